//! Nothing lost, the second round (issue 21): the edge cases a command line
//! can reach, each on the real binary. Links, FIFOs and device files are
//! made or named inside the scratch folder; nothing writes to the system's
//! own `/dev/stdout`.

use crate::util::{Scratch, fixture, root};

/// A zero ray (column 0 of `--raw-dir 80,0 --raw-cam 1,0`) looks nowhere in
/// every engine: the frame is drawn, that column is empty.
#[test]
fn a_zero_ray_is_no_hit_in_every_engine() {
    let s = Scratch::new("edges-zero-ray");
    let map = root().join("maps/arena1.txt");
    let sym = root().join("maps/arena1.sym");
    let list = root().join("maps/arena1.textures");
    for engine in ["fixed", "fixed16", "fixed16-dda", "robust", "exact"] {
        let csv = format!("{engine}.csv");
        s.run(&[
            "preview",
            "--map",
            map.to_str().unwrap(),
            "--symbols",
            sym.to_str().unwrap(),
            "--textures",
            list.to_str().unwrap(),
            "--raw-dir",
            "80,0",
            "--raw-cam",
            "1,0",
            "--engine",
            engine,
            "--dump-rays",
            &csv,
        ])
        .ok();
        let text = String::from_utf8(s.read(&csv)).unwrap();
        let column0 = text.lines().nth(1).unwrap();
        assert!(column0.starts_with("0,"), "{engine}: {column0}");
        assert!(
            column0.contains(",0,0,") && column0.ends_with(",0,,,,,,,"),
            "{engine}: column 0 hit: {column0}"
        );
    }
}

/// `-j` is bounded: past 256 a usage error naming it, before any work.
#[test]
fn worker_threads_are_bounded() {
    let s = Scratch::new("edges-jobs");
    let smiley = fixture("smiley-80x160.png");
    s.run(&[
        "dither",
        smiley.to_str().unwrap(),
        "-o",
        "x.bitmap",
        "-j",
        "16385",
    ])
    .fails(2, &["-j", "16385", "256"]);
    assert!(!s.path("x.bitmap").exists());
    s.run(&["dither", smiley.to_str().unwrap(), "-o", "x.bitmap", "-j", "0"])
        .fails(2, &["-j", "0"]);
    s.run(&["dither", smiley.to_str().unwrap(), "-o", "x.bitmap", "-j", "256"])
        .ok();
    assert_eq!(s.read("x.bitmap").len(), 6402);
}

/// A file that reports no size is still read through the limit:
/// `/dev/zero` ends with the usual one line, not a hung process.
#[cfg(unix)]
#[test]
fn reads_that_never_end_are_bounded() {
    let s = Scratch::new("edges-dev-zero");
    s.run(&["dither", "/dev/zero", "-o", "x.bitmap"])
        .fails(1, &["/dev/zero", "more than the 67108864 bytes allowed"]);
    assert!(!s.path("x.bitmap").exists());
    s.run(&["mapmake", "/dev/zero", "--symbols", "/dev/zero", "-o", "x.map"])
        .fails(1, &["/dev/zero", "more than the 67108864 bytes allowed"]);
    assert!(!s.path("x.map").exists() && !s.path("x.key").exists());
}

/// An output that is a symbolic link is written through to its target: the
/// link stays a link, the target gets the bytes, nothing is left beside
/// either.
#[cfg(unix)]
#[test]
fn a_link_as_an_output_is_written_through() {
    let s = Scratch::new("edges-link-output");
    let smiley = fixture("smiley-80x160.png");
    std::fs::create_dir_all(s.path("real")).unwrap();
    std::fs::write(s.path("real/t.bitmap"), b"old").unwrap();
    std::os::unix::fs::symlink("real/t.bitmap", s.path("link.bitmap")).unwrap();
    // A dangling link too: its target is made.
    std::os::unix::fs::symlink("real/new.png", s.path("dangling.png")).unwrap();
    s.run(&[
        "dither",
        smiley.to_str().unwrap(),
        "-o",
        "link.bitmap",
        "--png",
        "dangling.png",
    ])
    .ok();
    for link in ["link.bitmap", "dangling.png"] {
        let meta = std::fs::symlink_metadata(s.path(link)).unwrap();
        assert!(meta.file_type().is_symlink(), "{link} was replaced");
    }
    assert_eq!(s.read("real/t.bitmap").len(), 6402);
    assert!(s.read("real/new.png").starts_with(b"\x89PNG"));
    let mut names: Vec<String> = crate::util::walk(&s.dir)
        .iter()
        .map(|p| p.strip_prefix(&s.dir).unwrap().display().to_string())
        .collect();
    names.sort();
    assert_eq!(
        names,
        ["dangling.png", "link.bitmap", "real/new.png", "real/t.bitmap"]
    );
}

/// A FIFO and a character device as outputs are written in place, never
/// renamed over: the FIFO is still a FIFO and its reader got the bytes, a
/// link to `/dev/null` is still a link and `/dev/null` a device.
#[cfg(unix)]
#[test]
fn a_fifo_or_a_device_as_an_output_is_written_in_place() {
    use std::os::unix::fs::FileTypeExt;
    let s = Scratch::new("edges-fifo-output");
    let smiley = fixture("smiley-80x160.png");
    let fifo = s.path("pipe.bitmap");
    let made = std::process::Command::new("mkfifo").arg(&fifo).status();
    if !made.is_ok_and(|st| st.success()) {
        eprintln!("skipped the FIFO half: no mkfifo");
    } else {
        let reader = {
            let fifo = fifo.clone();
            std::thread::spawn(move || std::fs::read(fifo).unwrap())
        };
        s.run(&["dither", smiley.to_str().unwrap(), "-o", "pipe.bitmap"])
            .ok();
        assert_eq!(reader.join().unwrap().len(), 6402);
        assert!(std::fs::symlink_metadata(&fifo).unwrap().file_type().is_fifo());
    }
    std::os::unix::fs::symlink("/dev/null", s.path("null.bitmap")).unwrap();
    s.run(&["dither", smiley.to_str().unwrap(), "-o", "null.bitmap"])
        .ok();
    assert!(
        std::fs::symlink_metadata(s.path("null.bitmap"))
            .unwrap()
            .file_type()
            .is_symlink()
    );
    assert!(
        std::fs::metadata("/dev/null")
            .unwrap()
            .file_type()
            .is_char_device()
    );
}

/// An output that is a folder, or ends in `/`, is refused before anything
/// is written, with one line naming it: the other outputs are not written
/// either.
#[test]
fn a_folder_as_one_output_writes_none() {
    let s = Scratch::new("edges-folder-output");
    let smiley = fixture("smiley-80x160.png");
    std::fs::create_dir_all(s.path("pngdir")).unwrap();
    for png in ["pngdir", "pngdir/"] {
        s.run(&["dither", smiley.to_str().unwrap(), "-o", "y.bitmap", "--png", png])
            .fails(1, &[png, "an output is a file"]);
        assert!(!s.path("y.bitmap").exists(), "--png {png}: y.bitmap was written");
    }
}
