//! Names that say what a file is: an output's extension must name the
//! format the option writes (`dither -o x.png` would put a raw bitmap in a
//! `.png`), or the run is a usage error. The error points to the options
//! that take that name — this command's or another's — and to none when
//! no option does (`dither -o x.jpg`: nothing writes a JPEG). `-`
//! (standard output) and a device or pipe that exists (`/dev/null`, a
//! FIFO) carry no extension and are taken as they are; a folder is left to
//! the check that refuses it.

use super::{Result, STDOUT, usage};
use std::path::Path;

/// An option that writes a file, as a refusal names it: the option (with
/// the command before it when it is another command's, `crazy-tools
/// dither PICTURE -o`), the extensions it takes (lower case, without the
/// dot), and what it writes ("a PNG picture").
#[derive(Debug, Clone, Copy)]
pub struct Out<'a> {
    /// The option, as a hint shows it before the name.
    pub option: &'a str,
    /// The extensions it takes.
    pub exts: &'a [&'a str],
    /// What it writes.
    pub writes: &'a str,
}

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

/// Whether `path` needs no extension: standard output, a device or FIFO
/// that exists, a folder.
pub fn any_name(path: &Path) -> bool {
    path.as_os_str() == STDOUT || is_special(path) || path.is_dir()
}

/// The hint for `path`, refused by `option`: each of `others` (but
/// `option` itself) that takes its extension, with the name, as `--png
/// x.png writes a PNG picture`; "" when none does.
pub fn hint(option: &str, path: &Path, others: &[Out]) -> String {
    let ext = extension(path);
    let takers: Vec<String> = others
        .iter()
        .filter(|o| o.option != option && o.exts.contains(&ext.as_str()))
        .map(|o| format!("{} {} writes {}", o.option, path.display(), o.writes))
        .collect();
    if takers.is_empty() {
        String::new()
    } else {
        format!("; {}", takers.join(", "))
    }
}

/// Refuses `path`, given to `out`, unless its extension is one of
/// `out.exts`; the refusal names each of `others` that takes the name.
pub fn output(out: &Out, path: &Path, others: &[Out]) -> Result<()> {
    if any_name(path) || out.exts.contains(&extension(path).as_str()) {
        return Ok(());
    }
    let names: Vec<String> = out.exts.iter().map(|e| format!(".{e}")).collect();
    Err(usage(format!(
        "{} {}: this writes {}, named {}{}",
        out.option,
        path.display(),
        out.writes,
        names.join(" or "),
        hint(out.option, path, others),
    )))
}

/// [`output`] for an option that may be given.
pub fn optional(out: &Out, path: Option<&Path>, others: &[Out]) -> Result<()> {
    path.map_or(Ok(()), |p| output(out, p, others))
}

/// `crazy-tools dither`'s texture, for a hint from another command.
pub const DITHER: Out = Out {
    option: "crazy-tools dither PICTURE -o",
    exts: &["bitmap", "prg"],
    writes: "a texture",
};
