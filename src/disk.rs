//! A disk Crazy loads: the map, the key and every texture of the list on a
//! 1541 or 1581 image ([`crate::c64::disk_image`]), under the names the seed's Slang loads
//! them by (§5.3.1: `load "redbrick.bitmap",dev,$8000`), and that Slang.
//!
//! The files, in this order: `<map stem>.map` and `<map stem>.key` (the
//! bytes `mapmake` writes), every texture of the list in the order of its
//! numbers as `<picture stem>.bitmap` (the pipeline's `.bitmap` from the
//! `built` folder when it is there, else the picture dithered with its list
//! line's options, the bytes `dither --options-from` writes; a `.bitmap` in
//! the list as it is), then each added PRG under its own stem.

use crate::c64::bitmap::{Texture, texture_file_bytes};
use crate::c64::disk_image::{self as d64, Format};
use crate::dither::Settings;
use crate::error::{Error, Result};
use crate::scene::{Scene, built_bitmap, load_texture};
use rayon::prelude::*;
use std::path::{Path, PathBuf};

/// Where a file on the disk comes from, for messages.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Source {
    /// The map.
    Map,
    /// The key.
    Key,
    /// Texture `number`, named on `line` of the list.
    Texture {
        /// Its number.
        number: u8,
        /// Its line in the list (0 when it came from elsewhere).
        line: usize,
    },
    /// A file given to add.
    Added(PathBuf),
}

/// One file for the disk.
#[derive(Debug, Clone)]
pub struct Entry {
    /// Its name on the disk, as text (`redbrick.bitmap`).
    pub name: String,
    /// Where it comes from.
    pub source: Source,
    /// Its bytes, load address first.
    pub bytes: Vec<u8>,
}

/// The name a file is loaded by: the stem of `path` with `ext`.
fn disk_name(path: &Path, ext: &str) -> String {
    let stem = path
        .file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_default();
    if ext.is_empty() {
        stem
    } else {
        format!("{stem}.{ext}")
    }
}

/// The files of the disk for `scene` (its map, key, texture list and built
/// folder), with `added` (each a path and its bytes) last; textures are
/// dithered with `settings`' pens. Textures are made in parallel, in a
/// fixed order.
pub fn entries(scene: &Scene, added: &[(PathBuf, Vec<u8>)], settings: &Settings) -> Result<Vec<Entry>> {
    let mut out = vec![
        Entry {
            name: disk_name(&scene.map_path, "map"),
            source: Source::Map,
            bytes: scene.map.to_prg().to_bytes(),
        },
        Entry {
            name: disk_name(&scene.map_path, "key"),
            source: Source::Key,
            bytes: scene.key.to_prg().to_bytes(),
        },
    ];
    let list = &scene.textures;
    let modes = list.modes();
    let textures: Vec<(u8, &PathBuf)> = list.files.iter().map(|(&n, p)| (n, p)).collect();
    let made: Vec<Result<Entry>> = textures
        .par_iter()
        .map(|&(n, path)| {
            let bytes = if let Some(b) = built_bitmap(scene.built.as_deref(), path) {
                checked_texture(&b)?
            } else if crate::textures::is_picture(path) {
                let s = Settings {
                    mode: modes.get(&n).copied().unwrap_or(settings.mode),
                    pens: settings.pens,
                };
                texture_file_bytes(&load_texture(path, &s)?)
            } else {
                checked_texture(path)?
            };
            Ok(Entry {
                name: disk_name(path, "bitmap"),
                source: Source::Texture {
                    number: n,
                    line: list.lines.get(&n).copied().unwrap_or(0),
                },
                bytes,
            })
        })
        .collect();
    for e in made {
        out.push(e?);
    }
    for (path, bytes) in added {
        if bytes.len() < 2 {
            return Err(Error::input_at(
                path,
                format!("byte {}", bytes.len()),
                "not a PRG: a program file starts with its 2-byte load address",
            ));
        }
        out.push(Entry {
            name: disk_name(path, ""),
            source: Source::Added(path.clone()),
            bytes: bytes.clone(),
        });
    }
    Ok(out)
}

/// A `.bitmap`'s bytes, checked to be a texture.
fn checked_texture(path: &Path) -> Result<Vec<u8>> {
    let bytes = crate::io::read(path)?;
    Texture::from_file_bytes(path, &bytes)?;
    Ok(bytes)
}

/// Where an entry's mistakes are reported: the list's line for a texture,
/// the map, or the added file.
fn blame(scene: &Scene, e: &Entry) -> (PathBuf, Option<String>) {
    match &e.source {
        Source::Map | Source::Key => (scene.map_path.clone(), None),
        Source::Texture { line, .. } => match (&scene.list_path, line) {
            (Some(l), &n) if n > 0 => (l.clone(), Some(format!("{n}:1"))),
            _ => (scene.map_path.clone(), None),
        },
        Source::Added(p) => (p.clone(), None),
    }
}

