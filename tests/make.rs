//! The demo pipeline under make, on a copy of the demo (no `src/`) in a
//! scratch folder, with the binary cargo built for the tests (`BIN=...`, so
//! nothing is built, as with an installed one): everything, the site
//! with the binary's own engine included; a second make does nothing;
//! touching one picture remakes that texture and what shows every texture
//! (the frames, the walk, the map from above, the sheet, the disk, the
//! site) and not the map; `make -j2` writes the same bytes as `make`; a
//! picture saved beside the list with its line and another line changed
//! plan those two textures alone. The README's block likewise, and edited
//! as the editor saves: a new picture, a changed line, a changed default
//! line each remake only the textures whose options they change (the
//! others' bytes and times kept), then the map, walk and page.

use crate::util::{Scratch, gnu_make, make_ok, readme_makefile, root, walk};
use std::path::Path;
use std::process::Command;

fn copy_demo(to: &Path) {
    for dir in ["assets", "maps"] {
        let from = root().join(dir);
        std::fs::create_dir_all(to.join(dir)).unwrap();
        for e in std::fs::read_dir(&from).unwrap() {
            let p = e.unwrap().path();
            // The files only: of the subfolder assets/photos (the
            // report's photo corpus) the demo needs three files, below.
            if p.is_file() {
                std::fs::copy(&p, to.join(dir).join(p.file_name().unwrap())).unwrap();
            }
        }
    }
    // Of the photo corpus, what the fine-pattern sheet reads.
    std::fs::create_dir_all(to.join("assets/photos")).unwrap();
    for f in ["fine.textures", "brick.png", "gravel.png"] {
        std::fs::copy(
            root().join("assets/photos").join(f),
            to.join("assets/photos").join(f),
        )
        .unwrap();
    }
    std::fs::copy(root().join("Makefile"), to.join("Makefile")).unwrap();
}

fn make(dir: &Path, args: &[&str]) -> std::process::Output {
    Command::new("make")
        .arg(format!("BIN={}", env!("CARGO_BIN_EXE_crazy-tools")))
        .args(args)
        .current_dir(dir)
        .output()
        .expect("run make")
}

fn outputs(dir: &Path) -> Vec<(String, Vec<u8>)> {
    let mut v: Vec<(String, Vec<u8>)> = walk(&dir.join("out"))
        .into_iter()
        .map(|p| {
            let name = p.strip_prefix(dir).unwrap().display().to_string();
            (name, std::fs::read(&p).unwrap())
        })
        .collect();
    v.sort();
    v
}

