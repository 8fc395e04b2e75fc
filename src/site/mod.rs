//! A static web page that walks the world: the engine as WebAssembly, the
//! world as the C64's files (`crazy-tools site`; docs/site.md).
//!
//! The folder holds `index.html` and `crazy.js` (the page and its glue,
//! embedded here), `crazy.wasm` (the `web/` crate: [`player`] behind plain
//! exports) and `world/`: `world.txt` ([`world`]) and the files it names,
//! the bytes [`crate::disk`] puts on a disk: the map, the key and every
//! texture of the list. The page reads the URL's [`fragment`].

pub mod edit;
pub mod fragment;
pub mod player;
pub mod world;

use crate::c64::palette::Rgb;
use crate::disk;
use crate::dither::Settings;
use crate::error::{Error, Result};
use crate::raycast::Pose;
use crate::scene::Scene;
use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};
use world::World;

/// The page.
pub const INDEX_HTML: &str = include_str!("index.html");
/// The page's script: loads the module and the world, draws, reads keys.
pub const CRAZY_JS: &str = include_str!("crazy.js");
/// The module's name in the folder.
pub const WASM_NAME: &str = "crazy.wasm";
/// The world's folder in the site's.
pub const WORLD_DIR: &str = "world";
/// The world's description in [`WORLD_DIR`].
pub const WORLD_TXT: &str = "world.txt";

/// A WebAssembly module's first eight bytes: `\0asm` and version 1.
const WASM_MAGIC: [u8; 8] = [0, b'a', b's', b'm', 1, 0, 0, 0];

/// Refuses a file that is not a WebAssembly module.
pub fn check_wasm(path: &Path, bytes: &[u8]) -> Result<()> {
    if bytes.len() < 8 || bytes[..8] != WASM_MAGIC {
        return Err(Error::input_at(
            path,
            "byte 0",
            "not a WebAssembly module (it starts \\0asm, version 1): the page's engine is web/'s crazy_web.wasm",
        ));
    }
    Ok(())
}

/// The site's files for `scene` (its map, key, texture list and built
/// folder), relative to the site's folder: the page starts at `start` and
/// shows the pens as `pens` (textures not yet built are dithered with
/// `settings`), running `wasm`.
pub fn files(
    scene: &Scene,
    start: Pose,
    pens: [Rgb; 4],
    settings: &Settings,
    wasm: &[u8],
) -> Result<Vec<(PathBuf, Vec<u8>)>> {
    scene.check_pose(start)?;
    for (an, line) in &scene.textures.animations {
        if let Some(t) = an.textures.iter().find(|t| !scene.textures.files.contains_key(t)) {
            let msg = format!("animation {an} names texture {t}, which no line gives");
            return Err(match &scene.list_path {
                Some(l) => Error::input_at(l, line, msg),
                None => Error::input(&scene.map_path, msg),
            });
        }
    }
    let entries = disk::entries(scene, &[], settings)?;
    let mut names = BTreeSet::new();
    // Each file under its disk name where that is a plain name and no other
    // file has it; else under a name of its number.
    let mut name = |disk_name: &str, fallback: String| -> String {
        let n = if world::is_plain_name(disk_name)
            && !names.contains(&disk_name.to_ascii_lowercase())
            && disk_name != WORLD_TXT
        {
            disk_name.to_string()
        } else {
            fallback
        };
        names.insert(n.to_ascii_lowercase());
        n
    };
    let mut out = Vec::new();
    let mut world_files = Vec::new();
    let mut textures = BTreeMap::new();
    for e in &entries {
        let n = match e.source {
            // The page reads the whole map (the disk may hold it in
            // parts) and finds its rows as preview does.
            disk::Source::Map => {
                let n = name(&e.name, "map.map".into());
                world_files.push((n, scene.map.to_prg().to_bytes()));
                continue;
            }
            disk::Source::Key => name(&e.name, "map.key".into()),
            disk::Source::MapPart(_) | disk::Source::Rows => continue,
            disk::Source::Texture { number, .. } => {
                let n = name(&e.name, format!("t{number:03}.bitmap"));
                textures.insert(number, n.clone());
                n
            }
            disk::Source::Added(_) => continue,
        };
        world_files.push((n, e.bytes.clone()));
    }
    let world = World {
        map: (world_files[0].0.clone(), scene.map.size),
        key: world_files[1].0.clone(),
        textures,
        animations: scene.textures.animations.iter().map(|(a, _)| a.clone()).collect(),
        start,
        pens,
    };
    out.push((PathBuf::from("index.html"), INDEX_HTML.as_bytes().to_vec()));
    out.push((PathBuf::from("crazy.js"), CRAZY_JS.as_bytes().to_vec()));
    out.push((PathBuf::from(WASM_NAME), wasm.to_vec()));
    let dir = Path::new(WORLD_DIR);
    out.push((dir.join(WORLD_TXT), world.to_text().into_bytes()));
    for (n, bytes) in world_files {
        out.push((dir.join(n), bytes));
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn only_a_webassembly_module_is_taken() {
        assert!(check_wasm(Path::new("m.wasm"), &WASM_MAGIC).is_ok());
        let e = check_wasm(Path::new("m.wasm"), b"\x7fELF\x02\x01\x01\x00").unwrap_err();
        assert!(
            e.to_string()
                .starts_with("m.wasm:byte 0: not a WebAssembly module"),
            "{e}"
        );
    }
}
