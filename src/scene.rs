//! A scene: the map, its key and its textures, loaded the ways the tools
//! take them (CRAZY write-up §5.2 for the map and key, §4.2 for how a hit's
//! map value picks its texture, §5.1.2 for texture numbers).
//!
//! `preview` and `report` read scenes from here; the map may be a compiled
//! `.map` file with its `.key`, or a text map compiled in memory with its
//! symbol table.

use crate::blaster::Bank;
use crate::c64::bitmap::Texture;
use crate::dither::source::{Alpha, Fit, read_picture};
use crate::dither::{Settings, dither};
use crate::error::{Error, Problem, Result};
use crate::map::symbols::MAX_VALUE;
use crate::map::{CompileOptions, Key, Map, MapSize, SymbolTable};
use crate::raycast::Pose;
use crate::{io, map};
use rayon::prelude::*;
use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

/// A map and its key, with where they came from (for messages).
#[derive(Debug, Clone)]
pub struct Scene {
    /// The map.
    pub map: Map,
    /// The key.
    pub key: Key,
    /// The map's file.
    pub map_path: PathBuf,
    /// The key's file (or the symbol table it was compiled from).
    pub key_path: PathBuf,
    /// The map came from a text map (positions in messages are `line:col`),
    /// not a `.map` file (byte offsets).
    pub map_is_text: bool,
}

impl Scene {
    /// Compiles a text map with its symbol table, in memory. The border is
    /// not checked here: see [`Scene::check_border`].
    pub fn from_text(
        map_path: &Path,
        map_text: &str,
        symbols_path: &Path,
        symbols_text: &str,
        size: MapSize,
    ) -> Result<Scene> {
        let table = SymbolTable::parse(symbols_path, symbols_text)?;
        let opt = CompileOptions {
            size,
            allow_open_border: true,
        };
        let c = map::compile(map_path, map_text, &table, opt)?;
        Ok(Scene {
            map: c.map,
            key: c.key,
            map_path: map_path.to_path_buf(),
            key_path: symbols_path.to_path_buf(),
            map_is_text: true,
        })
    }

    /// The two files [`Scene::load`] reads: the map, and the symbol table
    /// when one is given, else the key (`key`, or the map's name with
    /// `.key`).
    pub fn files(map: &Path, key: Option<&Path>, symbols: Option<&Path>) -> [PathBuf; 2] {
        let second = match (symbols, key) {
            (Some(sym), _) => sym.to_path_buf(),
            (None, Some(k)) => k.to_path_buf(),
            (None, None) => map.with_extension("key"),
        };
        [map.to_path_buf(), second]
    }

    /// Reads a scene: a text map compiled with `symbols` when one is given,
    /// else a `.map` file and its key (see [`Scene::files`]). Values of a
    /// `.map` above 127 are refused: the key has no entry for them.
    pub fn load(map: &Path, key: Option<&Path>, symbols: Option<&Path>, size: MapSize) -> Result<Scene> {
        let [_, second] = Scene::files(map, key, symbols);
        if symbols.is_some() {
            return Scene::from_text(map, &io::read_text(map)?, &second, &io::read_text(&second)?, size);
        }
        // The map is checked before the key is read, so a bad map is named
        // even when its key is missing too.
        let map_cells = parse_map(map, &io::read(map)?, size)?;
        Ok(Scene {
            map: map_cells,
            key: Key::from_file_bytes(&second, &io::read(&second)?)?,
            map_path: map.to_path_buf(),
            key_path: second,
            map_is_text: false,
        })
    }

    /// Refuses a map whose outer ring has an empty square (see
    /// [`Map::check_border`]).
    pub fn check_border(&self) -> Result<()> {
        self.map.check_border(&self.map_path, self.map_is_text)
    }

