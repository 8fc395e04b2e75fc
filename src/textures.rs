//! The project's texture list: which file holds texture number N.
//!
//! One `NUMBER PATH` per line; `#` starts a comment; blank lines are
//! ignored; a path is relative to the list's own folder. NUMBER is what the
//! key files hold and `AddTexture` takes, 1..236 (§5.1.2). The Makefile, the
//! `mapmake --textures` check and `preview` all read the same list.

use crate::error::{Error, Result};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

/// Lowest texture number `AddTexture` takes.
pub const MIN_TEXTURE: u8 = 1;
/// Highest texture number `AddTexture` takes (§5.1.2: "texture number in .A (1-236)").
pub const MAX_TEXTURE: u8 = 236;

/// A parsed texture list.
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct TextureList {
    /// Texture number to file, paths already joined to the list's folder.
    pub files: BTreeMap<u8, PathBuf>,
}

impl TextureList {
    /// Parses the list `text`, read from `path`: paths in it are relative
    /// to `path`'s folder.
    pub fn parse(path: &Path, text: &str) -> Result<TextureList> {
        let base = path.parent().unwrap_or(Path::new(""));
        let mut files = BTreeMap::new();
        let mut lines_of: BTreeMap<u8, usize> = BTreeMap::new();
        for (i, raw) in text.lines().enumerate() {
            let line_no = i + 1;
            let line = raw.split('#').next().unwrap_or("").trim();
            if line.is_empty() {
                continue;
            }
            let mut parts = line.splitn(2, char::is_whitespace);
            let num = parts.next().unwrap_or("");
            let file = parts.next().map(str::trim).unwrap_or("");
            if file.is_empty() {
                return Err(Error::input_at(
                    path,
                    format!("{line_no}:1"),
                    "expected 'NUMBER PATH'",
                ));
            }
            let n: u32 = num.parse().map_err(|_| {
                Error::input_at(
                    path,
                    format!("{line_no}:1"),
                    format!("'{num}' is not a texture number"),
                )
            })?;
            if !(MIN_TEXTURE as u32..=MAX_TEXTURE as u32).contains(&n) {
                return Err(Error::input_at(
                    path,
                    format!("{line_no}:1"),
                    format!("texture number {n} is outside {MIN_TEXTURE}..{MAX_TEXTURE}"),
                ));
            }
            let n = n as u8;
            if let Some(prev) = lines_of.insert(n, line_no) {
                return Err(Error::input_at(
                    path,
                    format!("{line_no}:1"),
                    format!("texture {n} is already given on line {prev}"),
                ));
            }
            files.insert(n, base.join(file));
        }
        Ok(TextureList { files })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parses_and_refuses() {
        let dir = Path::new("maps");
        let p = dir.join("t.textures");
        let l =
            TextureList::parse(&p, "# demo\n1 ../assets/a.png\n\n 4  b c.bitmap  # spaces kept\n").unwrap();
        assert_eq!(l.files[&1], dir.join("../assets/a.png"));
        assert_eq!(l.files[&4], dir.join("b c.bitmap"));
        for (text, needle) in [
            ("1 a\n1 b\n", "2:1: texture 1 is already given on line 1"),
            ("0 a\n", "outside 1..236"),
            ("x a\n", "'x' is not a texture number"),
            ("7\n", "expected 'NUMBER PATH'"),
        ] {
            let e = TextureList::parse(&p, text).unwrap_err().to_string();
            assert!(e.contains(needle), "{e}");
        }
    }
}
