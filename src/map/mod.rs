//! `crazy-tools mapmake`: a text map and a symbol table to Crazy's map and
//! key files, and back.
//!
//! Replaces the seed's `mapmaker.m` (CRAZY write-up, appendix A.3); the file
//! layout and what the engine expects are in §5.2 and §4.3, the rule for
//! sizes other than 64x64 in docs/formats.md.
//!
//! * The text map has `H` lines of `W` characters (64x64 by default, up to
//!   128x128 as §5.2 allows). The **first** line is the top of the map, the
//!   highest y: as in `mapmaker.m` (`mapy = 64-y`), the last text line
//!   becomes row y = 0 ([`file_row_of_text_line`]). A space is an empty
//!   square.
//! * The map file is memory as Crazy reads it: load address `$c000`, row y
//!   at [`MapSize::row_address`], x = 0..W-1 within a row. A map of at most
//!   64x64 is placed in the seed's 64x64 array (4,098 bytes, rows 64 bytes
//!   apart, the tables `tables5100-5fff` loads at `$5e00`/`$5e80` find
//!   them), the squares outside the room solid ([`Map::filler`]). A wider or
//!   taller map has rows of W bytes one after the other, and a row table
//!   file for `$5e00`/`$5e80` ([`row_table`]).
//! * The key file: load address `$5000`, then 128 x-side textures indexed by
//!   map value (`xmaptex`, `$5000`), then 128 y-side textures (`ymaptex`,
//!   `$5080`); entries of values no symbol has are 0. The entries of value
//!   0, the empty square, which Crazy never reads (§4.3: a 0 is no hit),
//!   hold the room's W and H ([`Key::room_size`]; 0 for 64, as the seed's
//!   keys have it).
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
use crate::c64::{KEY_LOAD, MAP_AREA_BYTES, MAP_LOAD, MAP_ROW_ENTRIES, MAP_ROWS_LO, SEED_MAP_SIDE};
use crate::error::{BorderGaps, Error, Problem, Result};
use std::path::Path;
pub use symbols::{Symbol, SymbolTable};

/// Entries per side of the key (§5.2: `$5000-$507f`, `$5080-$50ff`).
pub const KEY_ENTRIES: usize = 128;
/// Largest map side (§5.2: "up to 128x128").
pub const MAX_SIDE: usize = 128;
/// The longest `.map` file: its load address and 128x128 squares (a map of
/// at most 64x64 is 4,098 bytes, a larger one 2 + W·H).
pub const MAX_MAP_FILE_BYTES: usize = 2 + MAX_SIDE * MAX_SIDE;
/// A `.key` file's length: its load address and both tables.
pub const KEY_FILE_BYTES: usize = 2 + 2 * KEY_ENTRIES;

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
        let lines = compile::text_lines(text);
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

    /// The map fits the seed's 64x64 array (§4.3), where the tables
    /// `tables5100-5fff` loads find its rows.
    pub fn in_seed_array(self) -> bool {
        self.w <= SEED_MAP_SIDE && self.h <= SEED_MAP_SIDE
    }

    /// Bytes from one row to the next in memory: 64 in the seed's array,
    /// else W (rows one after the other).
    pub fn row_stride(self) -> usize {
        if self.in_seed_array() {
            SEED_MAP_SIDE
        } else {
            self.w
        }
    }

    /// Data bytes of the `.map` file: the whole 64x64 array (4,096), or
    /// W·H.
    pub fn file_bytes(self) -> usize {
        if self.in_seed_array() {
            SEED_MAP_SIDE * SEED_MAP_SIDE
        } else {
            self.w * self.h
        }
    }

    /// Where Crazy finds row `y` (below [`MAX_SIDE`]): the address the row
    /// tables give it, `$c000 + stride·y`.
    pub fn row_address(self, y: usize) -> u16 {
        // At most $c000 + 127·128 = $ff80: no overflow.
        MAP_LOAD + (self.row_stride() * y) as u16
    }

    /// The map's bytes run past `$cfff`, into the I/O area and under the
    /// KERNAL ROM (§5.2: "switch out ROM at $d000-$ffff").
    pub fn runs_past_cfff(self) -> bool {
        self.file_bytes() > MAP_AREA_BYTES
    }
}

