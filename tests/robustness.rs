//! Never panic on input: arbitrary bytes through every parser.

use crazy_tools::map::{self, CompileOptions, Key, Map, MapSize, SymbolTable};
use crazy_tools::textures::TextureList;
use proptest::prelude::*;
use std::path::Path;

proptest! {
    #![proptest_config(ProptestConfig::with_cases(400))]

    #[test]
    fn symbol_tables_and_maps_never_panic(table in ".{0,200}", text in "[ 1a'#,\\t\\r\\n\u{e9}Q]{0,120}", w in 3usize..12, h in 3usize..12) {
        let p = Path::new("x");
        if let Ok(t) = SymbolTable::parse(p, &table) {
            let _ = map::compile(p, &text, &t, CompileOptions { size: MapSize { w, h }, allow_open_border: false });
        }
        let t = SymbolTable::parse(p, "1 1 1 1\na 2 3 4\n'#' 5 6 7\n").unwrap();
        let _ = map::compile(p, &text, &t, CompileOptions { size: MapSize { w, h }, allow_open_border: true });
    }

    #[test]
    fn binary_maps_and_keys_never_panic(bytes in proptest::collection::vec(any::<u8>(), 0..300), key in proptest::collection::vec(any::<u8>(), 0..300)) {
        let p = Path::new("x");
        let size = MapSize { w: 16, h: 16 };
        let mut mb = vec![0x00, 0xc0];
        mb.extend(bytes.iter().cycle().take(256));
        let mut kb = vec![0x00, 0x50];
        kb.extend(key.iter().cycle().take(256));
        for (m, k) in [(&bytes, &key), (&mb, &kb)] {
            if let (Ok(m), Ok(k)) = (Map::from_file_bytes(p, m, size), Key::from_file_bytes(p, k)) {
                let _ = map::decompile(p, p, &m, &k);
            }
        }
    }

    /// ReadJoy on random maps: whatever the joystick does, the position
    /// never enters a wall or leaves the map, theta stays 0..63, and a
    /// script or path of any text never panics.
    #[test]
    fn a_joystick_never_walks_into_a_wall(walls in proptest::collection::vec(any::<bool>(), 64), start in 0usize..64, keys in proptest::collection::vec((0u8..6, 1usize..40), 1..40), text in "[FBLRW0-9 #.\n-]{0,60}") {
        use crazy_tools::walk::{Input, parse_keys, parse_path, poses_of_inputs};
        // 10x10: a border, and the 8x8 inside walled where `walls` says.
        let size = MapSize { w: 10, h: 10 };
        let cells: Vec<u8> = (0..100)
            .map(|i| {
                let (x, y) = (i % 10, i / 10);
                let inside = (1..9).contains(&x) && (1..9).contains(&y);
                u8::from(!inside || walls[(y - 1) * 8 + x - 1])
            })
            .collect();
        let map = Map { size, cells };
        let (sx, sy) = (1 + start % 8, 1 + start / 8);
        prop_assume!(map.at(sx, sy) == 0);
        let pose = crazy_tools::raycast::Pose {
            x: crazy_tools::fixed::Fx((sx * 256 + 37) as i32),
            y: crazy_tools::fixed::Fx((sy * 256 + 200) as i32),
            theta: (start % 64) as u8,
        };
        let inputs: Vec<Input> = keys
            .iter()
            .flat_map(|&(k, n)| {
                let i = match k {
                    0 => Input { move_by: 1, turn: 0 },
                    1 => Input { move_by: -1, turn: 0 },
                    2 => Input { move_by: 1, turn: 1 },
                    3 => Input { move_by: -1, turn: -1 },
                    4 => Input { move_by: 0, turn: 1 },
                    _ => Input::default(),
                };
                std::iter::repeat_n(i, n)
            })
            .collect();
        let poses = poses_of_inputs(&map, pose, &inputs);
        prop_assert_eq!(poses.len(), inputs.len());
        for p in &poses {
            prop_assert!(map.is_free(p.x.raw(), p.y.raw()) && p.theta < 64);
        }
        let _ = parse_keys(Path::new("k"), &text);
        let _ = parse_path(Path::new("p"), &text);
    }

    #[test]
    fn pngs_of_any_bytes_never_panic(bytes in proptest::collection::vec(any::<u8>(), 0..400)) {
        let mut png = b"\x89PNG\r\n\x1a\n".to_vec();
        png.extend(&bytes);
        for b in [png, bytes] {
            let _ = decode_whole(Path::new("x.png"), b);
        }
    }
}

