//! Names that say what a file is: an output's extension must name the
//! format the option writes (`dither -o x.png` would put a raw bitmap in a
//! `.png`), or the run is a usage error pointing to the option that writes
//! that format. `-` (standard output) and a device or pipe that exists
//! (`/dev/null`, a FIFO) carry no extension and are taken as they are; a
//! folder is left to the check that refuses it.

use super::{Result, STDOUT, usage};
use std::path::Path;

/// An existing character device or FIFO (a link to one included).
fn is_special(p: &Path) -> bool {
    #[cfg(unix)]
    {
        use std::os::unix::fs::FileTypeExt;
        std::fs::metadata(p).is_ok_and(|m| m.file_type().is_char_device() || m.file_type().is_fifo())
    }
    #[cfg(not(unix))]
    {
        let _ = p;
        false
    }
}

/// `path`'s extension in lower case ("" when it has none).
pub fn extension(path: &Path) -> String {
    path.extension()
        .map(|e| e.to_string_lossy().to_ascii_lowercase())
        .unwrap_or_default()
}

/// Refuses output `path` of `option` unless its extension is one of `exts`
/// (lower case, without the dot). `writes` says what the option writes
/// ("a .bitmap texture"); `instead` names what to use for the format the
/// name asked for, if the command has it (`for a PNG, --png FILE`).
pub fn output(option: &str, path: &Path, exts: &[&str], writes: &str, instead: Option<&str>) -> Result<()> {
    if path.as_os_str() == STDOUT
        || is_special(path)
        || path.is_dir()
        || exts.contains(&extension(path).as_str())
    {
        return Ok(());
    }
    let names: Vec<String> = exts.iter().map(|e| format!(".{e}")).collect();
    let hint = instead.map(|h| format!("; {h}")).unwrap_or_default();
    Err(usage(format!(
        "{option} {}: this writes {writes}, named {}{hint}",
        path.display(),
        names.join(" or "),
    )))
}

/// [`output`] for an option that may be given.
pub fn optional(
    option: &str,
    path: Option<&Path>,
    exts: &[&str],
    writes: &str,
    instead: Option<&str>,
) -> Result<()> {
    path.map_or(Ok(()), |p| output(option, p, exts, writes, instead))
}
