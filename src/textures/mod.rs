//! The project's texture list: which file holds texture number N, and how
//! a picture becomes it.
//!
//! One `NUMBER PATH [DITHER OPTIONS]` per line, e.g.
//! `12 ../assets/face.png -a stucki`; a line `default OPTIONS` gives the
//! options of every line that has none; a line `animate VALUE=T1,T2,.../N`
//! makes map value VALUE cycle through textures T1, T2, ... one step every
//! N frames in a walk (`Animate()`, §5.3.3; [`Animation`]).
//! `#` starts a comment; blank lines
//! are ignored; a path is relative to the list's own folder (it ends where
//! the first option, a word starting with `-`, begins). NUMBER is what the
//! key files hold and `AddTexture` takes, 1..236 (§5.1.2). The options are
//! those of `dither` ([`crate::dither::options`]). The Makefile
//! (`dither --options-from`), the `mapmake --textures` check and `preview`
//! all read the same list, so a texture is dithered the same way
//! everywhere.

mod animation;

/// The extensions of the pictures a list line may name (dithered as they
/// are loaded); any other file is a `.bitmap`, used as it is. What a
/// picture's format is comes from its first bytes ([`crate::io::picture`]).
pub const PICTURE_EXTENSIONS: [&str; 8] = ["png", "jpg", "jpeg", "gif", "bmp", "webp", "tif", "tiff"];

/// Whether `path` names a picture (by its extension) rather than a texture
/// file.
pub fn is_picture(path: &Path) -> bool {
    path.extension()
        .and_then(|e| e.to_str())
        .is_some_and(|e| PICTURE_EXTENSIONS.iter().any(|p| p.eq_ignore_ascii_case(e)))
}

use crate::c64::{MAX_TEXTURE, MIN_TEXTURE};
use crate::dither::options::Options;
use crate::error::{Error, Result};
pub use animation::Animation;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

/// A parsed texture list.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct TextureList {
    /// Texture number to file, paths already joined to the list's folder.
    pub files: BTreeMap<u8, PathBuf>,
    /// Texture number to the dither options of its line (or the default
    /// line's), and the line number.
    pub options: BTreeMap<u8, (Options, usize)>,
    /// The `animate` lines, each with its line number.
    pub animations: Vec<(Animation, usize)>,
    /// Texture number to the line that names its file.
    pub lines: BTreeMap<u8, usize>,
    /// The list's folder, which its paths are relative to.
    pub folder: PathBuf,
    /// The `default` line's options and its line number, if it has one.
    pub default: Option<(Options, usize)>,
}

impl TextureList {
    /// The dither mode of every number a line's options (or the default
    /// line's) are given for. The parser checked that each fits together.
    pub fn modes(&self) -> BTreeMap<u8, crate::dither::Mode> {
        self.options
            .iter()
            .filter_map(|(n, (o, _))| o.mode().ok().map(|m| (*n, m)))
            .collect()
    }

    /// Texture `n` from `file` instead of the list's line for it, dithered
    /// with the default settings when a picture (`--texture N=PATH`).
    pub fn set(&mut self, n: u8, file: PathBuf) {
        self.files.insert(n, file);
        self.options.remove(&n);
        self.lines.remove(&n);
    }

    /// `e`, or, when it says a file a line of the list names is not there
    /// and the list is in another folder, the same with the rule that
    /// surprises: `maps/assets/photo.png: no such file (paths in a list are
    /// relative to the list's folder, maps/)`.
    pub fn explain(&self, e: Error) -> Error {
        let listed = |p: &Path| {
            self.lines
                .keys()
                .any(|n| self.files.get(n).is_some_and(|f| f == p))
        };
        match &e {
            Error::Io { path, source }
                if source.kind() == std::io::ErrorKind::NotFound
                    && !self.folder.as_os_str().is_empty()
                    && listed(path) =>
            {
                Error::input(
                    path,
                    format!(
                        "no such file (paths in a list are relative to the list's folder, {}/)",
                        self.folder.display()
                    ),
                )
            }
            _ => e,
        }
    }

    /// Reads and parses the list at `path`.
    pub fn read(path: &Path) -> Result<TextureList> {
        TextureList::parse(path, &crate::io::read_text(path)?)
    }

