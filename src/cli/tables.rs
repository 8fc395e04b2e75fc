//! The search's tables on disk (docs/speed.md, "The tables on disk"): a
//! `dither -a dbs --shimmer-weight W` process (W > 0: the wall terms)
//! reads the tables of its settings from the file an earlier process wrote
//! (`dither::dbs::tables`), and writes that file when there was none, or a
//! damaged or stale one.
//!
//! Where: `$CRAZY_TOOLS_CACHE` (`off` or empty: no files at all), else
//! `$XDG_CACHE_HOME/crazy-tools`, else `$HOME/.cache/crazy-tools` (only
//! absolute paths count, as the XDG rules say). The folder is made, for
//! the user alone, when a file is first written. The tool touches nothing
//! there but its own `dbs-*.tables` files, and keeps at most
//! [`MOST_FILES`] of them (the oldest go first). A file that cannot be read
//! or written only costs the time of building the tables: the command's
//! outputs and its exit are the same (`-v` says what happened).

use super::Ctx;
use crazy_tools::dither::dbs::{Search, tables};
use std::io::Read;
use std::path::{Path, PathBuf};

/// The most table files kept: each setting mix `make` runs is one (the
/// demo's is one, the wall setting's, about 2 MB).
const MOST_FILES: usize = 32;

/// The folder table files live in, if any.
fn folder() -> Option<PathBuf> {
    let absolute = |v: std::ffi::OsString| Some(PathBuf::from(v)).filter(|p| p.is_absolute());
    match std::env::var_os("CRAZY_TOOLS_CACHE") {
        Some(v) if v.is_empty() || v == "off" => None,
        Some(v) => Some(PathBuf::from(v)),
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
        // are built in a tenth of the time its 1.9 MB take to read
        // (`cargo bench --bench process dbs`, docs/speed.md).
        let searches: Vec<Search> = searches
            .iter()
            .copied()
            .filter(|s| s.shimmer_weight > 0.0)
            .collect();
        let path = folder()
            .filter(|_| !searches.is_empty())
            .map(|d| d.join(tables::file_name(&searches)));
        let read = path.as_deref().is_some_and(|p| match read_bounded(p) {
            Ok(None) => false,
            Ok(Some(bytes)) => match tables::import(&bytes) {
                // A file without every setting's tables is written again,
                // with them.
                Ok(_) if !tables::holds(&searches) => false,
                Ok(n) => {
                    ctx.note(format_args!("{}: {n} tables read back", p.display()));
                    true
                }
                Err(why) => {
                    ctx.note(format_args!("{}: {why}; the tables are built again", p.display()));
                    false
                }
            },
            Err(e) => {
                ctx.note(format_args!("{}: {e}; the tables are built again", p.display()));
                false
            }
        });
        Tables { path, read, searches }
    }

    /// Writes the tables built when none were read back (a temporary file,
    /// then a rename: a process reading it meanwhile sees the old file or
    /// the new one), and lets at most [`MOST_FILES`] stay.
    pub fn keep(self, ctx: &Ctx) {
        // Only a file with every setting's tables (a run whose pictures
        // all failed built none).
        let Some(path) = self.path.filter(|_| !self.read && tables::holds(&self.searches)) else {
            return;
        };
        let dir = path.parent().unwrap_or(Path::new("."));
        let made = make_folder(dir).and_then(|()| {
            crazy_tools::io::write(&path, &tables::export()).map_err(|e| std::io::Error::other(e.to_string()))
        });
        match made {
            Ok(()) => ctx.note(format_args!("{}: tables written", path.display())),
            Err(e) => ctx.note(format_args!("{}: {e}; the tables were not kept", path.display())),
        }
        prune(dir, ctx);
    }
}

/// The file's bytes, `None` when there is no file; a file longer than a
/// table file can be is an error.
fn read_bounded(p: &Path) -> std::io::Result<Option<Vec<u8>>> {
    let f = match std::fs::File::open(p) {
        Ok(f) => f,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(None),
        Err(e) => return Err(e),
    };
    // Sized from the file's length (a read that grows by doubling copies
    // it again and again); the bound holds whatever the length says.
    let len = f.metadata().map_or(0, |m| m.len()).min(tables::MOST_BYTES + 1);
    let mut bytes = Vec::with_capacity(usize::try_from(len).unwrap_or(0) + 1);
    f.take(tables::MOST_BYTES + 1).read_to_end(&mut bytes)?;
    if bytes.len() as u64 > tables::MOST_BYTES {
        return Err(std::io::Error::other(format!(
            "longer than a table file can be ({} bytes)",
            tables::MOST_BYTES
        )));
    }
    Ok(Some(bytes))
}

/// The folder, made for the user alone where it is missing.
fn make_folder(dir: &Path) -> std::io::Result<()> {
    let mut b = std::fs::DirBuilder::new();
    b.recursive(true);
    #[cfg(unix)]
    std::os::unix::fs::DirBuilderExt::mode(&mut b, 0o700);
    b.create(dir)
}

/// Whether `name` is one of the tool's table files.
fn is_tables(name: &str) -> bool {
    name.starts_with("dbs-") && name.ends_with(".tables")
}

/// Removes the oldest table files past [`MOST_FILES`], and nothing else.
fn prune(dir: &Path, ctx: &Ctx) {
    let Ok(entries) = std::fs::read_dir(dir) else {
        return;
    };
    let mut files: Vec<(std::time::SystemTime, PathBuf)> = entries
        .flatten()
        .filter(|e| e.file_name().to_str().is_some_and(is_tables))
        .filter_map(|e| {
            let m = e.metadata().ok().filter(std::fs::Metadata::is_file)?;
            Some((m.modified().ok()?, e.path()))
        })
        .collect();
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
        ] {
            assert!(!is_tables(other), "{other}");
        }
    }
}
