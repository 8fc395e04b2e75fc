//! `crazy-tools disk`: a D64 Crazy loads, read back by the project's own
//! reader (every file, byte for byte what mapmake and dither write) and by
//! cc1541's listing where it is installed; the Slang that loads it; every
//! error case with nothing written.

use crate::util::{Scratch, fixture};
use crazy_tools::c64::disk_image as d64;

/// A 16x16 world in the scratch folder: two pictures, a map, its table and
/// a texture list whose second line has options.
fn world(s: &Scratch) {
    std::fs::copy(fixture("smiley-80x160.png"), s.path("smiley.png")).unwrap();
    std::fs::copy(fixture("redbrick-80x160.png"), s.path("brick.png")).unwrap();
    let mut rows = vec!["W".repeat(16)];
    rows.extend((1..15).map(|y| {
        if y == 7 {
            format!("W{}P{}W", " ".repeat(6), " ".repeat(7))
        } else {
            format!("W{}W", " ".repeat(14))
        }
    }));
    rows.push("W".repeat(16));
    s.write("room.txt", (rows.join("\n") + "\n").as_bytes());
    s.write("room.sym", b"W 1 1 1\nP 2 2 2\n");
    s.write(
        "room.textures",
        b"# the room's textures\n1 brick.png\n2 smiley.png -a atkinson\n",
    );
}

/// `crazy-tools disk LIST` of the room's text map and table, with `extra`.
fn room_disk(s: &Scratch, list: &str, extra: &[&str]) -> crate::util::Run {
    let mut args = vec!["disk", list, "--map", "room.txt", "-s", "room.sym"];
    args.extend(extra);
    s.run(&args)
}

/// `full.textures`: 26 pictures, more than a D64 holds with the map.
fn full_list(s: &Scratch) {
    let mut list = String::new();
    for i in 0..26 {
        std::fs::copy(fixture("smiley-80x160.png"), s.path(&format!("p{i}.png"))).unwrap();
        list += &format!("{} p{i}.png -a nearest\n", i + 1);
    }
    s.write("full.textures", list.as_bytes());
}

