//! A scene: the map, its key and its textures, loaded the ways the tools
//! take them (CRAZY write-up §5.2 for the map and key, §4.2 for how a hit's
//! map value picks its texture, §5.1.2 for texture numbers).
//!
//! `preview`, `walk` and `report` open scenes here ([`Scene::open`] from its
//! [`Sources`]); the map may be a compiled `.map` file with its `.key`, or a
//! text map compiled in memory with its symbol table.

use crate::blaster::Bank;
use crate::c64::bitmap::Texture;
use crate::c64::{KEY_LOAD, MAP_LOAD};
use crate::dither::source::{Alpha, Fit, read_picture};
use crate::dither::{Settings, dither};
use crate::error::{Error, Problem, Result};
use crate::map::symbols::MAX_VALUE;
use crate::map::{CompileOptions, Key, Map, MapSize, SymbolTable};
use crate::raycast::Pose;
use crate::textures::TextureList;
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
    /// Which file gives each texture number, and how a picture is
    /// dithered: the texture list with [`Sources::overrides`] applied
    /// (empty for a scene of a map and key alone).
    pub textures: TextureList,
    /// The texture list's file, if there is one.
    pub list_path: Option<PathBuf>,
    /// The folder of the pipeline's `.bitmap`s ([`Sources::built`]).
    pub built: Option<PathBuf>,
}

/// Where a scene comes from: the files `preview` and `walk` take.
#[derive(Debug, Clone, Default)]
pub struct Sources {
    /// The map: a `.map` file, or a text map compiled with `symbols`.
    pub map: PathBuf,
    /// The key file (default: the map's name with `.key`); unread with
    /// `symbols`.
    pub key: Option<PathBuf>,
    /// A symbol table: the text map is compiled in memory.
    pub symbols: Option<PathBuf>,
    /// The map's size; `None`: the text's (its lines and their length) or,
    /// for a `.map`, its key's ([`MapSize::of_text`], [`Key::room_size`]).
    pub size: Option<MapSize>,
    /// The texture list.
    pub list: Option<PathBuf>,
    /// Single textures, each over the list's line for its number (and
    /// dithered with the default settings when a picture).
    pub overrides: Vec<(u8, PathBuf)>,
    /// The folder the pipeline dithers into: a listed PNG whose
    /// `built/<stem>.bitmap` exists is read from there (what the C64 will
    /// load).
    pub built: Option<PathBuf>,
}

impl Scene {
    /// Opens a scene from its sources: reads the texture list and applies
    /// the overrides, then reads the map and key (or compiles the text map)
    /// and refuses an open border. Textures are loaded later, only those a
    /// view needs ([`Scene::load_textures`]).
    pub fn open(s: &Sources) -> Result<Scene> {
        Scene::open_with(s, false)
    }

    /// [`Scene::open`], with an open border taken when `open_border` (the
    /// editor's `--allow-open-border`: the engines stop at the map's edge,
    /// the C64's would not).
    pub fn open_with(s: &Sources, open_border: bool) -> Result<Scene> {
        let mut textures = match &s.list {
            Some(l) => TextureList::read(l)?,
            None => TextureList::default(),
        };
        for (n, p) in &s.overrides {
            textures.set(*n, p.clone());
        }
        let mut scene = Scene::load(&s.map, s.key.as_deref(), s.symbols.as_deref(), s.size)?;
        if !open_border {
            scene.check_border()?;
        }
        scene.textures = textures;
        scene.list_path = s.list.clone();
        scene.built = s.built.clone();
        Ok(scene)
    }

    /// Every file the scene reads or may read: the map, the key or symbol
    /// table, the texture list, each texture's file and the built
    /// `.bitmap`s that stand in for them (for the output guard).
    pub fn inputs(&self) -> Vec<PathBuf> {
        let mut inputs = vec![self.map_path.clone(), self.key_path.clone()];
        inputs.extend(self.list_path.clone());
        inputs.extend(self.textures.files.values().cloned());
        inputs.extend(
            self.textures
                .files
                .values()
                .filter_map(|f| built_bitmap(self.built.as_deref(), f)),
        );
        inputs
    }

    /// Loads the textures `needed` from the scene's files (see
    /// [`load_textures`]), pictures dithered onto `pens` with their list
    /// line's options.
    pub fn load_textures(&self, needed: &BTreeSet<u8>, pens: [[u8; 3]; 4]) -> Result<Bank> {
        let settings = Settings {
            pens,
            ..Settings::default()
        };
        load_textures(
            needed,
            &self.textures.files,
            &self.textures.modes(),
            self.built.as_deref(),
            &self.key_path,
            &settings,
        )
        .map_err(|e| self.textures.explain(e))
    }

