//! Reads that end: every input is opened here (a folder refused, a size the
//! file system knows checked first) and read through [`Counted`], which
//! stops one byte past its limit ([`MAX_INPUT_BYTES`] for a picture,
//! [`MAX_TEXT_BYTES`] for a text), so a file that reports no size
//! (`/dev/zero`, a pipe) is bounded too. A whole read never holds more
//! than its limit and one buffer's growth: the buffer is sized from the
//! file's length where it is known.

use crate::error::{Error, Result};
use std::io::{Read, Seek};
use std::path::Path;

/// Largest input file read (64 MiB): anything larger is refused, before it
/// is read where its size is known, so a mistaken argument cannot exhaust
/// memory.
pub const MAX_INPUT_BYTES: u64 = 64 << 20;

/// Largest text input (a map, a symbol table, a texture list, a script, a
/// list of poses): 4 MiB, 250 times the largest text map (128 lines of 128
/// squares) and room for a walk of 100,000 poses, while `/dev/zero` given
/// as a map is refused having taken a few MiB.
pub const MAX_TEXT_BYTES: u64 = 4 << 20;

/// Opens `path` for reading: not a folder, not known to be larger than
/// `limit`. The length is the file system's (0 for a pipe or a device).
pub(super) fn open(path: &Path, limit: u64) -> Result<(std::fs::File, u64)> {
    let meta = std::fs::metadata(path).map_err(|e| Error::io(path, e))?;
    if meta.is_dir() {
        return Err(Error::input(path, "is a directory, not a file"));
    }
    if meta.len() > limit {
        return Err(too_big(path, format!("file is {} bytes", meta.len()), limit));
    }
    let f = std::fs::File::open(path).map_err(|e| Error::io(path, e))?;
    Ok((f, meta.len()))
}

/// The one line for an input past `limit`.
fn too_big(path: &Path, what: String, limit: u64) -> Error {
    Error::input(path, format!("{what}, more than the {limit} bytes allowed"))
}

/// The error for a read of `path` that failed: the limit's one line when
/// [`Counted`] stopped it, else the I/O error.
pub(super) fn read_error(path: &Path, e: std::io::Error) -> Error {
    match e.get_ref().and_then(|e| e.downcast_ref::<GoesOn>()) {
        Some(GoesOn(limit)) => too_big(path, "it goes on".into(), *limit),
        None => Error::io(path, e),
    }
}

/// What [`Counted`] returns once it passes its limit.
#[derive(Debug, thiserror::Error)]
#[error("more than {0} bytes")]
struct GoesOn(u64);

/// A reader that stops one byte past its limit. The PNG decoder
/// asks for `Seek` (for animations) but never seeks, so seeking is refused
/// rather than made to work on a pipe.
pub(super) struct Counted {
    inner: Box<dyn Read>,
    read: u64,
    limit: u64,
}

impl Counted {
    /// `inner`, stopped one byte past [`MAX_INPUT_BYTES`].
    pub(super) fn new(inner: Box<dyn Read>) -> Counted {
        Counted::up_to(inner, MAX_INPUT_BYTES)
    }

    /// `inner`, stopped one byte past `limit`.
    pub(super) fn up_to(inner: Box<dyn Read>, limit: u64) -> Counted {
        Counted {
            inner,
            read: 0,
            limit,
        }
    }
}

impl Read for Counted {
    fn read(&mut self, buf: &mut [u8]) -> std::io::Result<usize> {
        let room = (self.limit + 1 - self.read).min(buf.len() as u64) as usize;
        let n = self.inner.read(&mut buf[..room])?;
        self.read += n as u64;
        if self.read > self.limit {
            return Err(std::io::Error::other(GoesOn(self.limit)));
        }
        Ok(n)
    }
}

impl Seek for Counted {
    fn seek(&mut self, _: std::io::SeekFrom) -> std::io::Result<u64> {
        Err(std::io::Error::new(
            std::io::ErrorKind::Unsupported,
            "a picture is read from the start to the end",
        ))
    }
}