    /// Parses the list `text`, read from `path`: paths in it are relative
    /// to `path`'s folder.
    pub fn parse(path: &Path, text: &str) -> Result<TextureList> {
        let base = path.parent().unwrap_or(Path::new(""));
        let mut files = BTreeMap::new();
        let mut options = BTreeMap::new();
        let mut default: Option<(Options, usize)> = None;
        let mut lines_of: BTreeMap<u8, usize> = BTreeMap::new();
        let mut animations: Vec<(Animation, usize)> = Vec::new();
        for (i, raw) in text.lines().enumerate() {
            let line_no = i + 1;
            let line = raw.split('#').next().unwrap_or("").trim();
            if line.is_empty() {
                continue;
            }
            let mut parts = line.splitn(2, char::is_whitespace);
            let num = parts.next().unwrap_or("");
            let rest = parts.next().map(str::trim).unwrap_or("");
            // The path ends where the first option begins.
            let start = if rest.starts_with('-') {
                Some(0)
            } else {
                rest.find(" -")
            };
            let (file, opts) = match start {
                Some(i) => (rest[..i].trim(), rest[i..].trim()),
                None => (rest, ""),
            };
            let parse_options = |opts: &str| -> Result<Option<Options>> {
                if opts.is_empty() {
                    return Ok(None);
                }
                let tokens: Vec<&str> = opts.split_whitespace().collect();
                Options::parse(&tokens).map(Some).map_err(|(i, e)| {
                    // The column of the token the mistake is in.
                    let col = raw.find(opts).unwrap_or(0)
                        + opts
                            .match_indices(tokens[i.min(tokens.len() - 1)])
                            .next()
                            .map_or(0, |m| m.0)
                        + 1;
                    Error::input_at(path, format!("{line_no}:{col}"), e)
                })
            };
            if num == "animate" {
                let col = raw.find(rest).unwrap_or(0) + 1;
                let a = Animation::parse(rest)
                    .map_err(|e| Error::input_at(path, format!("{line_no}:{col}"), e))?;
                if let Some((_, prev)) = animations.iter().find(|(b, _)| b.value == a.value) {
                    return Err(Error::input_at(
                        path,
                        format!("{line_no}:{col}"),
                        format!("map value {} is already animated on line {prev}", a.value),
                    ));
                }
                animations.push((a, line_no));
                continue;
            }
            if num == "default" {
                if !file.is_empty() {
                    return Err(Error::input_at(
                        path,
                        format!("{line_no}:1"),
                        "expected 'default OPTIONS' (no path)",
                    ));
                }
                if let Some((_, prev)) = default {
                    return Err(Error::input_at(
                        path,
                        format!("{line_no}:1"),
                        format!("the default options are already given on line {prev}"),
                    ));
                }
                default = parse_options(opts)?.map(|o| (o, line_no));
                continue;
            }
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
            if let Some(o) = parse_options(opts)? {
                options.insert(n, (o, line_no));
            }
        }
        // Lines without options take the default line's, wherever it is.
        if let Some(d) = default {
            for n in files.keys() {
                options.entry(*n).or_insert(d);
            }
        }
        Ok(TextureList {
            files,
            options,
            animations,
            lines: lines_of,
            folder: base.to_path_buf(),
            default,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn per_line_options_and_a_default() {
        use crate::dither::{Algorithm, Method};
        let p = Path::new("maps/t.textures");
        let l = TextureList::parse(
            p,
            "1 a.png\n2 b c.png -a stucki --serpentine  # a path with a space\ndefault -a dbs --shimmer-weight 1\n",
        )
        .unwrap();
        assert_eq!(l.files[&2], Path::new("maps/b c.png"));
        assert_eq!(l.options[&2].0.algorithm, Algorithm::OnePass(Method::Stucki));
        assert!(l.options[&2].0.serpentine);
        assert_eq!((l.options[&1].0.algorithm, l.options[&1].1), (Algorithm::Dbs, 3));
        assert_eq!(
            l.default.map(|(o, n)| (o.algorithm, n)),
            Some((Algorithm::Dbs, 3))
        );
        assert!(TextureList::parse(p, "1 a.png\n").unwrap().options.is_empty());
        let l = TextureList::parse(p, "animate 127=1,2/8  # a cycle\n1 a.png\n").unwrap();
        assert_eq!(l.animations[0].0.to_string(), "127=1,2/8");
        assert_eq!(l.animations[0].1, 1);
    }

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
            ("3 a.png -a fancy\n", "1:12: -a fancy: 'fancy' is not one of"),
            ("3 a.png --strength\n", "1:9: --strength needs a value"),
            (
                "default -a dbs\ndefault -a nearest\n",
                "2:1: the default options are already given on line 1",
            ),
            ("default x.png\n", "expected 'default OPTIONS'"),
            ("animate 127=1,2/0\n", "1:9: frames per step '0'"),
            (
                "animate 127=1\n animate 127=2\n",
                "2:10: map value 127 is already animated on line 1",
            ),
        ] {
            let e = TextureList::parse(&p, text).unwrap_err().to_string();
            assert!(e.contains(needle), "{e}");
        }
    }
}
