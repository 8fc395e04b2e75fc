//! The file a request's path names: inside the folder once every link is
//! followed, and neither a dot-file nor in a dot-folder.

use std::fs::File;
use std::path::{Component, Path, PathBuf};
use std::time::SystemTime;

/// The file `target` (a request's path) names under `root` (canonical),
/// open, with its length and change time: `%XX` decoded, no `..`, a
/// folder's `index.html`. Each name is checked after the links so far are
/// followed, so that a link (`visible.txt` to `.hidden`, `g` to `.git`)
/// leads neither out of the folder nor into a dot-name.
pub fn open(root: &Path, target: &str) -> Option<(PathBuf, File, u64, Option<SystemTime>)> {
    let decoded = percent_decode(target.strip_prefix('/')?)?;
    let mut p = root.to_path_buf();
    for c in Path::new(&decoded).components() {
        match c {
            Component::Normal(s) if !s.as_encoded_bytes().starts_with(b".") => {
                p.push(s);
                p = visible(root, &p)?;
            }
            Component::CurDir => {}
            _ => return None,
        }
    }
    if p.is_dir() {
        p = visible(root, &p.join("index.html"))?;
    }
    let f = File::open(&p).ok()?;
    // What was opened, checked again by the kernel's own name for it: a
    // link swapped in between the check and the open (by someone who can
    // write in the folder) would otherwise send a file from outside it.
    #[cfg(target_os = "linux")]
    {
        use std::os::fd::AsRawFd;
        let opened = std::fs::read_link(format!("/proc/self/fd/{}", f.as_raw_fd())).ok()?;
        inside(root, &opened)?;
    }
    let md = f.metadata().ok()?;
    md.is_file().then(|| (p, f, md.len(), md.modified().ok()))
}

/// `p` with its links followed, if that lies in `root` and no name in it
/// under `root` starts with a dot.
fn visible(root: &Path, p: &Path) -> Option<PathBuf> {
    let real = p.canonicalize().ok()?;
    inside(root, &real)?;
    Some(real)
}

/// `Some` if `real` (a path with no links left in it) lies in `root` and no
/// name in it under `root` starts with a dot.
fn inside(root: &Path, real: &Path) -> Option<()> {
    let rel = real.strip_prefix(root).ok()?;
    rel.components()
        .all(|c| matches!(c, Component::Normal(s) if !s.as_encoded_bytes().starts_with(b".")))
        .then_some(())
}

fn percent_decode(s: &str) -> Option<String> {
    let b = s.as_bytes();
    let mut out = Vec::with_capacity(b.len());
    let mut i = 0;
    while i < b.len() {
        if b[i] == b'%' {
            let hex = std::str::from_utf8(b.get(i + 1..i + 3)?).ok()?;
            out.push(u8::from_str_radix(hex, 16).ok()?);
            i += 3;
        } else {
            out.push(b[i]);
            i += 1;
        }
    }
    let s = String::from_utf8(out).ok()?;
    (!s.contains(['\0', '\\'])).then_some(s)
}

pub fn content_type(p: &Path) -> &'static str {
    match p.extension().and_then(|e| e.to_str()).unwrap_or("") {
        "html" => "text/html; charset=utf-8",
        "js" => "text/javascript; charset=utf-8",
        "wasm" => "application/wasm",
        "txt" | "md" => "text/plain; charset=utf-8",
        "png" => "image/png",
        "gif" => "image/gif",
        "css" => "text/css; charset=utf-8",
        _ => "application/octet-stream",
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::os::unix::fs::symlink;

    fn found(root: &Path, t: &str) -> Option<PathBuf> {
        open(root, t).map(|(p, ..)| p)
    }

    #[test]
    fn paths_stay_in_the_folder_and_out_of_dot_names() {
        let d = tempfile::tempdir().unwrap();
        let root = d.path().join("site");
        std::fs::create_dir_all(root.join("world")).unwrap();
        std::fs::create_dir_all(root.join(".git")).unwrap();
        let root = root.canonicalize().unwrap();
        std::fs::write(root.join("index.html"), "x").unwrap();
        std::fs::write(root.join(".hidden"), "x").unwrap();
        std::fs::write(root.join(".git/config"), "x").unwrap();
        std::fs::write(root.join("world/a b.txt"), "x").unwrap();
        std::fs::write(d.path().join("outside"), "x").unwrap();
        symlink(".hidden", root.join("visible.txt")).unwrap();
        symlink(".git", root.join("g")).unwrap();
        symlink("world", root.join("w")).unwrap();
        symlink("../outside", root.join("out")).unwrap();
        symlink("../.git/config", root.join("world/config")).unwrap();
        assert_eq!(found(&root, "/"), Some(root.join("index.html")));
        assert_eq!(found(&root, "/world/a%20b.txt"), Some(root.join("world/a b.txt")));
        assert_eq!(found(&root, "/w/a%20b.txt"), Some(root.join("world/a b.txt")));
        for bad in [
            "/../etc/passwd",
            "/.hidden",
            "/visible.txt",
            "/g/config",
            "/g",
            "/out",
            "/world/config",
            "/world/../../x",
            "/%2e%2e/x",
            "/%2ehidden",
            "/%zz",
            "x",
            "/nope",
        ] {
            assert_eq!(found(&root, bad), None, "{bad}");
        }
    }
}
