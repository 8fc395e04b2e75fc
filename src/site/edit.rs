//! The editor's rules (`crazy-tools edit`; docs/site.md): what a file's
//! version is, how a saved text replaces the one on disk (only the lines
//! that changed), and the text map compiled as `mapmake` compiles it. Pure
//! functions: the server and the page's engine both call them.

use crate::error::Result;
use crate::map::{self, CompileOptions, Compiled, MapSize, SymbolTable};
use std::path::Path;

/// A file's version as the page sends it back: FNV-1a (64 bits) of its
/// bytes and their length, in hex. A save whose base is not the file's
/// version now is refused: the file changed on disk since the page read it.
pub fn version(bytes: &[u8]) -> String {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for &b in bytes {
        h ^= u64::from(b);
        h = h.wrapping_mul(0x0000_0100_0000_01b3);
    }
    format!("{h:016x}-{}", bytes.len())
}

/// `new` laid over `old` a line at a time: a line whose text is the same is
/// `old`'s, byte for byte (its CR LF or LF kept); a changed or added line
/// is `new`'s, ended as `old`'s line at that place was (or as `old`'s first
/// line, LF when `old` has none). Lines past `new`'s end are dropped; the
/// text ends with a line end when `new` does, or, when `new`'s last line is
/// `old`'s last, as `old` ends.
pub fn merge_lines(old: &str, new: &str) -> String {
    let olds: Vec<&str> = old.split_inclusive('\n').collect();
    let ending = |l: &str| {
        if l.ends_with("\r\n") { "\r\n" } else { "\n" }
    };
    let first_end = olds
        .first()
        .filter(|l| l.ends_with('\n'))
        .map_or("\n", |l| ending(l));
    let news: Vec<&str> = new.split_inclusive('\n').collect();
    let mut out = String::with_capacity(new.len() + news.len());
    for (i, n) in news.iter().enumerate() {
        let n_text = n.trim_end_matches('\n').trim_end_matches('\r');
        let n_ended = n.ends_with('\n');
        match olds.get(i) {
            Some(o) if o.trim_end_matches('\n').trim_end_matches('\r') == n_text => {
                if n_ended || !o.ends_with('\n') || i + 1 == olds.len() {
                    out.push_str(o);
                } else {
                    out.push_str(n_text);
                }
            }
            Some(o) => {
                out.push_str(n_text);
                if n_ended {
                    out.push_str(if o.ends_with('\n') { ending(o) } else { first_end });
                }
            }
            None => {
                out.push_str(n_text);
                if n_ended {
                    out.push_str(first_end);
                }
            }
        }
    }
    out
}

/// The text map compiled with the symbol table's text as `mapmake` compiles
/// it: the size the text's lines give, the border closed unless
/// `allow_open_border`.
pub fn compile(
    map_path: &Path,
    map_text: &str,
    symbols_path: &Path,
    symbols_text: &str,
    allow_open_border: bool,
) -> Result<Compiled> {
    let table = SymbolTable::parse(symbols_path, symbols_text)?;
    let size = MapSize::of_text(map_path, map_text)?;
    map::compile(
        map_path,
        map_text,
        &table,
        CompileOptions {
            size,
            allow_open_border,
        },
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn only_the_lines_that_changed_change() {
        assert_eq!(merge_lines("a\r\nb\r\nc\r\n", "a\nB\nc\n"), "a\r\nB\r\nc\r\n");
        assert_eq!(merge_lines("a\nb\nc", "a\nB\nc"), "a\nB\nc");
        assert_eq!(merge_lines("a\nb\n", "a\nb\nc\n"), "a\nb\nc\n");
        assert_eq!(merge_lines("a\nb\nc\n", "a\nb\n"), "a\nb\n");
        assert_eq!(merge_lines("a\nb\n", "a\nb"), "a\nb\n");
        assert_eq!(merge_lines("", "x\n"), "x\n");
        assert_eq!(merge_lines("a\r\n", "a\r\nb\r\n"), "a\r\nb\r\n");
    }

    #[test]
    fn a_version_changes_with_any_byte() {
        assert_eq!(version(b""), "cbf29ce484222325-0");
        assert_ne!(version(b"ab"), version(b"ba"));
        assert_ne!(version(b"a"), version(b"a\n"));
    }
}
