//! The symbol table: the seed's `mazeval` table as a text file.
//!
//! One entry per line, `SYMBOL VALUE X-TEXTURE Y-TEXTURE`, fields separated
//! by spaces or commas; `#` or `%` (Octave's comment, as the seed's table
//! uses: `'?',127,48,48 % animated texture`) to the end of a line is a
//! comment, outside quotes; blank lines are ignored. A symbol is one
//! printable ASCII character other than space, bare (`r 48 4 5`) or in
//! single quotes (`'r', 48, 4, 5` as in the seed); `#`, `%`, `'` and `,`
//! must be quoted (`'#'`, `'%'`, `'''`, `','`).
//!
//! **The seed's table as printed** (appendix A.3) reads with two repairs of
//! the PDF's OCR: it defines `'1'` twice (values 1 and 27: the second is
//! `'l'`, between `'k'` and `'m'`) and has `'0',78` between `'N'` and `'P'`
//! (an `'O'`). Left as printed, the duplicate `'1'` is refused, naming the
//! other line; `tests/fixtures/seed-mazeval.sym` is the repaired table.

use crate::c64::{MAX_TEXTURE, MIN_TEXTURE};
use crate::error::{Error, Result, show_char};
use std::path::Path;

/// Highest map value: the key holds 128 entries per side (§5.2), and 0 is
/// an empty square.
pub const MAX_VALUE: u8 = 127;

/// One line of the table.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Symbol {
    /// The character in the map.
    pub ch: u8,
    /// The map byte, 1..127.
    pub value: u8,
    /// Texture for hits on the square's x side (`xmaptex`).
    pub x_texture: u8,
    /// Texture for hits on the square's y side (`ymaptex`).
    pub y_texture: u8,
    /// 1-based line in the table file.
    pub line: usize,
}

/// A parsed and checked symbol table.
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct SymbolTable {
    /// Entries in file order.
    pub symbols: Vec<Symbol>,
}

impl SymbolTable {
    /// The entry for map character `ch`.
    pub fn get(&self, ch: u8) -> Option<&Symbol> {
        self.symbols.iter().find(|s| s.ch == ch)
    }

    /// Parses `text`, read from `path` (for messages), and checks it.
    pub fn parse(path: &Path, text: &str) -> Result<SymbolTable> {
        let mut symbols: Vec<Symbol> = Vec::new();
        for (i, raw) in text.split('\n').enumerate() {
            let line_no = i + 1;
            let line = raw.strip_suffix('\r').unwrap_or(raw);
            let fields = split_fields(path, line_no, line)?;
            if fields.is_empty() {
                continue;
            }
            let at = |col: usize| format!("{line_no}:{col}");
            if fields.len() != 4 {
                return Err(Error::input_at(
                    path,
                    at(fields[0].0),
                    format!(
                        "expected 'SYMBOL VALUE X-TEXTURE Y-TEXTURE', found {} field{}",
                        fields.len(),
                        if fields.len() == 1 { "" } else { "s" }
                    ),
                ));
            }
            let (scol, sym) = &fields[0];
            let ch = parse_symbol(sym).ok_or_else(|| {
                Error::input_at(
                    path,
                    at(*scol),
                    format!(
                        "'{}' is not a symbol: one printable character, quoted as 'x' if it is #, %, ' or ,",
                        sym.escape_default()
                    ),
                )
            })?;
            let num = |k: usize, what: &str, lo: u8, hi: u8| -> Result<u8> {
                let (col, f) = &fields[k];
                let n: i64 = f.parse().map_err(|_| {
                    Error::input_at(
                        path,
                        at(*col),
                        format!("{what} '{}' is not a number", f.escape_default()),
                    )
                })?;
                if n < lo as i64 || n > hi as i64 {
                    return Err(Error::input_at(
                        path,
                        at(*col),
                        format!("{what} {n} is outside {lo}..{hi}"),
                    ));
                }
                Ok(n as u8)
            };
            let value = num(1, "value", 1, MAX_VALUE)?;
            let x_texture = num(2, "x-texture", MIN_TEXTURE, MAX_TEXTURE)?;
            let y_texture = num(3, "y-texture", MIN_TEXTURE, MAX_TEXTURE)?;
            let s = Symbol {
                ch,
                value,
                x_texture,
                y_texture,
                line: line_no,
            };
            if let Some(prev) = symbols.iter().find(|p| p.ch == ch) {
                return Err(Error::input_at(
                    path,
                    at(*scol),
                    format!(
                        "symbol {} is already defined on line {}",
                        show_char(ch),
                        prev.line
                    ),
                ));
            }
            if let Some(prev) = symbols
                .iter()
                .find(|p| p.value == value && (p.x_texture, p.y_texture) != (x_texture, y_texture))
            {
                return Err(Error::input_at(
                    path,
                    at(fields[1].0),
                    format!(
                        "symbol {} has value {value} like symbol {} on line {}, but other textures ({x_texture},{y_texture} against {},{}): one value has one key entry",
                        show_char(ch),
                        show_char(prev.ch),
                        prev.line,
                        prev.x_texture,
                        prev.y_texture
                    ),
                ));
            }
            symbols.push(s);
        }
        Ok(SymbolTable { symbols })
    }