#[test]
fn make_is_incremental_and_parallel_make_writes_the_same_bytes() {
    if !gnu_make() {
        return;
    }
    let s = Scratch::new("make");
    let (a, b) = (s.path("a"), s.path("b"));
    copy_demo(&a);
    copy_demo(&b);
    let first = make(&a, &[]);
    assert!(
        first.status.success(),
        "make: {}",
        String::from_utf8_lossy(&first.stderr)
    );
    // With BIN given, nothing is built and nothing is said about src/.
    let stderr = String::from_utf8_lossy(&first.stderr);
    assert!(!stderr.contains("src") && !stderr.contains("cargo"), "{stderr}");
    // Everything is there, the site with the engine the binary holds.
    for f in [
        "out/arena1.map",
        "out/arena1.key",
        "out/preview/start.png",
        "out/walk.gif",
        "out/arena1-map.png",
        "out/sheet.png",
        "out/sheet-fine.png",
        "out/arena1.d81",
        "out/site/index.html",
        "out/site/crazy.js",
        "out/site/world/world.txt",
        "out/site/world/arena1.map",
    ] {
        assert!(a.join(f).is_file(), "make did not write {f}");
    }
    assert!(
        std::fs::read(a.join("out/site/crazy.wasm")).unwrap()
            == std::fs::read(root().join("src/cli/crazy.wasm")).unwrap(),
        "out/site/crazy.wasm is not the engine the binary holds"
    );
    // A second make has nothing to do.
    assert!(
        make(&a, &["-q"]).status.success(),
        "make is not up to date after a build"
    );
    // Touch one picture (a second ahead, so its time is surely newer): what
    // make would do now is that texture, the three frames, the walk, the map
    // picture (wall colours are texture averages), both sheets (wood is
    // among the fine patterns too), the disk and the site; not the map.
    let later = std::time::SystemTime::now() + std::time::Duration::from_secs(5);
    std::fs::File::options()
        .write(true)
        .open(a.join("assets/wood.png"))
        .unwrap()
        .set_modified(later)
        .unwrap();
    let plan = String::from_utf8(make(&a, &["-n"]).stdout).unwrap();
    let lines: Vec<&str> = plan
        .lines()
        .filter(|l| l.contains(env!("CARGO_BIN_EXE_crazy-tools")))
        .collect();
    let dithers: Vec<&&str> = lines.iter().filter(|l| l.contains(" dither ")).collect();
    assert_eq!(dithers.len(), 1, "{plan}");
    assert!(dithers[0].contains("assets/wood.png"), "{plan}");
    assert_eq!(
        lines.iter().filter(|l| l.contains(" preview ")).count(),
        3,
        "{plan}"
    );
    let mapmakes: Vec<&&str> = lines.iter().filter(|l| l.contains(" mapmake ")).collect();
    assert!(
        mapmakes.len() == 1
            && plan.contains("--png out/arena1-map.png")
            && !plan.contains("-o out/arena1.map"),
        "{plan}"
    );
    for (cmd, n) in [(" walk ", 1), (" sheet ", 2), (" disk ", 1), (" site ", 1)] {
        assert_eq!(
            lines.iter().filter(|l| l.contains(cmd)).count(),
            n,
            "{cmd}\n{plan}"
        );
    }
    // make -j2 from scratch: the same files, the same bytes.
    let par = make(&b, &["-j2"]);
    assert!(
        par.status.success(),
        "make -j2: {}",
        String::from_utf8_lossy(&par.stderr)
    );
    // The disk holds the map, the key, the 40 textures and the viewer.
    let disk = crazy_tools::c64::disk_image::read(&std::fs::read(b.join("out/arena1.d81")).unwrap()).unwrap();
    assert_eq!(disk.files.len(), 2 + 40 + 1);
    assert_eq!(disk.free, 3160 - 17 - 2 - 40 * 26 - 56);
    let (oa, ob) = (outputs(&a), outputs(&b));
    assert!(oa.len() >= 40 + 2 + 6 + 3, "{} outputs", oa.len());
    assert_eq!(
        oa.iter().map(|o| &o.0).collect::<Vec<_>>(),
        ob.iter().map(|o| &o.0).collect::<Vec<_>>()
    );
    for (x, y) in oa.iter().zip(&ob) {
        assert!(x.1 == y.1, "{} differs between make and make -j2", x.0);
    }
    // In b, a picture saved beside the list with its line at the end and
    // another line's options changed, as the editor saves them: make -n
    // (which makes the options files first, as make makes any makefile it
    // includes, and so plans from them) dithers those two pictures, no
    // other of the 41.
    std::fs::copy(b.join("assets/wood.png"), b.join("maps/extra.png")).unwrap();
    let list = b.join("maps/arena1.textures");
    after(&b.join("out/textures/options.mk"));
    let old = std::fs::read_to_string(&list).unwrap();
    let changed = old.replace("17 ../assets/frowny.png", "17 ../assets/frowny.png -a atkinson");
    assert_ne!(changed, old);
    let new = crazy_tools::site::edit::add_texture_line(&list, &changed, 91, "extra.png", "").unwrap();
    crazy_tools::io::write(&list, crazy_tools::site::edit::merge_lines(&old, &new).as_bytes()).unwrap();
    let plan = String::from_utf8(make(&b, &["-n"]).stdout).unwrap();
    let dithers: Vec<&str> = plan
        .lines()
        .filter(|l| l.contains(" dither ") && !l.contains("--stamp"))
        .collect();
    assert!(
        dithers.len() == 2
            && dithers[0].contains(" assets/frowny.png ")
            && dithers[1].contains(" maps/extra.png "),
        "{plan}"
    );
    assert_eq!(
        std::fs::read(b.join("out/textures/frowny.options")).unwrap(),
        b"-a atkinson\n"
    );
}

