//! `crazy-tools mapmake`: goldens, the row order and key layout, round trips,
//! and every error and warning of issue 3.

use crate::util::{Scratch, fixture, golden_bytes, root};
use crazy_tools::map::{self, CompileOptions, MapSize, SymbolTable};
use proptest::prelude::*;
use std::path::Path;

fn demo(name: &str) -> String {
    root().join("maps").join(name).display().to_string()
}

#[test]
fn small_map_golden() {
    let s = Scratch::new("mapmake-small");
    let (m, sym) = (fixture("small-8x6.txt"), fixture("small.sym"));
    s.run(&[
        "mapmake",
        m.to_str().unwrap(),
        "--symbols",
        sym.to_str().unwrap(),
        "--size",
        "8x6",
        "-o",
        "small.map",
    ])
    .ok();
    let map = s.read("small.map");
    let key = s.read("small.key");
    golden_bytes("mapmake/small.map", &map);
    golden_bytes("mapmake/small.key", &key);
    // Row order: byte 2 + 64*y + x in the seed's 64x64 array, y = 0 is
    // the last text line; the squares outside the room are solid.
    assert_eq!(&map[..2], &[0x00, 0xc0]);
    assert_eq!(map.len(), 2 + 64 * 64);
    assert_eq!(map[2..10], [1; 8], "the last line is row 0");
    assert_eq!(map[2 + 64 + 2], 3, "the ''' on line 5 is square (2,1)");
    assert_eq!(map[2 + 64 * 5 + 4], 48, "the 'r' on line 1 is square (4,5)");
    assert!(map[2 + 8..2 + 64].iter().all(|&v| v == 1), "row 0 past the room");
    assert!(map[2 + 64 * 6..].iter().all(|&v| v == 1), "rows past the room");
    // Key layout: $5000 + value = x texture, $5080 + value = y texture.
    assert_eq!(&key[..2], &[0x00, 0x50]);
    assert_eq!((key[2 + 48], key[2 + 128 + 48]), (4, 5));
    assert_eq!((key[2 + 4], key[2 + 128 + 4]), (40, 41));
    // Value 0's entries, which Crazy never reads, hold the room's W and H.
    assert_eq!((key[2], key[2 + 128]), (8, 6));
}

#[test]
fn demo_map_golden_and_no_warnings() {
    let s = Scratch::new("mapmake-demo");
    let r = s.run(&[
        "mapmake",
        &demo("arena1.txt"),
        "--symbols",
        &demo("arena1.sym"),
        "--textures",
        &demo("arena1.textures"),
        "--deny-warnings",
        "-o",
        "arena1.map",
    ]);
    r.ok();
    golden_bytes("mapmake/arena1.map", &s.read("arena1.map"));
    golden_bytes("mapmake/arena1.key", &s.read("arena1.key"));
    assert_eq!(s.read("arena1.map").len(), 4098);
    assert_eq!(s.read("arena1.key").len(), 258);
}

#[test]
fn decompile_gives_text_that_compiles_to_the_same_bytes() {
    let s = Scratch::new("mapmake-decompile");
    s.run(&[
        "mapmake",
        &demo("arena1.txt"),
        "--symbols",
        &demo("arena1.sym"),
        "-o",
        "a.map",
        "--key-out",
        "a.key",
    ])
    .ok();
    s.run(&[
        "mapmake",
        "--decompile",
        "a.map",
        "--key-in",
        "a.key",
        "-o",
        "back.txt",
    ])
    .ok();
    s.run(&["mapmake", "back.txt", "--symbols", "back.sym", "-o", "b.map"])
        .ok();
    assert_eq!(s.read("a.map"), s.read("b.map"));
    assert_eq!(s.read("a.key"), s.read("b.key"));
}

fn write_case(s: &Scratch, map: &str, sym: &str) {
    s.write("m.txt", map.as_bytes());
    s.write("t.sym", sym.as_bytes());
}

fn rows(r: &[&str]) -> String {
    r.iter().map(|l| format!("{l}\n")).collect()
}

