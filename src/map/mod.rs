//! `crazy-tools mapmake`: a text map and a symbol table to Crazy's map and
//! key files, and back.
//!
//! Replaces the seed's `mapmaker.m` (CRAZY write-up, appendix A.3); the file
//! layout and what the engine expects are in §5.2 and §4.3.
//!
//! * The text map has `H` lines of `W` characters (64x64 by default, up to
//!   128x128 as §5.2 allows). The **first** line is the top of the map, the
//!   highest y: as in `mapmaker.m` (`mapy = 64-y`), the last text line
//!   becomes row y = 0 ([`file_row_of_text_line`]). A space is an empty
//!   square.
//! * The map file: load address `$c000`, then W·H bytes, row y = 0 first,
//!   x = 0..W-1 within a row. Byte `2 + W*y + x` is square (x, y).
//! * The key file: load address `$5000`, then 128 x-side textures indexed by
//!   map value (`xmaptex`, `$5000`), then 128 y-side textures (`ymaptex`,
//!   `$5080`); entries of values no symbol has are 0.
//!
//! **A choice the seed leaves open.** `mapmaker.m` writes a key entry only
//! for values that occur in the map. crazy-tools fills the key from the whole
//! table, so a game that changes squares or key entries at run time (Crazy's
//! `Animate()` rewrites the key) finds every defined texture; a symbol the
//! map never uses is reported as a warning.
//!
//! The seed's other quirks are refused with an error instead of copied:
//! unknown characters (which it turns into empty squares), symbols defined
//! twice (the last one wins), values of 128 and more (their key entries are
//! silently lost).

mod compile;
pub mod symbols;

pub use compile::{CompileOptions, Compiled, Warning, compile, decompile, file_row_of_text_line};

use crate::c64::prg::Prg;
use crate::c64::{KEY_LOAD, MAP_LOAD};
use crate::error::{BorderGaps, Error, Problem, Result};
use std::path::Path;
pub use symbols::{Symbol, SymbolTable};

/// Entries per side of the key (§5.2: `$5000-$507f`, `$5080-$50ff`).
pub const KEY_ENTRIES: usize = 128;
/// Largest map side (§5.2: "up to 128x128").
pub const MAX_SIDE: usize = 128;

/// Width and height of a map, in squares.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct MapSize {
    /// Squares across (x).
    pub w: usize,
    /// Squares up (y).
    pub h: usize,
}

impl Default for MapSize {
    fn default() -> Self {
        MapSize { w: 64, h: 64 }
    }
}

impl MapSize {
    /// The size a text map has: as many squares up as it has lines (a final
    /// newline ends the last one), as many across as its first line has
    /// characters. Sides outside 3..[`MAX_SIDE`] are refused here; lines of
    /// other lengths are [`compile`]'s to name.
    pub fn of_text(path: &Path, text: &str) -> Result<MapSize> {
        let mut lines: Vec<&str> = text.split('\n').collect();
        if lines.last() == Some(&"") {
            lines.pop();
        }
        let first = lines.first().copied().unwrap_or("");
        let w = first.strip_suffix('\r').unwrap_or(first).chars().count();
        let h = lines.len();
        if !(3..=MAX_SIDE).contains(&w) || !(3..=MAX_SIDE).contains(&h) {
            return Err(Error::input_at(
                path,
                "1:1",
                format!(
                    "the map is {w}x{h} ({h} lines, the first {w} characters long): \
                     sides are 3..{MAX_SIDE} squares"
                ),
            ));
        }
        Ok(MapSize { w, h })
    }

    /// The size a `.map` file of `len` bytes has when none is given: the
    /// square its squares make (258 bytes: 16x16), else the seed's 64x64,
    /// which then names the length it expected.
    pub fn of_map_file(len: usize) -> MapSize {
        let n = len.saturating_sub(2);
        let side = n.isqrt();
        if side * side == n && (3..=MAX_SIDE).contains(&side) {
            MapSize { w: side, h: side }
        } else {
            MapSize::default()
        }
    }
}

impl std::str::FromStr for MapSize {
    type Err = String;
    fn from_str(s: &str) -> std::result::Result<Self, String> {
        let (w, h) = s
            .split_once(['x', 'X'])
            .ok_or_else(|| format!("'{s}' is not WxH (for example 64x64)"))?;
        let side = |t: &str| -> std::result::Result<usize, String> {
            let n: usize = t
                .trim()
                .parse()
                .map_err(|_| format!("'{s}' is not WxH (for example 64x64)"))?;
            if !(3..=MAX_SIDE).contains(&n) {
                return Err(format!("map sides are 3..{MAX_SIDE} squares, not {n}"));
            }
            Ok(n)
        };
        Ok(MapSize {
            w: side(w)?,
            h: side(h)?,
        })
    }
}

/// A compiled map: square values, row y = 0 first.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Map {
    /// Its size.
    pub size: MapSize,
    /// `cells[y * w + x]`, y = 0 at the bottom.
    pub cells: Vec<u8>,
}

