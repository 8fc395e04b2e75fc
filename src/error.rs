//! The one error type of the library.
//!
//! Every message about an input names the file it is about and, where the
//! input has one, the place in it (`line:col` for text, a byte offset for
//! binary files); [`Error::SamePens`] is about the pens an option gave. The
//! library has no usage errors: it takes typed values, and the command line
//! refuses bad options before the library sees them. `crazy-tools` prints
//! the message on one line and exits 1, or 2 where the command line gave
//! the bad value ([`Error::SamePens`] from `--colors`/`--rgb`).

use std::fmt;
use std::io;
use std::path::{Path, PathBuf};

/// `Result` with [`Error`].
pub type Result<T, E = Error> = std::result::Result<T, E>;

/// Everything that can go wrong in crazy-tools.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum Error {
    /// A file could not be read or written.
    #[error("{}: {}", .path.display(), io_reason(.source))]
    Io {
        /// The file.
        path: PathBuf,
        /// What the operating system said.
        #[source]
        source: io::Error,
    },
    /// A file was read but its contents are wrong; `at` says where, when the
    /// format has positions (`12:7`, `byte 2`).
    #[error("{}{}: {problem}", .path.display(), at.as_ref().map(|a| format!(":{a}")).unwrap_or_default())]
    Input {
        /// The file.
        path: PathBuf,
        /// A position in the file, already formatted (`line:col`, `byte N`).
        at: Option<String>,
        /// What is wrong (boxed: the decoder's errors are large, and an
        /// error is the rare path).
        #[source]
        problem: Box<Problem>,
    },
    /// Two of the four pens are the same colour.
    #[error("colours {first} and {second} are the same (#{:02x}{:02x}{:02x}): the four pens must differ", .rgb[0], .rgb[1], .rgb[2])]
    SamePens {
        /// The first of the two (1..4).
        first: usize,
        /// The second (1..4).
        second: usize,
        /// Their colour.
        rgb: [u8; 3],
    },
}

/// What is wrong with an input file: the cases a caller may want to act on
/// have a variant of their own, the rest are [`Problem::Other`].
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum Problem {
    /// A C64 file of the wrong length.
    #[error("file is {got} bytes, expected {expected} (2-byte load address ${load:04x} and {} data bytes)", .expected - 2)]
    WrongLength {
        /// Its length.
        got: usize,
        /// The length it must have, load address included.
        expected: usize,
        /// The load address it must have.
        load: u16,
    },
    /// A C64 file longer than its kind may be, read no further than one
    /// byte past that (`/dev/zero` given as a texture reads 6,403 bytes).
    #[error("{}", too_long(*.len, *.most, *.load, *.exact))]
    TooLong {
        /// Its length, where the file system knows it (not a pipe's or a
        /// device's).
        len: Option<u64>,
        /// The most it may have, load address included.
        most: usize,
        /// The load address it must have.
        load: u16,
        /// Whether its kind has that one length (a texture, a key), not
        /// only at most that (a map, whose length is its key's).
        exact: bool,
    },
    /// A C64 file with the wrong load address.
    #[error("load address is ${got:04x}, expected ${expected:04x}")]
    WrongLoadAddress {
        /// The one it has.
        got: u16,
        /// The one it must have.
        expected: u16,
    },
    /// A text map with the wrong number of lines for its size.
    #[error("the map has {got} lines, expected {h} (a {w}x{h} map)")]
    LineCount {
        /// Lines in the file.
        got: usize,
        /// Squares across of the map size asked for.
        w: usize,
        /// Squares up (the lines the map must have).
        h: usize,
    },
    /// A map character no symbol stands for.
    #[error("symbol {} is not in the symbol table", show_char(*.0))]
    UnknownSymbol(u8),
    /// Empty squares on the map's outer ring.
    #[error("{0}")]
    OpenBorder(BorderGaps),
    /// An output path that names a folder (it is one, or ends in a
    /// separator): an output is a file.
    #[error("is a folder: an output is a file (FOLDER/NAME)")]
    FolderAsOutput,
    /// Texture numbers the walls in view need and no file provides.
    #[error("the walls in view need texture{} {}, which no file provides", if .0.len() == 1 { "" } else { "s" }, .0.iter().map(u8::to_string).collect::<Vec<_>>().join(", "))]
    MissingTextures(Vec<u8>),
    /// A picture its decoder refused.
    #[error("{what}: {}", lowercase_first(.source))]
    Picture {
        /// What part failed ("corrupt PNG header", "corrupt or truncated JPEG").
        what: &'static str,
        /// The decoder's error.
        #[source]
        source: Box<dyn std::error::Error + Send + Sync>,
    },
    /// Anything else, lowercase, no trailing period.
    #[error("{0}")]
    Other(String),
}

/// [`Problem::TooLong`]'s message.
fn too_long(len: Option<u64>, most: usize, load: u16, exact: bool) -> String {
    let got = match len {
        Some(n) => format!("{n} bytes"),
        None => format!("it goes on past {most} bytes"),
    };
    let (expected, data) = if exact {
        ("expected", "")
    } else {
        ("expected at most", "at most ")
    };
    format!(
        "file is too long: {got}, {expected} {most} (2-byte load address ${load:04x} and {data}{} data bytes)",
        most - 2
    )
}

