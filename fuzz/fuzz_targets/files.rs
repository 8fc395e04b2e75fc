//! Arbitrary bytes as every file crazy-tools reads: a .bitmap, a .map, a
//! .key, a texture list, a walk's key script and path file, a PNG (with the
//! decode limits). None may panic; a path reads back what it wrote.
#![no_main]
use crazy_tools::c64::bitmap::Texture;
use crazy_tools::map::{Key, Map, MapSize};
use crazy_tools::textures::TextureList;
use libfuzzer_sys::fuzz_target;
use std::path::Path;

fuzz_target!(|data: &[u8]| {
    let p = Path::new("f");
    if let Ok(t) = Texture::from_file_bytes(p, data) {
        assert_eq!(t.to_bitmap_bytes().len(), 6400);
    }
    let _ = Map::from_file_bytes(p, data, MapSize::default());
    let _ = Key::from_file_bytes(p, data);
    let text = String::from_utf8_lossy(data);
    let _ = TextureList::parse(p, &text);
    if let Ok(keys) = crazy_tools::walk::parse_keys(p, &text) {
        assert!(!keys.is_empty() && keys.len() <= crazy_tools::walk::MAX_FRAMES);
    }
    if let Ok(path) = crazy_tools::walk::parse_path(p, &text) {
        let poses: Vec<_> = path.iter().map(|q| q.pose).collect();
        let back = crazy_tools::walk::parse_path(p, &crazy_tools::walk::path_text(&poses)).unwrap();
        assert!(back.iter().map(|q| q.pose).eq(poses));
    }
    if let Ok(rows) = crazy_tools::io::PictureRows::from_bytes(p, data.to_vec()) {
        let (w, h) = rows.dimensions();
        if w <= 512 && h <= 512 {
            use crazy_tools::dither::source::{fit_picture, Alpha, Fit};
            if let Ok(fitted) = fit_picture(rows, Fit::Stretch, Alpha::Ignore) {
                let _ = crazy_tools::dither::dither(&fitted, &Default::default());
            }
        }
    }
});