    /// `text` (a table, read from `path`) with every symbol of map value
    /// `value` textured `x` on its x side and `y` on its y side (a value has
    /// one key entry, so each symbol that has it changes): only those
    /// fields' bytes change, the rest of each line (its spaces, commas,
    /// quotes, comment and line end) and every other line are kept. Refused
    /// when `text` does not parse, names no symbol of that value, or a
    /// texture is outside the numbers a key takes.
    pub fn retexture(path: &Path, text: &str, value: u8, x: u8, y: u8) -> Result<String> {
        let table = SymbolTable::parse(path, text)?;
        for (what, t) in [("x-texture", x), ("y-texture", y)] {
            if !(MIN_TEXTURE..=MAX_TEXTURE).contains(&t) {
                return Err(Error::input(
                    path,
                    format!("{what} {t} is outside {MIN_TEXTURE}..{MAX_TEXTURE}"),
                ));
            }
        }
        let lines: Vec<usize> = table
            .symbols
            .iter()
            .filter(|s| s.value == value)
            .map(|s| s.line)
            .collect();
        if lines.is_empty() {
            return Err(Error::input(path, format!("no symbol has value {value}")));
        }
        let mut out = String::with_capacity(text.len() + 8);
        for (i, raw) in text.split('\n').enumerate() {
            if i > 0 {
                out.push('\n');
            }
            if !lines.contains(&(i + 1)) {
                out.push_str(raw);
                continue;
            }
            let line = raw.strip_suffix('\r').unwrap_or(raw);
            let fields = split_fields(path, i + 1, line)?;
            // Columns are 1-based byte offsets; fields 2 and 3 are numbers.
            let (xs, xf) = (fields[2].0 - 1, &fields[2].1);
            let (ys, yf) = (fields[3].0 - 1, &fields[3].1);
            out.push_str(&line[..xs]);
            out.push_str(&x.to_string());
            out.push_str(&line[xs + xf.len()..ys]);
            out.push_str(&y.to_string());
            out.push_str(&raw[ys + yf.len()..]);
        }
        Ok(out)
    }

    /// The table as text that [`SymbolTable::parse`] reads back.
    pub fn to_text(&self) -> String {
        let mut out = String::from("# symbol value x-texture y-texture\n");
        for s in &self.symbols {
            let sym = match s.ch {
                b'#' | b'%' | b'\'' | b',' => format!("'{}'", s.ch as char),
                c => (c as char).to_string(),
            };
            out.push_str(&format!("{sym} {} {} {}\n", s.value, s.x_texture, s.y_texture));
        }
        out
    }
}

fn parse_symbol(s: &str) -> Option<u8> {
    let b = s.as_bytes();
    let ch = match b {
        [c] => *c,
        [b'\'', c, b'\''] => *c,
        _ => return None,
    };
    let bare_forbidden = b.len() == 1 && matches!(ch, b'#' | b'%' | b'\'' | b',');
    (ch.is_ascii_graphic() && !bare_forbidden).then_some(ch)
}