/// The `format` disk image of `entries`, named `name` with ID `id`. A name
/// too long or unfit for PETSCII, two files with one name, or more than the
/// disk holds is an error naming what is involved (the list's lines).
pub fn image(scene: &Scene, entries: &[Entry], format: Format, name: &str, id: &str) -> Result<Vec<u8>> {
    let at = |e: &Entry, msg: String| {
        let (path, place) = blame(scene, e);
        match place {
            Some(p) => Error::input_at(&path, p, msg),
            None => Error::input(&path, msg),
        }
    };
    let mut files = Vec::with_capacity(entries.len());
    for (i, e) in entries.iter().enumerate() {
        let petscii = d64::petscii_name(&e.name).map_err(|why| at(e, why))?;
        if let Some(first) = entries[..i].iter().find(|f| f.name.eq_ignore_ascii_case(&e.name)) {
            let other = match (&first.source, &scene.list_path) {
                (Source::Texture { line, .. }, Some(l)) => format!("{}:{line}", l.display()),
                (Source::Added(p), _) => p.display().to_string(),
                _ => scene.map_path.display().to_string(),
            };
            return Err(at(
                e,
                format!(
                    "{} is a second file named {} on the disk (the first: {other})",
                    e.name, first.name
                ),
            ));
        }
        files.push(d64::File {
            name: petscii,
            kind: d64::TYPE_PRG,
            data: e.bytes.clone(),
        });
    }
    let disk_id: [u8; 2] = match id.as_bytes() {
        [a, b] if a.is_ascii_graphic() && b.is_ascii_graphic() => [*a, *b],
        _ => {
            return Err(Error::input(
                &scene.map_path,
                format!("disk ID '{id}' is not two characters"),
            ));
        }
    };
    let disk =
        d64::petscii_name(name).map_err(|why| Error::input(&scene.map_path, format!("disk name: {why}")))?;
    d64::write(format, &disk, disk_id, &files).map_err(|full| {
        let blocks: usize = entries.iter().map(|e| d64::blocks(e.bytes.len())).sum();
        // Where the files would fit, when a bigger disk holds them.
        let bigger = match format {
            Format::D64 if blocks <= Format::D81.free_on_empty() => format!(
                "; a {} holds {}",
                Format::D81.describe(),
                Format::D81.free_on_empty()
            ),
            _ => String::new(),
        };
        let what = match full {
            d64::Full::Blocks { .. } => format!(
                "the {} files need {blocks} blocks, more than the {} a {} holds{bigger}",
                entries.len(),
                format.free_on_empty(),
                format.describe()
            ),
            d64::Full::Entries { files } => {
                format!(
                    "{files} files, more than the {} a {} directory holds",
                    format.max_files(),
                    format.describe()
                )
            }
        };
        // The first of the largest (max_by_key keeps the last).
        let biggest = entries
            .iter()
            .rev()
            .max_by_key(|e| e.bytes.len())
            .map(|e| {
                format!(
                    " (the largest: {}, {} blocks)",
                    e.name,
                    d64::blocks(e.bytes.len())
                )
            })
            .unwrap_or_default();
        Error::input(&scene.map_path, format!("{what}{biggest}"))
    })
}

/// The loading code for these files in the seed's Slang (§5.3.1):
/// `InitMap()` loads the map to `$c000` and the key to `$5000`;
/// `LoadGfx()` loads each texture to `$8000` and hands it to `AddTexture`
/// under its list number, with `CountTex` first, as the seed's does.
pub fn slang(entries: &[Entry]) -> String {
    let name_of = |s: &Source| entries.iter().find(|e| &e.source == s).map(|e| e.name.as_str());
    let mut out = String::from(
        "; The loading code for this disk (crazy-tools disk), in the seed's Slang\n\
         ; (CRAZY, 5.3.1). The raycaster library (raycast3.o, at $3000) is loaded\n\
         ; by LoadGfx in the seed: put it on the disk with --add and load it first.\n\n",
    );
    out += "sub InitMap()\n  ubyte dev@$ba\n";
    if let (Some(m), Some(k)) = (name_of(&Source::Map), name_of(&Source::Key)) {
        out += &format!("  load \"{m}\",dev,$c000 ;map\n  load \"{k}\",dev,$5000 ;symbol-texture map\n");
    }
    out += "endsub\n\nsub LoadGfx()\n  byte dev@$ba\n";
    for e in entries {
        if let Source::Texture { number, .. } = e.source {
            out += &format!(
                "  CountTex({number})\n  load \"{}\",dev,$8000\n  AddTexture({number})\n",
                e.name
            );
        }
    }
    out += "endsub\n";
    out
}
