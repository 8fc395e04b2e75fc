//! The I/O edge: every file the library reads or writes goes through here.
//! The rest of the library computes on values.
//!
//! * Reads are bounded ([`MAX_INPUT_BYTES`]); PNG decoding is bounded too:
//!   the header is read first and anything larger than [`MAX_DIMENSION`] a
//!   side, or needing more than [`MAX_DECODE_BYTES`] to decode, is refused
//!   before pixel data is touched, so no decompression bomb gets through.
//! * PNG encoding is [`encode_png`], once.
//!
//! Every output is written to a temporary file in the same folder and then
//! renamed over the target, so a failed or interrupted run never leaves a
//! truncated file that `make` would take as up to date. When one run writes
//! several files (a map and its key), all of them are written to temporaries
//! first and renamed only when every one of them is complete.

use crate::c64::bitmap::Texture;
use crate::error::{Error, Problem, Result};
use image::{DynamicImage, ImageFormat, RgbImage};
use std::io::{Cursor, Write};
use std::path::{Path, PathBuf};

/// Largest accepted width or height of an input PNG.
pub const MAX_DIMENSION: u32 = 16_384;
/// Largest amount of memory the decoder may allocate.
pub const MAX_DECODE_BYTES: u64 = 256 << 20;

const PNG_SIGNATURE: &[u8; 8] = b"\x89PNG\r\n\x1a\n";

/// Largest input file read into memory (64 MiB): anything larger is refused
/// before it is read, so a mistaken argument cannot exhaust memory.
pub const MAX_INPUT_BYTES: u64 = 64 << 20;

/// Reads a whole file, refusing ones larger than [`MAX_INPUT_BYTES`].
pub fn read(path: &Path) -> Result<Vec<u8>> {
    let meta = std::fs::metadata(path).map_err(|e| Error::io(path, e))?;
    if meta.is_dir() {
        return Err(Error::input(path, "is a directory, not a file"));
    }
    if meta.len() > MAX_INPUT_BYTES {
        return Err(Error::input(
            path,
            format!(
                "file is {} bytes, more than the {} allowed",
                meta.len(),
                MAX_INPUT_BYTES
            ),
        ));
    }
    std::fs::read(path).map_err(|e| Error::io(path, e))
}

/// Reads a whole text file as UTF-8 (ASCII in practice).
pub fn read_text(path: &Path) -> Result<String> {
    let bytes = read(path)?;
    String::from_utf8(bytes).map_err(|e| {
        Error::input_at(
            path,
            format!("byte {}", e.utf8_error().valid_up_to()),
            "not valid UTF-8 text",
        )
    })
}

/// Writes one file atomically (temporary file in the same folder, then rename).
pub fn write(path: &Path, bytes: &[u8]) -> Result<()> {
    write_all(&[(path.to_path_buf(), bytes.to_vec())])
}

/// Temporary files `write_all` has made and not yet renamed into place:
/// what [`remove_staged`] deletes when the process is stopped by a signal
/// (destructors do not run then, so `tempfile` cannot clean up itself).
/// A temporary file is created and registered, and renamed and
/// unregistered, under this lock, so a signal sees either both or neither.
static STAGED: std::sync::Mutex<Vec<PathBuf>> = std::sync::Mutex::new(Vec::new());

fn registry() -> std::sync::MutexGuard<'static, Vec<PathBuf>> {
    STAGED.lock().unwrap_or_else(|e| e.into_inner())
}

/// Deletes every temporary file a write has not finished: for a signal
/// handler, just before the process exits (no output is ever half-written,
/// and no `.crazy-tools-*.tmp` is left behind). The returned value holds the
/// registry's lock, so no write can start a new one before the exit.
pub fn remove_staged() -> Stopped {
    let mut list = registry();
    let removed = remove_listed(&mut list);
    Stopped { _lock: list, removed }
}

fn remove_listed(list: &mut Vec<PathBuf>) -> usize {
    let n = list.len();
    for p in list.drain(..) {
        let _ = std::fs::remove_file(p);
    }
    n
}

/// What [`remove_staged`] did; writes wait while it is held.
pub struct Stopped {
    _lock: std::sync::MutexGuard<'static, Vec<PathBuf>>,
    /// Temporary files deleted.
    pub removed: usize,
}

