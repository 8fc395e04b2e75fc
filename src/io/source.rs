//! Where a picture decoded whole is read from: the file itself, or bytes
//! already in memory (a pipe's are spooled to a temporary file first, by
//! [`picture`](super::picture)). Both can be rewound, which the decoders
//! need: a header is read to check the size, then the picture from the
//! start.

use crate::error::{Error, Result};
use std::io::{BufReader, Cursor, Read};
use std::path::Path;

/// The first bytes of a picture, enough to tell its format.
pub(super) fn first_bytes(path: &Path, input: &mut impl Read) -> Result<Vec<u8>> {
    let mut start = Vec::with_capacity(16);
    input
        .take(16)
        .read_to_end(&mut start)
        .map_err(|e| Error::io(path, e))?;
    if start.is_empty() {
        return Err(Error::input(path, "empty file, not a picture"));
    }
    Ok(start)
}

/// Where a picture decoded whole is read from.
pub(super) enum Source {
    /// A regular file, read by the decoder itself.
    File(BufReader<std::fs::File>),
    /// Bytes handed in already in memory (a fuzzer's, the editor's page's):
    /// a pipe's are spooled to a temporary file, a `File`.
    Memory(Cursor<Vec<u8>>),
}

impl Source {
    /// Its length in bytes (a file's, as the file system knows it).
    pub(super) fn len(&self) -> u64 {
        match self {
            Source::File(f) => f.get_ref().metadata().map_or(u64::MAX, |m| m.len()),
            Source::Memory(m) => m.get_ref().len() as u64,
        }
    }
}

impl Read for Source {
    fn read(&mut self, buf: &mut [u8]) -> std::io::Result<usize> {
        match self {
            Source::File(f) => f.read(buf),
            Source::Memory(m) => m.read(buf),
        }
    }
}

impl std::io::BufRead for Source {
    fn fill_buf(&mut self) -> std::io::Result<&[u8]> {
        match self {
            Source::File(f) => f.fill_buf(),
            Source::Memory(m) => m.fill_buf(),
        }
    }
    fn consume(&mut self, n: usize) {
        match self {
            Source::File(f) => f.consume(n),
            Source::Memory(m) => m.consume(n),
        }
    }
}

impl std::io::Seek for Source {
    fn seek(&mut self, to: std::io::SeekFrom) -> std::io::Result<u64> {
        match self {
            Source::File(f) => f.seek(to),
            Source::Memory(m) => m.seek(to),
        }
    }
}
