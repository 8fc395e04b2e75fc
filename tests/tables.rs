//! The search's table files (`cli::tables`, docs/speed.md "The tables on
//! disk"): read back, they give the same bytes as tables built; damaged,
//! stale or oversized, they are built again and written whole; the folder
//! keeps only the tool's own files, at most 32; and a folder that cannot
//! be written costs nothing but time.

use crate::util::{Scratch, root};
use std::path::{Path, PathBuf};

/// The wall setting on letterK (few moves: quick), into `out`, with table
/// files in `cache`.
fn dither(s: &Scratch, cache: &str, out: &str) -> Vec<u8> {
    let pic = root().join("assets/letterK.png");
    s.run_env(
        &[
            "dither",
            "-a",
            "dbs",
            "--shimmer-weight",
            "1",
            pic.to_str().unwrap(),
            "-o",
            out,
        ],
        &[("CRAZY_TOOLS_CACHE", cache)],
    )
    .ok();
    s.read(out)
}

fn table_files(dir: &Path) -> Vec<PathBuf> {
    let mut v: Vec<PathBuf> = std::fs::read_dir(dir)
        .map(|rd| rd.flatten().map(|e| e.path()).collect())
        .unwrap_or_default();
    v.retain(|p| p.extension().is_some_and(|e| e == "tables"));
    v.sort();
    v
}

#[test]
fn tables_read_back_give_the_same_bytes_and_damaged_ones_are_built_again() {
    let s = Scratch::new("tables-read-back");
    let built = dither(&s, "off", "none.bitmap");
    let cache = s.path("cache");
    let c = cache.to_str().unwrap();
    assert!(
        dither(&s, c, "first.bitmap") == built,
        "the process that writes the file"
    );
    let files = table_files(&cache);
    assert_eq!(files.len(), 1, "{}", s.listing());
    let good = std::fs::read(&files[0]).unwrap();
    assert!(good.starts_with(b"CRAZYTBL"));
    assert!(dither(&s, c, "again.bitmap") == built, "from the file");
    assert!(
        std::fs::read(&files[0]).unwrap() == good,
        "a file read back is not written again"
    );
    // Damage of each kind: refused, the tables built, the file written
    // whole again.
    let flipped = |at: usize| {
        let mut b = good.clone();
        b[at] ^= 0x20;
        b
    };
    let damaged: Vec<(&str, Vec<u8>)> = vec![
        ("a bit flipped in the numbers", flipped(good.len() / 2)),
        ("another build", flipped(12)),
        ("another layout", flipped(8)),
        ("cut short", good[..good.len() - 100].to_vec()),
        ("empty", Vec::new()),
        ("not tables at all", b"hello".to_vec()),
    ];
    for (what, bytes) in damaged {
        std::fs::write(&files[0], &bytes).unwrap();
        assert!(dither(&s, c, "damaged.bitmap") == built, "{what}");
        assert!(std::fs::read(&files[0]).unwrap() == good, "{what}: written again");
    }
    // Longer than a table file can be (sparse: nothing is really written).
    let f = std::fs::OpenOptions::new().write(true).open(&files[0]).unwrap();
    f.set_len(65 << 20).unwrap();
    drop(f);
    assert!(dither(&s, c, "long.bitmap") == built);
    assert!(
        std::fs::read(&files[0]).unwrap() == good,
        "an oversized file is written again"
    );
    // -v says what happened.
    std::fs::write(&files[0], b"hello").unwrap();
    let pic = root().join("assets/letterK.png");
    let run = s.run_env(
        &[
            "-v",
            "dither",
            "-a",
            "dbs",
            "--shimmer-weight",
            "1",
            pic.to_str().unwrap(),
            "-o",
            "v.bitmap",
        ],
        &[("CRAZY_TOOLS_CACHE", c)],
    );
    let err = run.stderr();
    assert!(
        err.contains("not a table file of this layout; the tables are built again"),
        "{err}"
    );
    assert!(err.contains("tables written"), "{err}");
}

/// The same tables give the same file, whatever the thread count (which
/// search builds which table first is the threads' timing).
#[test]
fn the_file_is_the_same_on_one_thread_and_on_two() {
    let s = Scratch::new("tables-threads");
    let pic = root().join("assets/letterK.png");
    let mut files = Vec::new();
    for j in ["1", "2"] {
        let cache = s.path(&format!("cache{j}"));
        s.run_env(
            &[
                "dither",
                "-a",
                "dbs",
                "--shimmer-weight",
                "1",
                "-j",
                j,
                pic.to_str().unwrap(),
                "-o",
                "k.bitmap",
            ],
            &[("CRAZY_TOOLS_CACHE", cache.to_str().unwrap())],
        )
        .ok();
        let f = table_files(&cache);
        assert_eq!(f.len(), 1, "{}", s.listing());
        files.push((
            f[0].file_name().unwrap().to_owned(),
            std::fs::read(&f[0]).unwrap(),
        ));
    }
    assert_eq!(files[0].0, files[1].0, "the same name");
    assert!(files[0].1 == files[1].1, "the same bytes");
}

