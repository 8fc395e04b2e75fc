//! A disk Crazy loads: the map, the key and every texture of the list on a
//! 1541 or 1581 image ([`crate::c64::disk_image`]), under the names the seed's Slang loads
//! them by (§5.3.1: `load "redbrick.bitmap",dev,$8000`), and that Slang.
//!
//! The files, in this order: `<map stem>.map` and `<map stem>.key` (the
//! bytes `mapmake` writes; a map past `$cfff` in three parts, see
//! [`map_parts`]), `<map stem>.rows` for a map outside the seed's 64x64
//! array ([`crate::map::row_table`]), every texture of the list in the order of its
//! numbers as `<picture stem>.bitmap` (the pipeline's `.bitmap` from the
//! `built` folder when it is there, else the picture dithered with its list
//! line's options, the bytes `dither --options-from` writes; a `.bitmap` in
//! the list as it is), then each added PRG under its own stem.

use crate::c64::bitmap::{Texture, texture_file_bytes};
use crate::c64::disk_image::{self as d64, Format};
use crate::c64::prg::Prg;
use crate::c64::{IO_START, KERNAL_START, MAP_LOAD, MAP_ROWS_LO, TEXTURE_LOAD};
use crate::dither::Settings;
use crate::error::{Error, Result};
use crate::scene::{Scene, built_bitmap, load_texture};
use rayon::prelude::*;
use std::path::{Path, PathBuf};

/// Where a file on the disk comes from, for messages.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Source {
    /// The map (of a map past `$cfff`, the part for `$c000-$cfff`).
    Map,
    /// The part of a map past `$cfff` that goes to this address: `$d000`
    /// (loaded to `$8000` and copied) or `$e000` (see [`map_parts`]).
    MapPart(u16),
    /// The key.
    Key,
    /// The row table of a map outside the seed's 64x64 array.
    Rows,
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
    let map = scene.map.to_prg();
    let mut parts = map_parts(&map).into_iter();
    let mut out = vec![
        Entry {
            name: disk_name(&scene.map_path, "map"),
            source: Source::Map,
            bytes: parts.next().map(|p| p.to_bytes()).unwrap_or_default(),
        },
        Entry {
            name: disk_name(&scene.map_path, "key"),
            source: Source::Key,
            bytes: scene.key.to_prg().to_bytes(),
        },
    ];
    if let Some(rows) = crate::map::row_table(scene.map.size) {
        out.push(Entry {
            name: disk_name(&scene.map_path, "rows"),
            source: Source::Rows,
            bytes: rows.to_bytes(),
        });
    }
    for p in parts {
        out.push(Entry {
            name: disk_name(&scene.map_path, if p.load == IO_START { "mpd" } else { "mpe" }),
            source: Source::MapPart(p.load),
            bytes: p.to_bytes(),
        });
    }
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
        out.push(e.map_err(|e| list.explain(e))?);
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

/// The map's file cut where a KERNAL load must stop: the part for
/// `$c000-$cfff`, then the part for `$d000-$dfff` (where a load with I/O
/// banked in would write the VIC, SID and CIAs: InitMap loads it to `$8000`
/// and copies it with I/O out) and the part for `$e000-$ffff` (a load
/// there writes the RAM under the KERNAL ROM), each a PRG of the address
/// it belongs at. A map within `$c000-$cfff` is one part, itself.
pub fn map_parts(map: &Prg) -> Vec<Prg> {
    let cuts = [MAP_LOAD, IO_START, KERNAL_START];
    let mut parts = Vec::new();
    for (i, &at) in cuts.iter().enumerate() {
        let from = (at - MAP_LOAD) as usize;
        let to = cuts
            .get(i + 1)
            .map_or(map.data.len(), |&n| (n - MAP_LOAD) as usize);
        if from < map.data.len() {
            parts.push(Prg::new(at, map.data[from..to.min(map.data.len())].to_vec()));
        }
    }
    parts
}

/// A `.bitmap`'s bytes, checked to be a texture.
fn checked_texture(path: &Path) -> Result<Vec<u8>> {
    let bytes = crate::io::read_texture_bytes(path)?;
    Texture::from_file_bytes(path, &bytes)?;
    Ok(bytes)
}