    /// Compiles a text map with its symbol table, in memory. The border is
    /// not checked here: see [`Scene::check_border`].
    pub fn from_text(
        map_path: &Path,
        map_text: &str,
        symbols_path: &Path,
        symbols_text: &str,
        size: Option<MapSize>,
    ) -> Result<Scene> {
        let table = SymbolTable::parse(symbols_path, symbols_text)?;
        let size = match size {
            Some(s) => s,
            None => MapSize::of_text(map_path, map_text)?,
        };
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
            textures: TextureList::default(),
            list_path: None,
            built: None,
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
    pub fn load(
        map: &Path,
        key: Option<&Path>,
        symbols: Option<&Path>,
        size: Option<MapSize>,
    ) -> Result<Scene> {
        let [_, second] = Scene::files(map, key, symbols);
        if symbols.is_some() {
            return Scene::from_text(map, &io::read_text(map)?, &second, &io::read_text(&second)?, size);
        }
        // The map is read first, so a missing map is named even when its
        // key is missing too; its size is the key's.
        // Each is read no further than one byte past its longest
        // (`/dev/zero` as a map reads 16,387 bytes).
        let (bytes, len) = io::read_head(map, map::MAX_MAP_FILE_BYTES)?;
        if looks_like_a_text_map(&bytes) {
            return Err(Error::input(
                map,
                "is a text map, not a .map file (no load address $c000): add --symbols FILE to compile it",
            ));
        }
        if bytes.len() > map::MAX_MAP_FILE_BYTES {
            return Err(io::too_long(map, MAP_LOAD, map::MAX_MAP_FILE_BYTES, false, len));
        }
        let key = io::read_c64(&second, KEY_LOAD, map::KEY_FILE_BYTES, true)?;
        Scene::from_bytes((map, &bytes), (&second, &key), size)
    }

    /// A scene from a `.map` file's bytes and its key's, each with the
    /// name messages give it (the map's values above 127 are refused). The
    /// size is the one the key holds ([`Key::room_size`]); `size`, when
    /// given, must be the same.
    pub fn from_bytes(map: (&Path, &[u8]), key: (&Path, &[u8]), size: Option<MapSize>) -> Result<Scene> {
        let k = Key::from_file_bytes(key.0, key.1)?;
        let room = k.size_for(key.0, size)?;
        Ok(Scene {
            map: parse_map(map.0, map.1, room)?,
            key: k,
            map_path: map.0.to_path_buf(),
            key_path: key.0.to_path_buf(),
            map_is_text: false,
            textures: TextureList::default(),
            list_path: None,
            built: None,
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
                format!(
                    "position ({}, {}) is outside the {w}x{h} map (x counts squares from the left, 0..{w}; y up from the bottom line, 0..{h})",
                    pose.x, pose.y
                ),
            ));
        }
        let v = self.map.at(x as usize, y as usize);
        if v != 0 {
            return Err(Error::input(
                &self.map_path,
                format!(
                    "position ({}, {}) is inside a wall: square ({x}, {y}) holds value {v} (y counts up from the bottom line: square ({x}, {y}) is line {} of the text map, column {})",
                    pose.x,
                    pose.y,
                    h - y,
                    x + 1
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
            format!("byte {}", 2 + y * size.row_stride() + x),
            format!(
                "square ({x}, {y}) holds value {}, above {MAX_VALUE}: the key has no texture for it",
                map.cells[i]
            ),
        ));
    }
    Ok(map)
}

/// Reads texture `n`'s file: a `.bitmap` as it is, a picture dithered with
/// `settings` (the list's pictures are stretched to 80x160, transparency
/// over pen 0).
pub fn load_texture(path: &Path, settings: &Settings) -> Result<Texture> {
    let picture = crate::textures::is_picture(path);
    if picture {
        let img = read_picture(path, Fit::Stretch, Alpha::Over(settings.pens[0]))?;
        Ok(dither(&img, settings))
    } else {
        io::read_texture(path)
    }
}

/// The pipeline's `.bitmap` for picture `file` in folder `built`, if the
/// file is a PNG and it is there.
pub fn built_bitmap(built: Option<&Path>, file: &Path) -> Option<PathBuf> {
    let picture = crate::textures::is_picture(file);
    let b = built?.join(file.file_stem()?).with_extension("bitmap");
    (picture && b.is_file()).then_some(b)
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

/// Whether `bytes` read as a `.map` are a text map instead: no `$c000`
/// load address, and nothing but printable ASCII, spaces and line ends in
/// the first lines (a `.map` starts `00 c0`).
fn looks_like_a_text_map(bytes: &[u8]) -> bool {
    !bytes.starts_with(&crate::c64::MAP_LOAD.to_le_bytes())
        && bytes.len() >= 3
        && bytes
            .iter()
            .take(1024)
            .all(|&b| b == b'\n' || b == b'\r' || (b' '..=b'~').contains(&b))
}