/// The README's Makefile block, as written, pasted into an empty folder:
/// it defines everything it uses, and it runs on a world of its own (two
/// pictures, a 16x16 map, its table, texture list and walk) with
/// `crazy-tools` on PATH; a second make has nothing to do.
#[test]
fn the_readmes_makefile_block_runs_in_an_empty_folder() {
    if !gnu_make() {
        return;
    }
    let block = &readme_makefile();
    // Every variable the block uses, it sets (or make does: $@, $<, $*).
    for used in block.split("$(").skip(1) {
        let name = used.split([')', ' ', ':']).next().unwrap();
        let builtin =
            ["patsubst", "wildcard", "notdir"].contains(&name) || name.starts_with(['@', '<', '*', '^']);
        let set = block.lines().any(|l| {
            l.strip_prefix(name).is_some_and(|rest| {
                rest.trim_start().starts_with(":=") || rest.trim_start().starts_with("?=")
            })
        });
        assert!(
            builtin || set,
            "the README's Makefile uses $({name}) and does not set it"
        );
    }

    // An empty folder outside the repository, the installed binary alone
    // on PATH.
    let s = Scratch::outside("readme-recipe");
    std::fs::write(s.path("Makefile"), block).unwrap();
    for (name, colour) in [("a.png", [200u8, 40, 40]), ("b.png", [40, 40, 200])] {
        let img = image::RgbImage::from_fn(80, 160, |x, y| {
            image::Rgb(if (x / 8 + y / 16) % 2 == 0 {
                colour
            } else {
                [230, 230, 230]
            })
        });
        std::fs::create_dir_all(s.path("assets")).unwrap();
        img.save(s.path("assets").join(name)).unwrap();
    }
    // A 16x16 room bordered by texture 1, with texture 2 on one pillar.
    let mut map = String::new();
    for y in 0..16 {
        let row: String = (0..16)
            .map(|x| match (x, y) {
                (0 | 15, _) | (_, 0 | 15) => '1',
                (4, 4) => '2',
                _ => ' ',
            })
            .collect();
        map.push_str(&row);
        map.push('\n');
    }
    std::fs::create_dir_all(s.path("maps")).unwrap();
    std::fs::write(s.path("maps/world.txt"), map).unwrap();
    std::fs::write(s.path("maps/world.sym"), "1 1 1 1\n2 2 2 2\n").unwrap();
    std::fs::write(s.path("maps/world.walk"), "F8 L16 F8\n").unwrap();
    std::fs::write(
        s.path("maps/world.textures"),
        "# the room\ndefault -a atkinson\n1 ../assets/a.png\n2 ../assets/b.png -a nearest\n",
    )
    .unwrap();
    let path = s.installed_path();
    make_ok(&s.dir, &path, &[]);
    for f in ["out/textures/a.bitmap", "out/textures/b.bitmap"] {
        assert_eq!(std::fs::read(s.path(f)).unwrap().len(), 6402, "{f}");
    }
    // The 16x16 room in the seed's 64x64 array.
    assert_eq!(std::fs::read(s.path("out/world.map")).unwrap().len(), 2 + 64 * 64);
    assert_eq!(std::fs::read(s.path("out/world.key")).unwrap().len(), 258);
    let mut dec = gif::DecodeOptions::new()
        .read_info(std::fs::File::open(s.path("out/walk.gif")).unwrap())
        .unwrap();
    // The screen and the map beside it (16 squares of 12 pixels).
    assert_eq!((dec.width(), dec.height()), (320 + 16 * 12, 200));
    let mut frames = 0;
    while dec.read_next_frame().unwrap().is_some() {
        frames += 1;
    }
    assert_eq!(frames, 8 + 16 + 8);
    // The page, with the engine the installed binary carries.
    for f in ["index.html", "crazy.js", "crazy.wasm", "world/world.txt"] {
        assert!(s.path("out/site").join(f).exists(), "out/site/{f}");
    }
    let again = Command::new("make")
        .arg("-q")
        .env("PATH", &path)
        .current_dir(&s.dir)
        .status()
        .unwrap();
    assert!(again.success(), "make is not up to date after a build");
    let make_j2 = || make_ok(&s.dir, &path, &["-j2"]);
    assert!(
        make_j2().contains("Nothing to be done"),
        "a second make does something"
    );
    edits_remake_only_the_textures_they_change(&s.dir, make_j2);
}

/// A file's bytes and time.
fn state(p: &Path) -> (Vec<u8>, std::time::SystemTime) {
    (
        std::fs::read(p).unwrap(),
        std::fs::metadata(p).unwrap().modified().unwrap(),
    )
}

/// Waits until a file written now has a later time than `p`'s, so that an
/// edit is newer than what make wrote last on a file system with coarse
/// times (a wait on the clock, not a measure of speed).
fn after(p: &Path) {
    let was = std::fs::metadata(p).unwrap().modified().unwrap();
    let probe = p.with_extension("probe");
    loop {
        std::fs::write(&probe, b"").unwrap();
        let now = std::fs::metadata(&probe).unwrap().modified().unwrap();
        std::fs::remove_file(&probe).unwrap();
        if now > was {
            return;
        }
        std::thread::sleep(std::time::Duration::from_millis(10));
    }
}

/// The list of the README's world saved as the editor saves it: the new
/// text laid over the file a line at a time (`site::edit::merge_lines`),
/// written atomically.
fn save_list(dir: &Path, new: &str) {
    let list = dir.join("maps/world.textures");
    after(&dir.join("out/textures/options.mk"));
    let old = std::fs::read_to_string(&list).unwrap();
    crazy_tools::io::write(&list, crazy_tools::site::edit::merge_lines(&old, new).as_bytes()).unwrap();
}

