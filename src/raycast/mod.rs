//! The raycaster: Crazy's fixed-point engine and an exact reference
//! (CRAZY write-up §2, §3, §4.1–4.4).
//!
//! Coordinates: x grows to the east, **y grows to the north** (up the text
//! map: the text's last line is y = 0). Theta 0 looks east, 16 north.
//!
//! # The camera (§3, §4.2)
//! The look direction is `(64cos θ, 64sin θ)` from [`cos`]/[`sin`]. Column c
//! of 160 casts `dir + (c - 80)·cam` where `cam = (dy/128, -dx/128)` (the
//! seed's `DX128`/`DY128`: an arithmetic shift right by 7, rounding toward
//! minus infinity), so column 80 looks along `dir` and the edge rays are
//! `atan(80/128) = 32°` off it: a field of view of 64°. `--fov` replaces
//! the shift by `round(d·tan(fov/2)/80)`.
//!
//! # The fixed engine, step by step
//! 1. `SetDxDy` (§4.1.1): the quadrant from the signs; `|dx|`, `|dy|`;
//!    `lx` = the position's x fraction when dx < 0, `1 - fraction` when
//!    dx >= 0 — so exactly on an edge lx is 0 looking back and 1.0 looking
//!    forward, the rule of §4.1.1. (§4.4's "lx = 0: do not subtract one" is
//!    the same rule for the dx >= 0 case, where the seed stores 1.0 as a low
//!    byte of 0; holding lx as 0..=256 makes it fall out of `N + lx`.)
//! 2. Reciprocals 1/|dx|, 1/|dy| with 16 fractional bits by [`recip`] (shift
//!    to 8 bits, table, shift back; saturating at `$ffff` for |d| <= 1.0), or
//!    [`recip16`] for the seed's proposed 16-bit table (`fixed16`).
//! 3. `deltaXY = lx·(1/dx) - ly·(1/dy)` (products shifted to 16 fractional
//!    bits), then at most `max_steps` (16) iterations of §4.3's loop: if
//!    deltaXY < 0 step x and add 1/dx, else step y and subtract 1/dy — an
//!    exact tie steps y — and look the square up. The side is the axis of
//!    the last step. deltaXY stays within 17 bits signed, as in the seed.
//! 4. The distance `N + lx` (or `M + ly`) in 8.8, N = squares stepped - 1.
//! 5. Height `h = g·d/(N + lx)` by [`project`] (shift to 8 bits, `g/z`
//!    table, a multiply: the seed's quarter-square one is exact, see
//!    [`crate::fixed::mul8`]), an integer number of rows. The seed caps heights
//!    at 1023 ([`MAX_HEIGHT`]).
//! 6. Texture column (§4.4): `offset = g·d_other/h` by the same projection
//!    with the *capped* h as the denominator, added to or subtracted from
//!    the position's other coordinate by quadrant; the fraction times 80
//!    ([`tex_column`]); flipped as `80·(1 - frac)` on the left x-edge
//!    (dx > 0) and the top y-edge (dy < 0); clamped to 79 as `DrawVLine`
//!    does.
//!
//! # The `fixed16-dda` proposal
//! The seed's texture column divides by the *integer* height (step 6),
//! which loses the fraction: a third of columns are more than one texel
//! off. `fixed16-dda` keeps everything of `fixed16` but reads the hit's
//! position along the wall from deltaXY, which already holds `t_x - t_y`
//! (see `cast_fixed`): measured, the texture column is then more than
//! one texel off in 0.2% of columns. It replaces the second projection by one
//! multiply; `cargo bench -- frame` measures it no slower (11.2 against
//! 11.7 µs a frame at the seed's start).
//!
//! # The exact engine
//! The same rays (the fixed engine's 8.8 vectors, read exactly) stepped by an
//! exact integer DDA: an x-crossing comes first when `nx·|dy| < ny·|dx|`,
//! with nx, ny the raw distances to the next edges — no division, no
//! rounding, ties to y as the seed. Heights are `g/t` in f64 for the hit
//! point `p + t·d`; texture columns are computed from the exact rational hit
//! coordinate with the same flip rule. It is the reference every error is
//! measured against.

use crate::c64::{MAX_HEIGHT, SCREEN_W as COLUMNS, TEXTURE_W};

use crate::fixed::{Fx, cos, project, project_rounded, recip, recip16, sin, tex_column};
use crate::map::{Map, Side};

mod exact;
mod fixed_point;
mod robust;

use exact::cast_exact;
use fixed_point::cast_fixed;
use robust::cast_robust;