/// Every row of a PNG given as bytes, fitted to a texture when it is small.
fn decode_whole(p: &Path, bytes: Vec<u8>) -> crazy_tools::error::Result<()> {
    let rows = crazy_tools::io::PictureRows::from_bytes(p, bytes)?;
    let (w, h) = rows.dimensions();
    if w <= 512 && h <= 512 {
        let fit = crazy_tools::dither::source::Fit::Stretch;
        crazy_tools::dither::source::fit_picture(rows, fit, crazy_tools::dither::source::Alpha::Ignore)?;
    }
    Ok(())
}

#[test]
fn texture_lists_of_odd_text_never_panic() {
    let p = Path::new("t");
    for text in [
        "",
        "\n\n",
        "#",
        "1",
        "1 ",
        " 1 a",
        "999999999999 a",
        "-1 a",
        "1\ta",
        "1 a # b\n2 c",
    ] {
        let _ = TextureList::parse(p, text);
    }
}

/// SIGINT or SIGTERM in the middle of a batch: every output present is
/// complete (the same bytes an uninterrupted run writes), and no temporary
/// file is left behind.
#[test]
fn a_signal_mid_batch_leaves_no_partial_output_and_no_temporary_file() {
    use std::process::Command;
    let s = crate::util::Scratch::new("signals");
    let assets = crate::util::root().join("assets");
    let mut inputs: Vec<String> = std::fs::read_dir(&assets)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "png"))
        .map(|p| p.display().to_string())
        .collect();
    inputs.sort();
    let args = |out: &str| -> Vec<String> {
        let mut v: Vec<String> = [
            "dither",
            "-a",
            "dbs",
            "--shimmer-weight",
            "1",
            "-j",
            "1",
            "-o",
            out,
        ]
        .iter()
        .map(|a| a.to_string())
        .collect();
        v.extend(inputs.iter().cloned());
        v
    };
    let whole = s.run(&args("whole/").iter().map(String::as_str).collect::<Vec<_>>());
    whole.ok();
    for (signal, wait_ms) in [("TERM", 300u64), ("INT", 600)] {
        let out = format!("cut-{signal}");
        let mut child = Command::new(env!("CARGO_BIN_EXE_crazy-tools"))
            .args(args(&format!("{out}/")))
            .current_dir(&s.dir)
            .spawn()
            .unwrap();
        // Mid-batch: after the first output is in place (the handler is
        // installed with the first write), at most 20 s from the start.
        let first = std::time::Instant::now();
        while std::fs::read_dir(s.path(&out)).map_or(0, |d| d.count()) == 0
            && first.elapsed() < std::time::Duration::from_secs(20)
        {
            std::thread::sleep(std::time::Duration::from_millis(5));
        }
        std::thread::sleep(std::time::Duration::from_millis(wait_ms / 4));
        let killed = Command::new("kill")
            .args([&format!("-{signal}"), &child.id().to_string()])
            .status()
            .unwrap();
        assert!(killed.success());
        let status = child.wait().unwrap();
        // 130: the handler ran (it removes unfinished temporary files
        // first); a process killed outright has no exit code.
        assert_eq!(status.code(), Some(130), "SIG{signal}: {status}");
        let dir = s.path(&out);
        let names: Vec<String> = std::fs::read_dir(&dir)
            .map(|r| {
                r.map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
                    .collect()
            })
            .unwrap_or_default();
        assert!(
            names.iter().all(|n| !n.ends_with(".tmp")),
            "SIG{signal} left temporary files: {names:?}"
        );
        assert!(
            names.len() < inputs.len(),
            "SIG{signal} came too late to test anything"
        );
        for n in &names {
            assert_eq!(
                std::fs::read(dir.join(n)).unwrap(),
                std::fs::read(s.path("whole").join(n)).unwrap(),
                "SIG{signal}: {n} is not the complete output"
            );
        }
    }
}

