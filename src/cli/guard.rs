//! Nothing lost: before anything is written, every output is compared with
//! every input and with every other output. The same file — by the path
//! the kernel will write to ([`crazy_tools::io::resolve`]: links followed,
//! `.` and `..` taken, a `..` after a folder still to be made included), or
//! by device and inode where both exist — is a usage error naming both, and
//! nothing is written.

use super::{Result, usage};
use std::path::{Path, PathBuf};

/// What a path names: its device and inode when it exists, and its path
/// with the folder resolved.
#[derive(Debug, Clone, PartialEq, Eq)]
struct Identity {
    inode: Option<(u64, u64)>,
    path: PathBuf,
}

fn identity(p: &Path) -> Identity {
    // `-o -` is standard output: the file it was opened on, if it is one
    // (`-o - > in.png`, `1<>in.png`), is compared by its inode.
    if p.as_os_str() == super::STDOUT {
        #[cfg(unix)]
        let inode = {
            use std::os::fd::AsFd;
            use std::os::unix::fs::MetadataExt;
            std::io::stdout()
                .as_fd()
                .try_clone_to_owned()
                .ok()
                .and_then(|fd| std::fs::File::from(fd).metadata().ok())
                .filter(|m| m.is_file())
                .map(|m| (m.dev(), m.ino()))
        };
        #[cfg(not(unix))]
        let inode = None;
        return Identity {
            inode,
            path: PathBuf::from("-"),
        };
    }
    #[cfg(unix)]
    let inode = {
        use std::os::unix::fs::MetadataExt;
        std::fs::metadata(p).ok().map(|m| (m.dev(), m.ino()))
    };
    #[cfg(not(unix))]
    let inode = None;
    // Where the kernel will take the path once the writer has made its
    // missing folders (io::resolve, the path the writer itself writes to);
    // a path that cannot be resolved (a loop of links) is compared as
    // written, and the writer refuses it.
    let path = crazy_tools::io::resolve(p)
        .unwrap_or_else(|_| std::path::absolute(p).unwrap_or_else(|_| p.to_path_buf()));
    Identity { inode, path }
}

fn same(a: &Identity, b: &Identity) -> bool {
    a.path == b.path || matches!((a.inode, b.inode), (Some(x), Some(y)) if x == y)
}

/// Refuses outputs that are one of the inputs, or the same file as another
/// output.
pub fn check(inputs: &[&Path], outputs: &[&Path]) -> Result<()> {
    let ins: Vec<Identity> = inputs.iter().map(|p| identity(p)).collect();
    let outs: Vec<Identity> = outputs.iter().map(|p| identity(p)).collect();
    for (o, oid) in outputs.iter().zip(&outs) {
        if let Some((i, _)) = inputs.iter().zip(&ins).find(|(_, iid)| same(oid, iid)) {
            return Err(usage(format!(
                "output {} is the input {}: refusing to overwrite an input",
                o.display(),
                i.display()
            )));
        }
    }
    for (k, (o, oid)) in outputs.iter().zip(&outs).enumerate() {
        if let Some((p, _)) = outputs[..k]
            .iter()
            .zip(&outs[..k])
            .find(|(_, pid)| same(oid, pid))
        {
            return Err(usage(format!(
                "outputs {} and {} are the same file",
                p.display(),
                o.display()
            )));
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_same_file_by_any_name_is_refused() {
        let dir = tempfile::tempdir().unwrap();
        let a = dir.path().join("a.png");
        std::fs::write(&a, b"x").unwrap();
        std::fs::create_dir(dir.path().join("sub")).unwrap();
        let dotted = dir.path().join("sub/../a.png");
        assert!(check(&[&a], &[&dotted]).is_err());
        #[cfg(unix)]
        {
            let link = dir.path().join("link.png");
            std::os::unix::fs::symlink(&a, &link).unwrap();
            assert!(check(&[&link], &[&a]).is_err());
            let hard = dir.path().join("hard.png");
            std::fs::hard_link(&a, &hard).unwrap();
            assert!(check(&[&a], &[&hard]).is_err());
        }
        let b = dir.path().join("b.bitmap");
        assert!(check(&[&a], &[&b]).is_ok());
        let b2 = dir.path().join("sub/../b.bitmap");
        assert!(check(&[&a], &[&b, &b2]).is_err());
    }

    /// The property: whatever path an output is given, built from `.`,
    /// `..`, missing folders, links and the inputs' names, either the guard
    /// refuses it or writing it leaves every input as it was (and the bytes
    /// land where `resolve` said).
    #[cfg(unix)]
    #[test]
    fn no_output_path_replaces_an_input() {
        use proptest::prelude::*;
        use std::os::unix::fs::symlink;
        const PARTS: &[&str] = &[
            ".", "..", "sub", "tosub", "nodir", "nodir2", "lnk", "flink", "dangling", "in.png", "m.txt",
        ];
        let parts = prop::collection::vec(prop::sample::select(PARTS), 1..7);
        proptest!(ProptestConfig::with_cases(400), |(parts in parts)| {
            let d = tempfile::tempdir().unwrap();
            // Deep enough that `..` stays inside the scratch folder.
            let top = d.path().canonicalize().unwrap();
            let root = top.join("a/b/c");
            std::fs::create_dir_all(root.join("sub")).unwrap();
            let inputs = [root.join("in.png"), root.join("m.txt"), top.join("a/in.png")];
            for i in &inputs {
                std::fs::write(i, b"input").unwrap();
            }
            symlink("sub", root.join("tosub")).unwrap();
            symlink("..", root.join("sub/up")).unwrap();
            symlink("nodir/../in.png", root.join("lnk")).unwrap();
            symlink("in.png", root.join("flink")).unwrap();
            symlink("missing/x", root.join("dangling")).unwrap();
            let out = parts.iter().fold(root.clone(), |p, c| p.join(c));
            let lands = crazy_tools::io::resolve(&out).unwrap();
            prop_assume!(lands.starts_with(&top));
            let ins: Vec<&Path> = inputs.iter().map(PathBuf::as_path).collect();
            if check(&ins, &[&out]).is_ok() && crazy_tools::io::write(&out, b"output").is_ok() {
                prop_assert_eq!(std::fs::read(&lands).unwrap(), b"output");
            }
            for i in &inputs {
                prop_assert_eq!(std::fs::read(i).unwrap(), b"input", "{} replaced {}", out.display(), i.display());
            }
        });
    }
}
