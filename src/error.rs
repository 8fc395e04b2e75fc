//! The one error type of the library.
//!
//! Every message names the file it is about and, where the input has one, the
//! place in it (`line:col` for text, a byte offset for binary files). `main`
//! prints the message on one line and turns the variant into the exit code:
//! [`Error::Usage`] is 2, everything else 1.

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
    #[error("{}{}: {msg}", .path.display(), at.as_ref().map(|a| format!(":{a}")).unwrap_or_default())]
    Input {
        /// The file.
        path: PathBuf,
        /// A position in the file, already formatted (`line:col`, `byte N`).
        at: Option<String>,
        /// What is wrong, lowercase, no trailing period.
        msg: String,
    },
    /// The command line asks for something that cannot be done (exit code 2).
    #[error("{0}")]
    Usage(String),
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

/// `e`'s message with its first letter in lower case, as every message of
/// this crate is ("corrupt PNG: invalid signature").
pub fn lowercase_first(e: &dyn fmt::Display) -> String {
    let s = e.to_string();
    let mut c = s.chars();
    match c.next() {
        Some(f) => f.to_lowercase().chain(c).collect(),
        None => s,
    }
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
        Error::Input {
            path: path.as_ref().to_path_buf(),
            at: None,
            msg: msg.to_string(),
        }
    }

    /// Wrong contents of `path` at `at` (`line:col`, `byte N`, ...).
    pub fn input_at(path: impl AsRef<Path>, at: impl fmt::Display, msg: impl fmt::Display) -> Self {
        Error::Input {
            path: path.as_ref().to_path_buf(),
            at: Some(at.to_string()),
            msg: msg.to_string(),
        }
    }

    /// A usage error (exit code 2).
    pub fn usage(msg: impl fmt::Display) -> Self {
        Error::Usage(msg.to_string())
    }

    /// The process exit code this error maps to: 2 for usage, 1 otherwise.
    pub fn exit_code(&self) -> u8 {
        match self {
            Error::Usage(_) => 2,
            _ => 1,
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
        assert_eq!(e.exit_code(), 1);
        assert_eq!(Error::usage("bad").exit_code(), 2);
    }
}
