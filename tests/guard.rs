//! Nothing lost: an output that is an input (by any name) or another output
//! is a usage error, exit 2, naming both, and no file is written or changed.

use crate::util::{Scratch, fixture, root};

/// Runs `args` in `s`, expects exit 2 naming `needles`, and checks that
/// every file in the folder kept its bytes and no file was added.
fn refused(s: &Scratch, args: &[&str], needles: &[&str]) {
    let before: Vec<(std::path::PathBuf, Vec<u8>)> = crate::util::walk(&s.dir)
        .into_iter()
        .map(|p| {
            let b = contents(&p);
            (p, b)
        })
        .collect();
    s.run(args).fails(2, needles);
    let after = crate::util::walk(&s.dir);
    assert_eq!(
        after.len(),
        before.len(),
        "{args:?} added a file: {}",
        s.listing()
    );
    for (p, b) in before {
        assert_eq!(contents(&p), b, "{args:?} changed {}", p.display());
    }
}

/// A file's bytes, or for a link that leads nowhere, where it points.
fn contents(p: &std::path::Path) -> Vec<u8> {
    std::fs::read(p).unwrap_or_else(|_| {
        let to = std::fs::read_link(p).unwrap_or_else(|e| panic!("{}: {e}", p.display()));
        to.to_string_lossy().as_bytes().to_vec()
    })
}

#[test]
fn no_output_may_be_an_input_or_another_output() {
    let s = Scratch::new("guard");
    s.write("r.png", &std::fs::read(fixture("redbrick-80x160.png")).unwrap());
    s.write("g.png", &std::fs::read(fixture("gradient-80x160.png")).unwrap());
    let r = root();
    for f in ["arena1.txt", "arena1.sym", "arena1.textures"] {
        s.write(f, &std::fs::read(r.join("maps").join(f)).unwrap());
    }
    // The list names pictures beside it.
    s.write("t.textures", b"1 r.png\n2 g.png\n");
    std::fs::create_dir_all(s.path("sub")).unwrap();
    s.run(&["dither", "r.png", "-o", "r.bitmap"]).ok();
    s.run(&["mapmake", "arena1.txt", "--symbols", "arena1.sym", "-o", "a.map"])
        .ok();
    #[cfg(unix)]
    std::os::unix::fs::symlink("r.png", s.path("link.png")).unwrap();

    // Each case: the command line (split at spaces) and what stderr names.
    let mm = "mapmake arena1.txt --symbols arena1.sym";
    let pv = "preview --map arena1.txt --symbols arena1.sym --textures t.textures";
    let mut cases: Vec<(String, &str)> = vec![
        // dither: -o, -o DIR/<stem>.bitmap, --png, --decode's -o.
        ("dither r.png -o r.png".into(), "output r.png is the input r.png"),
        ("dither r.png -o sub/../r.png".into(), "is the input r.png"),
        (
            "dither r.png -o x.bitmap --png r.png".into(),
            "is the input r.png",
        ),
        (
            "dither r.png -o x.bitmap --png x.bitmap".into(),
            "outputs x.bitmap and x.bitmap are the same file",
        ),
        ("dither r.png g.png -o . --png .".into(), "is the input"),
        (
            "dither --decode r.bitmap -o r.bitmap".into(),
            "is the input r.bitmap",
        ),
        // mapmake: -o, --key-out, the symbol table, --textures; decompile's -o and --symbols.
        (format!("{mm} -o arena1.txt"), "is the input arena1.txt"),
        (
            format!("{mm} -o b.map --key-out arena1.sym"),
            "output arena1.sym is the input arena1.sym",
        ),
        (format!("{mm} -o b.map --key-out b.map"), "are the same file"),
        (
            format!("{mm} --textures t.textures -o t.textures"),
            "is the input t.textures",
        ),
        ("mapmake --decompile a.map -o a.key".into(), "is the input a.key"),
        (
            "mapmake --decompile a.map -o x.txt --symbols-out a.map".into(),
            "is the input a.map",
        ),
        // preview: every output against the map, symbols, list and the files it names.
        (format!("{pv} -o arena1.txt"), "is the input arena1.txt"),
        (format!("{pv} --koala arena1.sym"), "is the input arena1.sym"),
        (format!("{pv} --prg t.textures"), "is the input t.textures"),
        (format!("{pv} --dump-rays g.png"), "is the input g.png"),
        (
            format!("{pv} --texture 5=r.bitmap -o r.bitmap"),
            "is the input r.bitmap",
        ),
        (format!("{pv} -o f.png --dump-rays f.png"), "are the same file"),
        // report: its folder's files against the list and its pictures.
        (
            "report --quick --textures r.textures --map arena1.txt --symbols arena1.sym -o .".into(),
            "output ./engine-cost.png is the input engine-cost.png",
        ),
    ];
    #[cfg(unix)]
    cases.push(("dither link.png -o r.png".into(), "is the input link.png"));
    s.write("engine-cost.png", &std::fs::read(s.path("g.png")).unwrap());
    s.write("r.textures", b"1 engine-cost.png\n");
    for (line, needle) in &cases {
        let args: Vec<&str> = line.split(' ').collect();
        refused(&s, &args, &[needle]);
    }
}

