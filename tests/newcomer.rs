//! A newcomer's own folder, outside the repository, with only the
//! installed binary (`Scratch::outside`): every command finds what it needs
//! from the command line and the folder, and where it cannot, says what to
//! give it (issue 35).

use crate::util::{Scratch, fixture};

/// A square room `side` squares a side, W on its outer ring and P on the
/// squares `pillars` names (column, line from the top), as `NAME.txt`.
fn walled(s: &Scratch, name: &str, side: usize, pillars: &[(usize, usize)]) {
    let mut map = String::new();
    for y in 0..side {
        let row: String = (0..side)
            .map(|x| match (x, y) {
                _ if x == 0 || y == 0 || x == side - 1 || y == side - 1 => 'W',
                _ if pillars.contains(&(x, y)) => 'P',
                _ => ' ',
            })
            .collect();
        map += &row;
        map.push('\n');
    }
    s.write(&format!("{name}.txt"), map.as_bytes());
    s.write("photo.png", &std::fs::read(fixture("smiley-80x160.png")).unwrap());
}

/// The README's 16x16 room (W walls, P pillars), its table and a list.
fn room(s: &Scratch) {
    walled(s, "room", 16, &[(5, 3), (10, 3), (5, 11), (10, 11)]);
    s.write("room.sym", b"W 1 1 1\nP 2 2 2\n");
    s.write(
        "pillar.png",
        &std::fs::read(fixture("smiley-80x160.png")).unwrap(),
    );
    s.write("room.textures", b"1 photo.png\n2 pillar.png -a nearest\n");
}

/// `report` runs on the user's own list and map; without a list, where the
/// demo is not, it says what to give it (exit 2).
#[test]
fn report_runs_on_the_users_own_list_and_map() {
    let s = Scratch::outside("report");
    room(&s);
    s.run(&["report", "--quick", "-o", "r"]).fails(
        2,
        &[
            "report needs a texture list",
            "report LIST --map MAP",
            "maps/arena1.textures is not in this folder",
        ],
    );
    s.run(&["report", "room.textures", "--quick", "-o", "r"])
        .fails(2, &["report room.textures needs --map FILE"]);
    s.run(&[
        "report",
        "room.textures",
        "--map",
        "room.txt",
        "-s",
        "room.sym",
        "--quick",
        "--no-outside",
        "-o",
        "r",
    ])
    .ok();
    let md = String::from_utf8(s.read("r/report.md")).unwrap();
    assert!(
        md.contains("crazy-tools report --quick room.textures --map room.txt -s room.sym"),
        "{md}"
    );
    // A compiled map: its key is found beside it, as everywhere.
    s.run(&["mapmake", "room.txt", "-s", "room.sym", "-o", "room.map"])
        .ok();
    s.run(&[
        "report",
        "room.textures",
        "--map",
        "room.map",
        "--quick",
        "--no-outside",
        "-o",
        "r2",
    ])
    .ok();
    assert!(s.path("r2/report.md").exists());
}

/// One key rule: `-k` names a key to read in every command; mapmake's is
/// `--key-out`; every command finds `room.key` beside `room.map`.
#[test]
fn one_meaning_for_k_and_the_key_found_beside_the_map() {
    let s = Scratch::outside("key");
    room(&s);
    s.run(&[
        "mapmake",
        "room.txt",
        "-s",
        "room.sym",
        "-o",
        "room.map",
        "-k",
        "other.key",
    ])
    .fails(2, &["-k other.key", "names a key to read", "--key-out FILE"]);
    assert!(!s.path("room.map").exists() && !s.path("other.key").exists());
    s.run(&[
        "mapmake",
        "room.txt",
        "-s",
        "room.sym",
        "-o",
        "room.map",
        "--key-out",
        "k/room.key",
    ])
    .ok();
    assert_eq!(s.read("k/room.key").len(), 258);
    s.run(&["mapmake", "room.txt", "-s", "room.sym", "-o", "room.map"])
        .ok();
    assert_eq!(s.read("room.key").len(), 258);
    // disk, like preview and walk, reads room.key beside room.map.
    s.run(&["disk", "room.textures", "--map", "room.map", "-o", "room.d64"])
        .ok();
    s.run(&[
        "preview",
        "--map",
        "room.map",
        "--textures",
        "room.textures",
        "--pos",
        "8,8",
        "-o",
        "f.png",
    ])
    .ok();
    // ... or the one -k names; and mapmake --decompile reads with -k too.
    s.run(&[
        "disk",
        "room.textures",
        "--map",
        "room.map",
        "-k",
        "k/room.key",
        "-o",
        "k.d64",
    ])
    .ok();
    assert_eq!(s.read("room.d64"), s.read("k.d64"));
    s.run(&[
        "mapmake",
        "--decompile",
        "room.map",
        "-k",
        "k/room.key",
        "-o",
        "back.txt",
    ])
    .ok();
    // A text map without its table: what to add.
    s.run(&["disk", "room.textures", "--map", "room.txt", "-o", "t.d64"])
        .fails(1, &["room.txt", "is a text map", "--symbols FILE"]);
}

