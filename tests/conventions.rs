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
    // Placed in the seed's 64x64 array (docs/formats.md).
    assert_eq!(s.read("room.map").len(), 2 + 64 * 64);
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
        "--script",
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
    // A .map whose length is not the one its key's size makes says so.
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
    .fails(1, &["odd.map", "200 bytes", "the size is the key's"]);
    s.run(&[
        "mapmake",
        "--decompile",
        "odd.map",
        "--key-in",
        "room.key",
        "-o",
        "odd.txt",
    ])
    .fails(1, &["odd.map", "200 bytes", "the size is the key's"]);
    // A text too small to be a map.
    s.write("tiny.txt", b"WW\nWW\n");
    s.run(&["mapmake", "tiny.txt", "-s", "room.sym", "-o", "tiny.map"])
        .fails(1, &["tiny.txt:1:1", "2x2", "3..128"]);
    assert!(!s.path("x.map").exists() && !s.path("o.png").exists() && !s.path("tiny.map").exists());
}

/// Pictures in as people have them: JPEG, GIF, BMP, WebP and TIFF are read
/// by their first bytes (the name does not matter) with the same limits. The
/// lossless ones give the texture the PNG gives; a JPEG gives a texture.
#[test]
fn pictures_in_the_formats_people_have() {
    use image::ImageFormat as F;
    let s = Scratch::new("conventions-formats");
    let png = crate::util::fixture("smiley-80x160.png");
    let img = image::open(&png).unwrap();
    s.run(&["dither", png.to_str().unwrap(), "-o", "png.bitmap"]).ok();
    let want = s.read("png.bitmap");
    for (name, format, lossless) in [
        ("s.bmp", F::Bmp, true),
        ("s.tif", F::Tiff, true),
        ("s.webp", F::WebP, true),
        ("s.gif", F::Gif, true),
        ("s.jpg", F::Jpeg, false),
    ] {
        let rgb = image::DynamicImage::ImageRgb8(img.to_rgb8());
        let rgba = image::DynamicImage::ImageRgba8(img.to_rgba8());
        let pic = if format == F::Gif || format == F::WebP {
            rgba
        } else {
            rgb
        };
        if format == F::Jpeg {
            s.write(name, &crate::util::jpeg_bytes(&pic.to_rgb8()));
        } else {
            pic.save_with_format(s.path(name), format).unwrap();
        }
        let out = format!("{name}.bitmap");
        s.run(&["dither", name, "-o", &out]).ok();
        let got = s.read(&out);
        assert_eq!(got.len(), 6402, "{name}");
        if lossless {
            assert!(got == want, "{name} gives another texture than the PNG");
        }
        // Told by the bytes, not the name.
        std::fs::copy(s.path(name), s.path("renamed.png")).unwrap();
        s.run(&["dither", "renamed.png", "-o", "renamed.bitmap"]).ok();
        assert_eq!(s.read("renamed.bitmap"), got, "{name} renamed");
        // Cut short: one line naming the format.
        let bytes = s.read(name);
        s.write("cut", &bytes[..bytes.len() / 2]);
        let r = s.run(&["dither", "cut", "-o", "cut.bitmap"]);
        let kind = match format {
            F::Bmp => "BMP",
            F::Tiff => "TIFF",
            F::WebP => "WebP",
            F::Gif => "GIF",
            _ => "JPEG",
        };
        assert_eq!(r.out.status.code(), Some(1), "{name} cut: {}", r.stderr());
        assert!(
            r.stderr().contains(kind) && r.stderr().lines().count() == 1,
            "{name} cut: {}",
            r.stderr()
        );
        assert!(!s.path("cut.bitmap").exists());
    }
    // A list may name them too.
    s.write("t.textures", b"1 s.jpg\n2 s.webp\n");
    s.run(&["sheet", "t.textures", "-o", "sheet.png"]).ok();
    // Anything else is refused by its first bytes.
    s.write("x.png", b"%PDF-1.4 not a picture");
    s.run(&["dither", "x.png", "-o", "x.bitmap"]).fails(
        1,
        &[
            "x.png:byte 0",
            "not a picture crazy-tools reads (PNG, JPEG, GIF, BMP, WebP or TIFF)",
        ],
    );
}

/// The format follows the name where walk writes an animation: `.gif` a
/// GIF, `.png`/`.apng` an APNG; another name, an APNG option named `.gif`,
/// or a rate a GIF cannot hold is a usage error before any work; a file
/// given to `--script` says to use `--script-file`.
#[test]
fn walk_writes_the_format_its_name_says() {
    let s = Scratch::new("conventions-walk-format");
    small_map(&s);
    let list = root().join("maps/arena1.textures");
    let list = list.to_str().unwrap();
    let walk = |extra: &[&str]| {
        let mut v = vec![
            "walk",
            "--map",
            "room.txt",
            "--symbols",
            "room.sym",
            "--textures",
            list,
        ];
        v.extend(["--pos", "8.5,8.5", "--script", "F2 L2"]);
        v.extend(extra);
        s.run(&v)
    };
    walk(&["-o", "tour.png"]).ok();
    walk(&["-o", "tour.gif"]).ok();
    walk(&["-o", "tour.apng"]).ok();
    assert!(s.read("tour.png").starts_with(b"\x89PNG"), "tour.png is a PNG");
    assert!(s.read("tour.apng").starts_with(b"\x89PNG"));
    assert!(s.read("tour.gif").starts_with(b"GIF89a"), "tour.gif is a GIF");
    walk(&["-o", "tour.mp4"]).fails(2, &["-o tour.mp4", ".gif", ".png or .apng"]);
    walk(&["-o", "a.gif", "--apng", "b.gif"]).fails(2, &["--apng b.gif", ".png or .apng"]);
    walk(&["-o", "t30.gif", "--fps", "30"]).fails(2, &["--fps 30", "hundredths", "25", "APNG"]);
    walk(&["-o", "t30.png", "--fps", "30"]).ok();
    walk(&["-o", "t20.gif", "--fps", "20"]).ok();
    assert!(!s.path("tour.mp4").exists() && !s.path("a.gif").exists() && !s.path("t30.gif").exists());
    s.write("tour.walk", b"F4\n");
    let mut v = vec![
        "walk",
        "--map",
        "room.txt",
        "--symbols",
        "room.sym",
        "--textures",
        list,
    ];
    v.extend(["--pos", "8.5,8.5", "--script", "tour.walk", "-o", "k.gif"]);
    s.run(&v)
        .fails(2, &["--script tour.walk", "--script-file tour.walk"]);
}

