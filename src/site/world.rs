//! `world.txt`: what the page loads, beside the C64's own files.
//!
//! `crazy-tools site` writes the map, the key and every texture the map
//! can show as the bytes the C64 loads (§5.1–5.2: `$c000`, `$5000`,
//! `$8000` PRGs), and this one text file naming them with what the bytes
//! do not say: the map's size, the animations (§5.3.3's `Animate`), the
//! start pose and the pens' colours. The page hands the text to the
//! WebAssembly, which parses it here, asks for the files it names and
//! reads them with the same code `preview` uses.
//!
//! ```text
//! # crazy-tools site: the world this page shows
//! map arena1.map 64x64
//! key arena1.key
//! texture 1 t001.bitmap
//! animate 127=48,49,50,51/4
//! start 640 896 16
//! pens #000000 #626262 #898989 #adadad
//! ```

use crate::c64::palette::Rgb;
use crate::error::{Error, Result};
use crate::fixed::Fx;
use crate::map::MapSize;
use crate::raycast::Pose;
use crate::textures::Animation;
use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::path::Path;

/// The most bytes a `world.txt` may have: a line for each of the 236
/// textures and 127 animated values is far less.
pub const MAX_WORLD_BYTES: usize = 64 * 1024;

/// The world a page shows: the files it loads and what they do not say.
#[derive(Debug, Clone, PartialEq)]
pub struct World {
    /// The map's file (a `$c000` PRG) and its size.
    pub map: (String, MapSize),
    /// The key's file (a `$5000` PRG).
    pub key: String,
    /// Each texture number's file (an `$8000` `.bitmap`).
    pub textures: BTreeMap<u8, String>,
    /// The animated map values, as the texture list's `animate` lines.
    pub animations: Vec<Animation>,
    /// Where the page starts.
    pub start: Pose,
    /// The four pens' colours.
    pub pens: [Rgb; 4],
}

impl World {
    /// Every file the world names: the map, the key, then the textures in
    /// number order.
    pub fn files(&self) -> Vec<&str> {
        let mut f = vec![self.map.0.as_str(), self.key.as_str()];
        f.extend(self.textures.values().map(String::as_str));
        f
    }

    /// The text [`World::parse`] reads back.
    pub fn to_text(&self) -> String {
        let mut s = String::from("# crazy-tools site: the world this page shows (the files are the C64's)\n");
        let (name, size) = &self.map;
        let _ = writeln!(s, "map {name} {}x{}", size.w, size.h);
        let _ = writeln!(s, "key {}", self.key);
        for (n, f) in &self.textures {
            let _ = writeln!(s, "texture {n} {f}");
        }
        for a in &self.animations {
            let _ = writeln!(s, "animate {a}");
        }
        let p = self.start;
        let _ = writeln!(s, "start {} {} {}", p.x.raw(), p.y.raw(), p.theta);
        let pens: Vec<String> = self
            .pens
            .iter()
            .map(|[r, g, b]| format!("#{r:02x}{g:02x}{b:02x}"))
            .collect();
        let _ = writeln!(s, "pens {}", pens.join(" "));
        s
    }

