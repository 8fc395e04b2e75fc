//! The I/O edge: every file the library reads or writes goes through here.
//! The rest of the library computes on values.
//!
//! * Reads are bounded ([`MAX_INPUT_BYTES`]). Pictures are read a row at a
//!   time ([`picture`]), their header first: anything larger than
//!   [`MAX_DIMENSION`] a side is refused before pixel data is touched, and
//!   the memory a picture takes does not grow with its size.
//! * PNG encoding is [`encode_png`], once.
//!
//! Every output is written to a temporary file in the same folder and then
//! renamed over the target, so a failed or interrupted run never leaves a
//! truncated file that `make` would take as up to date. When one run writes
//! several files (a map and its key), all of them are written to temporaries
//! first and renamed only when every one of them is complete.

use crate::c64::bitmap::Texture;
use crate::error::{Error, Result};
use image::{ImageFormat, RgbImage};
use std::io::{Cursor, Write};
use std::path::{Path, PathBuf};

mod bounded;
mod jpeg;
mod landing;
pub mod picture;
mod source;

pub use bounded::{MAX_INPUT_BYTES, MAX_TEXT_BYTES};
pub use jpeg::{MAX_JPEG_METADATA, MAX_PROGRESSIVE_JPEG_PIXELS, MAX_WHOLE_JPEG_FILE, SCALED_JPEG_BYTES};
use landing::landing;
pub use landing::{MAX_LINKS, names_folder, resolve};
pub use picture::{MAX_DIMENSION, PictureRows, whole_budget};

/// Reads a whole file, within [`MAX_INPUT_BYTES`]: a folder is refused,
/// a size the file system knows is checked first, and the read stops one
/// byte past the limit, so `/dev/zero` or a pipe ends too.
pub fn read(path: &Path) -> Result<Vec<u8>> {
    read_up_to(path, MAX_INPUT_BYTES)
}

/// [`read`] within `limit` bytes.
fn read_up_to(path: &Path, limit: u64) -> Result<Vec<u8>> {
    use std::io::Read;
    let (file, len) = bounded::open(path, limit)?;
    // Sized from the length where it is known (one byte more, for the
    // read that finds the end), so the buffer does not double past it.
    let mut bytes = Vec::with_capacity(len.saturating_add(1).min(limit + 1) as usize);
    bounded::Counted::up_to(Box::new(file), limit)
        .read_to_end(&mut bytes)
        .map_err(|e| bounded::read_error(path, e))?;
    Ok(bytes)
}

/// Reads a C64 file (a load address, then its data) of at most `most`
/// bytes, the load address included: no more than one byte past `most` is
/// read, so a file too long — `/dev/zero` given as a texture, a pipe, a
/// 64 MiB file — is refused having read `most + 1` bytes. `exact` when its kind has that one
/// length (a texture, a key), not only at most that (a map). The bytes'
/// length and load address are the caller's to check
/// ([`Prg::parse_exact`](crate::c64::prg::Prg::parse_exact)).
pub fn read_c64(path: &Path, load: u16, most: usize, exact: bool) -> Result<Vec<u8>> {
    let (bytes, len) = read_head(path, most)?;
    if bytes.len() > most {
        return Err(too_long(path, load, most, exact, len));
    }
    Ok(bytes)
}

/// The first `most + 1` bytes of `path` (all of it, when shorter; none
/// past those), and its length as the file system gives it (0 for a pipe
/// or a device).
pub(crate) fn read_head(path: &Path, most: usize) -> Result<(Vec<u8>, u64)> {
    use std::io::Read;
    let (file, len) = bounded::open(path, u64::MAX)?;
    let most = most as u64;
    let mut bytes = Vec::with_capacity(len.min(most) as usize + 1);
    file.take(most + 1)
        .read_to_end(&mut bytes)
        .map_err(|e| Error::io(path, e))?;
    Ok((bytes, len))
}