/// The centre column, which looks along `dir` (§3: `xr = 80`).
pub const CENTRE: i32 = 80;
/// The seed's step cap (§4.3: "The maximum number of iterations is set at 16").
pub const DEFAULT_MAX_STEPS: u32 = 16;
/// The seed's `g`: 4 puts a wall one square away (perpendicular) at 256
/// rows, the height a 64° field of view gives with square pixels
/// (`160 px / tan 32° / |dir| = 256 / 64`).
pub const DEFAULT_G: u32 = 4;
/// Texture width (§4.4: "the texture width (80 in Crazy)").
const TEX_W: u32 = TEXTURE_W as u32;

/// Where the player stands and looks: 8.8 position in map squares, theta
/// 0..63 (64 steps a turn).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Pose {
    /// x in 8.8 (east).
    pub x: Fx,
    /// y in 8.8 (north).
    pub y: Fx,
    /// Look direction, 0..63.
    pub theta: u8,
}

impl Pose {
    /// The seed's start: `xpos=512, ypos=1011, theta=16` (§5.3.2).
    pub const SEED_START: Pose = Pose {
        x: Fx(512),
        y: Fx(1011),
        theta: 16,
    };
}

crate::named::named_enum! {
    /// Which engine computes the frame.
    #[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
    pub enum Engine {
        #[default]
        Fixed => "fixed", "The seed's 8.8 fixed-point arithmetic, tables and caps";
        Fixed16 => "fixed16", "The fixed engine with the seed's proposed 16-bit reciprocal table";
        Fixed16Dda => "fixed16-dda", "Fixed16, with texture columns from the stepper's state (a proposal)";
        Robust => "robust", "The seed's ray stepped by cross-multiplying (no reciprocal), so near-axis rays hit right (a proposal)";
        Exact => "exact", "Exact DDA and f64 heights: the reference";
    }
}

impl Engine {
    /// The fixed engines' reciprocal: the seed's 8-bit table (shift, look
    /// up, shift back) or its proposed 16-bit one ("at the cost of a bank of
    /// SuperRAM", §4.3).
    fn recip(self) -> fn(u32) -> u32 {
        match self {
            Engine::Fixed => recip,
            _ => recip16,
        }
    }
}

/// Camera constants.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Camera {
    /// The composite magnification g = d/c of §3.2 (1..=15).
    pub g: u32,
    /// Field of view in degrees, or `None` for the seed's `dir/128` step (64°).
    pub fov: Option<f64>,
    /// Iteration cap of the stepping loop (§4.3), 1..=255.
    pub max_steps: u32,
    /// A ray fan given as the engine holds it, instead of one from theta.
    pub fan: Option<Fan>,
}

/// A ray fan as the engine holds it: the centre ray and the per-column
/// camera-plane step, raw 8.8 (256 = 1.0). Column c casts
/// `dir + (c - 80)·step`, exactly as a fan from theta does. For probing any
/// ray (`preview --raw-dir/--raw-cam`): one LSB off an axis, exactly along
/// it, through a corner.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Fan {
    /// The centre ray (column 80).
    pub dir: (i32, i32),
    /// The step from one column to the next.
    pub step: (i32, i32),
}

impl Fan {
    /// Largest |component| of the centre ray: 64.0, so that with the
    /// largest step every ray stays within the engines' 16-bit range.
    pub const MAX_DIR: i32 = 16384;
    /// Largest |component| of the step: 80 columns of it stay below 64.0.
    pub const MAX_STEP: i32 = 204;
}

impl Default for Camera {
    fn default() -> Self {
        Camera {
            g: DEFAULT_G,
            fov: None,
            max_steps: DEFAULT_MAX_STEPS,
            fan: None,
        }
    }
}

impl Camera {
    /// The per-column camera-plane step for look direction (dx, dy).
    pub fn step(&self, dx: i32, dy: i32) -> (i32, i32) {
        match self.fov {
            None => (dy >> 7, -(dx >> 7)),
            Some(f) => {
                let k = (f.to_radians() / 2.0).tan() / CENTRE as f64;
                ((dy as f64 * k).round() as i32, -((dx as f64 * k).round() as i32))
            }
        }
    }

    /// The 8.8 ray of `column` (0..160) for look direction `theta`.
    /// With a [`Fan`], theta is not used.
    pub fn ray(&self, theta: u8, column: usize) -> (Fx, Fx) {
        let ((dx, dy), (cx, cy)) = match self.fan {
            Some(f) => (f.dir, f.step),
            None => {
                let (dx, dy) = (cos(theta).raw(), sin(theta).raw());
                ((dx, dy), self.step(dx, dy))
            }
        };
        let k = column as i32 - CENTRE;
        (Fx(dx + k * cx), Fx(dy + k * cy))
    }

