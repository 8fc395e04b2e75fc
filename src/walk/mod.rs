//! The rest of the seed's main loop (CRAZY write-up §5.3.3): `ReadJoy` and
//! `Animate`, and the frames a walk shows. Only what a scene needs is
//! modelled: the pose, the joystick and the key; not the SuperCPU.
//!
//! The loop is, in its entirety:
//!
//! ```text
//! repeat
//!   Animate()                           ; cycle key entries ([`Animation`])
//!   DrawCamera(theta, xpos, ypos, ...)  ; the frame ([`crate::preview`])
//!   dirx, diry = 64*cos, 64*sin(theta)  ; the look direction
//!   ReadJoy()                           ; turn, trial step ([`read_joy`])
//! forever
//! ```
//!
//! So frame k shows the pose after inputs 0..k-1: the first frame is the
//! start, and the last input is read but not drawn.
//!
//! Choices where the seed is silent:
//! - **Step size.** `ReadJoy` steps along `dirx, diry` (`64·cos θ`, `64·sin
//!   θ`, which the engine holds as 64.0 in 8.8); the seed does not say how
//!   far. [`STEP_SHIFT`] = 9 makes it `dir >> 9`, an eighth of a square
//!   (32/256): a shift, as a 6502 routine would do it. At 25 frames a
//!   second that is about 3 squares a second, a brisk walk past a wall
//!   that is about as tall as it is wide. Walking at a face-on wall, the
//!   point seen in the edge column (32° off the look direction) slides
//!   `step · tan 32° = 0.62 · step` squares a frame: 6 of a texture's 80
//!   columns for an eighth of a square, 12 for a quarter (`dir >> 8`), too
//!   far to follow.
//! - **Order.** The step goes along the direction the loop set *before*
//!   `ReadJoy` (the old theta), then the turn: the seed sets `dirx, diry`
//!   before `jsr ReadJoy`.
//! - **Collision.** The step is taken only if the square the new position
//!   is in is empty (value 0), as the seed says: there is no sliding along
//!   a wall, and the position never enters a wall.

pub mod encode;
mod joy;
mod script;

pub use joy::{Input, STEP_SHIFT, poses_of_inputs, read_joy};
pub use script::{PathPose, keys_text, parse_keys, parse_path, path_text};

use crate::blaster::Bank;
use crate::c64::bitmap::ScreenBitmap;
use crate::c64::palette::Rgb;
use crate::c64::{SCREEN_H, SCREEN_W};
use crate::canvas::{Canvas, pens_palette};
use crate::map::{Key, Map};
use crate::minimap::Minimap;
use crate::preview::{self, Ray};
use crate::raycast::{Camera, Engine, Pose};
use crate::textures::Animation;
use rayon::prelude::*;
use std::collections::BTreeSet;

/// The most frames one walk may have (a `--script` count, or path lines): a
/// bound on the work a script can ask for (40 minutes at 25 frames a
/// second).
pub const MAX_FRAMES: usize = 60_000;

/// Frames a second the GIF plays at by default: about Crazy's rate on a
/// SuperCPU (docs/walk.md, for the estimate).
pub const DEFAULT_FPS: u32 = 25;

/// `Animate()` for `frame`: the key with each animation's entries (x and y
/// side) set to the texture that frame shows.
pub fn animate(key: &Key, animations: &[Animation], frame: usize) -> Key {
    let mut k = key.clone();
    for a in animations {
        let t = a.texture_at(frame);
        k.x[a.value as usize] = t;
        k.y[a.value as usize] = t;
    }
    k
}

/// A walk: the scene, the poses (one a frame) and the animations, cast by
/// one engine. Every frame goes through the same engine and blaster as
/// `preview`.
#[derive(Debug, Clone, Copy)]
pub struct Walk<'a> {
    /// The map.
    pub map: &'a Map,
    /// The key as loaded (`Animate()` changes a copy each frame).
    pub key: &'a Key,
    /// One pose a frame.
    pub poses: &'a [Pose],
    /// The animated map values.
    pub animations: &'a [Animation],
    /// The camera.
    pub cam: Camera,
    /// The engine.
    pub engine: Engine,
}