/// cc1541's listing of a copy of `image` (with `flags`), checked to have
/// succeeded and to have left the copy as it was; `None`, said visibly,
/// where cc1541 is not installed.
fn cc1541_listing(s: &Scratch, image: &str, flags: &[&str]) -> Option<String> {
    if std::process::Command::new("cc1541").arg("-h").output().is_err() {
        eprintln!("SKIPPED: cc1541 is not installed (apt-get install cc1541)");
        return None;
    }
    // Without files to add cc1541 rewrites the image as it read it: it
    // lists a copy, which must come back unchanged. It tells the format by
    // the extension, in lowercase only.
    let copy = format!("copy-{}", image.to_ascii_lowercase());
    std::fs::copy(s.path(image), s.path(&copy)).unwrap();
    let out = std::process::Command::new("cc1541")
        .args(flags)
        .arg(&copy)
        .current_dir(&s.dir)
        .output()
        .unwrap();
    let listing = String::from_utf8_lossy(&out.stdout).into_owned();
    assert!(
        out.status.success(),
        "{listing}{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert_eq!(s.read(&copy), s.read(image), "cc1541 read {image} as written");
    Some(listing)
}

#[test]
fn a_disk_holds_what_mapmake_and_dither_write_under_the_seeds_names() {
    let s = Scratch::new("disk");
    world(&s);
    room_disk(&s, "room.textures", &["-o", "room.d64", "--slang", "room.s"]).ok();
    // What the other commands write for the same sources.
    s.run(&["mapmake", "room.txt", "-s", "room.sym", "-o", "m/room.map"])
        .ok();
    s.run(&[
        "dither",
        "--options-from",
        "room.textures",
        "brick.png",
        "smiley.png",
        "-o",
        "t/",
    ])
    .ok();
    let img = s.read("room.d64");
    assert_eq!(img.len(), 174_848);
    let disk = d64::read(&img).unwrap();
    let names: Vec<String> = disk.files.iter().map(|f| d64::name_text(&f.name)).collect();
    assert_eq!(names, ["room.map", "room.key", "brick.bitmap", "smiley.bitmap"]);
    assert!(disk.files.iter().all(|f| f.kind == d64::TYPE_PRG));
    let want = [
        s.read("m/room.map"),
        s.read("m/room.key"),
        s.read("t/brick.bitmap"),
        s.read("t/smiley.bitmap"),
    ];
    for (f, w) in disk.files.iter().zip(&want) {
        assert!(
            &f.data == w,
            "{} differs from what mapmake/dither write",
            d64::name_text(&f.name)
        );
    }
    assert_eq!(disk.free, 664 - 17 - 2 - 26 - 26);
    assert_eq!(d64::name_text(&disk.name), "room");
    // Names are PETSCII as a cross-assembler stores lowercase text.
    assert_eq!(disk.files[0].name, b"ROOM.MAP");
    // The Slang that loads it, numbers as in the list.
    let slang = String::from_utf8(s.read("room.s")).unwrap();
    for line in [
        "sub InitMap()",
        "  load \"room.map\",dev,$c000 ;map",
        "  load \"room.key\",dev,$5000 ;symbol-texture map",
        "sub LoadGfx()",
        "  CountTex(1)\n  load \"brick.bitmap\",dev,$8000\n  AddTexture(1)\n",
        "  CountTex(2)\n  load \"smiley.bitmap\",dev,$8000\n  AddTexture(2)\n",
        "endsub",
    ] {
        assert!(slang.contains(line), "the Slang lacks {line:?}:\n{slang}");
    }
    // From the built .bitmaps and a compiled .map, with a PRG added: the same
    // textures, and the added file last under its stem.
    s.write("viewer.prg", &[0x01, 0x08, 0x0b, 0x08, 0x0a, 0x00, 0x9e]);
    s.run(&[
        "disk",
        "room.textures",
        "--map",
        "m/room.map",
        "-k",
        "m/room.key",
        "--built",
        "t",
        "--add",
        "viewer.prg",
        "-o",
        "b.d64",
        "--name",
        "my world",
        "--id",
        "w1",
    ])
    .ok();
    let b = d64::read(&s.read("b.d64")).unwrap();
    assert_eq!(b.files.len(), 5);
    assert_eq!(d64::name_text(&b.files[4].name), "viewer");
    assert_eq!(b.files[4].data, s.read("viewer.prg"));
    for (x, y) in disk.files.iter().zip(&b.files[..4]) {
        assert_eq!(x.data, y.data);
    }
    assert_eq!((d64::name_text(&b.name).as_str(), b.id), ("my world", *b"w1"));
    // The same bytes again: deterministic.
    room_disk(&s, "room.textures", &["-o", "again.d64", "-j", "1"]).ok();
    assert_eq!(s.read("again.d64"), img);
}

/// cc1541 (Debian's package) lists the disk as the project's reader reads
/// it: the names, the blocks of each, the blocks free.
#[test]
fn cc1541_lists_the_disk() {
    let s = Scratch::new("disk-cc1541");
    world(&s);
    room_disk(&s, "room.textures", &["-o", "room.d64"]).ok();
    // -V: touch nothing unless the image is valid CBM DOS.
    let Some(listing) = cc1541_listing(&s, "room.d64", &["-V"]) else {
        return;
    };
    for line in [
        "\"room.map\"",
        "\"room.key\"",
        "\"brick.bitmap\"",
        "\"smiley.bitmap\"",
        "593 blocks free",
    ] {
        assert!(
            listing.contains(line),
            "cc1541's listing lacks {line}:\n{listing}"
        );
    }
    assert!(listing.contains("26   \"brick.bitmap\""), "{listing}");
}

#[test]
fn bad_disks_are_one_line_and_write_nothing() {
    let s = Scratch::new("disk-errors");
    world(&s);
    let disk = |list: &str, extra: &[&str]| {
        let mut v = vec!["-o", "x.d64", "--slang", "x.s"];
        v.extend(extra);
        room_disk(&s, list, &v)
    };
    // A name over 16 characters: the list line.
    std::fs::copy(fixture("smiley-80x160.png"), s.path("averyveryverylong.png")).unwrap();
    s.write("long.textures", b"1 brick.png\n2 averyveryverylong.png\n");
    disk("long.textures", &[]).fails(
        1,
        &[
            "long.textures:2:1",
            "averyveryverylong.bitmap",
            "24 characters",
            "16",
        ],
    );
    // Two files with one name: both lines.
    std::fs::create_dir_all(s.path("other")).unwrap();
    std::fs::copy(fixture("smiley-80x160.png"), s.path("other/brick.png")).unwrap();
    s.write("dup.textures", b"1 brick.png\n2 other/brick.png\n");
    disk("dup.textures", &[]).fails(
        1,
        &[
            "dup.textures:2:1",
            "second file named brick.bitmap",
            "dup.textures:1",
        ],
    );
    // A picture that is not there.
    s.write("missing.textures", b"1 brick.png\n2 gone.png\n");
    disk("missing.textures", &[]).fails(1, &["gone.png", "no such file"]);
    // More than 664 blocks: 26 textures of 26 blocks and the map.
    full_list(&s);
    disk("full.textures", &[]).fails(
        1,
        &["need 695 blocks", "more than the 664", "a .d81 (1581) holds 3160"],
    );
    // An image whose extension names no format: a usage error.
    s.run(&[
        "disk",
        "room.textures",
        "--map",
        "room.txt",
        "-s",
        "room.sym",
        "-o",
        "x.img",
    ])
    .fails(2, &["x.img", ".d64", ".d81"]);
    // A text --map without --symbols: what to add.
    s.run(&["disk", "room.textures", "--map", "room.txt", "-o", "x.d64"])
        .fails(1, &["room.txt", "is a text map", "--symbols FILE"]);
    // An --add file too short to be a PRG.
    s.write("one.prg", b"\x01");
    disk("room.textures", &["--add", "one.prg"]).fails(1, &["one.prg", "byte 1", "not a PRG"]);
    assert!(
        !s.path("x.d64").exists() && !s.path("x.s").exists() && !s.path("x.img").exists(),
        "{}",
        s.listing()
    );
}

/// `preview --viewer`: the program runs in a 6502 (the `mos6502` crate)
/// over 64 KiB of RAM from `SYS 2061` until its first call into ROM; then
/// the VIC's registers, its screen and colour RAM and the 8,000 bitmap bytes
/// where the VIC reads them show exactly the frame `--prg` writes, in the
/// colours `--colors` names.
#[test]
fn the_viewer_shows_the_frame_preview_writes() {
    use mos6502::cpu::CPU;
    use mos6502::instruction::Nmos6502;
    use mos6502::memory::{Bus, Memory};
    let s = Scratch::new("disk-viewer");
    world(&s);
    s.run(&[
        "preview",
        "--map",
        "room.txt",
        "-s",
        "room.sym",
        "--textures",
        "room.textures",
        "--pos",
        "8.5,3.5",
        "--theta",
        "16",
        "--prg",
        "frame.prg",
        "--viewer",
        "view.prg",
        "--colors",
        "black,white,brown,yellow",
        "--max-steps",
        "16",
    ])
    .ok();
    let prg = s.read("view.prg");
    assert_eq!(&prg[..2], &[0x01, 0x08], "loads at $0801");
    let mut cpu = CPU::new(Memory::new(), Nmos6502);
    cpu.memory.set_bytes(0x0801, &prg[2..]);
    // BASIC's SYS: a JSR from the interpreter; the RTS returns there.
    cpu.registers.program_counter = 0x080d;
    let mut steps = 0;
    while cpu.registers.program_counter < 0xa000 {
        assert!(
            cpu.single_step(),
            "a bad instruction at ${:04x}",
            cpu.registers.program_counter
        );
        steps += 1;
        assert!(steps < 100_000, "no call into ROM after {steps} instructions");
    }
    assert_eq!(
        cpu.registers.program_counter, 0xffe4,
        "the first call into ROM is GETIN"
    );
    let mut m = cpu.memory;
    assert_eq!(m.get_byte(0xdd00) & 3, 3, "VIC bank 0");
    let d018 = m.get_byte(0xd018);
    assert_eq!(m.get_byte(0xd011), 0x3b, "bitmap mode, display on, 25 rows");
    assert_eq!(m.get_byte(0xd016) & 0x18, 0x18, "multicolor, 40 columns");
    let bitmap_at = (d018 as u16 & 0x08) * 0x400;
    let screen_at = (d018 as u16 >> 4) * 0x400;
    let frame = s.read("frame.prg");
    let bitmap: Vec<u8> = (0..8000).map(|i| m.get_byte(bitmap_at + i)).collect();
    assert!(bitmap == frame[2..], "the bitmap the VIC reads is --prg's");
    // black, white, brown, yellow: 0, 1, 9, 7.
    assert_eq!(m.get_byte(0xd021) & 15, 0);
    assert!(
        (0..1000).all(|i| m.get_byte(screen_at + i) == 0x19),
        "screen RAM: 01 white, 10 brown"
    );
    assert!(
        (0..1000).all(|i| m.get_byte(0xd800 + i) & 15 == 7),
        "colour RAM: 11 yellow"
    );
}

/// What a D64 cannot hold, a D81 does: 26 textures, read back by the
/// project's reader and listed by cc1541 where it is installed.
#[test]
fn a_d81_holds_what_a_d64_cannot() {
    let s = Scratch::new("disk-d81");
    world(&s);
    full_list(&s);
    room_disk(&s, "full.textures", &["-o", "full.D81"]).ok();
    let disk = d64::read(&s.read("full.D81")).unwrap();
    assert_eq!(disk.format, d64::Format::D81);
    assert_eq!(disk.files.len(), 28);
    // The map in the seed's 64x64 array (17 blocks), the key (2).
    assert_eq!(disk.free, 3160 - 17 - 2 - 26 * 26);
    assert_eq!(d64::name_text(&disk.files[27].name), "p25.bitmap");
    // cc1541 4.0 validates (-V) only 1541 disks: a plain listing.
    let Some(listing) = cc1541_listing(&s, "full.D81", &[]) else {
        return;
    };
    for line in ["\"room.map\"", "26   \"p25.bitmap\"", "2465 blocks free"] {
        assert!(
            listing.contains(line),
            "cc1541's listing lacks {line}:\n{listing}"
        );
    }
}
