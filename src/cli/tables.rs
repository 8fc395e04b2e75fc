//! The search's tables on disk (docs/speed.md, "The tables on disk"): a
//! `dither -a dbs --shimmer-weight W` process (W > 0: the wall terms)
//! reads the tables of its settings from the file an earlier process wrote
//! (`dither::dbs::tables`), and writes that file when there was none, or a
//! damaged or stale one.
//!
//! Where: `$CRAZY_TOOLS_CACHE` (`off` or empty: no files at all), else
//! `$XDG_CACHE_HOME/crazy-tools`, else `$HOME/.cache/crazy-tools` (only
//! absolute paths count). The folder is made, for the user alone, when a
//! file is first written; one that is not the user's own, or that others
//! may write, is not used at all (what is in it would decide the search's
//! numbers). In it the tool reads, writes and removes only its own files:
//! `dbs-` and sixteen hex digits `.tables`, regular files (a link, a pipe
//! or a device there is left alone, and so is the cache), at most
//! [`MOST_FILES`] of them (the least recently used go first), and its own
//! temporary files an hour old. A file that cannot be read or written only
//! costs the time of building the tables: the command's outputs and its
//! exit are the same (`-v` says what happened).

use super::Ctx;
use crazy_tools::dither::dbs::{Search, tables};
use std::io::{Read, Write};
use std::path::{Path, PathBuf};

/// The most table files kept: each setting mix `make` runs is one (the
/// demo's wall setting's is about 2.4 MB, so 32 are about 80 MB).
const MOST_FILES: usize = 32;

/// A temporary file of this tool's older than this is one a killed
/// process left: removed when files are pruned.
const STALE_TEMPORARY: std::time::Duration = std::time::Duration::from_secs(3600);

/// The folder table files live in, if any.
fn folder() -> Option<PathBuf> {
    let absolute = |v: std::ffi::OsString| Some(PathBuf::from(v)).filter(|p| p.is_absolute());
    match std::env::var_os("CRAZY_TOOLS_CACHE") {
        Some(v) if v.is_empty() || v == "off" => None,
        Some(v) => absolute(v),
        None => std::env::var_os("XDG_CACHE_HOME")
            .and_then(absolute)
            .or_else(|| {
                std::env::var_os("HOME")
                    .and_then(absolute)
                    .map(|h| h.join(".cache"))
            })
            .map(|d| d.join("crazy-tools")),
    }
}

/// Why `dir` may not hold table files: it is not a folder, not the user's
/// own, or others may write in it. A missing folder is fine (it is made
/// private).
fn unsafe_folder(dir: &Path) -> Option<String> {
    let m = match std::fs::metadata(dir) {
        Ok(m) => m,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return None,
        Err(e) => return Some(e.to_string()),
    };
    if !m.is_dir() {
        return Some("not a folder".into());
    }
    #[cfg(unix)]
    {
        use std::os::unix::fs::MetadataExt;
        if m.uid() != nix::unistd::geteuid().as_raw() {
            return Some("a folder of another user's".into());
        }
        if m.mode() & 0o022 != 0 {
            return Some("a folder others may write in".into());
        }
    }
    None
}

/// Opens `p` to read, never through a link and never waiting on a pipe,
/// and only when it is a regular file; `None` when there is none.
fn open_regular(p: &Path, write: bool) -> std::io::Result<Option<std::fs::File>> {
    let mut o = std::fs::OpenOptions::new();
    o.read(true).write(write);
    #[cfg(unix)]
    std::os::unix::fs::OpenOptionsExt::custom_flags(&mut o, nix::libc::O_NOFOLLOW | nix::libc::O_NONBLOCK);
    let f = match o.open(p) {
        Ok(f) => f,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(None),
        Err(e) => return Err(e),
    };
    if !f.metadata()?.is_file() {
        return Err(std::io::Error::other("not a regular file; left alone"));
    }
    Ok(Some(f))
}