impl Map {
    /// The value of square (x, y).
    #[inline]
    pub fn at(&self, x: usize, y: usize) -> u8 {
        self.cells[y * self.size.w + x]
    }

    /// The `.map` file: `$c000`, then the cells.
    pub fn to_prg(&self) -> Prg {
        Prg::new(MAP_LOAD, self.cells.clone())
    }

    /// Reads a `.map` file of the given size.
    pub fn from_file_bytes(path: &Path, bytes: &[u8], size: MapSize) -> Result<Map> {
        let prg = Prg::parse_exact(path, bytes, MAP_LOAD, size.w * size.h)?;
        Ok(Map {
            size,
            cells: prg.data,
        })
    }

    /// The squares of the outer ring that are empty, as (x, y).
    pub fn border_gaps(&self) -> Vec<(usize, usize)> {
        let MapSize { w, h } = self.size;
        let mut gaps = Vec::new();
        // In text order (top line first, left to right) so messages read
        // like the file.
        for y in (0..h).rev() {
            for x in 0..w {
                let edge = x == 0 || y == 0 || x == w - 1 || y == h - 1;
                if edge && self.at(x, y) == 0 {
                    gaps.push((x, y));
                }
            }
        }
        gaps
    }

    /// The square holding 8.8 position (x, y) (raw 8.8: the square is
    /// `x >> 8`) is on the map and empty: where a player may stand.
    pub fn is_free(&self, x: i32, y: i32) -> bool {
        x >= 0
            && y >= 0
            && ((x >> 8) as usize) < self.size.w
            && ((y >> 8) as usize) < self.size.h
            && self.at((x >> 8) as usize, (y >> 8) as usize) == 0
    }

    /// Refuses a map whose outer ring has an empty square: the engine does
    /// not check map edges (§5.2) and would run off the map. `path` is the
    /// map's file; `text` says whether it is a text map (positions as
    /// `line:col`) or a `.map` file (positions as byte offsets).
    pub fn check_border(&self, path: &Path, text: bool) -> Result<()> {
        let squares = self.border_gaps();
        let Some(&first) = squares.first() else {
            return Ok(());
        };
        let gaps = BorderGaps {
            squares,
            w: self.size.w,
            h: self.size.h,
            text,
        };
        Err(Error::problem(
            path,
            Some(gaps.position(first)),
            Problem::OpenBorder(gaps),
        ))
    }
}

/// Which side of a square a ray hit: which axis its last step crossed
/// (§4.2), and so which half of the key textures it.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Side {
    /// A line x = const: the square's x side, textured from `xmaptex`.
    X,
    /// A line y = const: the y side, `ymaptex`.
    Y,
}

/// The key: x-side and y-side texture of each map value.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Key {
    /// `xmaptex` (`$5000`).
    pub x: [u8; KEY_ENTRIES],
    /// `ymaptex` (`$5080`).
    pub y: [u8; KEY_ENTRIES],
}

impl Default for Key {
    fn default() -> Self {
        Key {
            x: [0; KEY_ENTRIES],
            y: [0; KEY_ENTRIES],
        }
    }
}

impl Key {
    /// The texture number this key gives a hit on `value`'s `side` (§4.2:
    /// `xmaptex` for an x side, `ymaptex` for a y side); `None` for a value
    /// the key has no entry for.
    #[inline]
    pub fn texture_of(&self, value: u8, side: Side) -> Option<u8> {
        let table = match side {
            Side::X => &self.x,
            Side::Y => &self.y,
        };
        table.get(value as usize).copied()
    }

    /// The `.key` file: `$5000`, then `xmaptex`, then `ymaptex`.
    pub fn to_prg(&self) -> Prg {
        let mut data = self.x.to_vec();
        data.extend_from_slice(&self.y);
        Prg::new(KEY_LOAD, data)
    }

    /// Reads a `.key` file.
    pub fn from_file_bytes(path: &Path, bytes: &[u8]) -> Result<Key> {
        let prg = Prg::parse_exact(path, bytes, KEY_LOAD, 2 * KEY_ENTRIES)?;
        let mut k = Key::default();
        k.x.copy_from_slice(&prg.data[..KEY_ENTRIES]);
        k.y.copy_from_slice(&prg.data[KEY_ENTRIES..]);
        Ok(k)
    }
}

#[cfg(test)]
mod tests {
    #[test]
    fn the_key_puts_ymaptex_at_its_address() {
        let mut key = Key::default();
        key.x[5] = 9;
        key.y[5] = 7;
        let bytes = key.to_prg().to_bytes();
        let at = |addr: u16| bytes[2 + (addr - KEY_LOAD) as usize + 5];
        assert_eq!((at(KEY_LOAD), at(crate::c64::YMAPTEX)), (9, 7));
    }

    use super::*;

    #[test]
    fn size_parses() {
        assert_eq!("128x96".parse::<MapSize>().unwrap(), MapSize { w: 128, h: 96 });
        assert!("129x64".parse::<MapSize>().is_err());
        assert!("64".parse::<MapSize>().is_err());
    }
}
