//! `crazy-tools preview`: a frame exactly as Crazy would draw it.
//!
//! [`raycast`](crate::raycast) casts the 160 rays, [`blaster`](crate::blaster)
//! ORs each hit's texture column into an emulated `$6000` bitmap, and the
//! result is a real C64 multicolor bitmap (8000 bytes) plus the list of rays.
//! Textures are chosen as §4.2 does: the map value indexes `xmaptex` for an
//! x-side hit and `ymaptex` for a y-side hit.

use crate::blaster::{TextureBank, draw_column, draw_column_direct};
use crate::c64::bitmap::{ScreenBitmap, Texture};
use crate::error::{Error, Result};
use crate::map::{CompileOptions, Key, Map, MapSize, SymbolTable};
use crate::raycast::{Camera, Column, Engine, Pose, Side, cast_frame};
use std::collections::{BTreeMap, BTreeSet};
use std::fmt::Write as _;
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
}

impl Scene {
    /// Reads a scene: a text map compiled in memory with `symbols` when one
    /// is given, else a `.map` file and its key (`key`, or the map's name with
    /// `.key`). The border is not checked here: see [`Scene::check_border`].
    pub fn load(map: &Path, key: Option<&Path>, symbols: Option<&Path>, size: MapSize) -> Result<Scene> {
        if let Some(sym) = symbols {
            let table = SymbolTable::parse(sym, &crate::fsx::read_text(sym)?)?;
            let text = crate::fsx::read_text(map)?;
            let opt = CompileOptions {
                size,
                allow_open_border: true,
            };
            let c = crate::map::compile(map, &text, &table, opt)?;
            return Ok(Scene {
                map: c.map,
                key: c.key,
                map_path: map.to_path_buf(),
                key_path: sym.to_path_buf(),
            });
        }
        let key_path = key.map_or_else(|| map.with_extension("key"), Path::to_path_buf);
        Ok(Scene {
            map: Map::from_file_bytes(map, &crate::fsx::read(map)?, size)?,
            key: Key::from_file_bytes(&key_path, &crate::fsx::read(&key_path)?)?,
            map_path: map.to_path_buf(),
            key_path,
        })
    }

    /// The texture number for a hit on `value`'s `side`.
    #[inline]
    pub fn texture_of(&self, value: u8, side: Side) -> u8 {
        let v = (value as usize).min(127);
        match side {
            Side::X => self.key.x[v],
            Side::Y => self.key.y[v],
        }
    }

    /// Refuses a map whose outer ring has an empty square: the engine does
    /// not check map edges (§5.2) and would run off it.
    pub fn check_border(&self) -> Result<()> {
        let gaps = self.map.border_gaps();
        if let Some(&(x, y)) = gaps.first() {
            return Err(Error::input(
                &self.map_path,
                format!(
                    "open border: square ({x}, {y}) of the outer ring is empty ({} in all); the engine does not check map edges and would run off the map",
                    gaps.len()
                ),
            ));
        }
        Ok(())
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

/// The frame's rays and which texture each hit shows.
#[derive(Debug, Clone)]
pub struct Rays {
    /// The 160 columns.
    pub columns: Vec<Column>,
    /// The texture number of each column's hit (0 where no hit).
    pub textures: Vec<u8>,
}

/// Casts the frame's rays.
pub fn cast(scene: &Scene, pose: Pose, cam: &Camera, engine: Engine) -> Rays {
    let columns = cast_frame(&scene.map, pose, cam, engine);
    let textures = columns
        .iter()
        .map(|c| c.hit.map_or(0, |h| scene.texture_of(h.value, h.side)))
        .collect();
    Rays { columns, textures }
}

impl Rays {
    /// The texture numbers the visible walls need.
    pub fn needed(&self) -> BTreeSet<u8> {
        self.columns
            .iter()
            .zip(&self.textures)
            .filter(|(c, _)| c.hit.is_some_and(|h| h.drawn_height > 0))
            .map(|(_, &t)| t)
            .collect()
    }

    /// The rays as CSV, one row per column (the `--dump-rays` contract; see
    /// the README). px, py, dx, dy are the engine's exact 8.8 values as
    /// decimals; `height` is before any cap.
    pub fn to_csv(&self, pose: Pose, cam: &Camera) -> String {
        let mut s = String::from("column,px,py,dx,dy,g,hit,map_x,map_y,value,side,height,tex_x,texture\n");
        for (c, &t) in self.columns.iter().zip(&self.textures) {
            let _ = write!(
                s,
                "{},{},{},{},{},{},",
                c.column, pose.x, pose.y, c.dx, c.dy, cam.g
            );
            match c.hit {
                Some(h) => {
                    let side = if h.side == Side::X { "x" } else { "y" };
                    let height = if h.height.is_finite() {
                        format!("{}", h.height)
                    } else {
                        "inf".into()
                    };
                    let _ = writeln!(
                        s,
                        "1,{},{},{},{side},{height},{},{t}",
                        h.map_x, h.map_y, h.value, h.tex_x
                    );
                }
                None => {
                    let _ = writeln!(s, "0,,,,,,,");
                }
            }
        }
        s
    }
}

/// Textures by number, each as its pens and as `AddTexture`'s copies.
#[derive(Debug, Default)]
pub struct Textures {
    banks: BTreeMap<u8, (Texture, TextureBank)>,
}

impl Textures {
    /// Adds texture `n`.
    pub fn add(&mut self, n: u8, t: Texture) {
        let bank = TextureBank::new(&t);
        self.banks.insert(n, (t, bank));
    }

    /// Whether texture `n` is here.
    pub fn has(&self, n: u8) -> bool {
        self.banks.contains_key(&n)
    }
}

/// Renders the frame with the blaster: a cleared buffer, one column per hit.
pub fn render(rays: &Rays, textures: &Textures) -> ScreenBitmap {
    let mut bitmap = ScreenBitmap::default();
    render_into(&mut bitmap, rays, textures);
    bitmap
}

/// [`render`] into an existing buffer (cleared first, as `ClearBitmap`).
pub fn render_into(bitmap: &mut ScreenBitmap, rays: &Rays, textures: &Textures) {
    bitmap.bytes.fill(0);
    for (c, &t) in rays.columns.iter().zip(&rays.textures) {
        if let (Some(h), Some((_, bank))) = (c.hit, textures.banks.get(&t)) {
            draw_column(bitmap, c.column, bank, h.tex_x, h.drawn_height);
        }
    }
}

/// Renders the frame with the direct renderer (no tables), for tests.
pub fn render_direct(rays: &Rays, textures: &Textures) -> ScreenBitmap {
    let mut bitmap = ScreenBitmap::default();
    for (c, &t) in rays.columns.iter().zip(&rays.textures) {
        if let (Some(h), Some((tex, _))) = (c.hit, textures.banks.get(&t)) {
            draw_column_direct(&mut bitmap, c.column, tex, h.tex_x, h.drawn_height);
        }
    }
    bitmap
}

/// Reads texture `n` from `path`: a `.bitmap` as it is, a `.png` dithered
/// with `settings` (the default options, in the screen's colours).
pub fn load_texture(path: &Path, settings: &crate::dither::Settings) -> Result<Texture> {
    let is_png = path.extension().is_some_and(|e| e.eq_ignore_ascii_case("png"));
    if is_png {
        let img = crate::dither::source::load(
            path,
            crate::dither::source::Fit::Stretch,
            crate::dither::source::Alpha::Over(settings.pens[0]),
        )?;
        Ok(crate::dither::dither(&img, settings))
    } else {
        crate::c64::bitmap::read_texture_file(path)
    }
}