/// A list in another folder names pictures relative to itself: a missing
/// one says so, in every command that reads the list.
#[test]
fn a_missing_picture_of_a_list_names_the_lists_folder() {
    let s = Scratch::outside("list-folder");
    room(&s);
    s.write("maps/room.textures", b"1 photo.png\n2 pillar.png -a nearest\n");
    let why = "maps/photo.png: no such file (paths in a list are relative to the list's folder, maps/)";
    let map = ["--map", "room.txt", "-s", "room.sym"];
    s.run(
        &[
            &["preview"][..],
            &map,
            &["--textures", "maps/room.textures", "--pos", "8,8", "-o", "f.png"],
        ]
        .concat(),
    )
    .fails(1, &[why]);
    s.run(
        &[
            &["walk"][..],
            &map,
            &[
                "--textures",
                "maps/room.textures",
                "--pos",
                "8,8",
                "--script",
                "F4",
                "-o",
                "w.gif",
            ],
        ]
        .concat(),
    )
    .fails(1, &[why]);
    s.run(&[&["disk", "maps/room.textures"][..], &map, &["-o", "d.d64"]].concat())
        .fails(1, &[why]);
    s.run(&["sheet", "maps/room.textures", "-o", "s.png"])
        .fails(1, &[why]);
    s.run(&[
        "mapmake",
        "room.txt",
        "-s",
        "room.sym",
        "--textures",
        "maps/room.textures",
        "--png",
        "m.png",
    ])
    .fails(1, &[why]);
    s.run(&["dither", "photo.png", "--options-from", "maps/room.textures", "-o", "x.bitmap"])
        .fails(1, &["maps/room.textures: names no line for photo.png (paths in a list are relative to the list's folder, maps/)"]);
    // Written as the rule says, it works.
    s.write(
        "maps/room.textures",
        b"1 ../photo.png\n2 ../pillar.png -a nearest\n",
    );
    s.run(&[&["disk", "maps/room.textures"][..], &map, &["-o", "d.d64"]].concat())
        .ok();
}

/// A pose in a wall or off the map names the convention: x from the left,
/// y up from the bottom line (the README's pillar at line 4 is y = 12).
#[test]
fn a_pose_error_says_which_way_y_counts() {
    let s = Scratch::outside("pose");
    room(&s);
    let run = |pos: &str| {
        s.run(&[
            "preview",
            "--map",
            "room.txt",
            "-s",
            "room.sym",
            "--textures",
            "room.textures",
            "--pos",
            pos,
            "-o",
            "f.png",
        ])
    };
    run("5.5,12.5").fails(
        1,
        &[
            "inside a wall: square (5, 12)",
            "y counts up from the bottom line",
            "line 4 of the text map, column 6",
        ],
    );
    run("5.5,4.5").fails(1, &["square (5, 4)", "line 12 of the text map"]);
    // Where a newcomer counting lines from the top would put it: floor.
    run("5.5,3.5").ok();
    run("8,16.5").fails(1, &["outside the 16x16 map", "y up from the bottom line"]);
    run("8,8").ok();
}

/// A big room seen from its middle: the columns that run out of the
/// seed's 16 steps are said once, with the cap that reaches the far walls;
/// that cap leaves none out, and a cap the command line gives is not
/// warned about (the seed's default stays).
#[test]
fn columns_that_run_out_of_steps_are_said_once() {
    let s = Scratch::outside("steps");
    walled(&s, "big", 32, &[]);
    s.write("big.sym", b"W 1 1 1\n");
    s.write("big.textures", b"1 photo.png\n");
    let scene = [
        "--map",
        "big.txt",
        "-s",
        "big.sym",
        "--textures",
        "big.textures",
        "--pos",
        "16,16",
        "--theta",
        "8",
    ];
    let r = s.run(&[&["preview"][..], &scene, &["-o", "f.png"]].concat());
    assert!(r.out.status.success());
    let err = r.stderr();
    assert_eq!(err.lines().count(), 1, "{err}");
    assert!(
        err.starts_with("crazy-tools: warning: ")
            && err.contains(" of 160 columns ran out of steps (the seed's cap, 16); --max-steps "),
        "{err}"
    );
    let reach = err
        .split("--max-steps ")
        .nth(1)
        .unwrap()
        .split(' ')
        .next()
        .unwrap()
        .to_string();
    let v = s.run(
        &[
            &["preview", "-v"][..],
            &scene,
            &["-o", "g.png", "--max-steps", &reach],
        ]
        .concat(),
    );
    assert!(
        v.stderr().contains("160 of 160 columns hit") && !v.stderr().contains("warning"),
        "{}",
        v.stderr()
    );
    s.run(&[&["preview"][..], &scene, &["-o", "h.png", "--max-steps", "16"]].concat())
        .ok();
    // walk: one line for the whole walk.
    let w = s.run(&[&["walk"][..], &scene, &["--script", "L16 F8", "-o", "w.gif"]].concat());
    assert!(w.out.status.success());
    let err = w.stderr();
    assert_eq!(err.lines().count(), 1, "{err}");
    assert!(
        err.contains("frames, up to ") && err.contains("ran out of steps") && err.contains("--max-steps "),
        "{err}"
    );
    s.run(
        &[
            &["walk"][..],
            &scene,
            &["--script", "L16 F8", "-o", "w2.gif", "--max-steps", "16"],
        ]
        .concat(),
    )
    .ok();
}