#[test]
fn the_folder_keeps_the_tools_own_files_and_at_most_32() {
    let s = Scratch::new("tables-prune");
    let cache = s.path("cache");
    std::fs::create_dir_all(&cache).unwrap();
    // Forty old table files, and the user's own files beside them.
    let old = std::time::SystemTime::now() - std::time::Duration::from_secs(3600);
    for i in 0..40 {
        let p = cache.join(format!("dbs-{i:016x}.tables"));
        std::fs::write(&p, b"CRAZYTBL old").unwrap();
        let f = std::fs::File::options().write(true).open(&p).unwrap();
        f.set_modified(old + std::time::Duration::from_secs(i)).unwrap();
    }
    // ... among them two named as table files are (by a glob, or by
    // chance), and one of the tool's temporary names, new.
    let mine = [
        "notes.txt",
        "dbs-mine.tables.bak",
        "x.tables",
        "dbs-notes1.tables",
        "dbs-00000000000fffff.tables",
        ".dbs-new.tmp",
    ];
    for m in mine {
        std::fs::write(cache.join(m), b"mine").unwrap();
    }
    // And one the tool's crashed run left, an hour and more ago.
    let stale = cache.join(".dbs-stale.tmp");
    std::fs::write(&stale, b"half").unwrap();
    let f = std::fs::File::options().write(true).open(&stale).unwrap();
    f.set_modified(old - std::time::Duration::from_secs(60)).unwrap();
    drop(f);
    dither(&s, cache.to_str().unwrap(), "k.bitmap");
    let left: Vec<String> = table_files(&cache)
        .iter()
        .filter_map(|p| p.file_name()?.to_str().map(String::from))
        .filter(|n| n.starts_with("dbs-") && std::fs::read(cache.join(n)).unwrap().starts_with(b"CRAZYTBL"))
        .collect();
    assert_eq!(left.len(), 32, "{left:?}");
    assert!(!stale.exists(), "the stale temporary file stays");
    // The oldest went, the new one stayed.
    assert!(!left.contains(&format!("dbs-{:016x}.tables", 0)), "{left:?}");
    assert!(left.contains(&format!("dbs-{:016x}.tables", 39)), "{left:?}");
    for m in mine {
        assert_eq!(std::fs::read(cache.join(m)).unwrap(), b"mine", "{m}");
    }
}

#[test]
fn a_folder_that_cannot_be_written_costs_only_time() {
    let s = Scratch::new("tables-unwritable");
    let built = dither(&s, "off", "none.bitmap");
    // The folder's place is taken by a file: nothing can be made there.
    s.write("taken", b"a file");
    let under = s.path("taken/cache");
    assert!(dither(&s, under.to_str().unwrap(), "k.bitmap") == built);
    assert_eq!(s.read("taken"), b"a file");
    // One-pass methods and the still search write no table file (the
    // still search's tables cost less to build than to read).
    let cache = s.path("cache");
    let pic = root().join("assets/letterK.png");
    for options in [
        &[][..],
        &["-a", "dbs"][..],
        &["-a", "dbs", "--shimmer-weight", "0"][..],
    ] {
        let mut args = vec!["dither", pic.to_str().unwrap(), "-o", "still.bitmap"];
        args.extend_from_slice(options);
        s.run_env(&args, &[("CRAZY_TOOLS_CACHE", cache.to_str().unwrap())])
            .ok();
        assert!(!cache.exists(), "{options:?}: {}", s.listing());
    }
}

/// What is at a table file's name but is not a regular file (a link to the
/// user's file, a pipe) is left alone, read nor written, and the run is the
/// same; a folder others may write in, or a relative one, is not used.
#[cfg(unix)]
#[test]
fn links_pipes_and_open_folders_are_left_alone() {
    let s = Scratch::new("tables-links");
    let built = dither(&s, "off", "none.bitmap");
    let cache = s.path("cache");
    let c = cache.to_str().unwrap();
    dither(&s, c, "first.bitmap");
    let name = table_files(&cache)[0].file_name().unwrap().to_owned();
    let at = cache.join(&name);
    // A link to the user's file.
    s.write("precious.txt", b"precious user data");
    std::fs::remove_file(&at).unwrap();
    std::os::unix::fs::symlink(s.path("precious.txt"), &at).unwrap();
    assert!(dither(&s, c, "linked.bitmap") == built);
    assert_eq!(s.read("precious.txt"), b"precious user data");
    assert!(std::fs::symlink_metadata(&at).unwrap().file_type().is_symlink());
    // A pipe: nothing waits on it.
    std::fs::remove_file(&at).unwrap();
    assert!(
        std::process::Command::new("mkfifo")
            .arg(&at)
            .status()
            .unwrap()
            .success()
    );
    let pic = root().join("assets/letterK.png");
    let mut child = std::process::Command::new(&s.bin)
        .args([
            "dither",
            "-a",
            "dbs",
            "--shimmer-weight",
            "1",
            pic.to_str().unwrap(),
            "-o",
            "piped.bitmap",
        ])
        .env("CRAZY_TOOLS_CACHE", c)
        .current_dir(&s.dir)
        .spawn()
        .unwrap();
    let t = std::time::Instant::now();
    let status = loop {
        if let Some(st) = child.try_wait().unwrap() {
            break st;
        }
        if t.elapsed() > std::time::Duration::from_secs(60) {
            let _ = child.kill();
            panic!("a pipe at the table file's name held the run");
        }
        std::thread::sleep(std::time::Duration::from_millis(20));
    };
    assert!(status.success());
    assert!(s.read("piped.bitmap") == built);
    assert!(std::fs::symlink_metadata(&at).unwrap().file_type().is_fifo());
    // A folder others may write in: no file read or written there.
    use std::os::unix::fs::{FileTypeExt, PermissionsExt};
    let open = s.path("open");
    std::fs::create_dir(&open).unwrap();
    std::fs::set_permissions(&open, std::fs::Permissions::from_mode(0o777)).unwrap();
    assert!(dither(&s, open.to_str().unwrap(), "open.bitmap") == built);
    assert!(table_files(&open).is_empty(), "{}", s.listing());
    // A relative folder is not one.
    assert!(dither(&s, "rel", "rel.bitmap") == built);
    assert!(!s.path("rel").exists(), "{}", s.listing());
}
