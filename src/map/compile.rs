//! Compiling a text map with its symbol table to the map and key, and the
//! way back (see the module docs of `map` for the formats and the choices).

use super::{KEY_ENTRIES, Key, Map, MapSize, Symbol, SymbolTable, symbols};
use crate::c64::{MAX_TEXTURE, MIN_TEXTURE};
use crate::error::{Error, Problem, Result, show_char};
use std::path::Path;

/// The lines of a text map: split at LF (a CR before it is the line's,
/// taken off where the line is read), without the final newline and
/// without empty lines at the end, as an editor leaves them.
pub fn text_lines(text: &str) -> Vec<&str> {
    let mut lines: Vec<&str> = text.split('\n').collect();
    while lines.last().is_some_and(|l| l.is_empty() || *l == "\r") {
        lines.pop();
    }
    lines
}

/// The map file row that text line `line` (1-based, top line = 1) becomes:
/// `h - line`, the seed's `mapy = 64 - y` turned around.
pub const fn file_row_of_text_line(line: usize, h: usize) -> usize {
    h - line
}

/// Something worth saying that does not stop the build.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Warning {
    /// The file it is about and the place, formatted as errors are.
    pub msg: String,
}

/// The result of compiling a map.
#[derive(Debug, Clone)]
pub struct Compiled {
    /// The map.
    pub map: Map,
    /// The key.
    pub key: Key,
    /// Symbols the map never uses.
    pub warnings: Vec<Warning>,
}

/// Options of [`compile`].
#[derive(Debug, Clone, Copy, Default)]
pub struct CompileOptions {
    /// Map size.
    pub size: MapSize,
    /// Accept empty squares on the outer ring.
    pub allow_open_border: bool,
}

/// Compiles a text map (`map_text`, read from `map_path`) with `table`.
pub fn compile(
    map_path: &Path,
    map_text: &str,
    table: &SymbolTable,
    opt: CompileOptions,
) -> Result<Compiled> {
    let MapSize { w, h } = opt.size;
    let lines = text_lines(map_text);
    if lines.len() != h {
        let at = format!("{}:1", lines.len().min(h) + 1);
        return Err(Error::problem(
            map_path,
            Some(at),
            Problem::LineCount {
                got: lines.len(),
                w,
                h,
            },
        ));
    }
    let mut cells = vec![0u8; w * h];
    for (i, raw) in lines.iter().enumerate() {
        let line_no = i + 1;
        let line = raw.strip_suffix('\r').unwrap_or(raw);
        for (col, ch) in line.chars().enumerate() {
            let bad = match ch {
                '\t' => Some("a tab"),
                c if c.is_control() => Some("a control character"),
                c if !c.is_ascii() => Some("a non-ASCII character"),
                _ => None,
            };
            if let Some(what) = bad {
                return Err(Error::input_at(
                    map_path,
                    format!("{line_no}:{}", col + 1),
                    format!(
                        "{what} ('{}') in the map: use spaces and the table's symbols",
                        ch.escape_default()
                    ),
                ));
            }
        }
        let n = line.len();
        if n != w {
            // Spaces past the end are invisible in an editor: say so.
            let trailing = |l: &str| l.len() - l.trim_end_matches(' ').len();
            let first = lines[0].strip_suffix('\r').unwrap_or(lines[0]);
            let why = if n > w && trailing(line) >= n - w {
                format!(": {} trailing spaces", n - w)
            } else if n < w && trailing(first) > 0 && line_no > 1 {
                format!(
                    " (the first line's, which has {} trailing spaces)",
                    trailing(first)
                )
            } else {
                String::new()
            };
            return Err(Error::input_at(
                map_path,
                format!("{line_no}:{}", n.min(w) + 1),
                format!("line {line_no} is {n} characters long, expected {w}{why}"),
            ));
        }
        let y = file_row_of_text_line(line_no, h);
        for (x, ch) in line.bytes().enumerate() {
            if ch == b' ' {
                continue;
            }
            let s = table.get(ch).ok_or_else(|| {
                Error::problem(
                    map_path,
                    Some(format!("{line_no}:{}", x + 1)),
                    Problem::UnknownSymbol(ch),
                )
            })?;
            cells[y * w + x] = s.value;
        }
    }
    let map = Map {
        size: opt.size,
        cells,
    };
    if !opt.allow_open_border {
        map.check_border(map_path, true)?;
    }
    let mut key = Key::default();
    key.set_room_size(opt.size);
    let mut warnings = Vec::new();
    for s in &table.symbols {
        key.x[s.value as usize] = s.x_texture;
        key.y[s.value as usize] = s.y_texture;
        if !map_text.as_bytes().contains(&s.ch) {
            warnings.push(Warning {
                msg: format!(
                    "symbol {} (table line {}) is not used in the map",
                    show_char(s.ch),
                    s.line
                ),
            });
        }
    }
    Ok(Compiled { map, key, warnings })
}