/// Why the folder `dir` of output `path` could not be made: a file where a
/// folder should be is named, anything else is the system's reason.
fn folder_error(path: &Path, dir: &Path, e: std::io::Error) -> Error {
    let file = dir.ancestors().find(|a| a.is_file());
    match file {
        Some(f) => Error::input(
            path,
            format!("cannot write it: {} is a file, not a folder", f.display()),
        ),
        None => Error::input(path, format!("cannot make the folder {}: {e}", dir.display())),
    }
}

/// Writes several files so that either all of them are replaced or none is
/// (short of a failure between two renames). Parent folders are created.
pub fn write_all(files: &[(PathBuf, Vec<u8>)]) -> Result<()> {
    let mut staged = Vec::with_capacity(files.len());
    for (path, bytes) in files {
        let dir = match path.parent() {
            Some(d) if !d.as_os_str().is_empty() => d.to_path_buf(),
            _ => PathBuf::from("."),
        };
        std::fs::create_dir_all(&dir).map_err(|e| folder_error(path, &dir, e))?;
        let mut tmp = {
            let mut list = registry();
            let tmp = tempfile::Builder::new()
                .prefix(".crazy-tools-")
                .suffix(".tmp")
                .tempfile_in(&dir)
                .map_err(|e| {
                    let why = match e.kind() {
                        std::io::ErrorKind::PermissionDenied => "permission denied".to_string(),
                        std::io::ErrorKind::ReadOnlyFilesystem => "a read-only file system".to_string(),
                        std::io::ErrorKind::NotFound => "that folder takes no new files".to_string(),
                        _ => e.to_string(),
                    };
                    Error::input(path, format!("cannot create a file in {}: {why}", dir.display()))
                })?;
            list.push(tmp.path().to_path_buf());
            tmp
        };
        let unregister = |tmp: &Path| registry().retain(|p| p != tmp);
        if let Err(e) = tmp.write_all(bytes) {
            unregister(tmp.path());
            return Err(Error::io(path, e));
        }
        if let Err(e) = tmp.flush() {
            unregister(tmp.path());
            return Err(Error::io(path, e));
        }
        staged.push((path, tmp));
    }
    // Whatever happens below, nothing staged stays registered.
    struct Unregister(Vec<PathBuf>);
    impl Drop for Unregister {
        fn drop(&mut self) {
            registry().retain(|p| !self.0.contains(p));
        }
    }
    let _guard = Unregister(staged.iter().map(|(_, t)| t.path().to_path_buf()).collect());
    for (path, tmp) in staged {
        // Keep the permissions an ordinary `File::create` would give (tempfile
        // creates 0600), so outputs are readable by the rest of a build.
        #[cfg(unix)]
        {
            use std::os::unix::fs::PermissionsExt;
            let _ = tmp
                .as_file()
                .set_permissions(std::fs::Permissions::from_mode(0o644));
        }
        let mut list = registry();
        let tmp_path = tmp.path().to_path_buf();
        let done = tmp.persist(path);
        list.retain(|p| *p != tmp_path);
        drop(list);
        done.map_err(|e| Error::io(path, e.error))?;
    }
    Ok(())
}