    /// The field of view the step gives, in degrees.
    pub fn fov_degrees(&self) -> f64 {
        match self.fov {
            Some(f) => f,
            None => 2.0 * (CENTRE as f64 / 128.0).atan().to_degrees(),
        }
    }
}

/// What a ray hit.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Hit {
    /// Square hit.
    pub map_x: i32,
    /// Square hit.
    pub map_y: i32,
    /// Its map value (1..255).
    pub value: u8,
    /// Side hit.
    pub side: Side,
    /// Height as the engine computed it, before any cap (fixed: an integer;
    /// exact: `g/t`, infinite at t = 0).
    pub height: f64,
    /// The height the blaster draws: capped at [`MAX_HEIGHT`] (exact engine:
    /// rounded to the nearest row first).
    pub drawn_height: u32,
    /// Texture column 0..79, flipped and clamped.
    pub tex_x: u8,
}

/// One screen column's ray and result.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Column {
    /// Screen column 0..159.
    pub column: usize,
    /// The ray's 8.8 direction.
    pub dx: Fx,
    /// The ray's 8.8 direction.
    pub dy: Fx,
    /// Steps taken (at most the camera's `max_steps`).
    pub steps: u32,
    /// The hit, or `None` when nothing was hit within `max_steps`.
    pub hit: Option<Hit>,
}

/// Casts one ray with `engine`. A zero ray (`(0, 0)`, which a given
/// `--raw-dir`/`--raw-cam` fan can make for one column) looks nowhere: no
/// step, no hit, in every engine (the seed's code would divide by zero).
pub fn cast(map: &Map, pose: Pose, ray: (Fx, Fx), cam: &Camera, engine: Engine) -> (u32, Option<Hit>) {
    if ray == (Fx(0), Fx(0)) {
        return (0, None);
    }
    match engine {
        Engine::Fixed | Engine::Fixed16 | Engine::Fixed16Dda => cast_fixed(map, pose, ray, cam, engine),
        Engine::Robust => cast_robust(map, pose, ray, cam),
        Engine::Exact => cast_exact(map, pose, ray, cam),
    }
}

/// Casts the fan of 160 rays (§4.2's DrawCamera).
pub fn cast_frame(map: &Map, pose: Pose, cam: &Camera, engine: Engine) -> Vec<Column> {
    cast_columns(map, pose, cam, engine).collect()
}

/// The fan of [`cast_frame`] as an iterator, column 0 first, for callers
/// that keep something else per column (no second vector).
pub fn cast_columns<'a>(
    map: &'a Map,
    pose: Pose,
    cam: &'a Camera,
    engine: Engine,
) -> impl Iterator<Item = Column> + 'a {
    (0..COLUMNS).map(move |c| {
        let (dx, dy) = cam.ray(pose.theta, c);
        let (steps, hit) = cast(map, pose, (dx, dy), cam, engine);
        Column {
            column: c,
            dx,
            dy,
            steps,
            hit,
        }
    })
}

#[inline]
fn lookup(map: &Map, x: i32, y: i32) -> Option<u8> {
    let (w, h) = (map.size.w as i32, map.size.h as i32);
    // A bordered map never lets a ray leave it; should one, it hits nothing
    // (the seed would read whatever memory follows $c000).
    (x >= 0 && y >= 0 && x < w && y < h).then(|| map.cells[(y * w + x) as usize])
}

/// §4.4: "textures must be flipped when hitting the left x-edge (dx > 0) or
/// the upper y-edge (dy < 0)" — both engines use this one rule.
#[inline]
fn flipped(side: Side, negx: bool, negy: bool) -> bool {
    match side {
        Side::X => !negx,
        Side::Y => negy,
    }
}

/// §4.1.1's lx: distance to the next x edge in 1/256, 0..=256.
#[inline]
fn edge_distance(frac: i32, negative: bool) -> u32 {
    if negative {
        frac as u32
    } else {
        (256 - frac) as u32
    }
}

/// `robust`'s reciprocal for the texture, `floor(2^32/d)`.
#[inline]
fn recip_wide(d: u64) -> u64 {
    (1u64 << 32) / d
}

/// What one engine's ray does at a step and at a hit; the grid walk
/// ([`trace`]: step, look up, skip empty squares, stop at the cap) is the
/// same for every engine.
trait Stepper {
    /// What the hit needs of the state before the last step.
    type Before: Copy;
    /// The state before a step.
    fn before(&self) -> Self::Before;
    /// One step: [`Side::X`] when the next x edge is nearer.
    fn step(&mut self) -> Side;
    /// What a hit through `side` shows; `n` is the squares stepped along
    /// that side's axis, minus one (§4.4's N).
    fn hit(&self, side: Side, before: Self::Before, n: u32) -> Seen;
}