/// Refuses a map whose bytes run past `$cfff` (see
/// [`MapSize::runs_past_cfff`]) unless `rom_out` (the `--rom-out` option)
/// says the game switches ROM and I/O out at `$d000-$ffff`: a map read
/// there with them banked in is the VIC's registers and the KERNAL's code.
/// `path` is the map's file, named in the error.
pub fn check_fits(path: &Path, size: MapSize, rom_out: bool) -> Result<()> {
    if !size.runs_past_cfff() || rom_out {
        return Ok(());
    }
    Err(Error::input(
        path,
        format!(
            "a {}x{} map takes {} bytes from $c000, past $cfff (Crazy's map area, {MAP_AREA_BYTES} bytes): \
             --rom-out puts it at $c000-${:04x} for a game that switches ROM and I/O out at $d000-$ffff",
            size.w,
            size.h,
            size.file_bytes(),
            u32::from(MAP_LOAD) + size.file_bytes() as u32 - 1
        ),
    ))
}

/// The byte of the key that stands for a map side: the side, with 64 as 0
/// (what a 64x64 key has always held there).
fn side_byte(side: usize) -> u8 {
    if side == SEED_MAP_SIDE { 0 } else { side as u8 }
}

/// The row table file of a map outside the seed's 64x64 array: load
/// address `$5e00`, the low bytes of the 128 rows' addresses, then the high
/// bytes (`$5e80`), over the ones `tables5100-5fff` put there (§5.2). Rows
/// past the map's top give the top row's address, a wall when the border is
/// closed. `None` for a map in the seed's array: the library's tables find
/// it.
pub fn row_table(size: MapSize) -> Option<Prg> {
    if size.in_seed_array() {
        return None;
    }
    let addr = |y: usize| size.row_address(y.min(size.h - 1));
    let mut data: Vec<u8> = (0..MAP_ROW_ENTRIES).map(|y| addr(y).to_le_bytes()[0]).collect();
    data.extend((0..MAP_ROW_ENTRIES).map(|y| addr(y).to_le_bytes()[1]));
    Some(Prg::new(MAP_ROWS_LO, data))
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

    /// The value the squares of the seed's 64x64 array outside a smaller
    /// room hold: the room's corner square (0, 0), a wall of the room when
    /// its border is closed; with an open border, the first wall in row
    /// order; 1 in a map of no walls. Never 0: the raycaster does not check
    /// the edges (§5.2) and must meet a wall wherever it goes.
    pub fn filler(&self) -> u8 {
        self.cells.iter().copied().find(|&v| v != 0).unwrap_or(1)
    }

    /// The `.map` file: `$c000`, then memory as Crazy reads it (see
    /// [`MapSize::row_address`]; the squares of the 64x64 array outside a
    /// smaller room are [`Map::filler`]).
    pub fn to_prg(&self) -> Prg {
        let MapSize { w, h } = self.size;
        let stride = self.size.row_stride();
        let mut data = vec![self.filler(); self.size.file_bytes()];
        for y in 0..h {
            data[y * stride..y * stride + w].copy_from_slice(&self.cells[y * w..(y + 1) * w]);
        }
        Prg::new(MAP_LOAD, data)
    }

    /// Reads a `.map` file of the given size (the key's,
    /// [`Key::room_size`]). Outside a room smaller than 64x64 every square
    /// must be the [`Map::filler`] `to_prg` writes, so nothing in the file
    /// is lost when it is read.
    pub fn from_file_bytes(path: &Path, bytes: &[u8], size: MapSize) -> Result<Map> {
        let prg = Prg::parse_exact(path, bytes, MAP_LOAD, size.file_bytes())?;
        let MapSize { w, h } = size;
        let stride = size.row_stride();
        let mut cells = Vec::with_capacity(w * h);
        for y in 0..h {
            cells.extend_from_slice(&prg.data[y * stride..y * stride + w]);
        }
        let map = Map { size, cells };
        let filler = map.filler();
        if let Some(i) = (0..prg.data.len()).find(|&i| {
            let (x, y) = (i % stride, i / stride);
            (x >= w || y >= h) && prg.data[i] != filler
        }) {
            let (x, y) = (i % stride, i / stride);
            return Err(Error::input_at(
                path,
                format!("byte {}", i + 2),
                format!(
                    "square ({x}, {y}) of the 64x64 array is outside the {w}x{h} room the key gives \
                     and holds {}, not the filler {filler} mapmake writes there",
                    prg.data[i]
                ),
            ));
        }
        Ok(map)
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

    /// The room's size the key holds in the entries of value 0
    /// (`$5000` and `$5080`, which Crazy never reads): W and H, 0 for 64.
    /// A byte that is no side 3..128 is an error naming it.
    pub fn room_size(&self, path: &Path) -> Result<MapSize> {
        let side = |b: u8, offset: usize| -> Result<usize> {
            match b {
                0 => Ok(SEED_MAP_SIDE),
                3..=128 => Ok(b as usize),
                _ => Err(Error::input_at(
                    path,
                    format!("byte {offset}"),
                    format!(
                        "the key's entry for value 0 holds {b}: there the key gives the room's \
                         {} (3..{MAX_SIDE}, 0 for 64; docs/formats.md)",
                        if offset == 2 { "width" } else { "height" }
                    ),
                )),
            }
        };
        Ok(MapSize {
            w: side(self.x[0], 2)?,
            h: side(self.y[0], 2 + KEY_ENTRIES)?,
        })
    }

    /// The size of the map this key goes with: [`Key::room_size`], which
    /// `asked` (a `--size`), when given, must be.
    pub fn size_for(&self, path: &Path, asked: Option<MapSize>) -> Result<MapSize> {
        let room = self.room_size(path)?;
        match asked {
            Some(s) if s != room => Err(Error::input_at(
                path,
                "byte 2",
                format!(
                    "the key gives a {}x{} room, not the {}x{} asked for (a .map's size is its key's)",
                    room.w, room.h, s.w, s.h
                ),
            )),
            _ => Ok(room),
        }
    }

    /// Puts the room's size into the entries of value 0 (see
    /// [`Key::room_size`]).
    pub fn set_room_size(&mut self, size: MapSize) {
        self.x[0] = side_byte(size.w);
        self.y[0] = side_byte(size.h);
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

    /// Every size from 3x3 to 128x128 comes back from its files, and each
    /// square sits at its row's address plus its column.
    #[test]
    fn every_size_reads_back_from_its_files() {
        let p = Path::new("m");
        for w in (3..=MAX_SIDE).step_by(5).chain([64, 65, 128]) {
            for h in (3..=MAX_SIDE).step_by(7).chain([64, 65, 128]) {
                let size = MapSize { w, h };
                let cells: Vec<u8> = (0..w * h).map(|i| (i % 127 + 1) as u8).collect();
                let map = Map { size, cells };
                let bytes = map.to_prg().to_bytes();
                assert_eq!(bytes.len(), 2 + size.file_bytes());
                for (x, y) in [(0, 0), (w - 1, 0), (0, h - 1), (w - 1, h - 1), (w / 2, h / 3)] {
                    let at = (size.row_address(y) - MAP_LOAD) as usize + x;
                    assert_eq!(bytes[2 + at], map.at(x, y), "{w}x{h} ({x}, {y})");
                }
                assert_eq!(Map::from_file_bytes(p, &bytes, size).unwrap(), map);
                let mut key = Key::default();
                key.set_room_size(size);
                assert_eq!(key.room_size(p).unwrap(), size);
                let rows = row_table(size);
                assert_eq!(rows.is_none(), size.in_seed_array(), "{w}x{h}");
                if let Some(r) = rows {
                    let addr = |y: usize| u16::from_le_bytes([r.data[y], r.data[128 + y]]);
                    assert_eq!(addr(h - 1), size.row_address(h - 1));
                    assert_eq!(addr(127), size.row_address(h - 1));
                }
            }
        }
    }

    #[test]
    fn a_room_in_the_array_keeps_its_filler() {
        let p = Path::new("m");
        let map = Map {
            size: MapSize { w: 3, h: 3 },
            cells: vec![5, 5, 5, 5, 0, 5, 5, 5, 5],
        };
        let mut bytes = map.to_prg().to_bytes();
        assert!(bytes[2 + 3..].iter().all(|&v| v == 5 || v == 0));
        bytes[2 + 64 * 10 + 10] = 0;
        let e = Map::from_file_bytes(p, &bytes, map.size).unwrap_err().to_string();
        assert!(
            e.starts_with("m:byte 652: square (10, 10) of the 64x64 array is outside the 3x3 room"),
            "{e}"
        );
        let mut key = Key::default();
        key.x[0] = 2;
        let e = key.room_size(p).unwrap_err().to_string();
        assert!(
            e.starts_with("m:byte 2: the key's entry for value 0 holds 2"),
            "{e}"
        );
    }

    #[test]
    fn size_parses() {
        assert_eq!("128x96".parse::<MapSize>().unwrap(), MapSize { w: 128, h: 96 });
        assert!("129x64".parse::<MapSize>().is_err());
        assert!("64".parse::<MapSize>().is_err());
    }
}