/// The tables of one run's settings: read back when [`Tables::open`]ed,
/// written by [`Tables::keep`] when they were not.
pub struct Tables {
    path: Option<PathBuf>,
    read: bool,
    searches: Vec<Search>,
}

impl Tables {
    /// Reads the file of `searches`' settings, when there is one and it is
    /// whole; nothing when there are no searches.
    pub fn open(searches: &[Search], ctx: &Ctx) -> Tables {
        // Only the wall terms' tables are worth a file: a still search's
        // are built in less time than its 1.9 MB take to read
        // (`cargo bench --bench process dbs`, docs/speed.md).
        let searches: Vec<Search> = searches
            .iter()
            .copied()
            .filter(|s| s.shimmer_weight > 0.0)
            .collect();
        let dir = folder()
            .filter(|_| !searches.is_empty())
            .filter(|d| match unsafe_folder(d) {
                None => true,
                Some(why) => {
                    ctx.note(format_args!("{}: {why}; no table files kept there", d.display()));
                    false
                }
            });
        let mut path = dir.map(|d| d.join(tables::file_name(&searches)));
        let shown = path.as_deref().unwrap_or(Path::new("")).display().to_string();
        let read = match path.as_deref().map(read_bounded) {
            None | Some(Ok(Found::Nothing)) => false,
            Some(Ok(Found::Bytes(bytes))) => match tables::import(&bytes) {
                // A file without every setting's tables is written again,
                // with them.
                Ok(_) if !tables::holds(&searches) => false,
                Ok(n) => {
                    ctx.note(format_args!("{shown}: {n} tables read back"));
                    touch(path.as_deref().unwrap_or(Path::new("")));
                    true
                }
                Err(why) => {
                    ctx.note(format_args!("{shown}: {why}; the tables are built again"));
                    false
                }
            },
            Some(Ok(Found::TooLong)) => {
                ctx.note(format_args!(
                    "{shown}: longer than a table file can be ({} bytes); the tables are built again",
                    tables::MOST_BYTES
                ));
                false
            }
            // Not a regular file, or not readable: left as it is.
            Some(Err(e)) => {
                path = None;
                ctx.note(format_args!("{shown}: {e}; the tables are built without it"));
                false
            }
        };
        Tables { path, read, searches }
    }

    /// Writes the tables built when none were read back (a temporary file
    /// in the folder, then a rename, which replaces whatever name was there
    /// and never writes through a link: a process reading meanwhile sees
    /// the old file or the new one), and lets at most [`MOST_FILES`] stay.
    pub fn keep(self, ctx: &Ctx) {
        // Only a file with every setting's tables (a run whose pictures
        // all failed built none).
        let Some(path) = self.path.filter(|_| !self.read && tables::holds(&self.searches)) else {
            return;
        };
        let dir = path.parent().unwrap_or(Path::new("."));
        let made = make_folder(dir).and_then(|()| {
            let mut t = tempfile::Builder::new()
                .prefix(".dbs-")
                .suffix(".tmp")
                .tempfile_in(dir)?;
            t.write_all(&tables::export())?;
            t.persist(&path).map(|_| ()).map_err(|e| e.error)
        });
        match made {
            Ok(()) => ctx.note(format_args!("{}: tables written", path.display())),
            Err(e) => ctx.note(format_args!("{}: {e}; the tables were not kept", path.display())),
        }
        prune(dir, ctx);
    }
}

/// What is at a table file's name.
enum Found {
    Nothing,
    Bytes(Vec<u8>),
    /// A regular file longer than a table file can be.
    TooLong,
}

