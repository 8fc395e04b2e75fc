//! Issue 37: the map Crazy reads is the map the tools draw, at every size.
//!
//! [`crazy_reads`] is a model of the C64 side: it runs the generated
//! `InitMap` (its `load` lines and its copy under the I/O area) on 64 K of
//! memory that holds the seed's row tables (`tables5100-5fff` at
//! `$5e00`/`$5e80`: row y of the 64x64 array at `$c000 + 64·y`, §4.3),
//! taking each file from the disk image, and then reads every square as the
//! ray caster does (§4.3: `lda mapylo,x / sta zp / lda mapyhi,x / sta zp+1 /
//! lda (zp),y`).

use crate::util::Scratch;
use crazy_tools::c64::disk_image;

/// Memory: `None` where nothing was loaded.
type Memory = Vec<Option<u8>>;

/// The seed's row tables for the 64x64 array (§4.3, §5.2); rows 64..127
/// are unknown: a map that needs them must bring its own table.
fn seed_memory() -> Memory {
    let mut mem: Memory = vec![None; 0x10000];
    for y in 0..64usize {
        let a = 0xc000 + 64 * y;
        mem[0x5e00 + y] = Some(a as u8);
        mem[0x5e80 + y] = Some((a >> 8) as u8);
    }
    mem
}

/// The hex number after the last `$` of `s`, up to a non-hex character.
fn hex_after_dollar(s: &str) -> usize {
    let t = &s[s.rfind('$').expect("a $address") + 1..];
    let digits: String = t.chars().take_while(char::is_ascii_hexdigit).collect();
    usize::from_str_radix(&digits, 16).unwrap()
}

/// Runs `InitMap` from `slang` with the files of `disk`: every `load
/// "NAME",dev,$ADDR` puts the file's bytes (after its load address) at
/// ADDR, and must not write `$d000-$dfff` (with I/O banked in, as the
/// KERNAL loads, those writes go to the chips); the `sei`..`cli` block
/// copies `ldy #N ;pages` pages from `:from`'s address to `:to`'s with `$01
/// = $34`. Returns the memory Crazy's ray caster then reads, with RAM at
/// `$d000-$ffff` when the map reaches there.
pub fn run_init_map(slang: &str, disk: &disk_image::Disk) -> Memory {
    let mut mem = seed_memory();
    let body: Vec<&str> = slang
        .lines()
        .skip_while(|l| l.trim() != "sub InitMap()")
        .take_while(|l| l.trim() != "endsub")
        .collect();
    assert!(!body.is_empty(), "no InitMap in\n{slang}");
    let mut i = 0;
    while i < body.len() {
        let line = body[i].split(';').next().unwrap().trim();
        if let Some(rest) = line.strip_prefix("load \"") {
            let name = &rest[..rest.find('"').unwrap()];
            let addr = hex_after_dollar(line);
            let file = disk
                .files
                .iter()
                .find(|f| disk_image::name_text(&f.name) == name)
                .unwrap_or_else(|| panic!("InitMap loads {name}, which the disk lacks"));
            let data = &file.data[2..];
            assert!(addr + data.len() <= 0x10000, "{name} runs past $ffff");
            let (lo, hi) = (addr, addr + data.len());
            assert!(
                hi <= 0xd000 || lo >= 0xe000,
                "{name} loads to ${lo:04x}-${:04x}, into the I/O area",
                hi - 1
            );
            for (k, &b) in data.iter().enumerate() {
                mem[addr + k] = Some(b);
            }
        } else if line == "sei" {
            let block: Vec<&str> = body[i..]
                .iter()
                .map(|l| l.split(';').next().unwrap().trim())
                .take_while(|l| *l != "cli")
                .collect();
            assert!(
                block.contains(&"lda #$34"),
                "the copy switches I/O out: {block:?}"
            );
            let find = |p: &str| {
                let l = block
                    .iter()
                    .find(|l| l.starts_with(p))
                    .unwrap_or_else(|| panic!("no '{p}' in {block:?}"));
                hex_after_dollar(l)
            };
            let (from, to) = (find(":from lda"), find(":to sta"));
            let pages: usize = block
                .iter()
                .find_map(|l| l.strip_prefix("ldy #"))
                .expect("ldy #pages")
                .trim()
                .parse()
                .unwrap();
            for k in 0..pages * 256 {
                mem[to + k] = mem[from + k];
            }
            i += block.len();
        }
        i += 1;
    }
    mem
}

