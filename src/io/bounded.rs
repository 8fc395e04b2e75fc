//! Reads that end: every input is opened here (a folder refused, a size the
//! file system knows checked first) and read through [`Counted`], which
//! stops one byte past [`MAX_INPUT_BYTES`], so a file that reports no size
//! (`/dev/zero`, a pipe) is bounded too.

use crate::error::{Error, Result};
use std::io::{Read, Seek};
use std::path::Path;

/// Largest input file read (64 MiB): anything larger is refused, before it
/// is read where its size is known, so a mistaken argument cannot exhaust
/// memory.
pub const MAX_INPUT_BYTES: u64 = 64 << 20;

/// Opens `path` for reading: not a folder, not known to be too large.
pub(super) fn open(path: &Path) -> Result<std::fs::File> {
    let meta = std::fs::metadata(path).map_err(|e| Error::io(path, e))?;
    if meta.is_dir() {
        return Err(Error::input(path, "is a directory, not a file"));
    }
    if meta.len() > MAX_INPUT_BYTES {
        return Err(too_big(path, format!("file is {} bytes", meta.len())));
    }
    std::fs::File::open(path).map_err(|e| Error::io(path, e))
}

/// The one line for an input past [`MAX_INPUT_BYTES`].
fn too_big(path: &Path, what: String) -> Error {
    Error::input(
        path,
        format!("{what}, more than the {MAX_INPUT_BYTES} bytes allowed"),
    )
}

/// The error for a read of `path` that failed: the limit's one line when
/// [`Counted`] stopped it, else the I/O error.
pub(super) fn read_error(path: &Path, e: std::io::Error) -> Error {
    if is_past_limit(&e) {
        too_big(path, "it goes on".into())
    } else {
        Error::io(path, e)
    }
}

/// Whether `e` is [`Counted`]'s stop.
pub(super) fn is_past_limit(e: &std::io::Error) -> bool {
    e.get_ref().is_some_and(|e| e.is::<GoesOn>())
}

/// What [`Counted`] returns once it passes [`MAX_INPUT_BYTES`].
#[derive(Debug, thiserror::Error)]
#[error("more than {MAX_INPUT_BYTES} bytes")]
struct GoesOn;

/// A reader that stops one byte past [`MAX_INPUT_BYTES`]. The PNG decoder
/// asks for `Seek` (for animations) but never seeks, so seeking is refused
/// rather than made to work on a pipe.
pub(super) struct Counted {
    inner: Box<dyn Read>,
    read: u64,
}

impl Counted {
    pub(super) fn new(inner: Box<dyn Read>) -> Counted {
        Counted { inner, read: 0 }
    }
}

impl Read for Counted {
    fn read(&mut self, buf: &mut [u8]) -> std::io::Result<usize> {
        let room = (MAX_INPUT_BYTES + 1 - self.read).min(buf.len() as u64) as usize;
        let n = self.inner.read(&mut buf[..room])?;
        self.read += n as u64;
        if self.read > MAX_INPUT_BYTES {
            return Err(std::io::Error::other(GoesOn));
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