#[test]
fn every_error_names_the_place_and_writes_nothing() {
    let s = Scratch::new("mapmake-errors");
    let good_map = rows(&["1111", "1  1", "1111"]);
    let good_sym = "1 1 1 1\n";
    let cases: Vec<(String, &str, &[&str])> = vec![
        (
            rows(&["1111", "1Q 1", "1111"]),
            good_sym,
            &["m.txt:2:2", "symbol 'Q' is not in the symbol table"],
        ),
        (
            rows(&["1111", "1  1"]),
            good_sym,
            &["m.txt:3:1", "2 lines, expected 3"],
        ),
        (
            rows(&["1111", "1   1", "1111"]),
            good_sym,
            &["m.txt:2:5", "line 2 is 5 characters long, expected 4"],
        ),
        (
            rows(&["1111", "1\t 1", "1111"]),
            good_sym,
            &["m.txt:2:2", "a tab"],
        ),
        (
            rows(&["1111", "1\u{7} 1", "1111"]),
            good_sym,
            &["m.txt:2:2", "control character"],
        ),
        (
            rows(&["1111", "1\u{e9}1", "1111"]),
            good_sym,
            &["m.txt:2:2", "non-ASCII"],
        ),
        (
            rows(&["11 1", "   1", "1111"]),
            good_sym,
            &["m.txt:1:3", "open border", "1:3, 2:1", "--allow-open-border"],
        ),
        (
            good_map.clone(),
            "1 1 1 1\n1 2 2 2\n",
            &["t.sym:2:1", "symbol '1' is already defined on line 1"],
        ),
        (
            good_map.clone(),
            "1 128 1 1\n",
            &["t.sym:1:3", "value 128 is outside 1..127"],
        ),
        (good_map.clone(), "1 0 1 1\n", &["value 0 is outside 1..127"]),
        (
            good_map.clone(),
            "1 1 237 1\n",
            &["t.sym:1:5", "x-texture 237 is outside 1..236"],
        ),
        (
            good_map.clone(),
            "1 1 1 1\n2 1 2 2\n",
            &["t.sym:2:3", "symbol '2' has value 1 like symbol '1' on line 1"],
        ),
        (good_map.clone(), "1 1 1\n", &["t.sym:1:1", "found 3 fields"]),
        (
            good_map.clone(),
            "1 1 1 one\n",
            &["t.sym:1:7", "'one' is not a number"],
        ),
    ];
    for (map, sym, needles) in &cases {
        write_case(&s, map, sym);
        s.run(&[
            "mapmake",
            "m.txt",
            "--symbols",
            "t.sym",
            "--size",
            "4x3",
            "-o",
            "out.map",
        ])
        .fails(1, needles);
        assert!(
            !s.path("out.map").exists() && !s.path("out.key").exists(),
            "{needles:?}: {}",
            s.listing()
        );
    }
    // An open border is accepted when asked for.
    write_case(&s, &rows(&["11 1", "   1", "1111"]), good_sym);
    s.run(&[
        "mapmake",
        "m.txt",
        "--symbols",
        "t.sym",
        "--size",
        "4x3",
        "--allow-open-border",
        "-o",
        "open.map",
    ])
    .ok();
    // Missing files and a missing table.
    s.run(&["mapmake", "nope.txt", "--symbols", "t.sym", "-o", "x.map"])
        .fails(1, &["no such file"]);
    s.run(&["mapmake", "m.txt", "-o", "x.map"])
        .fails(2, &["--symbols"]);
    s.run(&[
        "mapmake",
        "m.txt",
        "--symbols",
        "t.sym",
        "--size",
        "200x3",
        "-o",
        "x.map",
    ])
    .fails(2, &["3..128"]);
    // Without --size, the size is the text's: 4x3 here.
    write_case(&s, &good_map, good_sym);
    s.run(&["mapmake", "m.txt", "--symbols", "t.sym", "-o", "x.map"])
        .ok();
    // In the seed's 64x64 array, as every map up to 64x64.
    assert_eq!(s.read("x.map").len(), 2 + 64 * 64);
}

#[test]
fn warnings_go_to_stderr_and_deny_warnings_makes_them_errors() {
    let s = Scratch::new("mapmake-warnings");
    write_case(&s, &rows(&["1111", "1  1", "1111"]), "1 1 1 1\nz 9 9 7\n");
    s.write("t.textures", b"1 a.png\n9 b.png\n");
    let r = s.run(&[
        "mapmake",
        "m.txt",
        "--symbols",
        "t.sym",
        "--size",
        "4x3",
        "--textures",
        "t.textures",
        "-o",
        "w.map",
    ]);
    assert!(r.out.status.success());
    let err = r.stderr();
    assert!(
        err.contains("warning: t.sym: symbol 'z' (table line 2) is not used in the map"),
        "{err}"
    );
    assert!(
        err.contains("warning: t.sym:2: texture 7 (y side of 'z') has no file in t.textures"),
        "{err}"
    );
    assert_eq!(err.lines().count(), 2, "{err}");
    assert!(s.path("w.map").exists());
    s.run(&[
        "mapmake",
        "m.txt",
        "--symbols",
        "t.sym",
        "--size",
        "4x3",
        "--deny-warnings",
        "-o",
        "d.map",
    ])
    .fails(1, &["1 warning with --deny-warnings", "'z'"]);
    assert!(!s.path("d.map").exists());
}

