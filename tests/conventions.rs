//! The conventions a newcomer expects (issue 22), each on the real binary.

use crate::util::{Scratch, root};

/// A 16x16 text map (a ring of walls, one pillar) and its one-line table.
fn small_map(s: &Scratch) {
    let mut rows = vec!["W".repeat(16)];
    for y in 1..15 {
        let mut r = format!("W{}W", " ".repeat(14));
        if y == 5 {
            r.replace_range(8..9, "P");
        }
        rows.push(r);
    }
    rows.push("W".repeat(16));
    s.write("room.txt", (rows.join("\n") + "\n").as_bytes());
    s.write("room.sym", b"W  1  1  1\nP  2  2  2\n");
}

/// The map's size comes from the text: a 16-line map of 16 characters is
/// 16x16 without `--size` in mapmake, preview, walk and report; a square
/// `.map` is read at its size; `--size` still insists, and the errors name
/// it.
#[test]
fn the_map_size_comes_from_the_map() {
    let s = Scratch::new("conventions-map-size");
    small_map(&s);
    let list = root().join("maps/arena1.textures");
    let list = list.to_str().unwrap();
    s.run(&["mapmake", "room.txt", "-s", "room.sym", "-o", "room.map"])
        .ok();
    assert_eq!(s.read("room.map").len(), 2 + 16 * 16);
    assert_eq!(s.read("room.key").len(), 258);
    let pose = ["--pos", "8.5,8.5", "--theta", "16"];
    let from_text = [
        &[
            "preview",
            "--map",
            "room.txt",
            "--symbols",
            "room.sym",
            "--textures",
            list,
        ][..],
        &pose,
    ]
    .concat();
    s.run(&[&from_text[..], &["-o", "text.png"]].concat()).ok();
    let from_map = [&["preview", "--map", "room.map", "--textures", list][..], &pose].concat();
    s.run(&[&from_map[..], &["-o", "map.png"]].concat()).ok();
    assert_eq!(s.read("text.png"), s.read("map.png"), "the same room either way");
    s.run(&[
        "walk",
        "--map",
        "room.map",
        "--textures",
        list,
        "--pos",
        "8.5,8.5",
        "--keys",
        "F4 L4",
        "-o",
        "w.gif",
    ])
    .ok();
    s.run(&[
        "report",
        "--quick",
        "--map",
        "room.map",
        "--textures",
        list,
        "-o",
        "rep",
    ])
    .ok();
    assert!(s.path("rep/report.md").exists());
    // Decompiled at its size, and compiled back to the same bytes.
    s.run(&["mapmake", "--decompile", "room.map", "-o", "back.txt"])
        .ok();
    s.run(&["mapmake", "back.txt", "-s", "back.sym", "-o", "back.map"])
        .ok();
    assert_eq!(s.read("back.map"), s.read("room.map"));

    // --size insists, and says so when the text disagrees.
    s.run(&[
        "mapmake", "room.txt", "-s", "room.sym", "-o", "x.map", "--size", "16x17",
    ])
    .fails(1, &["room.txt:17:1", "16 lines, expected 17", "--size"]);
    // A .map whose length is no square names --size.
    let mut odd = s.read("room.map");
    odd.truncate(200);
    s.write("odd.map", &odd);
    s.run(
        &[
            &[
                "preview",
                "--map",
                "odd.map",
                "--key",
                "room.key",
                "--textures",
                list,
            ][..],
            &pose,
            &["-o", "o.png"],
        ]
        .concat(),
    )
    .fails(1, &["odd.map", "200 bytes", "--size WxH"]);
    s.run(&[
        "mapmake",
        "--decompile",
        "odd.map",
        "--key-in",
        "room.key",
        "-o",
        "odd.txt",
    ])
    .fails(1, &["odd.map", "200 bytes", "--size WxH"]);
    // A text too small to be a map.
    s.write("tiny.txt", b"WW\nWW\n");
    s.run(&["mapmake", "tiny.txt", "-s", "room.sym", "-o", "tiny.map"])
        .fails(1, &["tiny.txt:1:1", "2x2", "3..128"]);
    assert!(!s.path("x.map").exists() && !s.path("o.png").exists() && !s.path("tiny.map").exists());
}