/// The value of every square as the ray caster reads it, row y = 0
/// first: row address from `$5e00 + y` and `$5e80 + y`, plus the column.
/// A square read from memory nothing was loaded to is a panic.
pub fn crazy_reads(mem: &Memory, w: usize, h: usize) -> Vec<u8> {
    let mut cells = Vec::with_capacity(w * h);
    for y in 0..h {
        let lo = mem[0x5e00 + y].unwrap_or_else(|| panic!("row {y}: $5e00 table entry unknown"));
        let hi = mem[0x5e80 + y].unwrap_or_else(|| panic!("row {y}: $5e80 table entry unknown"));
        let row = usize::from(u16::from_le_bytes([lo, hi]));
        for x in 0..w {
            assert!(row + x <= 0xffff, "square ({x}, {y}) is past $ffff");
            cells.push(mem[row + x].unwrap_or_else(|| {
                panic!("square ({x}, {y}) at ${:04x}: nothing was loaded there", row + x)
            }));
        }
    }
    cells
}

/// The squares of a text map read with `sym` (symbol and value per
/// line), row y = 0 (the last line) first.
pub fn text_squares(text: &str, sym: &str) -> Vec<u8> {
    let value = |c: char| -> u8 {
        if c == ' ' {
            return 0;
        }
        sym.lines()
            .find_map(|l| {
                let mut w = l.split_whitespace();
                (w.next()? == c.to_string()).then(|| w.next().unwrap().parse().unwrap())
            })
            .unwrap_or_else(|| panic!("symbol {c:?} not in the table"))
    };
    text.lines().rev().flat_map(|l| l.chars().map(value)).collect()
}

/// A `w`x`h` map with a closed border of `1` and, inside, a fixed
/// scatter of 35 symbols and floor: every square's value depends on where
/// it is, so a row or column read from the wrong place shows.
fn text_map(w: usize, h: usize) -> String {
    const SYMBOLS: &[u8] = b"123456789abcdefghijklmnopqrstuvwxyz";
    let mut state: u64 = (w * 1000 + h) as u64;
    let mut text = String::new();
    for y in 0..h {
        for x in 0..w {
            state = state
                .wrapping_mul(6_364_136_223_846_793_005)
                .wrapping_add(1_442_695_040_888_963_407);
            let edge = x == 0 || y == 0 || x == w - 1 || y == h - 1;
            let r = (state >> 33) as usize;
            // Square (1, 1) (text line h - 1) is floor: preview stands there.
            let start = x == 1 && y == h - 2;
            text.push(if edge {
                '1'
            } else if r.is_multiple_of(3) && !start {
                SYMBOLS[r / 3 % SYMBOLS.len()] as char
            } else {
                ' '
            });
        }
        text.push('\n');
    }
    text
}

/// The table of the symbols `text` uses (an unused one is a warning, and
/// a run must be silent), each value its place in the list of 35.
fn symbol_table(text: &str) -> String {
    b"123456789abcdefghijklmnopqrstuvwxyz"
        .iter()
        .enumerate()
        .filter(|&(_, &c)| text.contains(c as char))
        .map(|(i, &c)| format!("{} {} 1 1\n", c as char, i + 1))
        .collect()
}

/// Writes a `w`x`h` text map, its table and a one-texture list into `s`.
fn world(s: &Scratch, w: usize, h: usize) -> (String, String) {
    let text = text_map(w, h);
    let sym = symbol_table(&text);
    s.write("m.txt", text.as_bytes());
    s.write("m.sym", sym.as_bytes());
    let mut tex = vec![0x00, 0x80];
    tex.extend(std::iter::repeat_n(0u8, 6400));
    s.write("t.bitmap", &tex);
    s.write("m.textures", b"1 t.bitmap\n");
    (text, sym)
}

/// The disk of `s`'s world, and what Crazy reads from it.
fn disk_reads(s: &Scratch, w: usize, h: usize, extra: &[&str]) -> Vec<u8> {
    let mut args = vec![
        "disk",
        "m.textures",
        "--map",
        "m.txt",
        "-s",
        "m.sym",
        "-o",
        "m.d64",
        "--slang",
        "m.s",
    ];
    args.extend(extra);
    s.run(&args).ok();
    let disk = disk_image::read(&s.read("m.d64")).unwrap();
    let slang = String::from_utf8(s.read("m.s")).unwrap();
    crazy_reads(&run_init_map(&slang, &disk), w, h)
}

#[test]
fn crazy_reads_the_text_map_from_the_disk_at_every_size() {
    for (w, h, extra) in [
        (16, 16, &[][..]),
        (20, 12, &[]),
        (64, 64, &[]),
        (3, 3, &[]),
        (20, 100, &[]),
        (128, 32, &[]),
        (64, 65, &["--rom-out"]),
        (100, 100, &["--rom-out"]),
        (128, 128, &["--rom-out"]),
    ] {
        let s = Scratch::new(&format!("maprule-{w}x{h}"));
        let (text, sym) = world(&s, w, h);
        let read = disk_reads(&s, w, h, extra);
        let want = text_squares(&text, &sym);
        assert_eq!(read.len(), w * h);
        if let Some(i) = (0..read.len()).find(|&i| read[i] != want[i]) {
            panic!(
                "{w}x{h}: square ({}, {}) reads {}, the text has {}",
                i % w,
                i / w,
                read[i],
                want[i]
            );
        }
    }
}

