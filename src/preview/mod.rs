//! A frame as the seed's engine computes it (CRAZY write-up §2–4): cast and
//! render.
//!
//! [`raycast`] casts the 160 rays, each hit gets the texture
//! §4.2 picks for it (the map value indexes `xmaptex` for an x-side hit and
//! `ymaptex` for a y-side hit, [`Key::texture_of`]), and
//! [`blaster`](crate::blaster) ORs each hit's texture column into an
//! emulated `$6000` bitmap: a real C64 multicolor bitmap (8000 bytes).
//! [`csv`] writes the rays as `--dump-rays` does.

pub mod csv;

use crate::blaster::{Bank, draw_column};
use crate::c64::bitmap::ScreenBitmap;
use crate::fixed::Fx;
use crate::map::{Key, Map};
use crate::raycast::{self, Camera, Column, Engine, Hit, Pose, cast_columns};
use crate::scene::Scene;
use std::collections::BTreeSet;

/// A hit and the texture it shows.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Wall {
    /// What the ray hit.
    pub hit: Hit,
    /// The texture number the key gives that side of that square (0: none).
    pub texture: u8,
}

/// One screen column's ray as the engine cast it, and the texture its hit
/// shows.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Ray {
    /// The column, the ray and what it hit.
    pub cast: Column,
    /// The texture number the key gives the side hit (0: none, or no hit).
    pub texture: u8,
}

impl Ray {
    /// The wall, or `None` when nothing was hit within the step cap.
    pub fn wall(&self) -> Option<Wall> {
        self.cast.hit.map(|hit| Wall {
            hit,
            texture: self.texture,
        })
    }
}

/// Casts the frame's 160 rays and picks each hit's texture.
pub fn cast(scene: &Scene, pose: Pose, cam: &Camera, engine: Engine) -> Vec<Ray> {
    cast_keyed(&scene.map, &scene.key, pose, cam, engine)
}

/// [`cast`] with `key` for the scene's key: a walk's frame, after
/// `Animate()` has changed the key ([`crate::walk`]).
pub fn cast_keyed(map: &Map, key: &Key, pose: Pose, cam: &Camera, engine: Engine) -> Vec<Ray> {
    cast_columns(map, pose, cam, engine)
        .map(|c| Ray {
            cast: c,
            texture: c
                .hit
                .and_then(|hit| key.texture_of(hit.value, hit.side))
                .unwrap_or(0),
        })
        .collect()
}

/// The largest step cap a ray takes (the stepper counts in a `u32`, and
/// Crazy's is a byte).
pub const MOST_STEPS: u32 = 255;

/// Columns of a frame that ran out of steps: how many hit nothing within the
/// camera's cap, and the cap that lets every one of them hit (the most steps
/// any of them takes with a cap of [`MOST_STEPS`]; a column that hit took
/// fewer), or `None` when one hits nothing even then. `None` overall when
/// every column hit. Only the columns that ran out are cast again.
pub fn out_of_steps(
    map: &Map,
    pose: Pose,
    cam: &Camera,
    engine: Engine,
    rays: &[Ray],
) -> Option<(usize, Option<u32>)> {
    let far = Camera {
        max_steps: MOST_STEPS,
        ..*cam
    };
    let short: Vec<(Fx, Fx)> = rays
        .iter()
        .filter(|r| r.cast.hit.is_none() && (r.cast.dx.0, r.cast.dy.0) != (0, 0))
        .map(|r| (r.cast.dx, r.cast.dy))
        .collect();
    if short.is_empty() {
        return None;
    }
    let reach = short.iter().try_fold(0, |most, &ray| {
        match raycast::cast(map, pose, ray, &far, engine) {
            (steps, Some(_)) => Some(most.max(steps)),
            (_, None) => None,
        }
    });
    Some((short.len(), reach))
}

/// The texture numbers the visible walls need.
pub fn needed(rays: &[Ray]) -> BTreeSet<u8> {
    rays.iter()
        .filter_map(|r| r.wall())
        .filter(|w| w.hit.drawn_height > 0)
        .map(|w| w.texture)
        .collect()
}

/// Renders the frame with the blaster: a cleared buffer, one column per hit.
pub fn render(rays: &[Ray], textures: &Bank) -> ScreenBitmap {
    let mut bitmap = ScreenBitmap::default();
    render_into(&mut bitmap, rays, textures);
    bitmap
}

/// [`render`] into an existing buffer (cleared first, as `ClearBitmap`).
pub fn render_into(bitmap: &mut ScreenBitmap, rays: &[Ray], textures: &Bank) {
    bitmap.bytes.fill(0);
    for r in rays {
        if let Some(w) = r.wall()
            && let Some(unpacked) = textures.unpacked(w.texture)
        {
            draw_column(bitmap, r.cast.column, unpacked, w.hit.tex_x, w.hit.drawn_height);
        }
    }
}
