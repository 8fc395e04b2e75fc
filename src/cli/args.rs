//! Arguments shared by several subcommands, and the value parsers of every
//! structured option: clap checks each value (and its range) while parsing,
//! so a bad value is a usage error (exit 2) that names the option, before
//! any file is read.

use clap::Args;
use clap::builder::{PossibleValue, PossibleValuesParser, TypedValueParser};
use crazy_tools::c64::palette::{C64Palette, CRAZY_COLOURS, Colour, Rgb, parse_hex_rgb};
use crazy_tools::c64::{MAX_TEXTURE, MIN_TEXTURE};
use crazy_tools::dither::Strength;
use crazy_tools::named::Named;
use std::path::PathBuf;

/// What a `.map` of the wrong length is told (docs/formats.md): its size
/// is the key's, and the length follows from it.
pub const MAP_LENGTH_HINT: &str =
    "the size is the key's: a map of at most 64x64 is 4,098 bytes, a larger one 2 + W*H";

/// A parser for a [`Named`] enum: its names, each with its description in
/// `--help`.
pub fn choice<T: Named + Clone + Send + Sync>() -> impl TypedValueParser<Value = T> {
    PossibleValuesParser::new(
        T::all()
            .iter()
            .map(|v| PossibleValue::new(v.name()).help(v.about())),
    )
    .map(|s| crazy_tools::named::parse::<T>(&s).expect("clap checked the name"))
}

/// `--colors`' long help: the names it takes (a test keeps them equal to
/// [`Colour::all_names`]).
pub const COLORS_LONG_HELP: &str = "Four C64 colours for bit pairs 00,01,10,11 [default: black,red,blue,light-grey]

Each is a number 0..15 or a name: black, white, red, cyan, purple, green, blue, yellow, orange, brown, light-red, dark-grey, grey, light-green, light-blue, light-grey";

/// `-j`, on the commands that work in parallel.
#[derive(Debug, Args)]
pub struct Jobs {
    /// Worker threads, 1..=256 [default: one per core]
    #[arg(short = 'j', long, value_name = "n", value_parser = clap::value_parser!(u16).range(1..=super::MAX_JOBS as i64))]
    pub jobs: Option<u16>,
}

/// The four colours, by C64 colour names or numbers.
#[derive(Debug, Args)]
pub struct ColourArgs {
    /// Four C64 colours for bit pairs 00,01,10,11 [default: black,red,blue,light-grey]
    #[arg(long, value_name = "list", value_parser = colour_list, long_help = COLORS_LONG_HELP)]
    pub colors: Option<[Colour; 4]>,
    /// RGB values of the C64 colours
    #[arg(long, value_parser = choice::<C64Palette>(), value_name = "name", default_value_t = C64Palette::Colodore)]
    pub c64_palette: C64Palette,
}

impl ColourArgs {
    /// The four colours given (or Crazy's default).
    pub fn colours(&self) -> [Colour; 4] {
        self.colors.unwrap_or(CRAZY_COLOURS)
    }

    /// Their RGB in the chosen palette.
    pub fn rgb(&self) -> [Rgb; 4] {
        self.colours().map(|c| self.c64_palette.rgb(c))
    }
}

/// Splits `s` at commas into exactly four parts.
fn four(s: &str) -> Result<[&str; 4], String> {
    let parts: Vec<&str> = s.split(',').collect();
    parts
        .try_into()
        .map_err(|p: Vec<&str>| format!("needs exactly four colours, got {}", p.len()))
}

/// `--colors`: four C64 colours by name or number.
pub fn colour_list(s: &str) -> Result<[Colour; 4], String> {
    let parts = four(s)?;
    let mut out = [Colour::BLACK; 4];
    for (o, p) in out.iter_mut().zip(parts) {
        *o = Colour::parse(p).ok_or_else(|| {
            format!(
                "unknown colour '{}' (names: {}; or a number 0..15)",
                p.trim(),
                Colour::all_names()
            )
        })?;
    }
    Ok(out)
}

/// `--rgb`: four `rrggbb` colours.
pub fn rgb_list(s: &str) -> Result<[Rgb; 4], String> {
    let parts = four(s)?;
    let mut out = [[0u8; 3]; 4];
    for (o, p) in out.iter_mut().zip(parts) {
        *o = parse_hex_rgb(p)
            .ok_or_else(|| format!("'{}' is not a colour (write rrggbb in hex)", p.trim()))?;
    }
    Ok(out)
}

/// `--strength`: a fraction 0..1.
pub fn strength(s: &str) -> Result<Strength, String> {
    crazy_tools::dither::options::strength(s)
}

pub use crazy_tools::dither::options::{blur as blur_sigma, calm, max_passes, row_steps, shimmer_weight};

/// `X,Y` as two numbers.
fn pair<T: std::str::FromStr>(s: &str, what: &str) -> Result<(T, T), String> {
    let (a, b) = s.split_once(',').ok_or_else(|| "not X,Y".to_string())?;
    let num = |t: &str| {
        t.trim()
            .parse::<T>()
            .map_err(|_| format!("'{}' is not {what}", t.trim()))
    };
    Ok((num(a)?, num(b)?))
}