/// The README's world, built: a picture saved beside the list with one new
/// line (what the editor's Save writes), then one picture's line changed,
/// then the default line changed. Each time make (-j2) remakes the
/// textures whose options changed or are new and what reads the list (the
/// map, the walk, the page), and not the other textures: their bytes and
/// times are as they were. A make after each has nothing to do.
fn edits_remake_only_the_textures_they_change(dir: &Path, make: impl Fn() -> String) {
    let bitmap = |n: &str| dir.join(format!("out/textures/{n}.bitmap"));
    let dithered = |plan: &str| -> Vec<String> {
        let mut v: Vec<String> = plan
            .lines()
            .filter(|l| l.contains("crazy-tools dither ") && !l.contains("--stamp"))
            .map(|l| {
                let input = l.split_whitespace().nth(4).unwrap_or("");
                Path::new(input)
                    .file_stem()
                    .unwrap()
                    .to_string_lossy()
                    .into_owned()
            })
            .collect();
        v.sort();
        v
    };
    let rest = |plan: &str| {
        for cmd in ["crazy-tools mapmake ", "crazy-tools walk ", "crazy-tools site "] {
            assert_eq!(
                plan.lines().filter(|l| l.contains(cmd)).count(),
                1,
                "{cmd}\n{plan}"
            );
        }
        assert_eq!(
            plan.lines().filter(|l| l.contains("--stamp")).count(),
            1,
            "{plan}"
        );
    };
    let list = |dir: &Path| std::fs::read_to_string(dir.join("maps/world.textures")).unwrap();

    // 1. A picture dropped and saved: beside the list, and one line at the
    // list's end (site::edit::add_texture_line), no options of its own.
    let (a, b) = (state(&bitmap("a")), state(&bitmap("b")));
    let picture = image::RgbImage::from_fn(80, 160, |x, _| image::Rgb([(x * 3) as u8, 120, 60]));
    picture.save(dir.join("maps/c.png")).unwrap();
    let path = dir.join("maps/world.textures");
    let with_c = crazy_tools::site::edit::add_texture_line(&path, &list(dir), 3, "c.png", "").unwrap();
    assert!(with_c.ends_with("\n3 c.png\n"), "{with_c}");
    save_list(dir, &with_c);
    let plan = make();
    assert_eq!(dithered(&plan), ["c"], "{plan}");
    rest(&plan);
    assert!(
        state(&bitmap("a")) == a && state(&bitmap("b")) == b,
        "an old texture was written\n{plan}"
    );
    assert_eq!(std::fs::read(bitmap("c")).unwrap().len(), 6402);
    assert_eq!(
        std::fs::read(dir.join("out/textures/c.options")).unwrap(),
        b"-a atkinson\n",
        "the default line's"
    );
    assert!(
        make().contains("Nothing to be done"),
        "a second make does something"
    );

    // 2. One picture's line changed: that texture only.
    let c = state(&bitmap("c"));
    save_list(dir, &list(dir).replace("b.png -a nearest", "b.png -a bayer4"));
    let plan = make();
    assert_eq!(dithered(&plan), ["b"], "{plan}");
    rest(&plan);
    assert!(state(&bitmap("a")) == a && state(&bitmap("c")) == c, "{plan}");
    assert!(state(&bitmap("b")) != b);
    assert!(make().contains("Nothing to be done"));

    // 3. The default line changed: the textures that take it (a and c),
    // not b, which has options of its own.
    let b = state(&bitmap("b"));
    save_list(
        dir,
        &list(dir).replace("default -a atkinson", "default -a stucki"),
    );
    let plan = make();
    assert_eq!(dithered(&plan), ["a", "c"], "{plan}");
    rest(&plan);
    assert!(state(&bitmap("b")) == b, "{plan}");
    assert!(make().contains("Nothing to be done"));
}

/// The README's Makefile on a world `edit --new` just started (its three
/// files, no picture yet): make builds its map and page, the stamps step
/// with no pictures doing nothing, and a second make nothing either.
#[test]
fn the_readmes_makefile_builds_a_new_world_before_any_picture() {
    if !gnu_make() {
        return;
    }
    let s = Scratch::outside("readme-new-world");
    std::fs::write(s.path("Makefile"), readme_makefile()).unwrap();
    let size = crazy_tools::map::MapSize { w: 16, h: 16 };
    let [map, sym, list] = crazy_tools::site::edit::starter(size);
    for (f, t) in [
        ("maps/world.txt", map),
        ("maps/world.sym", sym),
        ("maps/world.textures", list),
    ] {
        s.write(f, t.as_bytes());
    }
    let path = s.installed_path();
    make_ok(&s.dir, &path, &["out/world.map", "out/site/index.html"]);
    assert!(s.path("out/site/index.html").is_file());
    // A second make has nothing to do (-q exits 0).
    make_ok(&s.dir, &path, &["-q", "out/world.map", "out/site/index.html"]);
}
