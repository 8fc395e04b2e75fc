//! The README as a newcomer reads it: at most 400 lines, the quick start
//! in its first 100, and the quick start's commands run as written.

use crate::util::{Scratch, root};
use std::process::Command;

fn readme() -> String {
    std::fs::read_to_string(root().join("README.md")).unwrap()
}

#[test]
fn the_readme_is_short_and_starts_with_the_quick_start() {
    let text = readme();
    let lines = text.lines().count();
    assert!(lines <= 400, "README.md is {lines} lines");
    let quick = text
        .lines()
        .position(|l| l.starts_with("## Quick start"))
        .expect("a Quick start section");
    assert!(quick < 100, "the quick start begins on line {}", quick + 1);
    // Every page it links to is there.
    for link in text.split("](").skip(1) {
        let target = link.split([')', '#']).next().unwrap();
        if !target.starts_with("http") {
            assert!(
                root().join(target).exists(),
                "README links to {target}, which is missing"
            );
        }
    }
}

/// The quick start's shell block, run with bash in a scratch folder that
/// holds a `photo.jpg`, with `crazy-tools` on PATH: every command succeeds
/// and leaves the files the README says.
#[test]
fn the_quick_start_runs_as_written() {
    let text = readme();
    let section = &text[text.find("## Quick start").unwrap()..];
    let start = section.find("```sh\n").unwrap() + "```sh\n".len();
    let script = &section[start..start + section[start..].find("```").unwrap()];
    // An empty folder outside the repository, the installed binary alone
    // on PATH.
    let s = Scratch::outside("readme-quick-start");
    // A picture of one's own: the smiley, as a JPEG.
    let img = image::open(crate::util::fixture("smiley-80x160.png"))
        .unwrap()
        .to_rgb8();
    s.write("photo.jpg", &crate::util::jpeg_bytes(&img));
    std::fs::write(s.path("quick-start.sh"), format!("set -eu\n{script}")).unwrap();
    let path = s.installed_path();
    let out = Command::new("bash")
        .arg("quick-start.sh")
        .env("PATH", path)
        .current_dir(&s.dir)
        .output()
        .expect("run bash");
    assert!(
        out.status.success(),
        "the quick start failed:\n{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(out.stderr.is_empty(), "{}", String::from_utf8_lossy(&out.stderr));
    assert_eq!(s.read("photo.bitmap").len(), 6402);
    assert_eq!(s.read("room.map").len(), 4098);
    assert_eq!(s.read("room.key").len(), 258);
    for f in ["photo-look.png", "frame.png"] {
        image::open(s.path(f)).unwrap();
    }
    assert!(s.read("walk.gif").starts_with(b"GIF89a"));
    let disk = crazy_tools::c64::disk_image::read(&s.read("room.d64")).unwrap();
    assert_eq!(disk.files.len(), 5);
    assert_eq!(
        crazy_tools::c64::disk_image::name_text(&disk.files[4].name),
        "frame"
    );
    assert_eq!(disk.files[4].data, s.read("frame.prg"));
    let slang = String::from_utf8(s.read("loadgfx.s")).unwrap();
    assert!(slang.contains("AddTexture(2)"));
    // One type for the device number in every routine (the seed's LoadTables
    // and LoadGfx have `byte`).
    let decls: Vec<&str> = slang.lines().filter(|l| l.contains("dev@$ba")).collect();
    assert!(
        decls.len() >= 2 && decls.iter().all(|l| l.trim() == "byte dev@$ba"),
        "{decls:?}"
    );
    // And Crazy, loading the disk with that Slang, reads the room as the
    // text has it (issue 37's model: tests/maprule.rs).
    let text = String::from_utf8(s.read("room.txt")).unwrap();
    let sym = String::from_utf8(s.read("room.sym")).unwrap();
    let read = crate::maprule::crazy_reads(&crate::maprule::run_init_map(&slang, &disk), 16, 16);
    assert_eq!(read, crate::maprule::text_squares(&text, &sym));
}
