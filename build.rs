//! Names the build of the library's sources for the search's table files
//! (`dither::dbs::tables`, docs/speed.md "The tables on disk"): a file
//! written by a build of other sources is never read back as this one's.
//!
//! `CRAZY_TOOLS_SOURCES` is FNV-1a (64 bits) of every file under `src/`
//! and of `Cargo.toml`, each path and its bytes, in path order, but the
//! committed WebAssembly (`src/cli/*.wasm`): it is built from these
//! sources, not one of them.

use std::path::{Path, PathBuf};

fn files(dir: &Path, out: &mut Vec<PathBuf>) {
    let Ok(entries) = std::fs::read_dir(dir) else {
        return;
    };
    for e in entries.flatten() {
        let p = e.path();
        if p.is_dir() {
            files(&p, out);
        } else if p.extension().is_none_or(|e| e != "wasm") {
            out.push(p);
        }
    }
}

fn main() {
    let mut all = vec![PathBuf::from("Cargo.toml")];
    files(Path::new("src"), &mut all);
    all.sort();
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    let mut eat = |bytes: &[u8]| {
        for &b in bytes {
            h ^= u64::from(b);
            h = h.wrapping_mul(0x0000_0100_0000_01b3);
        }
    };
    for p in &all {
        eat(p.to_string_lossy().as_bytes());
        eat(&[0]);
        eat(&std::fs::read(p).unwrap_or_default());
        eat(&[0]);
    }
    println!("cargo:rustc-env=CRAZY_TOOLS_SOURCES={h:016x}");
    println!("cargo:rerun-if-changed=src");
    println!("cargo:rerun-if-changed=Cargo.toml");
}
