//! Names that lie: an output's extension names the format written, or the
//! run is a usage error naming the option for that format; several inputs
//! go into a folder, never a file's name; `disk --add` takes C64 files.

use crate::util::{Scratch, fixture, root};

fn scratch(name: &str) -> Scratch {
    let s = Scratch::new(name);
    s.write(
        "photo.png",
        &std::fs::read(fixture("redbrick-80x160.png")).unwrap(),
    );
    s.write("one.png", &std::fs::read(fixture("gradient-80x160.png")).unwrap());
    let r = root();
    for f in ["arena1.txt", "arena1.sym"] {
        s.write(f, &std::fs::read(r.join("maps").join(f)).unwrap());
    }
    s.write("t.textures", b"1 photo.png\n2 one.png\n");
    s
}

#[test]
fn an_output_named_for_another_format_is_refused_and_nothing_is_written() {
    let s = scratch("names");
    s.run(&["dither", "photo.png", "-o", "x.bitmap"]).ok();
    s.run(&["mapmake", "arena1.txt", "-s", "arena1.sym", "-o", "a.map"])
        .ok();
    let pv = "preview --map a.map --textures t.textures";
    let cases: Vec<(String, Vec<&str>)> = vec![
        (
            "dither photo.png -o x.png".into(),
            vec!["-o x.png", ".bitmap", "--png x.png"],
        ),
        (
            "dither photo.png -o x.bitmap --png x.jpg".into(),
            vec!["--png x.jpg", ".png"],
        ),
        (
            "dither --decode x.bitmap -o back.jpg".into(),
            vec!["-o back.jpg", ".png"],
        ),
        (format!("{pv} -o f.jpg"), vec!["-o f.jpg", "a PNG", "--koala"]),
        (format!("{pv} --koala f.png"), vec!["--koala f.png", ".koa"]),
        (format!("{pv} --prg f.bin"), vec!["--prg f.bin", ".prg"]),
        (
            format!("{pv} --dump-rays rays.txt"),
            vec!["--dump-rays rays.txt", ".csv"],
        ),
        (
            "mapmake arena1.txt -s arena1.sym -o r.txt".into(),
            vec!["-o r.txt", ".map", "--decompile"],
        ),
        (
            "mapmake arena1.txt -s arena1.sym -o r.map --key-out r.txt".into(),
            vec!["--key-out r.txt", ".key"],
        ),
        (
            "mapmake --decompile a.map -o back.map".into(),
            vec!["-o back.map", ".txt"],
        ),
        (
            "sheet t.textures -o sheet.gif".into(),
            vec!["-o sheet.gif", ".png"],
        ),
        (
            "disk t.textures --map a.map -k a.key -o d.d64 --slang load.txt".into(),
            vec!["--slang load.txt", ".s"],
        ),
        (
            "disk t.textures --map a.map -k a.key -o d.d64 --add photo.png".into(),
            vec!["--add photo.png", ".prg"],
        ),
        (
            "dither photo.png one.png -o single.bitmap".into(),
            vec!["-o single.bitmap", "2 inputs", "folder", "/"],
        ),
    ];
    let before = s.listing();
    for (line, needles) in &cases {
        let args: Vec<&str> = line.split(' ').collect();
        s.run(&args).fails(2, needles);
        assert_eq!(s.listing(), before, "{line} wrote something");
        assert!(!s.path("single.bitmap").exists(), "{line} made single.bitmap");
    }
    // What the messages point to works, and so do the names that say the
    // format: .prg for a texture, a trailing / or a folder for a batch,
    // a device for any output.
    s.run(&["dither", "photo.png", "-o", "x2.bitmap", "--png", "x.png"])
        .ok();
    s.run(&["dither", "photo.png", "-o", "x.prg"]).ok();
    s.run(&["dither", "photo.png", "one.png", "-o", "several.d/"])
        .ok();
    assert!(s.path("several.d/one.bitmap").is_file());
    s.run(&["dither", "photo.png", "-o", "/dev/null"]).ok();
    s.run(&[
        "disk",
        "t.textures",
        "--map",
        "a.map",
        "-k",
        "a.key",
        "-o",
        "d.d64",
        "--add",
        "x.prg",
    ])
    .ok();
}
