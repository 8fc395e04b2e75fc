//! A symbol table and a text map, as bytes: parse, compile, check the
//! border, decompile what compiled and compile that again (the same bytes).
#![no_main]
use crazy_tools::map::{self, CompileOptions, MapSize, SymbolTable};
use libfuzzer_sys::fuzz_target;
use std::path::Path;

fuzz_target!(|data: &[u8]| {
    let text = String::from_utf8_lossy(data);
    let (sym, map_text) = text.split_once("\n\n").unwrap_or((&text, ""));
    let Ok(table) = SymbolTable::parse(Path::new("f.sym"), sym) else {
        return;
    };
    let size = MapSize { w: 8, h: 8 };
    let opt = CompileOptions {
        size,
        allow_open_border: true,
    };
    let Ok(c) = map::compile(Path::new("f.txt"), map_text, &table, opt) else {
        return;
    };
    let _ = c.map.check_border(Path::new("f.txt"), true);
    if let Ok((text2, table2)) = map::decompile(Path::new("f.map"), Path::new("f.key"), &c.map, &c.key) {
        let again = map::compile(Path::new("g.txt"), &text2, &table2, opt).expect("decompiled text compiles");
        assert_eq!(again.map.to_prg().to_bytes(), c.map.to_prg().to_bytes());
    }
});