impl Walk<'_> {
    /// The key frame `k` is drawn with.
    pub fn key_at(&self, k: usize) -> Key {
        animate(self.key, self.animations, k)
    }

    /// Frame `k`'s rays, each hit with the texture the frame's key gives it.
    pub fn rays(&self, k: usize) -> Vec<Ray> {
        preview::cast_keyed(self.map, &self.key_at(k), self.poses[k], &self.cam, self.engine)
    }

    /// Frames with columns that ran out of steps ([`preview::out_of_steps`]):
    /// how many frames, the most columns one of them has, and the cap that
    /// lets every column of every frame hit (`None` if none up to
    /// [`preview::MOST_STEPS`] does). `None` when every column of every
    /// frame hit.
    pub fn out_of_steps(&self) -> Option<(usize, usize, Option<u32>)> {
        let per_frame: Vec<(usize, Option<u32>)> = (0..self.poses.len())
            .into_par_iter()
            .filter_map(|k| {
                preview::out_of_steps(self.map, self.poses[k], &self.cam, self.engine, &self.rays(k))
            })
            .collect();
        if per_frame.is_empty() {
            return None;
        }
        let most = per_frame.iter().map(|f| f.0).max().unwrap_or(0);
        let reach = per_frame.iter().try_fold(0, |m, f| f.1.map(|n| m.max(n)));
        Some((per_frame.len(), most, reach))
    }

    /// The textures some frame shows.
    pub fn needed(&self) -> BTreeSet<u8> {
        (0..self.poses.len())
            .into_par_iter()
            .map(|k| preview::needed(&self.rays(k)))
            .reduce(BTreeSet::new, |mut a, b| {
                a.extend(b);
                a
            })
    }

    /// Frame `k` as the blaster writes it.
    pub fn bitmap(&self, k: usize, textures: &Bank) -> ScreenBitmap {
        preview::render(&self.rays(k), textures)
    }
}

/// How a walk's frames look: the C64's 320x200 screen (2x-wide pixels) in
/// the four pens, scaled, with the map from above beside it.
#[derive(Debug, Clone, Copy)]
pub struct Look<'a> {
    /// The pens' colours.
    pub pens: [Rgb; 4],
    /// Pixels per C64 pixel row.
    pub scale: usize,
    /// The map from above, drawn to the right of the screen with the
    /// pose, the field of view and the path so far.
    pub minimap: Option<&'a Minimap>,
}