/// Slips get clap's "did you mean", kept in the one-line error.
#[test]
fn slips_get_a_hint() {
    let s = Scratch::new("conventions-slips");
    s.run(&["prevew"])
        .fails(2, &["'prevew'", "did you mean 'preview'?"]);
    s.run(&["dither", "--algoritm", "dbs", "x.png", "-o", "x.bitmap"])
        .fails(2, &["--algoritm", "did you mean '--algorithm'?"]);
    let r = s.run(&["walk", "--fsp", "25"]);
    assert_eq!(r.stderr().lines().count(), 1, "{}", r.stderr());
}

/// Help fits a terminal: when not one, no line is wider than 100 columns;
/// the top-level line names every command.
#[test]
fn help_fits_in_100_columns() {
    let s = Scratch::new("conventions-help-width");
    for args in [
        &["-h"][..],
        &["--help"],
        &["dither", "-h"],
        &["dither", "--help"],
        &["mapmake", "-h"],
        &["preview", "-h"],
        &["preview", "--help"],
        &["walk", "-h"],
        &["walk", "--help"],
        &["report", "-h"],
        &["sheet", "-h"],
        &["disk", "-h"],
        &["disk", "--help"],
    ] {
        let r = s.run(args);
        r.ok();
        for line in r.stdout().lines() {
            assert!(
                line.chars().count() <= 100,
                "crazy-tools {}: {} columns: {line}",
                args.join(" "),
                line.chars().count()
            );
        }
    }
    let top = s.run(&["--help"]).stdout();
    for cmd in ["dither", "mapmake", "preview", "walk", "sheet", "report", "disk"] {
        assert!(top.contains(cmd), "{cmd}");
    }
}

/// `-v` names every file a command writes.
#[test]
fn verbose_names_every_file_written() {
    let s = Scratch::new("conventions-verbose");
    small_map(&s);
    let smiley = crate::util::fixture("smiley-80x160.png");
    let r = s.run(&[
        "dither",
        smiley.to_str().unwrap(),
        "-o",
        "s.bitmap",
        "--png",
        "s.png",
        "-v",
    ]);
    assert!(r.stderr().contains("wrote s.bitmap, s.png"), "{}", r.stderr());
    let list = root().join("maps/arena1.textures");
    let list = list.to_str().unwrap();
    let scene = [
        "--map",
        "room.txt",
        "--symbols",
        "room.sym",
        "--textures",
        list,
        "--pos",
        "8.5,8.5",
    ];
    let r = s.run(
        &[
            &["preview"][..],
            &scene,
            &["-o", "p.png", "--koala", "p.koa", "--prg", "p.prg", "-v"],
        ]
        .concat(),
    );
    assert!(r.stderr().contains("wrote p.png, p.koa, p.prg"), "{}", r.stderr());
    let r = s.run(
        &[
            &["walk"][..],
            &scene,
            &["--script", "F2", "-o", "w.gif", "--poses", "w.path", "-v"],
        ]
        .concat(),
    );
    assert!(r.stderr().contains("wrote w.gif, w.path"), "{}", r.stderr());
}

/// Options named alike mean alike: `-s`/`-k` are `--symbols`/`--key` in
/// every command that reads a map; walk's moves are `--script` (the old
/// `--keys`, beside the `--key` file, is kept as a hidden alias).
#[test]
fn options_named_alike_mean_alike() {
    let s = Scratch::new("conventions-names");
    small_map(&s);
    let list = root().join("maps/arena1.textures");
    let list = list.to_str().unwrap();
    s.run(&[
        "mapmake",
        "room.txt",
        "-s",
        "room.sym",
        "-o",
        "room.map",
        "--key-out",
        "room.key",
    ])
    .ok();
    let pose = ["--pos", "8.5,8.5"];
    s.run(
        &[
            &[
                "preview",
                "--map",
                "room.txt",
                "-s",
                "room.sym",
                "--textures",
                list,
            ][..],
            &pose,
            &["-o", "a.png"],
        ]
        .concat(),
    )
    .ok();
    s.run(
        &[
            &[
                "preview",
                "--map",
                "room.map",
                "-k",
                "room.key",
                "--textures",
                list,
            ][..],
            &pose,
            &["-o", "b.png"],
        ]
        .concat(),
    )
    .ok();
    assert_eq!(s.read("a.png"), s.read("b.png"));
    let walk = [
        "walk",
        "--map",
        "room.map",
        "-k",
        "room.key",
        "--textures",
        list,
        "--pos",
        "8.5,8.5",
    ];
    s.run(&[&walk[..], &["--script", "F2", "-o", "a.gif"]].concat())
        .ok();
    s.run(&[&walk[..], &["--keys", "F2", "-o", "b.gif"]].concat())
        .ok();
    assert_eq!(s.read("a.gif"), s.read("b.gif"));
    let help = s.run(&["walk", "--help"]).stdout();
    assert!(help.contains("--script") && !help.contains("--keys"), "{help}");
}