/// `--pos`: a position in map squares, `X,Y`.
pub fn position(s: &str) -> Result<(f64, f64), String> {
    let (x, y) = pair::<f64>(s, "a number")?;
    if !x.is_finite() || !y.is_finite() {
        return Err("not a finite position".into());
    }
    Ok((x, y))
}

/// The pose `--pos X,Y` (squares) and `--theta` give, the seed's start
/// for what is not given.
pub fn pose_of(pos: Option<(f64, f64)>, theta: Option<u8>) -> crazy_tools::raycast::Pose {
    use crazy_tools::fixed::Fx;
    use crazy_tools::raycast::Pose;
    let (x, y) = pos.map_or((Pose::SEED_START.x, Pose::SEED_START.y), |(x, y)| {
        (Fx::from_f64(x), Fx::from_f64(y))
    });
    Pose {
        x,
        y,
        theta: theta.unwrap_or(Pose::SEED_START.theta),
    }
}

/// `--raw-pos`: a position in the seed's 8.8 form, two integers 0..65535.
pub fn raw_position(s: &str) -> Result<(u16, u16), String> {
    pair::<u16>(s, "an integer 0..65535")
}

/// `--raw-dir`: the centre ray, raw 8.8, each component within ±16384 and
/// not both zero.
pub fn raw_dir(s: &str) -> Result<(i32, i32), String> {
    let (x, y) = pair::<i32>(s, "an integer")?;
    let m = crazy_tools::raycast::Fan::MAX_DIR;
    if x.abs() > m || y.abs() > m {
        return Err(format!("out of range -{m}..{m} (raw 8.8: 256 = 1.0)"));
    }
    if (x, y) == (0, 0) {
        return Err("not a direction".into());
    }
    Ok((x, y))
}

/// `--raw-cam`: the per-column step, raw 8.8, each component within ±204.
pub fn raw_cam(s: &str) -> Result<(i32, i32), String> {
    let (x, y) = pair::<i32>(s, "an integer")?;
    let m = crazy_tools::raycast::Fan::MAX_STEP;
    if x.abs() > m || y.abs() > m {
        return Err(format!("out of range -{m}..{m} (raw 8.8: 256 = 1.0)"));
    }
    Ok((x, y))
}

/// `--theta`: 0..63.
pub fn theta(s: &str) -> Result<u8, String> {
    let t: i64 = s.trim().parse().map_err(|_| "not a whole number".to_string())?;
    u8::try_from(t)
        .ok()
        .filter(|&t| t < 64)
        .ok_or_else(|| "out of range 0..63".to_string())
}

/// `--fov`: degrees, 10..150.
pub fn fov(s: &str) -> Result<f64, String> {
    let f: f64 = s.trim().parse().map_err(|_| "not a number".to_string())?;
    if !(10.0..=150.0).contains(&f) {
        return Err("out of range 10..150 degrees".into());
    }
    Ok(f)
}

/// `--texture N=PATH`.
pub fn texture(s: &str) -> Result<(u8, PathBuf), String> {
    let (n, p) = s.split_once('=').ok_or_else(|| "not N=PATH".to_string())?;
    let n: u8 = n
        .trim()
        .parse()
        .ok()
        .filter(|n| (MIN_TEXTURE..=MAX_TEXTURE).contains(n))
        .ok_or_else(|| format!("the number must be {MIN_TEXTURE}..{MAX_TEXTURE}"))?;
    if p.is_empty() {
        return Err("the path is empty".into());
    }
    Ok((n, PathBuf::from(p)))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parsers_refuse_what_is_out_of_range() {
        assert_eq!(theta("63"), Ok(63));
        assert!(theta("64").is_err() && theta("-1").is_err() && theta("x").is_err());
        assert_eq!(raw_position("512,1011"), Ok((512, 1011)));
        assert!(raw_position("512,70000").is_err() && raw_position("1.5,2").is_err());
        assert_eq!(position("2,3.5"), Ok((2.0, 3.5)));
        assert!(position("2").is_err() && position("inf,1").is_err());
        assert!(texture("0=a.png").is_err() && texture("237=a.png").is_err() && texture("5").is_err());
        assert_eq!(texture("5=a.png"), Ok((5, PathBuf::from("a.png"))));
        assert_eq!(
            colour_list("black,red,blue").unwrap_err(),
            "needs exactly four colours, got 3"
        );
        assert!(
            rgb_list("000000,c0311d,000096,zzzzzz")
                .unwrap_err()
                .contains("zzzzzz")
        );
        assert!(strength("1.5").is_err() && strength("0.5").is_ok());
        assert!(fov("200").is_err() && fov("90").is_ok());
    }

    #[test]
    fn colors_help_lists_every_name_colour_takes() {
        assert!(
            COLORS_LONG_HELP.ends_with(&format!("a name: {}", Colour::all_names())),
            "{COLORS_LONG_HELP}"
        );
    }
}