/// A signal from the first instant (issue 33): SIGTERM sent as soon as the
/// process exists leaves nothing — no output, no temporary file — and,
/// once `main` has begun (its libraries loaded), is handled (exit 130)
/// rather than killing the process by its default action. The handler is
/// installed after the command line is parsed; a signal before then waits
/// for it. A command line of 100,000 inputs takes the parse past 30 ms, and
/// the signal is sent while it runs: once `/proc` shows the signals held
/// (or caught), else 10 ms after Rust's runtime began (a build that holds
/// nothing was killed mid-parse, exit by SIGTERM). Loading the program
/// took up to 54 ms here, beside other builds: the signal waits for it.
#[cfg(target_os = "linux")]
#[test]
fn a_signal_from_the_first_instant_leaves_nothing() {
    use nix::sys::signal::{Signal, kill};
    use nix::unistd::Pid;
    use std::process::{Command, Stdio};
    let s = crate::util::Scratch::new("signals-first-instant");
    let smiley = crate::util::fixture("smiley-80x160.png");
    s.write("s.png", &std::fs::read(smiley).unwrap());
    let term = |child: &std::process::Child| {
        kill(Pid::from_raw(child.id() as i32), Signal::SIGTERM).unwrap();
    };
    let nothing_left = |what: &str| {
        let names: Vec<String> = std::fs::read_dir(s.path("out"))
            .map(|r| {
                r.map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
                    .collect()
            })
            .unwrap_or_default();
        let whole = names
            .iter()
            .all(|n| n == "x.bitmap" && std::fs::metadata(s.path("out").join(n)).unwrap().len() == 6402);
        assert!(whole, "{what} left {names:?}");
        let _ = std::fs::remove_dir_all(s.path("out"));
    };
    // Right after spawn, twenty times: killed by the default action (before
    // main), or stopped by the handler (130), or done; nothing half-written.
    for i in 0..20 {
        let mut child = Command::new(env!("CARGO_BIN_EXE_crazy-tools"))
            .args(["dither", "-a", "dbs", "s.png", "-o", "out/x.bitmap"])
            .current_dir(&s.dir)
            .stderr(Stdio::null())
            .spawn()
            .unwrap();
        term(&child);
        let status = child.wait().unwrap();
        use std::os::unix::process::ExitStatusExt;
        assert!(
            status.signal() == Some(15) || matches!(status.code(), Some(0 | 130)),
            "run {i}: {status}"
        );
        nothing_left(&format!("run {i} ({status})"));
    }
    // While the command line is parsed: held, then handled.
    let status_of = |pid: u32, field: &str| -> Option<u64> {
        let text = std::fs::read_to_string(format!("/proc/{pid}/status")).ok()?;
        let line = text.lines().find(|l| l.starts_with(field))?;
        u64::from_str_radix(line[field.len()..].trim(), 16).ok()
    };
    let (sigterm, sigsegv) = (1u64 << 14, 1u64 << 10);
    let mut args = vec!["dither".to_string(), "-o".into(), "out/".into()];
    // Names that are not there: were the run to go on, checking them would
    // take longer than the handler takes to stop it.
    args.extend((0..100_000).map(|i| format!("n{i}.png")));
    for i in 0..3 {
        let mut child = Command::new(env!("CARGO_BIN_EXE_crazy-tools"))
            .args(&args)
            .current_dir(&s.dir)
            .stderr(Stdio::null())
            .spawn()
            .unwrap();
        let pid = child.id();
        let start = std::time::Instant::now();
        let mut in_main = None;
        loop {
            let held = status_of(pid, "SigBlk:").is_some_and(|m| m & sigterm != 0);
            let caught = status_of(pid, "SigCgt:").unwrap_or(0);
            // Rust's runtime catches SIGSEGV just before `main`: 10 ms on,
            // `main` has begun (and a build that holds nothing is parsing).
            if caught & sigsegv != 0 && in_main.is_none() {
                in_main = Some(std::time::Instant::now());
            }
            let parsing = in_main.is_some_and(|t| t.elapsed().as_millis() >= 10);
            if held || caught & sigterm != 0 || parsing || start.elapsed().as_secs() > 20 {
                break;
            }
            std::thread::sleep(std::time::Duration::from_micros(100));
        }
        term(&child);
        let status = child.wait().unwrap();
        assert_eq!(status.code(), Some(130), "run {i}: {status}");
        nothing_left(&format!("parse run {i}"));
    }
}

