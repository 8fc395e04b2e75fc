//! The 16 C64 colours: their numbers and names, and the RGB values of two
//! published measurements of the VIC-II's output.
//!
//! * `pepto` — Philip "Pepto" Timmermann, *Calculating the Color Palette of
//!   the VIC II* (2001), www.pepto.de/projects/colorvic/2001/. For years the
//!   palette most emulators and converters used.
//! * `colodore` — Pepto's 2017 revision measured from real PAL machines
//!   (www.colodore.com), the default of current tools and of crazy-tools:
//!   it is the nearer match to what a real C64 on a modern screen shows.

use std::fmt;

/// One of the C64's 16 colours, by its number (`$d021` value 0..15).
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub struct Colour(u8);

/// A colour as 8-bit sRGB.
pub type Rgb = [u8; 3];

/// Colour names, by number, in the spelling crazy-tools prints.
const NAMES: [&str; 16] = [
    "black",       // 0
    "white",       // 1
    "red",         // 2
    "cyan",        // 3
    "purple",      // 4
    "green",       // 5
    "blue",        // 6
    "yellow",      // 7
    "orange",      // 8
    "brown",       // 9
    "light-red",   // 10
    "dark-grey",   // 11  (Slang: gray1)
    "grey",        // 12  (Slang: gray2)
    "light-green", // 13
    "light-blue",  // 14
    "light-grey",  // 15  (Slang: gray3)
];

/// Other spellings accepted on the command line. The `grayN` names are the
/// ones the seed's Slang code uses (`InitBitmaps(black, red, blue, gray3)`).
const ALIASES: [(&str, u8); 12] = [
    ("violet", 4),
    ("pink", 10),
    ("dark-gray", 11),
    ("gray1", 11),
    ("grey1", 11),
    ("gray", 12),
    ("gray2", 12),
    ("grey2", 12),
    ("medium-grey", 12),
    ("light-gray", 15),
    ("gray3", 15),
    ("grey3", 15),
];

impl Colour {
    /// Black, colour 0.
    pub const BLACK: Colour = Colour(0);
    /// Red, colour 2.
    pub const RED: Colour = Colour(2);
    /// Blue, colour 6.
    pub const BLUE: Colour = Colour(6);
    /// Light grey, colour 15.
    pub const LIGHT_GREY: Colour = Colour(15);

    /// The colour numbered `n`, if `n < 16`.
    pub fn new(n: u8) -> Option<Colour> {
        (n < 16).then_some(Colour(n))
    }

    /// Its number, 0..15.
    pub fn number(self) -> u8 {
        self.0
    }

    /// Its name (`"light-grey"`).
    pub fn name(self) -> &'static str {
        NAMES[self.0 as usize]
    }

    /// Parses a name (any case, `_` or `-` or space between words, `gray` or
    /// `grey`) or a number 0..15.
    pub fn parse(s: &str) -> Option<Colour> {
        let t = s.trim().to_ascii_lowercase().replace(['_', ' '], "-");
        if let Ok(n) = t.parse::<u8>() {
            return Colour::new(n);
        }
        if let Some(i) = NAMES.iter().position(|n| *n == t) {
            return Some(Colour(i as u8));
        }
        ALIASES.iter().find(|(a, _)| *a == t).map(|&(_, n)| Colour(n))
    }

    /// All names, for error messages.
    pub fn all_names() -> String {
        NAMES.join(", ")
    }
}