/// The files `mapmake` writes are the ones `disk` puts on the disk, and
/// InitMap's model reads the same squares from them.
#[test]
fn mapmake_writes_what_the_disk_holds() {
    for (w, h, extra) in [(16, 16, &[][..]), (20, 100, &[]), (100, 100, &["--rom-out"])] {
        let s = Scratch::new(&format!("maprule-mapmake-{w}x{h}"));
        world(&s, w, h);
        let mut args = vec!["mapmake", "m.txt", "-s", "m.sym", "-o", "m.map"];
        args.extend(extra);
        s.run(&args).ok();
        disk_reads(&s, w, h, extra);
        let disk = disk_image::read(&s.read("m.d64")).unwrap();
        let on_disk = |name: &str| {
            disk.files
                .iter()
                .find(|f| disk_image::name_text(&f.name) == name)
                .map(|f| f.data.clone())
        };
        assert_eq!(on_disk("m.key").unwrap(), s.read("m.key"));
        let map = s.read("m.map");
        let mut parts = on_disk("m.map").unwrap();
        for (ext, at) in [("mpd", 0xd000usize), ("mpe", 0xe000)] {
            if let Some(p) = on_disk(&format!("m.{ext}")) {
                assert_eq!(&p[..2], &(at as u16).to_le_bytes());
                parts.extend_from_slice(&p[2..]);
            }
        }
        assert_eq!(parts, map, "{w}x{h}: the disk's map parts are mapmake's map");
        let rows = on_disk("m.rows");
        assert_eq!(rows.is_some(), w > 64 || h > 64);
        if let Some(r) = rows {
            assert_eq!(r, s.read("m.rows"));
            assert_eq!(r.len(), 2 + 256);
        }
    }
}

/// A map past $cfff without `--rom-out` is refused by every command that
/// writes for the C64, in one line naming the limit and the option; a
/// 64x65 map is 4,160 bytes, 64 past it.
#[test]
fn a_map_past_cfff_needs_rom_out() {
    let s = Scratch::new("maprule-64x65");
    world(&s, 64, 65);
    let needles = [
        "m.txt: a 64x65 map takes 4160 bytes from $c000, past $cfff",
        "--rom-out",
    ];
    let r = s.run(&["mapmake", "m.txt", "-s", "m.sym", "-o", "m.map"]);
    r.fails(1, &needles);
    assert_eq!(r.stderr().lines().count(), 1, "{}", r.stderr());
    s.run(&[
        "disk",
        "m.textures",
        "--map",
        "m.txt",
        "-s",
        "m.sym",
        "-o",
        "m.d64",
    ])
    .fails(1, &needles);
    assert!(!s.path("m.map").exists() && !s.path("m.d64").exists());
    // With it: the map, its key and its row table; the Slang says why.
    s.run(&["mapmake", "m.txt", "-s", "m.sym", "-o", "m.map", "--rom-out"])
        .ok();
    assert_eq!(s.read("m.map").len(), 2 + 64 * 65);
    assert_eq!(s.read("m.rows").len(), 2 + 256);
    s.run(&[
        "disk",
        "m.textures",
        "--map",
        "m.map",
        "-k",
        "m.key",
        "-o",
        "m.d64",
        "--slang",
        "m.s",
        "--rom-out",
    ])
    .ok();
    let slang = String::from_utf8(s.read("m.s")).unwrap();
    assert!(slang.contains("switch out ROM at $d000-$ffff"), "{slang}");
    assert!(slang.contains("ldy #1 ;pages"), "{slang}");
}

/// `preview` draws the same frame from the text map as from the files
/// `mapmake` writes, and the map from above shows the room, not the 64x64
/// array it sits in.
#[test]
fn preview_draws_the_files_as_the_text() {
    let s = Scratch::new("maprule-preview");
    world(&s, 20, 12);
    s.run(&["mapmake", "m.txt", "-s", "m.sym", "-o", "m.map"]).ok();
    assert_eq!(s.read("m.map").len(), 4098);
    let common = ["--textures", "m.textures", "--pos", "1.5,1.5", "--theta", "8"];
    let mut a = vec!["preview", "--map", "m.txt", "-s", "m.sym", "-o", "a.png"];
    a.extend(common);
    s.run(&a).ok();
    let mut b = vec!["preview", "--map", "m.map", "-o", "b.png"];
    b.extend(common);
    s.run(&b).ok();
    assert_eq!(s.read("a.png"), s.read("b.png"));
    s.run(&["mapmake", "--decompile", "m.map", "-o", "back.txt"]).ok();
    assert_eq!(s.read("back.txt").len(), 21 * 12, "the 20x12 room comes back");
}
