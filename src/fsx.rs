//! Reading and writing files the way a Makefile needs it.
//!
//! Every output is written to a temporary file in the same folder and then
//! renamed over the target, so a failed or interrupted run never leaves a
//! truncated file that `make` would take as up to date. When one run writes
//! several files (a map and its key), all of them are written to temporaries
//! first and renamed only when every one of them is complete.

use crate::error::{Error, Result};
use std::io::Write;
use std::path::{Path, PathBuf};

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

/// Writes several files so that either all of them are replaced or none is
/// (short of a failure between two renames). Parent folders are created.
pub fn write_all(files: &[(PathBuf, Vec<u8>)]) -> Result<()> {
    let mut staged = Vec::with_capacity(files.len());
    for (path, bytes) in files {
        let dir = match path.parent() {
            Some(d) if !d.as_os_str().is_empty() => d.to_path_buf(),
            _ => PathBuf::from("."),
        };
        std::fs::create_dir_all(&dir).map_err(|e| Error::io(&dir, e))?;
        let mut tmp = tempfile::Builder::new()
            .prefix(".crazy-tools-")
            .suffix(".tmp")
            .tempfile_in(&dir)
            .map_err(|e| Error::io(path, e))?;
        tmp.write_all(bytes).map_err(|e| Error::io(path, e))?;
        tmp.flush().map_err(|e| Error::io(path, e))?;
        staged.push((path, tmp));
    }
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
        tmp.persist(path).map_err(|e| Error::io(path, e.error))?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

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
}