/// Decodes `bytes` (read from `path`) as a PNG, within the limits above.
pub fn decode_png(path: &Path, bytes: &[u8]) -> Result<DynamicImage> {
    if bytes.is_empty() {
        return Err(Error::input(path, "empty file, not a PNG image"));
    }
    if bytes.len() < 8 || &bytes[..8] != PNG_SIGNATURE {
        let what = if bytes.starts_with(b"\xff\xd8\xff") {
            " (it looks like a JPEG)"
        } else if bytes.starts_with(b"GIF8") {
            " (it looks like a GIF)"
        } else {
            ""
        };
        return Err(Error::input_at(path, "byte 0", format!("not a PNG image{what}")));
    }
    let reader = |bounded: bool| {
        let mut r = image::ImageReader::with_format(Cursor::new(bytes), ImageFormat::Png);
        if !bounded {
            // Only the header is read with this one, to report the size.
            r.no_limits();
            return r;
        }
        let mut limits = image::Limits::default();
        limits.max_image_width = Some(MAX_DIMENSION);
        limits.max_image_height = Some(MAX_DIMENSION);
        limits.max_alloc = Some(MAX_DECODE_BYTES);
        r.limits(limits);
        r
    };
    let (w, h) = reader(false).into_dimensions().map_err(|source| {
        Error::problem(
            path,
            None,
            Problem::Png {
                what: "corrupt PNG header",
                source,
            },
        )
    })?;
    if w > MAX_DIMENSION || h > MAX_DIMENSION {
        return Err(Error::input(
            path,
            format!("image is {w}x{h}, larger than the {MAX_DIMENSION}x{MAX_DIMENSION} allowed"),
        ));
    }
    if w == 0 || h == 0 {
        return Err(Error::input(path, format!("image is {w}x{h}, it has no pixels")));
    }
    reader(true).decode().map_err(|e| match e {
        image::ImageError::Limits(_) => Error::input(
            path,
            format!(
                "image is {w}x{h}: decoding it needs more than the {} MiB allowed",
                MAX_DECODE_BYTES >> 20
            ),
        ),
        source => Error::problem(
            path,
            None,
            Problem::Png {
                what: "corrupt or truncated PNG",
                source,
            },
        ),
    })
}

/// A picture as PNG bytes.
pub fn encode_png(img: &RgbImage) -> Vec<u8> {
    let mut out = Vec::new();
    // Encoding an RGB8 image into memory cannot fail.
    img.write_to(&mut Cursor::new(&mut out), ImageFormat::Png)
        .expect("PNG encoding into memory");
    out
}

/// Reads a `.bitmap` texture file (load address `$8000`, 6400 bytes).
pub fn read_texture(path: &Path) -> Result<Texture> {
    Texture::from_file_bytes(path, &read(path)?)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn unfinished_writes_are_registered_and_removed_finished_ones_are_not() {
        let dir = tempfile::tempdir().unwrap();
        // A finished write leaves nothing registered under its folder.
        let done = dir.path().join("done.bin");
        write(&done, b"whole").unwrap();
        assert!(registry().iter().all(|p| !p.starts_with(dir.path())));
        assert_eq!(
            std::fs::read_dir(dir.path()).unwrap().count(),
            1,
            "no temporary file left"
        );
        // What the signal handler does to an unfinished one.
        let stray = dir.path().join(".crazy-tools-x.tmp");
        std::fs::write(&stray, b"half").unwrap();
        let mut list = vec![stray.clone()];
        assert_eq!(remove_listed(&mut list), 1);
        assert!(!stray.exists() && done.exists() && list.is_empty());
    }

    #[test]
    fn write_all_creates_folders_and_leaves_no_temporaries() {
        let dir = tempfile::tempdir().unwrap();
        let a = dir.path().join("sub/a.bin");
        let b = dir.path().join("sub/b.bin");
        write_all(&[(a.clone(), vec![1, 2]), (b.clone(), vec![3])]).unwrap();
        assert_eq!(std::fs::read(&a).unwrap(), [1, 2]);
        assert_eq!(std::fs::read(&b).unwrap(), [3]);
        let names: Vec<_> = std::fs::read_dir(dir.path().join("sub"))
            .unwrap()
            .map(|e| e.unwrap().file_name())
            .collect();
        assert_eq!(names.len(), 2, "{names:?}");
    }

    #[test]
    fn read_refuses_directories_and_missing_files() {
        let dir = tempfile::tempdir().unwrap();
        assert!(read(dir.path()).unwrap_err().to_string().contains("directory"));
        let missing = dir.path().join("nope");
        assert!(read(&missing).unwrap_err().to_string().ends_with("no such file"));
    }

    #[test]
    fn not_a_png_is_named() {
        let p = Path::new("x.png");
        assert_eq!(
            decode_png(p, b"").unwrap_err().to_string(),
            "x.png: empty file, not a PNG image"
        );
        assert!(
            decode_png(p, b"\xff\xd8\xff\xe0 jpeg")
                .unwrap_err()
                .to_string()
                .contains("JPEG")
        );
    }
}