/// [`read_c64`]'s refusal of `path`, `len` bytes long as the file system
/// says (0 when it does not know), for more than `most`.
pub(crate) fn too_long(path: &Path, load: u16, most: usize, exact: bool, len: u64) -> Error {
    Error::problem(
        path,
        Some(format!("byte {most}")),
        crate::error::Problem::TooLong {
            len: (len > most as u64).then_some(len),
            most,
            load,
            exact,
        },
    )
}

/// The UTF-8 byte-order mark.
const UTF8_BOM: &[u8] = b"\xef\xbb\xbf";

/// Reads a whole text file as UTF-8 (ASCII in practice), within
/// [`MAX_TEXT_BYTES`]. A byte-order mark at the start, as Windows Notepad
/// writes one, is dropped: it is no part of the text (it would be an
/// invisible '\u{feff}' in the first symbol, number or square).
pub fn read_text(path: &Path) -> Result<String> {
    let mut bytes = read_up_to(path, MAX_TEXT_BYTES)?;
    let skipped = if bytes.starts_with(UTF8_BOM) {
        bytes.drain(..UTF8_BOM.len());
        UTF8_BOM.len()
    } else {
        0
    };
    // A picture where a text belongs (`--textures photo.jpg`) says so.
    if let Ok(format) = image::guess_format(&bytes) {
        return Err(Error::input(
            path,
            format!(
                "is a {} picture, not a text file: a picture becomes a texture through a list's line \
                 (NUMBER PATH) or --texture N=PATH",
                format
                    .extensions_str()
                    .first()
                    .map_or("", |e| e)
                    .to_ascii_uppercase()
            ),
        ));
    }
    String::from_utf8(bytes).map_err(|e| {
        Error::input_at(
            path,
            format!("byte {}", skipped + e.utf8_error().valid_up_to()),
            "not valid UTF-8 text",
        )
    })
}

/// Writes one file atomically (temporary file in the same folder, then rename).
pub fn write(path: &Path, bytes: &[u8]) -> Result<()> {
    write_all(&[(path.to_path_buf(), bytes.to_vec())])
}