    /// Parses a `world.txt`; errors name `path` and the `line:col`.
    pub fn parse(path: &Path, text: &str) -> Result<World> {
        if text.len() > MAX_WORLD_BYTES {
            return Err(Error::input(
                path,
                format!(
                    "{} bytes is more than a world file's {MAX_WORLD_BYTES}",
                    text.len()
                ),
            ));
        }
        let mut map = None;
        let mut key = None;
        let mut textures = BTreeMap::new();
        let mut animations: Vec<Animation> = Vec::new();
        let mut start = None;
        let mut pens = None;
        for (i, line) in text.lines().enumerate() {
            let words: Vec<(usize, &str)> = words(uncommented(line)).collect();
            let Some(&(col, word)) = words.first() else {
                continue;
            };
            let at = |col: usize| format!("{}:{}", i + 1, col);
            let args: Vec<&str> = words[1..].iter().map(|w| w.1).collect();
            let want = |n: usize| -> Result<()> {
                if args.len() == n {
                    Ok(())
                } else {
                    Err(Error::input_at(
                        path,
                        at(col),
                        format!("'{word}' takes {n} values, found {}", args.len()),
                    ))
                }
            };
            let bad = |k: usize, msg: String| Error::input_at(path, at(words[k + 1].0), msg);
            match word {
                "map" => {
                    want(2)?;
                    let size: MapSize = args[1]
                        .parse()
                        .map_err(|e| bad(1, format!("'{}': {e}", args[1])))?;
                    map = Some((file_name(args[0]).map_err(|e| bad(0, e))?, size));
                }
                "key" => {
                    want(1)?;
                    key = Some(file_name(args[0]).map_err(|e| bad(0, e))?);
                }
                "texture" => {
                    want(2)?;
                    let n: u8 = args[0]
                        .parse()
                        .ok()
                        .filter(|n| (crate::c64::MIN_TEXTURE..=crate::c64::MAX_TEXTURE).contains(n))
                        .ok_or_else(|| bad(0, format!("'{}' is not a texture number 1..236", args[0])))?;
                    textures.insert(n, file_name(args[1]).map_err(|e| bad(1, e))?);
                }
                "animate" => {
                    want(1)?;
                    let a = Animation::parse(args[0]).map_err(|e| bad(0, e))?;
                    if animations.iter().any(|b| b.value == a.value) {
                        return Err(bad(0, format!("value {} is animated twice", a.value)));
                    }
                    animations.push(a);
                }
                "start" => {
                    want(3)?;
                    let mut raw = [0i32; 2];
                    for (k, r) in raw.iter_mut().enumerate() {
                        *r = args[k]
                            .parse::<u16>()
                            .map_err(|_| bad(k, format!("'{}' is not an 8.8 position 0..65535", args[k])))?
                            .into();
                    }
                    let theta =
                        args[2].parse::<u8>().ok().filter(|&t| t < 64).ok_or_else(|| {
                            bad(2, format!("theta '{}' is not a whole number 0..63", args[2]))
                        })?;
                    start = Some(Pose {
                        x: Fx(raw[0]),
                        y: Fx(raw[1]),
                        theta,
                    });
                }
                "pens" => {
                    want(4)?;
                    let mut p = [[0u8; 3]; 4];
                    for (k, pen) in p.iter_mut().enumerate() {
                        *pen = hex_colour(args[k])
                            .ok_or_else(|| bad(k, format!("'{}' is not a colour #rrggbb", args[k])))?;
                    }
                    pens = Some(p);
                }
                _ => {
                    return Err(Error::input_at(
                        path,
                        at(col),
                        format!("'{word}': expected map, key, texture, animate, start or pens"),
                    ));
                }
            }
        }
        let missing = |what: &str| Error::input(path, format!("the world has no '{what}' line"));
        let world = World {
            map: map.ok_or_else(|| missing("map"))?,
            key: key.ok_or_else(|| missing("key"))?,
            textures,
            animations,
            start: start.ok_or_else(|| missing("start"))?,
            pens: pens.ok_or_else(|| missing("pens"))?,
        };
        for a in &world.animations {
            if let Some(t) = a.textures.iter().find(|t| !world.textures.contains_key(t)) {
                return Err(Error::input(
                    path,
                    format!("animation {a} names texture {t}, which no 'texture' line gives"),
                ));
            }
        }
        Ok(world)
    }
}

/// `line` up to its comment: a `#` at the line's start, or a word `#` (a
/// `#` between spaces or before the line's end). A colour (`#813338`) is
/// not one.
fn uncommented(line: &str) -> &str {
    let b = line.as_bytes();
    let end = (0..b.len())
        .find(|&i| {
            let starts_word = i == 0 || b[i - 1].is_ascii_whitespace();
            let alone = b.get(i + 1).is_none_or(u8::is_ascii_whitespace);
            b[i] == b'#' && starts_word && (i == 0 || alone)
        })
        .unwrap_or(b.len());
    &line[..end]
}

