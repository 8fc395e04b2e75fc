//! Never panic on input: arbitrary bytes through every parser.

use crazy_tools::map::{self, CompileOptions, Key, Map, MapSize, SymbolTable};
use crazy_tools::textures::TextureList;
use proptest::prelude::*;
use std::path::Path;

proptest! {
    #![proptest_config(ProptestConfig::with_cases(400))]

    #[test]
    fn symbol_tables_and_maps_never_panic(table in ".{0,200}", text in "[ 1a'#,\\t\\r\\n\u{e9}Q]{0,120}", w in 3usize..12, h in 3usize..12) {
        let p = Path::new("x");
        if let Ok(t) = SymbolTable::parse(p, &table) {
            let _ = map::compile(p, &text, &t, CompileOptions { size: MapSize { w, h }, allow_open_border: false });
        }
        let t = SymbolTable::parse(p, "1 1 1 1\na 2 3 4\n'#' 5 6 7\n").unwrap();
        let _ = map::compile(p, &text, &t, CompileOptions { size: MapSize { w, h }, allow_open_border: true });
    }

    #[test]
    fn binary_maps_and_keys_never_panic(bytes in proptest::collection::vec(any::<u8>(), 0..300), key in proptest::collection::vec(any::<u8>(), 0..300)) {
        let p = Path::new("x");
        let size = MapSize { w: 16, h: 16 };
        let mut mb = vec![0x00, 0xc0];
        mb.extend(bytes.iter().cycle().take(256));
        let mut kb = vec![0x00, 0x50];
        kb.extend(key.iter().cycle().take(256));
        for (m, k) in [(&bytes, &key), (&mb, &kb)] {
            if let (Ok(m), Ok(k)) = (Map::from_file_bytes(p, m, size), Key::from_file_bytes(p, k)) {
                let _ = map::decompile(p, p, &m, &k);
            }
        }
    }

    #[test]
    fn pngs_of_any_bytes_never_panic(bytes in proptest::collection::vec(any::<u8>(), 0..400)) {
        let mut png = b"\x89PNG\r\n\x1a\n".to_vec();
        png.extend(&bytes);
        let _ = crazy_tools::io::decode_png(Path::new("x.png"), &png);
        let _ = crazy_tools::io::decode_png(Path::new("x.png"), &bytes);
    }
}

#[test]
fn texture_lists_of_odd_text_never_panic() {
    let p = Path::new("t");
    for text in [
        "",
        "\n\n",
        "#",
        "1",
        "1 ",
        " 1 a",
        "999999999999 a",
        "-1 a",
        "1\ta",
        "1 a # b\n2 c",
    ] {
        let _ = TextureList::parse(p, text);
    }
}