/// Splits a line into (1-based column, field) pairs: separators are spaces,
/// tabs and commas; `'x'` is one field even when x is a separator or `#`;
/// `#` or `%` outside quotes ends the line.
fn split_fields(path: &Path, line_no: usize, line: &str) -> Result<Vec<(usize, String)>> {
    let b = line.as_bytes();
    let mut out = Vec::new();
    let mut i = 0;
    while i < b.len() {
        let c = b[i];
        if c == b' ' || c == b'\t' || c == b',' {
            i += 1;
            continue;
        }
        if c == b'#' || c == b'%' {
            break;
        }
        let start = i;
        if c == b'\'' {
            if i + 2 < b.len() && b[i + 2] == b'\'' {
                i += 3;
            } else {
                return Err(Error::input_at(
                    path,
                    format!("{line_no}:{}", start + 1),
                    "unclosed quote: a quoted symbol is 'x', one character between single quotes",
                ));
            }
        } else {
            while i < b.len() && !matches!(b[i], b' ' | b'\t' | b',' | b'#' | b'%') {
                i += 1;
            }
        }
        out.push((start + 1, String::from_utf8_lossy(&b[start..i]).into_owned()));
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn parse(t: &str) -> Result<SymbolTable> {
        SymbolTable::parse(Path::new("s.sym"), t)
    }

    #[test]
    fn retexturing_changes_only_the_texture_fields() {
        let p = Path::new("s.sym");
        let t = "# table\n'r', 48, 4, 5  # crazy1\r\n1 1 1 1\ns 48,4,5\n";
        assert_eq!(
            SymbolTable::retexture(p, t, 48, 120, 7).unwrap(),
            "# table\n'r', 48, 120, 7  # crazy1\r\n1 1 1 1\ns 48,120,7\n"
        );
        assert_eq!(SymbolTable::retexture(p, "1 1 1 1", 1, 2, 3).unwrap(), "1 1 2 3");
        for (value, x, says) in [
            (9, 1, "no symbol has value 9"),
            (1, 0, "x-texture 0 is outside 1..236"),
        ] {
            let e = SymbolTable::retexture(p, t, value, x, 1).unwrap_err().to_string();
            assert!(e.contains(says), "{e}");
        }
    }

    #[test]
    fn reads_the_seed_form_and_the_bare_form() {
        let t = parse("'r', 48, 4, 5  # crazy1\nr2 1 1 1\n").unwrap_err();
        assert!(t.to_string().contains("s.sym:2:1: 'r2' is not a symbol"), "{t}");
        assert!(
            t.to_string().ends_with("quoted as 'x' if it is #, %, ' or ,"),
            "{t}"
        );
        let t = parse(
            "# comment\n% octave\n'r', 48, 4, 5  # crazy1\n1 1 1 1\r\n'#' 2 2 2\n''' 3 3 3\n',' 4,4,4\n'%',5,5,5 % seed\n",
        )
        .unwrap();
        assert_eq!(t.symbols.len(), 6);
        assert_eq!(t.get(b'%').unwrap().value, 5);
        assert!(
            parse("% 1 1 1\n").unwrap().symbols.is_empty(),
            "a bare % starts a comment"
        );
        assert_eq!(t.get(b'r').unwrap().value, 48);
        assert_eq!(t.get(b'#').unwrap().value, 2);
        assert_eq!(t.get(b'\'').unwrap().value, 3);
        assert_eq!(t.get(b',').unwrap().y_texture, 4);
        assert_eq!(
            parse(&t.to_text())
                .unwrap()
                .symbols
                .iter()
                .map(|s| (s.ch, s.value))
                .collect::<Vec<_>>(),
            t.symbols.iter().map(|s| (s.ch, s.value)).collect::<Vec<_>>()
        );
    }

    #[test]
    fn every_error_names_line_and_column() {
        for (text, needle) in [
            (
                "a 1 1\n",
                "1:1: expected 'SYMBOL VALUE X-TEXTURE Y-TEXTURE', found 3 fields",
            ),
            ("a 0 1 1\n", "1:3: value 0 is outside 1..127"),
            ("a 128 1 1\n", "value 128 is outside 1..127"),
            ("a 1 237 1\n", "1:5: x-texture 237 is outside 1..236"),
            ("a 1 1 0\n", "y-texture 0 is outside 1..236"),
            ("a 1 1 x\n", "y-texture 'x' is not a number"),
            (
                "a 1 1 1\na 2 2 2\n",
                "2:1: symbol 'a' is already defined on line 1",
            ),
            (
                "a 1 1 1\nb 1 2 2\n",
                "2:3: symbol 'b' has value 1 like symbol 'a' on line 1",
            ),
            ("'a 1 1 1\n", "1:1: unclosed quote"),
            ("# 1 1 1\n'x 2 2 2", "unclosed quote"),
        ] {
            let e = parse(text).unwrap_err().to_string();
            assert!(e.contains(needle), "{text:?}: {e}");
        }
        // The same value with the same textures is an alias, not an error.
        assert!(parse("a 1 1 1\nb 1 1 1\n").is_ok());
    }
}
