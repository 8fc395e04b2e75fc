//! Names the build of the library's sources for the search's table files
//! (`dither::dbs::tables`, docs/speed.md "The tables on disk"): a file
//! written by a build of other sources is never read back as this one's.
//!
//! `CRAZY_TOOLS_SOURCES` is FNV-1a (64 bits) of every file under `src/`
//! and of `Cargo.toml`, each path and its bytes, in path order, but the
//! committed WebAssembly (`src/cli/*.wasm`: it is built from these sources,
//! not one of them); then of `Cargo.lock`, the target, the profile, the
//! flags and `rustc -vV`. (`dither::dbs::tables::stamp` adds the machine's
//! maths library at run time.)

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
    // What else decides the tables' bits: the dependencies' versions, the
    // target, the compiler and its flags.
    eat(&std::fs::read("Cargo.lock").unwrap_or_default());
    for var in ["TARGET", "PROFILE", "OPT_LEVEL", "CARGO_ENCODED_RUSTFLAGS"] {
        eat(var.as_bytes());
        eat(std::env::var(var).unwrap_or_default().as_bytes());
        eat(&[0]);
        println!("cargo:rerun-if-env-changed={var}");
    }
    let rustc = std::env::var("RUSTC").unwrap_or_else(|_| "rustc".into());
    let version = std::process::Command::new(rustc).arg("-vV").output();
    eat(&version.map(|o| o.stdout).unwrap_or_default());
    println!("cargo:rustc-env=CRAZY_TOOLS_SOURCES={h:016x}");
    println!("cargo:rerun-if-changed=src");
    println!("cargo:rerun-if-changed=Cargo.toml");
    println!("cargo:rerun-if-changed=Cargo.lock");
}