/// Where an entry's mistakes are reported: the list's line for a texture,
/// the map, or the added file.
fn blame(scene: &Scene, e: &Entry) -> (PathBuf, Option<String>) {
    match &e.source {
        Source::Map | Source::MapPart(_) | Source::Key | Source::Rows => (scene.map_path.clone(), None),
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
/// `InitMap()` loads the map to `$c000` and the key to `$5000` (and a map's
/// row table to `$5e00`, its parts past `$cfff` as [`map_parts`] says, with
/// comments that say what the game must do);
/// `LoadGfx()` loads each texture to `$8000` and hands it to `AddTexture`
/// under its list number, with `CountTex` first, as the seed's does.
pub fn slang(entries: &[Entry]) -> String {
    let entry_of = |s: &Source| entries.iter().find(|e| &e.source == s);
    let name_of = |s: &Source| entry_of(s).map(|e| e.name.as_str());
    let mut out = String::from(
        "; The loading code for this disk (crazy-tools disk), in the seed's Slang\n\
         ; (CRAZY, 5.3.1). The raycaster library (raycast3.o, at $3000) is loaded\n\
         ; by LoadGfx in the seed: put it on the disk with --add and load it first.\n\n",
    );
    let rows = name_of(&Source::Rows);
    let io_part = entry_of(&Source::MapPart(IO_START));
    if let Some(r) = rows {
        out += &format!(
            "; The map is not the seed's 64x64 array: Crazy finds its rows through the\n\
             ; row table {r}, which InitMap loads over the library's at $5e00 (low\n\
             ; bytes) and $5e80 (high; CRAZY 5.2). Call InitMap after LoadTables.\n"
        );
    }
    if io_part.is_some() {
        out += "; The map runs past $cfff, under the I/O area and the KERNAL ROM (CRAZY 5.2:\n\
                ; \"up to 128x128 if you switch out ROM at $d000-$ffff\"). InitMap loads the\n\
                ; part for $e000-$ffff straight there (a write under ROM reaches the RAM) and\n\
                ; the part for $d000-$dfff to $8000 (free until LoadGfx), then copies it there\n\
                ; with interrupts off and $01 = $34 (RAM everywhere), and puts $01 back.\n\
                ; The game must switch the same way to read the map: DrawCamera, RayCast and\n\
                ; ReadJoy's look at the map run with $01 = $34 and interrupts off, and $01 is\n\
                ; put back before the joystick, SetVICBuffer or the KERNAL are used.\n";
    }
    if rows.is_some() {
        out += "\n";
    }
    // `byte dev@$ba` in both routines: the seed's §5.3.1 has `byte` in the
    // library's own LoadTables and in LoadGfx, and `ubyte` once, in InitMap;
    // one type for one variable (the device number, 8..30, fits either).
    out += "sub InitMap()\n  byte dev@$ba\n";
    if let (Some(m), Some(k)) = (name_of(&Source::Map), name_of(&Source::Key)) {
        if io_part.is_none() {
            out += &format!("  load \"{m}\",dev,$c000 ;map\n");
        } else {
            out += &format!("  load \"{m}\",dev,$c000 ;map, $c000-$cfff\n");
        }
        if let Some(e) = entry_of(&Source::MapPart(KERNAL_START)) {
            out += &format!(
                "  load \"{}\",dev,$e000 ;map, $e000-$ffff (under the KERNAL ROM)\n",
                e.name
            );
        }
        if let Some(e) = io_part {
            let pages = (e.bytes.len() - 2).div_ceil(256);
            out += &format!(
                "  load \"{}\",dev,${TEXTURE_LOAD:04x} ;map, $d000-$dfff: copied there below\n\
                 \x20 sei\n\
                 \x20 lda $01\n\
                 \x20 pha\n\
                 \x20 lda #$34 ;RAM at $a000-$ffff: ROM and I/O out\n\
                 \x20 sta $01\n\
                 \x20 lda #${:02x}\n\
                 \x20 sta :from+2\n\
                 \x20 lda #${:02x}\n\
                 \x20 sta :to+2\n\
                 \x20 ldy #{pages} ;pages\n\
                 \x20 ldx #0\n\
                 :copy\n\
                 :from lda ${TEXTURE_LOAD:04x},x\n\
                 :to sta ${IO_START:04x},x\n\
                 \x20 inx\n\
                 \x20 bne :copy\n\
                 \x20 inc :from+2\n\
                 \x20 inc :to+2\n\
                 \x20 dey\n\
                 \x20 bne :copy\n\
                 \x20 pla\n\
                 \x20 sta $01\n\
                 \x20 cli\n",
                e.name,
                TEXTURE_LOAD >> 8,
                IO_START >> 8
            );
        }
        out += &format!("  load \"{k}\",dev,$5000 ;symbol-texture map\n");
        if let Some(r) = rows {
            out += &format!("  load \"{r}\",dev,${MAP_ROWS_LO:04x} ;the map's row addresses, $5e00-$5eff\n");
        }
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
