//! The engine experiment: each engine's time per frame and error against
//! the exact engine, and how the cost grows with rays x steps and map size.

use super::{Input, median};
use crate::blaster::Bank;
use crate::c64::bitmap::{ScreenBitmap, Texture};
use crate::c64::{TEXTURE_H, TEXTURE_W};
use crate::map::{Map, MapSize};
use crate::measure::{EngineError, compare};
use crate::poses::{hard_poses, random_walk};
use crate::preview;
use crate::raycast::{Camera, Engine, Pose, cast_frame};
use std::time::Instant;

/// One engine's results.
#[derive(Debug, Clone)]
pub struct EngineRow {
    /// The engine.
    pub engine: Engine,
    /// Median time per frame (160 rays + blaster), µs.
    pub frame_us: f64,
    /// Error against the exact engine.
    pub error: EngineError,
}

/// A point of the cost-growth measurement.
#[derive(Debug, Clone, Copy)]
pub struct CostPoint {
    /// Map side (64 or 128).
    pub map_side: usize,
    /// The step cap.
    pub max_steps: u32,
    /// Mean ray steps per frame (sum over the 160 columns).
    pub steps_per_frame: f64,
    /// Mean µs per frame, rays only.
    pub frame_us: f64,
}

/// The experiment's results.
pub struct Engines {
    /// One row per engine.
    pub rows: Vec<EngineRow>,
    /// Cost growth.
    pub cost: Vec<CostPoint>,
    /// Poses the errors were measured on.
    pub poses: usize,
}

/// Runs the experiment on the input's scene: the hard cases plus a seeded
/// walk for the errors, every second (quick: eighth) pose timed.
pub fn run(input: &Input) -> Engines {
    let q = input.quick;
    let scene = &input.scene;
    let cam = Camera::default();
    let mut poses = hard_poses(&scene.map);
    poses.extend(random_walk(&scene.map, if q { 200 } else { 1000 }, 64));
    // A texture for every number so the blaster does real work.
    let mut textures = Bank::default();
    let pens: Vec<u8> = (0..TEXTURE_W * TEXTURE_H)
        .map(|i| ((i * 7 + i / 80) % 4) as u8)
        .collect();
    for n in 1..=236 {
        textures.add(n, Texture::from_pens(pens.clone()));
    }
    let timing_poses: Vec<Pose> = poses.iter().step_by(if q { 8 } else { 2 }).copied().collect();
    let rows = Engine::ALL
        .iter()
        .map(|&engine| {
            let mut bitmap = ScreenBitmap::default();
            let mut times = Vec::new();
            for &p in &timing_poses {
                let start = Instant::now();
                let rays = preview::cast(scene, p, &cam, engine);
                preview::render_into(&mut bitmap, &rays, &textures);
                std::hint::black_box(&bitmap);
                times.push(start.elapsed().as_secs_f64() * 1e6);
            }
            EngineRow {
                engine,
                frame_us: median(times),
                error: compare(&scene.map, &poses, &cam, engine, Engine::Exact),
            }
        })
        .collect();
    Engines {
        rows,
        cost: cost_growth(&scene.map, q),
        poses: poses.len(),
    }
}

/// Step caps varied on the demo map and on it tiled to 128x128: the time
/// per step should stay flat.
fn cost_growth(map: &Map, quick: bool) -> Vec<CostPoint> {
    let big = tile(map);
    let walk = random_walk(map, if quick { 50 } else { 300 }, 7);
    let mut cost = Vec::new();
    for (side, m) in [(64, map), (128, &big)] {
        for max_steps in [2u32, 4, 8, 16, 32, 64] {
            let c = Camera {
                max_steps,
                ..Camera::default()
            };
            let mut steps = 0u64;
            let start = Instant::now();
            for &p in &walk {
                let cols = cast_frame(m, p, &c, Engine::Fixed);
                steps += cols.iter().map(|c| c.steps as u64).sum::<u64>();
            }
            let us = start.elapsed().as_secs_f64() * 1e6 / walk.len() as f64;
            cost.push(CostPoint {
                map_side: side,
                max_steps,
                steps_per_frame: steps as f64 / walk.len() as f64,
                frame_us: us,
            });
        }
    }
    cost
}

/// The map repeated 2x2 into a map twice the size (its own borders stay
/// inside).
pub fn tile(m: &Map) -> Map {
    let (w, h) = (m.size.w, m.size.h);
    let size = MapSize { w: 2 * w, h: 2 * h };
    let cells = (0..size.w * size.h)
        .map(|i| m.at((i % size.w) % w, (i / size.w) % h))
        .collect();
    Map { size, cells }
}