/// The characters [`decompile`] gives map values, in order of preference:
/// digits first (the seed's walls are 1..6), then letters, then the rest of
/// printable ASCII except the ones a symbol table must quote.
const DECOMPILE_SYMBOLS: &[u8] =
    b"123456789abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ0!\"$%&()*+-./:;<=>?@[\\]^_`{|}~#',";

/// Turns a map and key back into a text map and a symbol table that compile
/// to the same bytes (with [`CompileOptions::allow_open_border`] when the
/// map's border is open). The key must give the map's size
/// ([`Key::room_size`]).
pub fn decompile(map_path: &Path, key_path: &Path, map: &Map, key: &Key) -> Result<(String, SymbolTable)> {
    if key.room_size(key_path)? != map.size {
        let k = key.room_size(key_path)?;
        return Err(Error::input_at(
            key_path,
            "byte 2",
            format!(
                "the key gives a {}x{} room, the map is {}x{}",
                k.w, k.h, map.size.w, map.size.h
            ),
        ));
    }
    let mut values: Vec<u8> = Vec::new();
    for (i, &v) in map.cells.iter().enumerate() {
        if v > symbols::MAX_VALUE {
            return Err(Error::input_at(
                map_path,
                format!("byte {}", i + 2),
                format!(
                    "map value {v} is above {}: the key has no entry for it",
                    symbols::MAX_VALUE
                ),
            ));
        }
        if v != 0 && !values.contains(&v) {
            values.push(v);
        }
    }
    // Value 0's entries hold the room's size, not textures.
    for v in 1..KEY_ENTRIES as u8 {
        if (key.x[v as usize] != 0 || key.y[v as usize] != 0) && !values.contains(&v) {
            values.push(v);
        }
    }
    values.sort_unstable();
    if values.len() > DECOMPILE_SYMBOLS.len() {
        return Err(Error::input(
            map_path,
            format!(
                "{} different values, more than the {} printable symbols",
                values.len(),
                DECOMPILE_SYMBOLS.len()
            ),
        ));
    }
    let mut table = SymbolTable::default();
    for (i, &v) in values.iter().enumerate() {
        let (xt, yt) = (key.x[v as usize], key.y[v as usize]);
        let range = MIN_TEXTURE..=MAX_TEXTURE;
        if !range.contains(&xt) || !range.contains(&yt) {
            return Err(Error::input_at(
                key_path,
                format!(
                    "byte {}",
                    2 + v as usize + if range.contains(&xt) { KEY_ENTRIES } else { 0 }
                ),
                format!(
                    "value {v} has textures ({xt},{yt}); a symbol needs both in {MIN_TEXTURE}..{MAX_TEXTURE}"
                ),
            ));
        }
        table.symbols.push(Symbol {
            ch: DECOMPILE_SYMBOLS[i],
            value: v,
            x_texture: xt,
            y_texture: yt,
            line: i + 2,
        });
    }
    let MapSize { w, h } = map.size;
    let mut text = String::with_capacity((w + 1) * h);
    for line in 1..=h {
        let y = file_row_of_text_line(line, h);
        for x in 0..w {
            let v = map.at(x, y);
            text.push(if v == 0 {
                ' '
            } else {
                table
                    .symbols
                    .iter()
                    .find(|s| s.value == v)
                    .map_or(' ', |s| s.ch as char)
            });
        }
        text.push('\n');
    }
    Ok((text, table))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn table(t: &str) -> SymbolTable {
        SymbolTable::parse(Path::new("t.sym"), t).unwrap()
    }

    fn small(rows: &[&str]) -> String {
        rows.iter().map(|r| format!("{r}\n")).collect()
    }

    const OPT: CompileOptions = CompileOptions {
        size: MapSize { w: 4, h: 3 },
        allow_open_border: false,
    };

    #[test]
    fn the_last_text_line_is_row_zero() {
        assert_eq!(file_row_of_text_line(64, 64), 0);
        assert_eq!(file_row_of_text_line(1, 64), 63);
        let t = table("1 1 1 1\n2 2 2 2\n3 3 5 6\n");
        let c = compile(Path::new("m"), &small(&["1111", "3  1", "2222"]), &t, OPT).unwrap();
        assert_eq!(c.map.cells, [2, 2, 2, 2, 3, 0, 0, 1, 1, 1, 1, 1]);
        let bytes = c.map.to_prg().to_bytes();
        assert_eq!(&bytes[..2], &[0x00, 0xc0]);
        // In the seed's 64x64 array, byte 2 + 64*y + x: square (0, 1) is
        // the '3'; the squares outside the 4x3 room are the corner's 2.
        assert_eq!(bytes.len(), 4098);
        assert_eq!(bytes[2 + 64], 3);
        assert_eq!((bytes[2 + 4], bytes[2 + 64 * 3]), (2, 2));
    }

    #[test]
    fn the_key_is_indexed_by_value_x_then_y() {
        let t = table("1 1 1 1\n'r', 48, 4, 5\n");
        let c = compile(Path::new("m"), &small(&["1111", "1  1", "1r11"]), &t, OPT).unwrap();
        let b = c.key.to_prg().to_bytes();
        assert_eq!(b.len(), 258);
        assert_eq!(&b[..2], &[0x00, 0x50]);
        assert_eq!(b[2 + 48], 4);
        assert_eq!(b[2 + 128 + 48], 5);
        assert_eq!(b[2 + 1], 1);
        // Value 0's entries hold the room's size, 4x3.
        assert_eq!((b[2], b[2 + 128]), (4, 3));
        assert_eq!(b.iter().skip(2).filter(|&&v| v != 0).count(), 6);
    }

    #[test]
    fn map_errors_name_line_and_column() {
        let t = table("1 1 1 1\n");
        let p = Path::new("m.txt");
        let cases: &[(&[&str], &str)] = &[
            (
                &["1111", "1Q 1", "1111"],
                "m.txt:2:2: symbol 'Q' is not in the symbol table",
            ),
            (&["1111", "1  1"], "m.txt:3:1: the map has 2 lines, expected 3"),
            (
                &["1111", "1  1", "1111", "1111"],
                "the map has 4 lines, expected 3",
            ),
            (
                &["1111", "1  11", "1111"],
                "m.txt:2:5: line 2 is 5 characters long, expected 4",
            ),
            (&["1111", "1 1", "1111"], "m.txt:2:4: line 2 is 3 characters long"),
            (&["1111", "1\t 1", "1111"], "m.txt:2:2: a tab"),
            (&["1111", "1\u{1} 1", "1111"], "a control character ('\\u{1}')"),
            (&["1111", "1é1", "1111"], "m.txt:2:2: a non-ASCII character"),
            (
                &["1 11", "1  1", "11 1"],
                "m.txt:1:2: open border: the outer ring has empty squares at 1:2, 3:3",
            ),
        ];
        for (rows, needle) in cases {
            let e = compile(p, &small(rows), &t, OPT).unwrap_err().to_string();
            assert!(e.contains(needle), "{rows:?}: {e}");
        }
        let open = compile(
            p,
            &small(&["1 11", "1  1", "1111"]),
            &t,
            CompileOptions {
                allow_open_border: true,
                ..OPT
            },
        );
        assert!(open.is_ok());
    }

    #[test]
    fn crlf_and_no_final_newline_are_accepted() {
        let t = table("1 1 1 1\n");
        let a = compile(Path::new("m"), "1111\r\n1  1\r\n1111\r\n", &t, OPT).unwrap();
        let b = compile(Path::new("m"), "1111\n1  1\n1111", &t, OPT).unwrap();
        assert_eq!(a.map, b.map);
    }

    #[test]
    fn unused_symbols_warn() {
        let t = table("1 1 1 1\nz 9 9 9\n");
        let c = compile(Path::new("m"), &small(&["1111", "1  1", "1111"]), &t, OPT).unwrap();
        assert_eq!(c.warnings.len(), 1);
        assert!(c.warnings[0].msg.contains("'z' (table line 2) is not used"));
        assert_eq!(c.key.x[9], 9, "the key is filled from the whole table");
    }

    #[test]
    fn decompile_round_trips() {
        let t = table("5 5 5 5\n'r', 48, 4, 5\nq 9 2 3\n");
        let c = compile(Path::new("m"), &small(&["5555", "5r 5", "5555"]), &t, OPT).unwrap();
        let (text, t2) = decompile(Path::new("m"), Path::new("k"), &c.map, &c.key).unwrap();
        let c2 = compile(
            Path::new("m2"),
            &text,
            &SymbolTable::parse(Path::new("t2"), &t2.to_text()).unwrap(),
            OPT,
        )
        .unwrap();
        assert_eq!(c2.map, c.map);
        assert_eq!(c2.key, c.key);
    }
}
