//! Nothing lost: an output that is an input (by any name) or another output
//! is a usage error, exit 2, naming both, and no file is written or changed.

use crate::util::{Scratch, fixture, root};

/// Runs `args` in `s`, expects exit 2 naming `needles`, and checks that
/// every file in the folder kept its bytes and no file was added.
fn refused(s: &Scratch, args: &[&str], needles: &[&str]) {
    let before: Vec<(std::path::PathBuf, Vec<u8>)> = crate::util::walk(&s.dir)
        .into_iter()
        .map(|p| {
            let b = std::fs::read(&p).unwrap();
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
        assert_eq!(std::fs::read(&p).unwrap(), b, "{args:?} changed {}", p.display());
    }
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

    // dither: -o, -o DIR/<stem>.bitmap, --png, --decode's -o.
    refused(
        &s,
        &["dither", "r.png", "-o", "r.png"],
        &["output r.png is the input r.png"],
    );
    refused(
        &s,
        &["dither", "r.png", "-o", "sub/../r.png"],
        &["is the input r.png"],
    );
    #[cfg(unix)]
    refused(
        &s,
        &["dither", "link.png", "-o", "r.png"],
        &["is the input link.png"],
    );
    refused(
        &s,
        &["dither", "r.png", "-o", "x.bitmap", "--png", "r.png"],
        &["is the input r.png"],
    );
    refused(
        &s,
        &["dither", "r.png", "-o", "x.bitmap", "--png", "x.bitmap"],
        &["outputs x.bitmap and x.bitmap are the same file"],
    );
    refused(
        &s,
        &["dither", "r.png", "g.png", "-o", ".", "--png", "."],
        &["is the input"],
    );
    refused(
        &s,
        &["dither", "--decode", "r.bitmap", "-o", "r.bitmap"],
        &["is the input r.bitmap"],
    );
    // mapmake: -o, --key, the symbol table, --textures; decompile's -o and --symbols.
    refused(
        &s,
        &[
            "mapmake",
            "arena1.txt",
            "--symbols",
            "arena1.sym",
            "-o",
            "arena1.txt",
        ],
        &["is the input arena1.txt"],
    );
    refused(
        &s,
        &[
            "mapmake",
            "arena1.txt",
            "--symbols",
            "arena1.sym",
            "-o",
            "b.map",
            "--key",
            "arena1.sym",
        ],
        &["output arena1.sym is the input arena1.sym"],
    );
    refused(
        &s,
        &[
            "mapmake",
            "arena1.txt",
            "--symbols",
            "arena1.sym",
            "-o",
            "b.map",
            "--key",
            "b.map",
        ],
        &["are the same file"],
    );
    refused(
        &s,
        &[
            "mapmake",
            "arena1.txt",
            "--symbols",
            "arena1.sym",
            "--textures",
            "t.textures",
            "-o",
            "t.textures",
        ],
        &["is the input t.textures"],
    );
    refused(
        &s,
        &["mapmake", "--decompile", "a.map", "-o", "a.key"],
        &["is the input a.key"],
    );
    refused(
        &s,
        &[
            "mapmake",
            "--decompile",
            "a.map",
            "-o",
            "x.txt",
            "--symbols",
            "a.map",
        ],
        &["is the input a.map"],
    );
    // preview: -o, --koala, --prg, --dump-rays against the map, key, list and the files it names.
    let p = [
        "preview",
        "--map",
        "arena1.txt",
        "--symbols",
        "arena1.sym",
        "--textures",
        "t.textures",
    ];
    for (opt, target) in [
        ("-o", "arena1.txt"),
        ("--koala", "arena1.sym"),
        ("--prg", "t.textures"),
        ("--dump-rays", "g.png"),
    ] {
        let mut args = p.to_vec();
        args.extend([opt, target]);
        refused(&s, &args, &[&format!("is the input {target}")]);
    }
    let mut args = p.to_vec();
    args.extend(["--texture", "5=r.bitmap", "-o", "r.bitmap"]);
    refused(&s, &args, &["is the input r.bitmap"]);
    let mut args = p.to_vec();
    args.extend(["-o", "f.png", "--dump-rays", "f.png"]);
    refused(&s, &args, &["are the same file"]);
    // report: its folder's files against the list and its pictures.
    s.write("engine-cost.png", &std::fs::read(s.path("g.png")).unwrap());
    s.write("r.textures", b"1 engine-cost.png\n");
    refused(
        &s,
        &[
            "report",
            "--quick",
            "--textures",
            "r.textures",
            "--map",
            "arena1.txt",
            "--symbols",
            "arena1.sym",
            "-o",
            ".",
        ],
        &["output ./engine-cost.png is the input engine-cost.png"],
    );
}