/// The words of a line with their 1-based columns.
fn words(line: &str) -> impl Iterator<Item = (usize, &str)> {
    line.split_ascii_whitespace()
        .map(move |w| (w.as_ptr() as usize - line.as_ptr() as usize + 1, w))
}

/// A plain file name (letters, digits, `.`, `-`, `_`; not starting with
/// `.`): what `world.txt` may name, so the page fetches only from its own
/// folder.
pub fn is_plain_name(s: &str) -> bool {
    !s.is_empty()
        && !s.starts_with('.')
        && s.bytes()
            .all(|b| b.is_ascii_alphanumeric() || matches!(b, b'.' | b'-' | b'_'))
}

/// A file beside `world.txt` ([`is_plain_name`]).
fn file_name(s: &str) -> std::result::Result<String, String> {
    if is_plain_name(s) {
        Ok(s.to_string())
    } else {
        Err(format!(
            "'{s}' is not a plain file name (letters, digits, '.', '-', '_'; not starting with '.')"
        ))
    }
}

fn hex_colour(s: &str) -> Option<Rgb> {
    let h = s.strip_prefix('#')?;
    if h.len() != 6 || !h.bytes().all(|b| b.is_ascii_hexdigit()) {
        return None;
    }
    let v = u32::from_str_radix(h, 16).ok()?;
    Some([(v >> 16) as u8, (v >> 8) as u8, v as u8])
}

#[cfg(test)]
mod tests {
    use super::*;

    fn world() -> World {
        World {
            map: ("arena1.map".into(), MapSize { w: 64, h: 64 }),
            key: "arena1.key".into(),
            textures: BTreeMap::from([(1, "t001.bitmap".into()), (48, "t048.bitmap".into())]),
            animations: vec![Animation::parse("127=48,1/4").unwrap()],
            start: Pose::SEED_START,
            pens: [
                [0, 0, 0],
                [0x62, 0x62, 0x62],
                [0x89, 0x89, 0x89],
                [0xad, 0xad, 0xad],
            ],
        }
    }

    #[test]
    fn a_world_reads_back_as_written() {
        let w = world();
        let text = w.to_text();
        assert_eq!(World::parse(Path::new("world.txt"), &text).unwrap(), w);
        // Comments at the ends of lines, after colours too.
        let commented = text.replace('\n', " # a comment\n");
        assert_eq!(World::parse(Path::new("world.txt"), &commented).unwrap(), w);
        assert_eq!(
            w.files(),
            ["arena1.map", "arena1.key", "t001.bitmap", "t048.bitmap"]
        );
    }

    #[test]
    fn bad_worlds_name_the_line_and_column() {
        let good = world().to_text();
        for (from, to, needle) in [
            (
                "map arena1.map",
                "map ../x.map",
                "w:2:5: '../x.map' is not a plain file name",
            ),
            ("64x64", "64", "w:2:16: '64':"),
            ("texture 1 ", "texture 0 ", "w:4:9: '0' is not a texture number"),
            (
                "start 512",
                "start 512 3 99 2",
                "w:7:1: 'start' takes 3 values, found 6",
            ),
            ("start 512 1011 16", "start 512 1011 64", "w:7:16: theta '64'"),
            ("#000000", "#00000g", "w:8:6: '#00000g' is not a colour"),
            ("key arena1.key", "door x", "w:3:1: 'door': expected map"),
            ("key arena1.key", "", "w: the world has no 'key' line"),
            ("127=48,1/4", "127=48,2/4", "animation 127=48,2/4 names texture 2"),
        ] {
            assert!(good.contains(from), "{from}");
            let text = good.replacen(from, to, 1);
            let e = World::parse(Path::new("w"), &text).unwrap_err().to_string();
            assert!(e.contains(needle), "{e} lacks {needle}");
        }
        let big = "#".repeat(MAX_WORLD_BYTES + 1);
        assert!(World::parse(Path::new("w"), &big).is_err());
    }
}