/// The file's bytes, when it is there and a regular file (anything else at
/// the name is an error, and left alone).
fn read_bounded(p: &Path) -> std::io::Result<Found> {
    let Some(f) = open_regular(p, false)? else {
        return Ok(Found::Nothing);
    };
    // Sized from the file's length (a read that grows by doubling copies
    // it again and again); the bound holds whatever the length says, and
    // a file that says it is too long is not read at all.
    let len = f.metadata()?.len();
    if len > tables::MOST_BYTES {
        return Ok(Found::TooLong);
    }
    let mut bytes = Vec::with_capacity(usize::try_from(len).unwrap_or(0) + 1);
    f.take(tables::MOST_BYTES + 1).read_to_end(&mut bytes)?;
    if bytes.len() as u64 > tables::MOST_BYTES {
        return Ok(Found::TooLong);
    }
    Ok(Found::Bytes(bytes))
}

/// Marks a file read back as just used, so that pruning keeps it.
fn touch(p: &Path) {
    if let Ok(Some(f)) = open_regular(p, true) {
        let _ = f.set_modified(std::time::SystemTime::now());
    }
}

/// The folder, made for the user alone where it is missing.
fn make_folder(dir: &Path) -> std::io::Result<()> {
    let mut b = std::fs::DirBuilder::new();
    b.recursive(true);
    #[cfg(unix)]
    std::os::unix::fs::DirBuilderExt::mode(&mut b, 0o700);
    b.create(dir)
}

/// Whether `name` is one of the tool's table files' names: `dbs-`, sixteen
/// lowercase hex digits, `.tables`.
fn is_tables(name: &str) -> bool {
    name.strip_prefix("dbs-")
        .and_then(|r| r.strip_suffix(".tables"))
        .is_some_and(|h| {
            h.len() == 16
                && h.bytes()
                    .all(|b| b.is_ascii_digit() || (b'a'..=b'f').contains(&b))
        })
}

/// Whether `p` is a regular file that starts as a table file does.
fn holds_tables(p: &Path) -> bool {
    let mut magic = [0u8; 8];
    let Ok(Some(mut f)) = open_regular(p, false) else {
        return false;
    };
    f.read_exact(&mut magic).is_ok() && &magic == tables::MAGIC
}

/// Removes the least recently used table files past [`MOST_FILES`], and
/// this tool's temporary files an hour old, and nothing else.
fn prune(dir: &Path, ctx: &Ctx) {
    let Ok(entries) = std::fs::read_dir(dir) else {
        return;
    };
    let now = std::time::SystemTime::now();
    let mut files: Vec<(std::time::SystemTime, PathBuf)> = Vec::new();
    for e in entries.flatten() {
        let Some(name) = e.file_name().to_str().map(str::to_owned) else {
            continue;
        };
        // `DirEntry::metadata` does not follow links: a link is never
        // counted, read or removed.
        let Some(modified) = e
            .metadata()
            .ok()
            .filter(std::fs::Metadata::is_file)
            .and_then(|m| m.modified().ok())
        else {
            continue;
        };
        if name.starts_with(".dbs-") && name.ends_with(".tmp") {
            if now
                .duration_since(modified)
                .is_ok_and(|age| age > STALE_TEMPORARY)
            {
                let _ = std::fs::remove_file(e.path());
            }
        } else if is_tables(&name) && holds_tables(&e.path()) {
            files.push((modified, e.path()));
        }
    }
    if files.len() <= MOST_FILES {
        return;
    }
    files.sort();
    for (_, p) in &files[..files.len() - MOST_FILES] {
        if let Err(e) = std::fs::remove_file(p) {
            ctx.note(format_args!("{}: {e}", p.display()));
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn only_its_own_files_are_table_files() {
        assert!(is_tables("dbs-0123456789abcdef.tables"));
        for other in [
            "dbs-1.tables.tmp",
            "x.tables",
            "dbs-1",
            ".crazy-tools-ab.tmp",
            "notes.txt",
            "dbs-notes1.tables",
            "dbs-0123456789ABCDEF.tables",
            "dbs-0123456789abcdef0.tables",
        ] {
            assert!(!is_tables(other), "{other}");
        }
    }
}
