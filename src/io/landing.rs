//! Where a write lands: the path as the kernel will resolve it once the
//! writer has made the missing folders. The guard that keeps outputs off
//! inputs (the command line's) compares these paths, and the writer writes
//! to exactly this path, so the two cannot disagree: `sub/../s.png` with no
//! `sub` is `s.png` to both, and a link to `nodir/../in.png` is `in.png`.

use crate::error::{Error, Problem, Result};
use std::collections::VecDeque;
use std::ffi::OsString;
use std::path::{Component, Path, PathBuf};

/// The kernel's limit on symbolic links followed in one path (Linux's
/// `MAXSYMLINKS`): a loop of links ends here.
pub const MAX_LINKS: usize = 40;

/// `p` is written as a folder (`out/`): its last character is a separator.
pub fn names_folder(p: &Path) -> bool {
    let s = p.as_os_str().to_string_lossy();
    s.ends_with(std::path::MAIN_SEPARATOR) || s.ends_with('/')
}

/// One step of a path still to walk.
enum Step {
    Root,
    Up,
    Name(OsString),
}

fn steps(p: &Path) -> impl Iterator<Item = Step> + '_ {
    p.components().filter_map(|c| match c {
        Component::Prefix(_) | Component::RootDir => Some(Step::Root),
        Component::CurDir => None,
        Component::ParentDir => Some(Step::Up),
        Component::Normal(n) => Some(Step::Name(n.to_os_string())),
    })
}

/// The absolute path `path` names once every symbolic link in it is
/// followed, `.` dropped and `..` taken, component by component, the way
/// the kernel walks it; a component that does not exist yet is one the
/// writer will make as a folder (or the file itself), so a `..` after it
/// returns to where it was made. The result has no link, `.` or `..` in
/// it: two paths that land on one file resolve equal (short of hard links,
/// which the guard compares by inode).
pub fn resolve(path: &Path) -> Result<PathBuf> {
    let abs = std::path::absolute(path).map_err(|e| Error::io(path, e))?;
    let mut todo: VecDeque<Step> = steps(&abs).collect();
    let mut out = PathBuf::from("/");
    let mut links = 0;
    while let Some(step) = todo.pop_front() {
        match step {
            Step::Root => out = PathBuf::from("/"),
            // At the root, `..` is the root (POSIX).
            Step::Up => {
                out.pop();
            }
            Step::Name(name) => {
                let next = out.join(&name);
                let is_link = std::fs::symlink_metadata(&next).is_ok_and(|m| m.file_type().is_symlink());
                if !is_link {
                    out = next;
                    continue;
                }
                links += 1;
                if links > MAX_LINKS {
                    return Err(Error::input(
                        path,
                        format!("more than {MAX_LINKS} symbolic links: not written"),
                    ));
                }
                let to = std::fs::read_link(&next).map_err(|e| Error::io(path, e))?;
                // The link's own steps come next; a relative link is read
                // from the folder it is in (`out`, as it stands).
                for s in steps(&to).collect::<Vec<_>>().into_iter().rev() {
                    todo.push_front(s);
                }
            }
        }
    }
    Ok(out)
}

/// Where writing `path` lands, and whether it is written in place: the
/// path [`resolve`]d (a symbolic link is followed to its target; the link
/// stays a link), a character device or a FIFO (`/dev/null`, a pipe) is
/// written directly, anything else that exists must be a regular file.
pub fn landing(path: &Path) -> Result<(PathBuf, bool)> {
    let folder = || Error::problem(path, None, Problem::FolderAsOutput);
    if names_folder(path) {
        return Err(folder());
    }
    let target = resolve(path)?;
    let meta = match std::fs::symlink_metadata(&target) {
        Ok(m) => m,
        // Nothing there (or a file where a folder should be, which making
        // the folder names): a new file.
        Err(_) => return Ok((target, false)),
    };
    let kind = meta.file_type();
    if kind.is_file() {
        return Ok((target, false));
    }
    if kind.is_dir() {
        return Err(folder());
    }
    #[cfg(unix)]
    {
        use std::os::unix::fs::FileTypeExt;
        if kind.is_char_device() || kind.is_fifo() {
            return Ok((target, true));
        }
    }
    Err(Error::input(
        path,
        "is not a regular file, a character device or a pipe: not written",
    ))
}

#[cfg(all(test, unix))]
mod tests {
    use super::*;
    use std::os::unix::fs::symlink;

    #[test]
    fn missing_folders_and_links_resolve_as_the_kernel_walks_them() {
        let d = tempfile::tempdir().unwrap();
        let root = d.path().canonicalize().unwrap();
        std::fs::write(root.join("in.png"), b"x").unwrap();
        std::fs::create_dir(root.join("sub")).unwrap();
        symlink("nodir/../in.png", root.join("lnk.bitmap")).unwrap();
        symlink("sub", root.join("to-sub")).unwrap();
        symlink("../in.png", root.join("sub/up")).unwrap();
        symlink("loop", root.join("loop")).unwrap();
        let r = |p: &str| resolve(&root.join(p)).unwrap();
        let input = root.join("in.png");
        assert_eq!(r("nope/../in.png"), input);
        assert_eq!(r("a/b/../../in.png"), input);
        assert_eq!(r("./sub/./../in.png"), input);
        assert_eq!(r("lnk.bitmap"), input);
        // A link's `..` is taken from the link's target folder.
        assert_eq!(r("to-sub/../in.png"), input);
        assert_eq!(r("to-sub/up"), input);
        assert_eq!(r("nope/x.bitmap"), root.join("nope/x.bitmap"));
        assert_eq!(resolve(Path::new("/../..")).unwrap(), PathBuf::from("/"));
        let e = resolve(&root.join("loop")).unwrap_err().to_string();
        assert!(e.contains("more than 40 symbolic links"), "{e}");
    }
}
