//! Nothing lost: before anything is written, every output is compared with
//! every input and with every other output. The same file — by path after
//! resolving `.`, `..` and symbolic links, or by device and inode where both
//! exist — is a usage error naming both, and nothing is written.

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
    #[cfg(unix)]
    let inode = {
        use std::os::unix::fs::MetadataExt;
        std::fs::metadata(p).ok().map(|m| (m.dev(), m.ino()))
    };
    #[cfg(not(unix))]
    let inode = None;
    // Resolve the folder (it may exist when the file does not yet) and keep
    // the file name; a path whose folder does not exist stays as written,
    // made absolute.
    let path = std::fs::canonicalize(p).unwrap_or_else(|_| {
        let abs = std::path::absolute(p).unwrap_or_else(|_| p.to_path_buf());
        match (abs.parent(), abs.file_name()) {
            (Some(dir), Some(name)) => std::fs::canonicalize(dir)
                .map(|d| d.join(name))
                .unwrap_or(abs.clone()),
            _ => abs,
        }
    });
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
}