#[test]
fn larger_maps_up_to_128x128() {
    let s = Scratch::new("mapmake-128");
    let mut lines = vec!["1".repeat(128)];
    for _ in 0..126 {
        lines.push(format!("1{}1", " ".repeat(126)));
    }
    lines.push("1".repeat(128));
    write_case(&s, &(lines.join("\r\n")), "1 1 1 1\n");
    s.run(&[
        "mapmake",
        "m.txt",
        "--symbols",
        "t.sym",
        "--size",
        "128x128",
        "-o",
        "big.map",
    ])
    .fails(1, &["m.txt", "past $cfff", "--rom-out"]);
    assert!(!s.path("big.map").exists());
    // The map from above alone writes no map: any size.
    s.write("t.textures", b"1 t.bitmap\n");
    let mut tex = vec![0x00, 0x80];
    tex.resize(6402, 0);
    s.write("t.bitmap", &tex);
    let png = ["mapmake", "m.txt", "--symbols", "t.sym", "--png", "big.png"];
    s.run(&[&png[..], &["--textures", "t.textures"]].concat()).ok();
    s.run(&[
        "mapmake",
        "m.txt",
        "--symbols",
        "t.sym",
        "--size",
        "128x128",
        "--rom-out",
        "-o",
        "big.map",
    ])
    .ok();
    assert_eq!(s.read("big.map").len(), 2 + 128 * 128);
    // And the row table for $5e00/$5e80 beside it.
    let rows = s.read("big.rows");
    assert_eq!(rows.len(), 2 + 256);
    assert_eq!((rows[2 + 1], rows[2 + 128 + 1]), (0x80, 0xc0), "row 1 at $c080");
}

/// A random valid map: solid border, random interior, random table.
fn random_case() -> impl Strategy<Value = (MapSize, String, SymbolTable)> {
    (3usize..20, 3usize..20, any::<u64>(), 1usize..20).prop_map(|(w, h, seed, nsym)| {
        let mut z = seed | 1;
        let mut rnd = move |n: u64| {
            z ^= z << 13;
            z ^= z >> 7;
            z ^= z << 17;
            z % n
        };
        let chars: Vec<u8> = (b'!'..=b'~')
            .filter(|c| !matches!(c, b'#' | b'\'' | b','))
            .collect();
        let mut text = String::new();
        let mut syms = String::new();
        let mut used = Vec::new();
        for i in 0..nsym {
            let ch = chars[i * 3 % chars.len()];
            if used.contains(&ch) {
                continue;
            }
            used.push(ch);
            let value = 1 + (rnd(127) as usize + i * 7) % 127;
            syms.push_str(&format!(
                "{} {} {} {}\n",
                ch as char,
                value,
                1 + rnd(236),
                1 + rnd(236)
            ));
        }
        let table = SymbolTable::parse(Path::new("t"), &syms);
        // Values must be distinct per textures; if the draw collided, use one symbol.
        let (table, syms) = match table {
            Ok(t) => (t, syms),
            Err(_) => {
                let s = "1 1 1 1\n".to_string();
                (SymbolTable::parse(Path::new("t"), &s).unwrap(), s)
            }
        };
        let _ = syms;
        let pick: Vec<u8> = table.symbols.iter().map(|s| s.ch).collect();
        for y in 0..h {
            for x in 0..w {
                let edge = x == 0 || y == 0 || x == w - 1 || y == h - 1;
                let c = if edge || rnd(3) == 0 {
                    pick[rnd(pick.len() as u64) as usize]
                } else {
                    b' '
                };
                text.push(c as char);
            }
            text.push('\n');
        }
        (MapSize { w, h }, text, table)
    })
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(200))]

    #[test]
    fn compile_decompile_compile_is_identity((size, text, table) in random_case()) {
        let opt = CompileOptions { size, allow_open_border: false };
        let a = map::compile(Path::new("m"), &text, &table, opt).unwrap();
        let (text2, table2) = map::decompile(Path::new("m"), Path::new("k"), &a.map, &a.key).unwrap();
        let table2 = SymbolTable::parse(Path::new("t2"), &table2.to_text()).unwrap();
        let b = map::compile(Path::new("m2"), &text2, &table2, opt).unwrap();
        prop_assert_eq!(a.map.to_prg().to_bytes(), b.map.to_prg().to_bytes());
        prop_assert_eq!(a.key.to_prg().to_bytes(), b.key.to_prg().to_bytes());
    }
}

