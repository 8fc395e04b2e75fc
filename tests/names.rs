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
        (format!("{pv} -o f.jpg"), vec!["-o f.jpg", "a PNG"]),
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

/// Every hint names an option that takes the name refused, and only such
/// options (issue 33): `dither -o x.jpg` pointed to `--png x.jpg`, refused
/// too; `mapmake -o a.png` to `--decompile`; `sheet -o x.bitmap` and
/// `disk -o a.png` had none. Each refusal's hints are the ones listed (and
/// a name nothing writes gets none); each command a hint points to, run
/// with that name, succeeds.
#[test]
fn every_hint_names_an_option_that_takes_the_name() {
    let s = scratch("names-hints");
    s.run(&["dither", "photo.png", "-o", "x.bitmap"]).ok();
    s.run(&["mapmake", "arena1.txt", "-s", "arena1.sym", "-o", "a.map"])
        .ok();
    let list = root().join("maps/arena1.textures");
    let pv = format!("preview --map a.map --textures {}", list.display());
    let disk = "disk t.textures --map a.map -k a.key";
    let mm = "mapmake arena1.txt -s arena1.sym";
    // The refused line, the end of its message (every hint, or the names
    // it takes when there is none), and the lines its hints stand for.
    let cases: Vec<(String, String, Vec<String>)> = vec![
        (
            "dither photo.png -o x.jpg".into(),
            "named .bitmap or .prg".into(),
            vec![],
        ),
        (
            "dither photo.png -o x.png".into(),
            "; --png x.png writes a PNG of the texture".into(),
            vec!["dither photo.png -o x2.bitmap --png x.png".into()],
        ),
        (
            "dither photo.png -o x.bitmap --png y.bitmap".into(),
            "; -o y.bitmap writes a texture (load $8000)".into(),
            vec!["dither photo.png -o y.bitmap".into()],
        ),
        (
            "dither --decode x.bitmap -o back.jpg".into(),
            "named .png".into(),
            vec![],
        ),
        (
            "dither --decode x.bitmap -o back.bitmap".into(),
            "; without --decode, crazy-tools dither PICTURE -o back.bitmap writes a texture".into(),
            vec!["dither photo.png -o back.bitmap".into()],
        ),
        (
            format!("{mm} -o a.png"),
            "; --png a.png writes the map from above (with --textures LIST)".into(),
            vec![format!("{mm} --textures {} --png a.png", list.display())],
        ),
        (
            format!("{mm} -o r.txt"),
            "; crazy-tools mapmake --decompile MAP -o r.txt writes the text map of a .map".into(),
            vec!["mapmake --decompile a.map -o r.txt".into()],
        ),
        (
            format!("{mm} -o k.key --key-out j.key"),
            "; --key-out k.key writes the key (load $5000)".into(),
            vec![format!("{mm} -o k.map --key-out k.key")],
        ),
        (
            format!("{mm} -o m.map --key-out m2.map"),
            "; -o m2.map writes the map (load $c000)".into(),
            vec![format!("{mm} -o m2.map")],
        ),
        (
            format!("{mm} --textures {} --png m.map", list.display()),
            "; -o m.map writes the map (load $c000)".into(),
            vec![format!("{mm} -o m.map")],
        ),
        (
            "mapmake --decompile a.map -o back.map".into(),
            "; without --decompile, crazy-tools mapmake TEXT -s SYMBOLS -o back.map writes the map".into(),
            vec![format!("{mm} -o back.map")],
        ),
        (
            "mapmake --decompile a.map -o t.sym --symbols-out u.sym".into(),
            "; --symbols-out t.sym writes the symbol table".into(),
            vec!["mapmake --decompile a.map -o t2.txt --symbols-out t.sym".into()],
        ),
        (format!("{pv} -o f.jpg"), "named .png".into(), vec![]),
        (
            format!("{pv} -o f.koa"),
            "; --koala f.koa writes a Koala Painter picture".into(),
            vec![format!("{pv} --koala f.koa")],
        ),
        (
            format!("{pv} -o f.prg"),
            "; --prg f.prg writes the bitmap with its load address, \
             --viewer f.prg writes a C64 program that shows the frame"
                .into(),
            vec![format!("{pv} --prg f.prg"), format!("{pv} --viewer f.prg")],
        ),
        (
            format!("{pv} --koala k.png"),
            "; -o k.png writes a PNG picture".into(),
            vec![format!("{pv} -o k.png")],
        ),
        (
            format!("{pv} --dump-rays r.koa"),
            "; --koala r.koa writes a Koala Painter picture".into(),
            vec![format!("{pv} --koala r.koa")],
        ),
        (
            "sheet t.textures -o s.bitmap".into(),
            "; crazy-tools dither PICTURE -o s.bitmap writes a texture".into(),
            vec!["dither photo.png -o s.bitmap".into()],
        ),
        (
            format!("{disk} -o d.png"),
            "; crazy-tools preview --map MAP ... -o d.png writes a frame of the scene, \
             crazy-tools mapmake TEXT -s SYMBOLS --textures LIST --png d.png writes the map from above"
                .into(),
            vec![
                format!("{pv} -o d.png"),
                format!("{mm} --textures {} --png d.png", list.display()),
            ],
        ),
        (
            format!("{disk} -o d.s"),
            "; --slang d.s writes Slang source".into(),
            vec![format!("{disk} -o d.d64 --slang d.s")],
        ),
        (
            format!("{disk} -o d.d64 --slang load.d81"),
            "; -o load.d81 writes the disk image".into(),
            vec![format!("{disk} -o load.d81")],
        ),
        (
            format!("{disk} -o d.bitmap"),
            "; crazy-tools dither PICTURE -o d.bitmap writes a texture".into(),
            vec!["dither photo.png -o d.bitmap".into()],
        ),
    ];
    for (line, end, follow) in &cases {
        let args: Vec<&str> = line.split(' ').collect();
        let before = s.listing();
        let run = s.run(&args);
        run.fails(2, &[]);
        let err = run.stderr();
        assert!(err.trim_end().ends_with(end.as_str()), "{line}: {err}");
        assert_eq!(s.listing(), before, "{line} wrote something");
        for f in follow {
            let args: Vec<&str> = f.split(' ').collect();
            s.run(&args).ok();
        }
    }
}