/// Two processes writing the same output at once: one complete, valid file
/// (either one's), no temporary file left.
#[test]
fn two_writers_of_one_output_leave_one_complete_file() {
    use std::process::Command;
    let s = crate::util::Scratch::new("two-writers");
    let a = crate::util::root().join("assets/wood.png");
    let b = crate::util::root().join("assets/marble512.png");
    s.run(&["dither", a.to_str().unwrap(), "-o", "a.bitmap"]).ok();
    s.run(&["dither", b.to_str().unwrap(), "-o", "b.bitmap"]).ok();
    let (want_a, want_b) = (s.read("a.bitmap"), s.read("b.bitmap"));
    for round in 0..5 {
        let spawn = |input: &std::path::Path| {
            Command::new(env!("CARGO_BIN_EXE_crazy-tools"))
                .args(["dither", input.to_str().unwrap(), "-o", "same.bitmap"])
                .arg("--png")
                .arg("same.png")
                .current_dir(&s.dir)
                .spawn()
                .unwrap()
        };
        let (mut p, mut q) = (spawn(&a), spawn(&b));
        let (p, q) = (p.wait().unwrap(), q.wait().unwrap());
        assert!(p.success() && q.success(), "round {round}");
        let got = s.read("same.bitmap");
        assert!(
            got == want_a || got == want_b,
            "round {round}: {} bytes, neither output",
            got.len()
        );
        let names: Vec<String> = std::fs::read_dir(&s.dir)
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .collect();
        assert!(
            names.iter().all(|n| !n.ends_with(".tmp")),
            "round {round}: {names:?}"
        );
    }
}