    /// Refuses a pose outside the map or inside a wall.
    pub fn check_pose(&self, pose: Pose) -> Result<()> {
        let (w, h) = (self.map.size.w as i32, self.map.size.h as i32);
        let (x, y) = (pose.x.int(), pose.y.int());
        if pose.x.raw() < 0 || pose.y.raw() < 0 || x >= w || y >= h {
            return Err(Error::input(
                &self.map_path,
                format!("position ({}, {}) is outside the {w}x{h} map", pose.x, pose.y),
            ));
        }
        let v = self.map.at(x as usize, y as usize);
        if v != 0 {
            return Err(Error::input(
                &self.map_path,
                format!(
                    "position ({}, {}) is inside a wall: square ({x}, {y}) holds value {v}",
                    pose.x, pose.y
                ),
            ));
        }
        Ok(())
    }
}

/// A `.map` file's bytes; values above 127 are refused (the key has no
/// entry for them).
fn parse_map(map_path: &Path, bytes: &[u8], size: MapSize) -> Result<Map> {
    let map = Map::from_file_bytes(map_path, bytes, size)?;
    if let Some(i) = map.cells.iter().position(|&v| v > MAX_VALUE) {
        let (x, y) = (i % size.w, i / size.w);
        return Err(Error::input_at(
            map_path,
            format!("byte {}", i + 2),
            format!(
                "square ({x}, {y}) holds value {}, above {MAX_VALUE}: the key has no texture for it",
                map.cells[i]
            ),
        ));
    }
    Ok(map)
}

/// Reads texture `n`'s file: a `.bitmap` as it is, a `.png` dithered with
/// `settings` (the list's pictures are stretched to 80x160, transparency
/// over pen 0).
pub fn load_texture(path: &Path, settings: &Settings) -> Result<Texture> {
    let is_png = path.extension().is_some_and(|e| e.eq_ignore_ascii_case("png"));
    if is_png {
        let img = read_picture(path, Fit::Stretch, Alpha::Over(settings.pens[0]))?;
        Ok(dither(&img, settings))
    } else {
        io::read_texture(path)
    }
}

/// The pipeline's `.bitmap` for picture `file` in folder `built`, if the
/// file is a PNG and it is there.
pub fn built_bitmap(built: Option<&Path>, file: &Path) -> Option<PathBuf> {
    let is_png = file.extension().is_some_and(|e| e.eq_ignore_ascii_case("png"));
    let b = built?.join(file.file_stem()?).with_extension("bitmap");
    (is_png && b.is_file()).then_some(b)
}

/// Loads the textures `needed` from `files` (texture number to file), in
/// parallel; a PNG is dithered with its number's mode in `modes` (the
/// texture list's options for it), else with `settings`' mode. A number no
/// file provides is an error naming every such number (about `key_path`,
/// the key that asks for them); otherwise the first failure in number order
/// is returned.
///
/// With `built` (the folder the pipeline dithers into), a PNG whose
/// `built/<stem>.bitmap` exists is read from there instead: what the C64
/// will load.
pub fn load_textures(
    needed: &BTreeSet<u8>,
    files: &BTreeMap<u8, PathBuf>,
    modes: &BTreeMap<u8, crate::dither::Mode>,
    built: Option<&Path>,
    key_path: &Path,
    settings: &Settings,
) -> Result<Bank> {
    let missing: Vec<u8> = needed
        .iter()
        .copied()
        .filter(|n| !files.contains_key(n))
        .collect();
    if !missing.is_empty() {
        return Err(Error::problem(key_path, None, Problem::MissingTextures(missing)));
    }
    let loaded: Vec<Result<(u8, Texture)>> = needed
        .par_iter()
        .map(|&n| {
            let s = match modes.get(&n) {
                Some(&mode) => Settings {
                    mode,
                    pens: settings.pens,
                },
                None => settings.clone(),
            };
            if let Some(b) = built_bitmap(built, &files[&n]) {
                return Ok((n, io::read_texture(&b)?));
            }
            Ok((n, load_texture(&files[&n], &s)?))
        })
        .collect();
    let mut textures = Bank::default();
    for r in loaded {
        let (n, t) = r?;
        textures.add(n, t);
    }
    Ok(textures)
}