impl Look<'_> {
    /// The screen's width and height in pixels.
    fn screen(&self) -> (usize, usize) {
        (2 * SCREEN_W * self.scale, SCREEN_H * self.scale)
    }

    /// A frame's width and height.
    pub fn size(&self) -> (usize, usize) {
        let (w, h) = self.screen();
        match self.minimap {
            Some(m) => (w + m.canvas.width, h.max(m.canvas.height)),
            None => (w, h),
        }
    }

    /// The palette a frame's indexes mean: the pens, then the minimap's.
    pub fn palette(&self) -> Vec<Rgb> {
        match self.minimap {
            Some(m) => m.palette.clone(),
            None => pens_palette(&self.pens),
        }
    }

    /// Frame `k` of `walk`.
    pub fn frame(&self, walk: &Walk, textures: &Bank, k: usize) -> Canvas {
        let bitmap = walk.bitmap(k, textures);
        self.compose(&bitmap, walk.poses[k], &walk.cam, &walk.poses[..k])
    }

    /// A frame from the blaster's `bitmap`: the screen scaled, and the map
    /// from above marked with `pose`, its field of view under `cam` and the
    /// `path` walked before it.
    pub fn compose(&self, bitmap: &ScreenBitmap, pose: Pose, cam: &Camera, path: &[Pose]) -> Canvas {
        let (w, h) = self.size();
        let mut c = Canvas::new(w, h, 0);
        let s = self.scale;
        for y in 0..SCREEN_H {
            let row = y * s * w;
            for x in 0..SCREEN_W {
                let pen = bitmap.pen(x, y);
                c.pixels[row + 2 * s * x..row + 2 * s * (x + 1)].fill(pen);
            }
            for r in 1..s {
                c.pixels.copy_within(row..row + self.screen().0, row + r * w);
            }
        }
        if let Some(m) = self.minimap {
            let ox = self.screen().0;
            for y in 0..m.canvas.height {
                let src = &m.canvas.pixels[y * m.canvas.width..(y + 1) * m.canvas.width];
                c.pixels[y * w + ox..y * w + ox + src.len()].copy_from_slice(src);
            }
            m.mark(&mut c, (ox, 0), pose, cam, path);
        }
        c
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::fixed::Fx;
    use crate::map::MapSize;
    use std::path::Path;

    /// 8x8, walls on the ring and at (4, 3).
    fn room() -> Map {
        let size = MapSize { w: 8, h: 8 };
        let cells = (0..64)
            .map(|i: usize| {
                u8::from(i.is_multiple_of(8) || i % 8 == 7 || !(8..56).contains(&i) || i == 3 * 8 + 4)
            })
            .collect();
        Map { size, cells }
    }

    fn pose(x: f64, y: f64, theta: u8) -> Pose {
        Pose {
            x: Fx::from_f64(x),
            y: Fx::from_f64(y),
            theta,
        }
    }

    #[test]
    fn a_step_is_an_eighth_of_a_square_along_the_old_theta() {
        let m = room();
        let p = read_joy(&m, pose(2.5, 2.5, 0), Input { move_by: 1, turn: 1 });
        assert_eq!((p.x, p.y, p.theta), (Fx::from_f64(2.625), Fx::from_f64(2.5), 1));
        let p = read_joy(
            &m,
            pose(2.5, 2.5, 16),
            Input {
                move_by: -1,
                turn: -1,
            },
        );
        assert_eq!((p.x, p.y, p.theta), (Fx::from_f64(2.5), Fx::from_f64(2.375), 15));
        assert_eq!(
            read_joy(&m, pose(2.5, 2.5, 0), Input { move_by: 0, turn: -1 }).theta,
            63
        );
    }

    #[test]
    fn walking_into_a_wall_stops_before_it_and_turning_64_times_comes_back() {
        let m = room();
        let inputs = parse_keys(Path::new("k"), "F40 L64 F3").unwrap();
        let poses = poses_of_inputs(&m, pose(1.5, 3.5, 0), &inputs);
        assert_eq!(poses.len(), 107);
        assert!(poses.iter().all(|p| m.is_free(p.x.raw(), p.y.raw())));
        // Stopped in front of the wall at x = 4, within one step of it.
        let x = poses[39].x.raw();
        assert!((4 * 256 - 32..4 * 256).contains(&x), "{x}");
        assert_eq!(poses[40 + 64].theta, 0);
        assert_eq!(poses[40 + 63].theta, 63);
    }

    #[test]
    fn key_scripts_and_their_errors() {
        let p = Path::new("walk.keys");
        let k = parse_keys(p, "F2 l # comment\n FR w3\n").unwrap();
        assert_eq!(keys_text(&k), "F2 L FR W3");
        assert_eq!(parse_keys(p, &keys_text(&k)).unwrap(), k);
        let f = Input { move_by: 1, turn: 0 };
        let l = Input { move_by: 0, turn: 1 };
        let fr = Input { move_by: 1, turn: -1 };
        let w = Input::default();
        assert_eq!(k, vec![f, f, l, fr, w, w, w]);
        for (text, needle) in [
            ("F2 X3", "walk.keys:1:4: 'X3': unknown key 'X'"),
            ("F2\n  FB", "walk.keys:2:3: 'FB': two keys on the same axis"),
            ("F0", "1:1: 'F0': the count is not a whole number"),
            ("12", "1:1: '12': a count needs a key"),
            ("WF", "W (wait) with another key"),
            ("# nothing\n", "walk.keys: the script has no input"),
            ("F60000 F", "1:8: the walk is longer than 60000 frames"),
        ] {
            let e = parse_keys(p, text).unwrap_err().to_string();
            assert!(e.contains(needle), "{e}");
        }
    }

    #[test]
    fn path_files_and_their_errors() {
        let p = Path::new("walk.path");
        let v = parse_path(p, "# X Y THETA\n2 3.94921875 16\n\n 20.5 16.5 0 # hall\n").unwrap();
        assert_eq!(v[0].pose, Pose::SEED_START);
        assert_eq!((v[1].pose, v[1].line), (pose(20.5, 16.5, 0), 4));
        let back = parse_path(p, &path_text(&[v[0].pose, v[1].pose])).unwrap();
        assert_eq!((back[0].pose, back[1].pose), (v[0].pose, v[1].pose));
        for (text, needle) in [
            ("1 2\n", "walk.path:1:1: expected X Y THETA, found 2 fields"),
            ("1 2 64\n", "1:5: theta '64' is not a whole number 0..63"),
            ("1 2 -1\n", "1:5: theta '-1'"),
            ("1 nan 3\n", "1:3: 'nan' is not a position"),
            ("255.999 1 3\n", "1:1: '255.999' is not a position"),
            ("\n", "walk.path: the path has no pose"),
        ] {
            let e = parse_path(p, text).unwrap_err().to_string();
            assert!(e.contains(needle), "{e}");
        }
    }

    #[test]
    fn animate_sets_both_sides_of_the_value() {
        let a = Animation::parse("127=48,49,50,51/4").unwrap();
        let k = animate(&Key::default(), &[a], 9);
        assert_eq!((k.x[127], k.y[127], k.x[126]), (50, 50, 0));
    }
}