/// The cases of the third round: `..` after a folder that does not exist
/// (the writer makes it, then renames through it), and a link whose target
/// does so. Each once destroyed its input with exit 0.
#[test]
fn a_missing_folder_before_dot_dot_leads_no_output_onto_an_input() {
    let s = Scratch::new("guard-missing");
    s.write("s.png", &std::fs::read(fixture("redbrick-80x160.png")).unwrap());
    s.write("in.png", &std::fs::read(fixture("gradient-80x160.png")).unwrap());
    let r = root();
    for (from, to) in [("arena1.txt", "m.txt"), ("arena1.sym", "m.sym")] {
        s.write(to, &std::fs::read(r.join("maps").join(from)).unwrap());
    }
    s.write("t.textures", b"1 s.png\n2 in.png\n");
    let mm = "mapmake m.txt -s m.sym";
    let mut cases: Vec<(String, &str)> = vec![
        ("dither s.png -o ./sub/../s.png".into(), "is the input s.png"),
        (format!("{mm} -o a/../m.txt"), "is the input m.txt"),
        (
            format!("{mm} -o q.map --key-out b/../m.sym"),
            "is the input m.sym",
        ),
        (
            "disk t.textures --map m.txt -s m.sym -o x.d81 --slang z/../t.textures".into(),
            "is the input t.textures",
        ),
        (
            "dither s.png -o x.bitmap --png nope/../s.png".into(),
            "is the input s.png",
        ),
        (
            "dither s.png -o a/b/../../c/../s.png".into(),
            "is the input s.png",
        ),
    ];
    #[cfg(unix)]
    {
        std::os::unix::fs::symlink("nodir/../in.png", s.path("lnk.bitmap")).unwrap();
        cases.push(("dither in.png -o lnk.bitmap".into(), "is the input in.png"));
    }
    for (line, needle) in &cases {
        let args: Vec<&str> = line.split(' ').collect();
        refused(&s, &args, &[needle]);
        for d in ["sub", "a", "b", "z", "nope", "nodir", "c"] {
            assert!(!s.path(d).exists(), "{line} made the folder {d}");
        }
    }
}

/// The pictures a texture list names are inputs of every command that
/// reads the list, `mapmake --textures` and `dither --options-from`
/// included, and so are the pipeline's `.bitmap`s (`--built`): the tester
/// of the third round replaced one with the map from above.
#[test]
fn a_listed_picture_is_an_input_of_mapmake_and_dither() {
    let s = Scratch::new("guard-listed");
    s.write("pic.png", &std::fs::read(fixture("redbrick-80x160.png")).unwrap());
    s.write("t6.png", &std::fs::read(fixture("gradient-80x160.png")).unwrap());
    let r = root();
    for (from, to) in [("arena1.txt", "m.txt"), ("arena1.sym", "m.sym")] {
        s.write(to, &std::fs::read(r.join("maps").join(from)).unwrap());
    }
    s.write("l.textures", b"1 pic.png\n6 t6.png\n");
    std::fs::create_dir_all(s.path("built")).unwrap();
    s.write("built/pic.bitmap", &[0u8; 6402]);
    let mm = "mapmake m.txt -s m.sym --textures l.textures";
    let mut cases: Vec<(String, &str)> = vec![
        (format!("{mm} -o a.map --png pic.png"), "pic.png"),
        (format!("{mm} -o pic.png"), "pic.png"),
        (format!("{mm} -o a.map --key-out pic.png"), "pic.png"),
        (
            format!("{mm} --built built -o a.map --png built/pic.bitmap"),
            "pic.bitmap",
        ),
    ];
    #[cfg(unix)]
    {
        std::os::unix::fs::symlink("pic.png", s.path("p.map")).unwrap();
        std::os::unix::fs::symlink("pic.png", s.path("of.bitmap")).unwrap();
        cases.push((format!("{mm} -o p.map"), "pic.png"));
        cases.push((
            "dither t6.png --options-from l.textures -o of.bitmap".into(),
            "pic.png",
        ));
    }
    for (line, needle) in &cases {
        let args: Vec<&str> = line.split(' ').collect();
        refused(&s, &args, &[needle]);
    }
}

/// `-o -` when standard output is an input (`>> in.png`, `1<>in.png`): the
/// file behind it is compared by its inode, and refused.
#[cfg(unix)]
#[test]
fn standard_output_on_an_input_is_refused() {
    let s = Scratch::new("guard-stdout");
    s.write("r.png", &std::fs::read(fixture("redbrick-80x160.png")).unwrap());
    let before = s.read("r.png");
    let append = std::fs::OpenOptions::new()
        .append(true)
        .open(s.path("r.png"))
        .unwrap();
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_crazy-tools"))
        .args(["dither", "r.png", "-o", "-"])
        .current_dir(s.path(""))
        .stdout(append)
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("output - is the input r.png"), "{err}");
    assert_eq!(s.read("r.png"), before);
    // Another file on standard output is fine.
    let other = std::fs::File::create(s.path("x.bitmap")).unwrap();
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_crazy-tools"))
        .args(["dither", "r.png", "-o", "-"])
        .current_dir(s.path(""))
        .stdout(other)
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    assert_eq!(s.read("x.bitmap").len(), 6402);
}