/// Whether `path` is a regular file (a link to one included) holding
/// exactly `bytes`: then writing them would change nothing but its time,
/// and a caller that leaves it alone keeps that time (make does not remake
/// what depends on it). No more than `bytes.len() + 1` bytes are read; a
/// file that cannot be read is not unchanged.
pub fn unchanged(path: &Path, bytes: &[u8]) -> bool {
    std::fs::metadata(path).is_ok_and(|m| m.is_file() && m.len() == bytes.len() as u64)
        && read_head(path, bytes.len()).is_ok_and(|(b, _)| b == bytes)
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
/// Each output is checked before anything is written, and written where
/// [`resolve`] says it lands. A symbolic link is written through (the
/// temporary file beside its target, renamed onto the target). A character
/// device or FIFO cannot be staged: it is written in place once every file
/// is staged and before any is renamed, so a device that fails
/// (`/dev/full`) leaves none of the files.
pub fn write_all(files: &[(PathBuf, Vec<u8>)]) -> Result<()> {
    let mut landings = Vec::with_capacity(files.len());
    for (path, _) in files {
        landings.push(landing(path)?);
    }
    let mut staged = Vec::with_capacity(files.len());
    let mut in_place = Vec::new();
    for ((path, bytes), (target, direct)) in files.iter().zip(&landings) {
        if *direct {
            in_place.push((path, target, bytes));
            continue;
        }
        let dir = match target.parent() {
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
        staged.push((path, target, tmp));
    }
    // Whatever happens below, nothing staged stays registered.
    struct Unregister(Vec<PathBuf>);
    impl Drop for Unregister {
        fn drop(&mut self) {
            registry().retain(|p| !self.0.contains(p));
        }
    }
    let _guard = Unregister(staged.iter().map(|(_, _, t)| t.path().to_path_buf()).collect());
    // The staged files are still temporaries: a failure here drops them.
    for (path, target, bytes) in in_place {
        let mut f = std::fs::OpenOptions::new()
            .write(true)
            .open(target)
            .map_err(|e| Error::io(path, e))?;
        f.write_all(bytes).map_err(|e| Error::io(path, e))?;
    }
    for (path, target, tmp) in staged {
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
        let done = tmp.persist(target);
        list.retain(|p| *p != tmp_path);
        drop(list);
        done.map_err(|e| Error::io(path, e.error))?;
    }
    Ok(())
}

/// Writes `bytes` as a new file at `path`, atomically (a temporary file
/// beside it, linked into place only when whole) and never over a file
/// that is there: one that is, even one made meanwhile, is an error naming
/// it and nothing is written.
pub fn write_new(path: &Path, bytes: &[u8]) -> Result<()> {
    let dir = match path.parent() {
        Some(d) if !d.as_os_str().is_empty() => d.to_path_buf(),
        _ => PathBuf::from("."),
    };
    let exists = || Error::input(path, "is there already: a new file never replaces one");
    if std::fs::symlink_metadata(path).is_ok() {
        return Err(exists());
    }
    let mut tmp = {
        let mut list = registry();
        let tmp = tempfile::Builder::new()
            .prefix(".crazy-tools-")
            .suffix(".tmp")
            .tempfile_in(&dir)
            .map_err(|e| Error::input(path, format!("cannot create a file in {}: {e}", dir.display())))?;
        list.push(tmp.path().to_path_buf());
        tmp
    };
    let tmp_path = tmp.path().to_path_buf();
    let unregister = || registry().retain(|p| *p != tmp_path);
    if let Err(e) = tmp.write_all(bytes).and_then(|()| tmp.flush()) {
        unregister();
        return Err(Error::io(path, e));
    }
    #[cfg(unix)]
    {
        use std::os::unix::fs::PermissionsExt;
        let _ = tmp
            .as_file()
            .set_permissions(std::fs::Permissions::from_mode(0o644));
    }
    let list = registry();
    let done = tmp.persist_noclobber(path);
    drop(list);
    unregister();
    match done {
        Ok(_) => Ok(()),
        Err(e) if e.error.kind() == std::io::ErrorKind::AlreadyExists => Err(exists()),
        Err(e) => Err(Error::io(path, e.error)),
    }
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
    Texture::from_file_bytes(path, &read_texture_bytes(path)?)
}

/// The bytes of a `.bitmap` texture file, within its 6,402 ([`read_c64`]).
pub fn read_texture_bytes(path: &Path) -> Result<Vec<u8>> {
    use crate::c64::{TEXTURE_BITMAP_BYTES, TEXTURE_LOAD};
    read_c64(path, TEXTURE_LOAD, 2 + TEXTURE_BITMAP_BYTES, true)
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
    fn unchanged_is_the_same_bytes_in_a_regular_file() {
        let dir = tempfile::tempdir().unwrap();
        let f = dir.path().join("a.options");
        assert!(!unchanged(&f, b"-a dbs\n"), "missing");
        write(&f, b"-a dbs\n").unwrap();
        assert!(unchanged(&f, b"-a dbs\n"));
        for other in [&b"-a dbt\n"[..], b"-a dbs", b"-a dbs\n\n", b""] {
            assert!(!unchanged(&f, other), "{other:?}");
        }
        assert!(!unchanged(dir.path(), b""), "a folder");
        #[cfg(unix)]
        {
            let link = dir.path().join("link.options");
            std::os::unix::fs::symlink(&f, &link).unwrap();
            assert!(unchanged(&link, b"-a dbs\n"), "a link to it");
            assert!(!unchanged(Path::new("/dev/null"), b""), "a device");
        }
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
    fn not_a_picture_is_named() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("x.png");
        let open = |bytes: &[u8]| {
            std::fs::write(&p, bytes).unwrap();
            PictureRows::open(&p).err().unwrap().to_string()
        };
        assert_eq!(open(b""), format!("{}: empty file, not a picture", p.display()));
        assert!(open(b"\xff\xd8\xff\xe0 jpeg").contains("JPEG"));
        assert!(open(b"%PDF").contains("not a picture crazy-tools reads"));
        assert!(open(b"\x89PNG\r\n\x1a\n").contains("corrupt PNG header"));
    }
}