/// A hit's height and texture column, as an engine computes them.
struct Seen {
    height: f64,
    drawn: u32,
    tex: u32,
}

/// The grid walk of every engine: from the pose's square, one square a
/// step in the ray's x or y direction as `s` says, up to `max_steps`; the
/// first square with a value is the hit.
#[inline(always)]
fn trace<S: Stepper>(
    map: &Map,
    pose: Pose,
    (negx, negy): (bool, bool),
    max_steps: u32,
    s: &mut S,
) -> (u32, Option<Hit>) {
    let (x0, y0) = (pose.x.int(), pose.y.int());
    let (mut mx, mut my) = (x0, y0);
    let (sx, sy) = (if negx { -1 } else { 1 }, if negy { -1 } else { 1 });
    for step in 1..=max_steps {
        let before = s.before();
        let side = s.step();
        match side {
            Side::X => mx += sx,
            Side::Y => my += sy,
        }
        let v = match lookup(map, mx, my) {
            Some(v) => v,
            None => return (step, None),
        };
        if v == 0 {
            continue;
        }
        let n = match side {
            Side::X => (mx - x0).unsigned_abs() - 1,
            Side::Y => (my - y0).unsigned_abs() - 1,
        };
        let seen = s.hit(side, before, n);
        return (
            step,
            Some(Hit {
                map_x: mx,
                map_y: my,
                value: v,
                side,
                height: seen.height,
                drawn_height: seen.drawn,
                tex_x: seen.tex.min(TEX_W - 1) as u8,
            }),
        );
    }
    (max_steps, None)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::map::MapSize;

    /// A 16x16 room with a solid border and a pillar at (8, 8).
    fn room() -> Map {
        let size = MapSize { w: 16, h: 16 };
        let mut cells = vec![0u8; 256];
        for i in 0..16 {
            cells[i] = 1;
            cells[15 * 16 + i] = 1;
            cells[i * 16] = 1;
            cells[i * 16 + 15] = 1;
        }
        cells[8 * 16 + 8] = 2;
        Map { size, cells }
    }

    #[test]
    fn camera_fan_is_centred_and_64_degrees() {
        let cam = Camera::default();
        assert_eq!(cam.ray(16, 80), (Fx(0), Fx(16384)));
        assert_eq!(cam.ray(16, 81), (Fx(128), Fx(16384)));
        assert_eq!(cam.ray(16, 0), (Fx(-80 * 128), Fx(16384)));
        assert!((cam.fov_degrees() - 64.01).abs() < 0.01);
    }

    #[test]
    fn facing_a_wall_3_5_squares_away_gives_g_times_64_over_3_5_rows() {
        // Standing at (4.5, 8.0) looking east at the pillar (8, 8): the
        // wall's west face is x = 8, 3.5 squares away: h = 4*64/3.5 = 73.1.
        let m = room();
        let pose = Pose {
            x: Fx(4 * 256 + 128),
            y: Fx(8 * 256 + 128),
            theta: 0,
        };
        let cam = Camera::default();
        for engine in [Engine::Fixed, Engine::Fixed16, Engine::Fixed16Dda, Engine::Exact] {
            let (_, hit) = cast(&m, pose, cam.ray(0, 80), &cam, engine);
            let hit = hit.unwrap();
            assert_eq!((hit.map_x, hit.map_y, hit.value, hit.side), (8, 8, 2, Side::X));
            assert!((hit.height - 73.14).abs() < 1.0, "{engine:?}: {}", hit.height);
            assert_eq!(hit.tex_x, 40, "{engine:?}: the centre of the face");
        }
    }

    #[test]
    fn exact_ties_step_y_and_zero_components_never_step() {
        let m = room();
        let cam = Camera::default();
        // Looking exactly north from the middle of a square: never an x step.
        let pose = Pose {
            x: Fx(3 * 256 + 128),
            y: Fx(3 * 256 + 128),
            theta: 16,
        };
        for engine in [Engine::Fixed, Engine::Exact] {
            let (steps, hit) = cast(&m, pose, (Fx(0), Fx(16384)), &cam, engine);
            let hit = hit.unwrap();
            assert_eq!((hit.map_x, hit.map_y, hit.side), (3, 15, Side::Y), "{engine:?}");
            assert_eq!(steps, 12);
        }
    }
}