/// The seed's own table (appendix A.3) in its printed form — indentation,
/// quotes, commas, `%` comments — with the two OCR repairs: the key is what
/// `mapmaker.m` writes (`xmaptex(sval+1) = mazeval{k,3}`) for a map that
/// uses every symbol. As printed, the second `'1'` is refused.
#[test]
fn the_seeds_table_as_printed_compiles_to_mapmakers_key() {
    let s = Scratch::new("mapmake-seed-table");
    let table = std::fs::read_to_string(crate::util::fixture("seed-mazeval.sym")).unwrap();
    s.write("seed.sym", table.as_bytes());
    // mapmaker.m's reading of each row: strip the % comment, split at commas.
    let rows: Vec<(u8, usize, u8, u8)> = table
        .lines()
        .map(|l| l.split('%').next().unwrap().trim())
        .filter(|l| !l.is_empty())
        .map(|l| {
            let f: Vec<&str> = l.split(',').map(str::trim).collect();
            let ch = f[0].trim_matches('\'').as_bytes()[0];
            (
                ch,
                f[1].parse().unwrap(),
                f[2].parse().unwrap(),
                f[3].parse().unwrap(),
            )
        })
        .collect();
    assert_eq!(rows.len(), 62);
    // A 64x64 map: a border of '1', every symbol once on line 2.
    let mut lines = vec!["1".repeat(64); 64];
    let mut l2: Vec<u8> = b"1"
        .iter()
        .copied()
        .chain(std::iter::repeat_n(b' ', 62))
        .chain(*b"1")
        .collect();
    for (i, r) in rows.iter().enumerate() {
        l2[1 + i] = r.0;
    }
    lines[1] = String::from_utf8(l2).unwrap();
    for l in &mut lines[2..63] {
        *l = format!("1{}1", " ".repeat(62));
    }
    s.write("seed.txt", (lines.join("\n") + "\n").as_bytes());
    s.run(&["mapmake", "seed.txt", "--symbols", "seed.sym", "-o", "seed.map"])
        .ok();
    let mut key = vec![0u8; 258];
    key[1] = 0x50;
    for &(_, v, x, y) in &rows {
        key[2 + v] = x;
        key[2 + 128 + v] = y;
    }
    assert_eq!(s.read("seed.key"), key);
    // As printed: 'l' read as '1'.
    let printed = table.replace(" 'l',27,27,27", " '1',27,27,27");
    s.write("printed.sym", printed.as_bytes());
    let line = printed
        .lines()
        .position(|l| l.trim_start().starts_with("'1',27"))
        .unwrap()
        + 1;
    s.run(&["mapmake", "seed.txt", "--symbols", "printed.sym", "-o", "p.map"])
        .fails(
            1,
            &[
                &format!("printed.sym:{line}:2"),
                "symbol '1' is already defined on line 6",
            ],
        );
}

/// Files as editors leave them: a byte-order mark (Windows Notepad writes
/// one) at the start of the map, the table and a texture list, CR LF, and
/// blank lines after the map are taken as the plain file; spaces past a
/// line's end are named in the error.
#[test]
fn files_as_editors_leave_them() {
    let s = Scratch::new("mapmake-editors");
    let map = std::fs::read_to_string(fixture("small-8x6.txt")).unwrap();
    let sym = std::fs::read_to_string(fixture("small.sym")).unwrap();
    s.write("m.txt", map.as_bytes());
    s.write("m.sym", sym.as_bytes());
    s.run(&["mapmake", "m.txt", "-s", "m.sym", "-o", "plain.map"])
        .ok();
    let bom = "\u{feff}";
    let crlf = map.replace('\n', "\r\n");
    s.write("e.txt", format!("{bom}{crlf}\r\n\n\n").as_bytes());
    s.write("e.sym", format!("{bom}{sym}").as_bytes());
    s.run(&["mapmake", "e.txt", "-s", "e.sym", "-o", "e.map"]).ok();
    assert_eq!(s.read("e.map"), s.read("plain.map"));
    assert_eq!(s.read("e.key"), s.read("plain.key"));
    // A texture list with a mark, read by sheet.
    std::fs::copy(fixture("redbrick-80x160.png"), s.path("r.png")).unwrap();
    s.write("t.textures", format!("{bom}1 r.png\n").as_bytes());
    s.run(&["sheet", "t.textures", "-o", "sheet.png"]).ok();
    // Two spaces past the end of line 3, and a first line with them.
    let mut lines: Vec<String> = map.lines().map(String::from).collect();
    lines[2].push_str("  ");
    s.write("sp.txt", (lines.join("\n") + "\n").as_bytes());
    s.run(&["mapmake", "sp.txt", "-s", "m.sym", "-o", "sp.map"])
        .fails(
            1,
            &[
                "sp.txt:3:9",
                "line 3 is 10 characters long, expected 8: 2 trailing spaces",
            ],
        );
    let mut lines: Vec<String> = map.lines().map(String::from).collect();
    lines[0].push_str("  ");
    s.write("sp1.txt", (lines.join("\n") + "\n").as_bytes());
    s.run(&["mapmake", "sp1.txt", "-s", "m.sym", "-o", "sp1.map"])
        .fails(
            1,
            &[
                "sp1.txt:2:9",
                "expected 10 (the first line's, which has 2 trailing spaces)",
            ],
        );
    assert!(!s.path("sp.map").exists() && !s.path("sp1.map").exists());
}
