//! The command line, fuzzed: argument lists built from the real option set
//! with values at their edges (0, −1, the range limits and one past, huge
//! numbers, empty text, a zero ray, folders, links, `/dev/null`), each run
//! by the real binary in a scratch folder. Every run ends with exit 0, 1 or
//! 2 and one line (never a panic), and writes nothing outside the folder.
//! Bounded: a fixed number of cases from a fixed seed, and options chosen
//! so that no run can take long (no `report` without `--quick`, short
//! walks, small lists).

use crate::util::{Scratch, fixture, root};
use proptest::prelude::*;
use proptest::test_runner::{Config, TestRunner};

/// Values at the edges, for any option.
const EDGES: &[&str] = &[
    "0",
    "-1",
    "1",
    "2",
    "15",
    "16",
    "63",
    "64",
    "100",
    "255",
    "256",
    "1000",
    "1001",
    "65535",
    "65536",
    "99999999999999999999",
    "",
    " ",
    "nan",
    "inf",
    "-0",
    "0.5",
    "1e309",
    "x",
    "80,0",
    "0,0",
    "1,0",
    "-1,-1",
    "-32768,32767",
    "2,3.9",
    "64x64",
    "3x3",
    "129x129",
    "0x0",
    "1=a.png",
    "236=in.png",
    "237=in.png",
    "dir",
    "dir/",
    "link.png",
    "/dev/null",
    "missing.png",
    "-",
];

/// Each command with the options it takes (flags have no value) and the
/// arguments that make a run of it possible.
fn commands() -> Vec<(&'static str, Vec<&'static str>, Vec<&'static str>)> {
    let scene = vec![
        "--map",
        "--key",
        "--symbols",
        "--size",
        "--textures",
        "--texture",
        "--built",
        "--engine",
        "--max-steps",
        "--g",
        "--fov",
        "--colors",
        "--rgb",
        "--c64-palette",
    ];
    let mut preview = scene.clone();
    preview.extend([
        "--pos",
        "--raw-pos",
        "--theta",
        "--raw-dir",
        "--raw-cam",
        "-o",
        "--scale",
        "--koala",
        "--prg",
        "--dump-rays",
    ]);
    let mut walk = scene;
    walk.extend([
        "--pos",
        "--theta",
        "--script",
        "--animate",
        "-o",
        "--apng",
        "--poses",
        "--minimap",
        "--scale",
        "--fps",
    ]);
    vec![
        (
            "dither",
            vec![
                "-o",
                "-a",
                "--distance",
                "--serpentine",
                "--strength",
                "--blur",
                "--max-passes",
                "--shimmer-weight",
                "--png",
                "--fit",
                "--compat",
                "--colors",
                "--rgb",
                "--decode",
                "-j",
            ],
            vec!["in.png", "-o", "out.bitmap", "-a", "nearest"],
        ),
        (
            "mapmake",
            vec![
                "--symbols",
                "-o",
                "--key-out",
                "--size",
                "--allow-open-border",
                "--textures",
                "--decompile",
                "--png",
                "--square",
                "--pos",
                "--theta",
                "--key-in",
                "--symbols-out",
            ],
            vec!["arena.txt", "--symbols", "arena.sym", "-o", "out.map"],
        ),
        (
            "preview",
            preview,
            vec![
                "--map",
                "arena.txt",
                "--symbols",
                "arena.sym",
                "--textures",
                "small.textures",
                "-o",
                "frame.png",
            ],
        ),
        (
            "walk",
            walk,
            vec![
                "--map",
                "arena.txt",
                "--symbols",
                "arena.sym",
                "--textures",
                "small.textures",
                "--script",
                "F2 L1",
                "-o",
                "walk.gif",
            ],
        ),
        (
            "sheet",
            vec!["-o", "--colors", "--rgb", "--columns"],
            vec!["small.textures", "-o", "sheet.png"],
        ),
    ]
}

/// What the folder around the runs' working folder holds.
fn snapshot(s: &Scratch) -> Vec<String> {
    let parent = s.dir.parent().unwrap();
    let mut names: Vec<String> = std::fs::read_dir(parent)
        .unwrap()
        .flatten()
        .map(|e| e.file_name().to_string_lossy().into_owned())
        .collect();
    names.sort();
    names
}

#[test]
fn the_command_line_never_panics_and_stays_in_its_folder() {
    // The runs work in argfuzz/work; argfuzz/ itself must stay as it is.
    let outer = Scratch::new("argfuzz");
    let s = outer.within("work");
    s.write("in.png", &std::fs::read(fixture("smiley-80x160.png")).unwrap());
    s.write(
        "arena.txt",
        &std::fs::read(root().join("maps/arena1.txt")).unwrap(),
    );
    s.write(
        "arena.sym",
        &std::fs::read(root().join("maps/arena1.sym")).unwrap(),
    );
    // Every texture the arena needs, from the one small picture, nearest.
    let mut list = String::from("default -a nearest\n");
    for n in 1..=236 {
        list.push_str(&format!("{n} in.png\n"));
    }
    s.write("small.textures", list.as_bytes());
    std::fs::create_dir_all(s.path("dir")).unwrap();
    #[cfg(unix)]
    std::os::unix::fs::symlink("in.png", s.path("link.png")).unwrap();
    let before = snapshot(&s);
    let cmds = commands();
    let lens: Vec<usize> = cmds.iter().map(|c| c.1.len()).collect();
    let case = (0..cmds.len()).prop_flat_map(move |c| {
        (
            Just(c),
            proptest::collection::vec((0..lens[c], 0..EDGES.len()), 0..4),
        )
    });
    // ARGFUZZ_CASES=N for a longer run (docs/testing.md's fuzzing table).
    let cases: u32 = std::env::var("ARGFUZZ_CASES")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(120);
    let mut runner = TestRunner::new_with_rng(
        Config {
            cases,
            failure_persistence: None,
            ..Config::default()
        },
        proptest::test_runner::TestRng::deterministic_rng(proptest::test_runner::RngAlgorithm::ChaCha),
    );
    let exits = std::cell::RefCell::new([0usize; 3]);
    runner
        .run(&case, |(c, picks)| {
            let (name, opts, base) = &cmds[c];
            let mut args: Vec<&str> = vec![name];
            args.extend(base.iter().copied());
            for (o, v) in &picks {
                args.push(opts[*o]);
                args.push(EDGES[*v]);
            }
            let r = s.run(&args);
            let code = r.out.status.code();
            prop_assert!(
                matches!(code, Some(0..=2)),
                "crazy-tools {}: exit {code:?}\n{}",
                args.join(" "),
                r.stderr()
            );
            let err = r.stderr();
            prop_assert!(!err.contains("panicked"), "crazy-tools {}: {err}", args.join(" "));
            if code != Some(0) {
                prop_assert_eq!(err.lines().count(), 1, "crazy-tools {}: {}", args.join(" "), err);
            }
            if let Some(k) = code {
                exits.borrow_mut()[k as usize] += 1;
            }
            Ok(())
        })
        .unwrap();
    assert_eq!(snapshot(&s), before, "a run wrote beside its scratch folder");
    // The cases both succeed and fail (the fuzzing is not idle).
    let exits = exits.into_inner();
    assert!(exits[0] > 0 && exits[1] + exits[2] > 0, "exits 0/1/2: {exits:?}");
    println!("argfuzz: {cases} runs, exits 0/1/2: {exits:?}");
}