fn io_reason(e: &io::Error) -> String {
    match e.kind() {
        io::ErrorKind::NotFound => "no such file".to_string(),
        io::ErrorKind::PermissionDenied => "permission denied".to_string(),
        _ => {
            // io::Error's Display appends "(os error N)"; keep it, it helps.
            lowercase_first(e)
        }
    }
}

/// A map character as messages show it: `'Q'`, or escaped (`'\t'`, `'\u{e9}'`).
pub fn show_char(ch: u8) -> String {
    format!("'{}'", (ch as char).escape_default())
}

/// How many open squares the open-border message lists before "and N more".
const SHOW_GAPS: usize = 6;

/// The empty squares of a map's outer ring: the one open-border message.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct BorderGaps {
    /// The squares, as (x, y), in text order.
    pub squares: Vec<(usize, usize)>,
    /// The map's squares across.
    pub w: usize,
    /// The map's squares up.
    pub h: usize,
    /// Positions are given as `line:col` of a text map, else as byte
    /// offsets of a `.map` file.
    pub text: bool,
}

impl BorderGaps {
    /// Where square (x, y) is in the file: a text map's first line is its
    /// top row (y = h - 1); a `.map` file is row-major after its 2-byte
    /// load address.
    pub fn position(&self, (x, y): (usize, usize)) -> String {
        if self.text {
            format!("{}:{}", self.h - y, x + 1)
        } else {
            format!("byte {}", 2 + y * self.w + x)
        }
    }
}

impl fmt::Display for BorderGaps {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let mut list: Vec<String> = self
            .squares
            .iter()
            .take(SHOW_GAPS)
            .map(|&sq| self.position(sq))
            .collect();
        if self.squares.len() > SHOW_GAPS {
            list.push(format!("and {} more", self.squares.len() - SHOW_GAPS));
        }
        let (x, y) = self.squares.first().copied().unwrap_or_default();
        write!(
            f,
            "open border: the outer ring has empty squares at {} (square ({x}, {y}) first, {} in all): the engine does not check map edges and would run off the map",
            list.join(", "),
            self.squares.len()
        )
    }
}

/// `e`'s message with its first letter in lower case, as every message of
/// this crate is ("corrupt PNG: invalid signature"), on one line: a
/// decoder's own line breaks (zune-jpeg's I/O errors ended with one, `image`'s
/// parameter errors put their cause on a second line) are joined with `: `,
/// blank lines dropped.
pub fn lowercase_first(e: &dyn fmt::Display) -> String {
    let s = one_line(&e.to_string());
    let mut c = s.chars();
    match c.next() {
        Some(f) => f.to_lowercase().chain(c).collect(),
        None => s,
    }
}

/// `text` on one line: its lines trimmed, the blank ones dropped, the rest
/// joined with `: `.
pub fn one_line(text: &str) -> String {
    let lines: Vec<&str> = text.lines().map(str::trim).filter(|l| !l.is_empty()).collect();
    lines.join(": ")
}

impl Error {
    /// An I/O error on `path`.
    pub fn io(path: impl AsRef<Path>, source: io::Error) -> Self {
        Error::Io {
            path: path.as_ref().to_path_buf(),
            source,
        }
    }

    /// Wrong contents of `path`, with no position.
    pub fn input(path: impl AsRef<Path>, msg: impl fmt::Display) -> Self {
        Error::problem(path, None, Problem::Other(msg.to_string()))
    }

    /// Wrong contents of `path` at `at` (`line:col`, `byte N`, ...).
    pub fn input_at(path: impl AsRef<Path>, at: impl fmt::Display, msg: impl fmt::Display) -> Self {
        Error::problem(path, Some(at.to_string()), Problem::Other(msg.to_string()))
    }

    /// A picture of `path` its decoder refused: `what` names the part
    /// ("corrupt PNG header"), `source` the decoder's own error.
    pub fn picture(
        path: impl AsRef<Path>,
        what: &'static str,
        source: impl Into<Box<dyn std::error::Error + Send + Sync>>,
    ) -> Self {
        Error::problem(
            path,
            None,
            Problem::Picture {
                what,
                source: source.into(),
            },
        )
    }

    /// A typed problem with `path`, at `at` when the format has positions.
    pub fn problem(path: impl AsRef<Path>, at: Option<String>, problem: Problem) -> Self {
        Error::Input {
            path: path.as_ref().to_path_buf(),
            at,
            problem: Box::new(problem),
        }
    }

    /// The problem, when this is about an input file's contents.
    pub fn input_problem(&self) -> Option<&Problem> {
        match self {
            Error::Input { problem, .. } => Some(problem.as_ref()),
            _ => None,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn messages_name_the_file_and_place() {
        let e = Error::input_at("maps/a.txt", "3:7", "unknown symbol 'Q'");
        assert_eq!(e.to_string(), "maps/a.txt:3:7: unknown symbol 'Q'");
        let e = Error::io("x.png", io::Error::from(io::ErrorKind::NotFound));
        assert_eq!(e.to_string(), "x.png: no such file");
        let e = Error::problem(
            "t.map",
            Some("byte 1".into()),
            Problem::WrongLoadAddress {
                got: 0x8100,
                expected: 0x8000,
            },
        );
        assert_eq!(
            e.to_string(),
            "t.map:byte 1: load address is $8100, expected $8000"
        );
        assert!(std::error::Error::source(&e).is_some());
    }
}