/// A folder that takes no files, and a file where a folder should be: one
/// line naming the output and the folder, exit 1, nothing left behind.
#[test]
fn an_output_folder_that_cannot_be_written_is_named() {
    let s = crate::util::Scratch::new("unwritable");
    let input = crate::util::root().join("assets/wood.png");
    let input = input.to_str().unwrap();
    s.write("afile", b"not a folder");
    s.run(&["dither", input, "-o", "afile/x.bitmap"])
        .fails(1, &["afile/x.bitmap", "afile is a file, not a folder"]);
    if std::path::Path::new("/proc/self").exists() {
        // procfs refuses new files, even to root.
        s.run(&["dither", input, "-o", "/proc/x.bitmap"])
            .fails(1, &["/proc/x.bitmap", "cannot create a file in /proc"]);
    }
    let names: Vec<String> = std::fs::read_dir(&s.dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    assert_eq!(names, ["afile"], "{names:?}");
}

/// The fuzz targets' seeds (and any input a fuzz run found, kept in
/// `fuzz/seeds/`), replayed on stable by `cargo test`: every reader takes
/// them without a panic, and text maps that compile decompile to text that
/// compiles to the same bytes.
#[test]
fn the_fuzz_seeds_replay_without_a_panic() {
    use crazy_tools::c64::bitmap::Texture;
    use crazy_tools::map::{self, CompileOptions, Key, Map, MapSize, SymbolTable};
    use crazy_tools::textures::TextureList;
    use std::path::Path;
    let seeds = crate::util::root().join("fuzz/seeds");
    let read_dir = |t: &str| -> Vec<Vec<u8>> {
        std::fs::read_dir(seeds.join(t))
            .unwrap()
            .map(|e| std::fs::read(e.unwrap().path()).unwrap())
            .collect()
    };
    let p = Path::new("f");
    let files = read_dir("files");
    assert!(files.len() >= 5);
    for data in &files {
        let _ = Texture::from_file_bytes(p, data);
        let _ = Map::from_file_bytes(p, data, MapSize::default());
        let _ = Key::from_file_bytes(p, data);
        let _ = TextureList::parse(p, &String::from_utf8_lossy(data));
        let _ = decode_whole(p, data.clone());
    }
    for data in read_dir("text_map") {
        let text = String::from_utf8_lossy(&data);
        let (sym, map_text) = text.split_once("\n\n").unwrap_or((&text, ""));
        let Ok(table) = SymbolTable::parse(Path::new("f.sym"), sym) else {
            continue;
        };
        let opt = CompileOptions {
            size: MapSize { w: 8, h: 8 },
            allow_open_border: true,
        };
        if let Ok(c) = map::compile(Path::new("f.txt"), map_text, &table, opt) {
            let (text2, table2) =
                map::decompile(Path::new("f.map"), Path::new("f.key"), &c.map, &c.key).unwrap();
            let again = map::compile(Path::new("g.txt"), &text2, &table2, opt).unwrap();
            assert_eq!(again.map.to_prg().to_bytes(), c.map.to_prg().to_bytes());
        }
    }
    // serve's head reader: what a head reads as does not change with what
    // follows it (the fuzz target's check; `two-crs` was its find).
    use crazy_tools::http::{Read, read_head};
    let heads = read_dir("http_head");
    assert!(heads.len() >= 5);
    for data in heads {
        let r = read_head(&data);
        let mut more = data.clone();
        more.extend_from_slice(b"\r\n\r\nGET / HTTP/1.1\r\n\r\n");
        if let Read::Head { len, .. } = &r {
            assert_eq!(read_head(&data[..*len]), r);
        }
        if !matches!(r, Read::More) {
            assert_eq!(read_head(&more), r, "{}", String::from_utf8_lossy(&data));
        }
    }
}

/// A device among the outputs cannot be staged: it is written before any
/// staged file is renamed, so when it fails (`/dev/full`) none of the
/// files is there.
#[cfg(target_os = "linux")]
#[test]
fn a_failing_device_beside_files_leaves_none_of_them() {
    let s = crate::util::Scratch::new("device-all-or-none");
    let r = crate::util::root();
    for f in ["arena1.txt", "arena1.sym", "arena1.textures"] {
        s.write(f, &std::fs::read(r.join("maps").join(f)).unwrap());
    }
    // Every texture the arena names, each a copy of one picture (the disk
    // wants a file name for each).
    let brick = std::fs::read(crate::util::fixture("redbrick-80x160.png")).unwrap();
    let mut list = String::new();
    for l in std::fs::read_to_string(r.join("maps/arena1.textures"))
        .unwrap()
        .lines()
    {
        if let Some(n) = l.split_whitespace().next().filter(|n| n.parse::<u32>().is_ok()) {
            s.write(&format!("r{n}.png"), &brick);
            list += &format!("{n} r{n}.png\n");
        }
    }
    s.write("t.textures", list.as_bytes());
    let mm = ["mapmake", "arena1.txt", "-s", "arena1.sym"];
    s.run(&[&mm[..], &["-o", "a.map"]].concat()).ok();
    let pv = ["preview", "--map", "a.map", "--textures", "t.textures"];
    let disk = ["disk", "t.textures", "--map", "a.map", "-k", "a.key"];
    let cases: Vec<(Vec<&str>, &str)> = vec![
        (
            [&pv[..], &["-o", "ok/x.png", "--viewer", "/dev/full"]].concat(),
            "ok/x.png",
        ),
        (
            [&disk[..], &["-o", "ok/x.d81", "--slang", "/dev/full"]].concat(),
            "ok/x.d81",
        ),
        (
            [&mm[..], &["-o", "ok/a.map", "--key-out", "/dev/full"]].concat(),
            "ok/a.map",
        ),
    ];
    for (args, file) in cases {
        s.run(&args).fails(1, &["/dev/full", "space"]);
        assert!(!s.path(file).exists(), "{args:?} left {file}");
        let left: Vec<_> = crate::util::walk(&s.path("ok"));
        assert!(left.is_empty(), "{args:?} left {left:?}");
    }
}

/// The signal handler is in place before any work: a TERM just after the
/// start (well inside what the first picture takes) ends with 130, not by
/// the default action.
#[cfg(unix)]
#[test]
fn a_signal_in_the_first_instant_is_caught() {
    use std::process::Command;
    let s = crate::util::Scratch::new("signal-early");
    let pic = crate::util::root().join("assets/marble512.png");
    // Four pictures one after the other, each building its search's tables
    // (no table files): the signal lands well before the last (one alone
    // took 60-100 ms here).
    let pics: Vec<String> = (0..4)
        .map(|i| {
            let p = s.path(&format!("m{i}.png"));
            std::fs::copy(&pic, &p).unwrap();
            p.to_str().unwrap().to_string()
        })
        .collect();
    for wait_ms in [40u64, 80] {
        let mut child = Command::new(env!("CARGO_BIN_EXE_crazy-tools"))
            .args([
                "dither",
                "-a",
                "dbs",
                "--shimmer-weight",
                "2",
                "-j",
                "1",
                "-o",
                "out/",
            ])
            .args(&pics)
            .env("CRAZY_TOOLS_CACHE", "off")
            .current_dir(&s.dir)
            .spawn()
            .unwrap();
        std::thread::sleep(std::time::Duration::from_millis(wait_ms));
        let killed = Command::new("kill")
            .args(["-TERM", &child.id().to_string()])
            .status()
            .unwrap();
        assert!(killed.success());
        let status = child.wait().unwrap();
        assert_eq!(status.code(), Some(130), "TERM after {wait_ms} ms: {status}");
        // It stopped: not every picture was written, and no temporary
        // file is left (one written before the signal is whole).
        let left = crate::util::walk(&s.path("out"));
        assert!(
            left.len() < pics.len(),
            "TERM after {wait_ms} ms did not stop it: {left:?}"
        );
        assert!(
            left.iter().all(|p| p.extension().is_some_and(|e| e == "bitmap")),
            "{left:?}"
        );
        let _ = std::fs::remove_dir_all(s.path("out"));
    }
}