impl fmt::Display for Colour {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

crate::named::named_enum! {
    /// A published set of RGB values for the 16 colours.
    #[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
    pub enum C64Palette {
        #[default]
        Colodore => "colodore", "Pepto 2017, measured on real PAL machines (the default)";
        Pepto => "pepto", "Pepto 2001, \"Calculating the color palette of the VIC II\"";
    }
}

impl C64Palette {
    /// The RGB value of `c` in this palette.
    pub fn rgb(self, c: Colour) -> Rgb {
        let table = match self {
            C64Palette::Colodore => &COLODORE,
            C64Palette::Pepto => &PEPTO,
        };
        table[c.0 as usize]
    }
}

/// Pepto 2001 (see the module docs).
pub const PEPTO: [Rgb; 16] = [
    [0x00, 0x00, 0x00], // black
    [0xff, 0xff, 0xff], // white
    [0x68, 0x37, 0x2b], // red
    [0x70, 0xa4, 0xb2], // cyan
    [0x6f, 0x3d, 0x86], // purple
    [0x58, 0x8d, 0x43], // green
    [0x35, 0x28, 0x79], // blue
    [0xb8, 0xc7, 0x6f], // yellow
    [0x6f, 0x4f, 0x25], // orange
    [0x43, 0x39, 0x00], // brown
    [0x9a, 0x67, 0x59], // light red
    [0x44, 0x44, 0x44], // dark grey
    [0x6c, 0x6c, 0x6c], // grey
    [0x9a, 0xd2, 0x84], // light green
    [0x6c, 0x5e, 0xb5], // light blue
    [0x95, 0x95, 0x95], // light grey
];

/// Colodore, Pepto 2017 (see the module docs).
pub const COLODORE: [Rgb; 16] = [
    [0x00, 0x00, 0x00], // black
    [0xff, 0xff, 0xff], // white
    [0x81, 0x33, 0x38], // red
    [0x75, 0xce, 0xc8], // cyan
    [0x8e, 0x3c, 0x97], // purple
    [0x56, 0xac, 0x4d], // green
    [0x2e, 0x2c, 0x9b], // blue
    [0xed, 0xf1, 0x71], // yellow
    [0x8e, 0x50, 0x29], // orange
    [0x55, 0x38, 0x00], // brown
    [0xc4, 0x6c, 0x71], // light red
    [0x4a, 0x4a, 0x4a], // dark grey
    [0x7b, 0x7b, 0x7b], // grey
    [0xa9, 0xff, 0x9f], // light green
    [0x70, 0x6d, 0xeb], // light blue
    [0xb2, 0xb2, 0xb2], // light grey
];

/// The four colours `InitBitmaps` gets in Crazy (§5.3.1: black, red, blue,
/// gray3), in bit-pair order 00, 01, 10, 11.
pub const CRAZY_COLOURS: [Colour; 4] = [Colour::BLACK, Colour::RED, Colour::BLUE, Colour::LIGHT_GREY];

/// `dither_test.m`'s "general colormap" (appendix A.2): the seed's own RGB
/// values, used by `--compat seed` when no colours are given.
pub const SEED_GENERAL_COLORMAP: [Rgb; 4] = [[0, 0, 0], [192, 49, 29], [0, 0, 150], [187, 187, 187]];

/// Parses `rrggbb` (an optional leading `#`).
pub fn parse_hex_rgb(s: &str) -> Option<Rgb> {
    let t = s.trim().trim_start_matches('#');
    if t.len() != 6 || !t.bytes().all(|b| b.is_ascii_hexdigit()) {
        return None;
    }
    let v = u32::from_str_radix(t, 16).ok()?;
    Some([(v >> 16) as u8, (v >> 8) as u8, v as u8])
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_numbers_and_aliases() {
        assert_eq!(Colour::parse("light-grey"), Some(Colour::LIGHT_GREY));
        assert_eq!(Colour::parse("Light_Gray"), Some(Colour::LIGHT_GREY));
        assert_eq!(Colour::parse("gray3"), Some(Colour::LIGHT_GREY));
        assert_eq!(Colour::parse("6"), Some(Colour::BLUE));
        assert_eq!(Colour::parse("16"), None);
        assert_eq!(Colour::parse("mauve"), None);
        for n in 0..16u8 {
            let c = Colour::new(n).unwrap();
            assert_eq!(Colour::parse(c.name()), Some(c));
        }
    }

    #[test]
    fn palettes_pin_a_few_entries() {
        assert_eq!(C64Palette::Pepto.rgb(Colour::RED), [0x68, 0x37, 0x2b]);
        assert_eq!(C64Palette::Colodore.rgb(Colour::BLUE), [0x2e, 0x2c, 0x9b]);
        assert_eq!(parse_hex_rgb("#c0311d"), Some([192, 49, 29]));
        assert_eq!(parse_hex_rgb("c0311"), None);
    }
}
