//! The page's player: Crazy's main loop (§5.3.3) over a world loaded from
//! the C64's files, one tick at a time, drawn as `preview` and `walk` draw.
//!
//! The WebAssembly (`web/`) is a thin layer over this: the page feeds it
//! the files and the keys held, and puts the pixels it returns on a canvas.
//! Each tick is one pass of the loop: `ReadJoy` with the keys held (the
//! step, turn and collision of [`read_joy`]), then `Animate` for the next
//! frame; the frame drawn is the one `walk` draws for the same inputs
//! ([`Look::compose`], through [`preview::render`]).

use super::fragment::{self, Fragment};
use super::world::World;
use crate::blaster::Bank;
use crate::c64::bitmap::Texture;
use crate::c64::palette::Rgb;
use crate::error::{Error, Result};
use crate::fixed::Fx;
use crate::map::{Key, Map};
use crate::minimap::{Minimap, averages, wall_textures};
use crate::preview;
use crate::raycast::{Camera, Engine, Pose};
use crate::scene::Scene;
use crate::textures::Animation;
use crate::walk::{Input, Look, MAX_FRAMES, animate, keys_text, read_joy};
use std::collections::BTreeMap;
use std::path::Path;

/// The most poses the map from above draws as the path walked: the last
/// minute or so at 25 frames a second (older ones are dropped).
pub const MAX_TRAIL: usize = 2048;

/// A world being walked.
#[derive(Debug)]
pub struct Player {
    scene: Scene,
    bank: Bank,
    animations: Vec<Animation>,
    pens: [Rgb; 4],
    averages: BTreeMap<u8, Rgb>,
    start: Pose,
    /// The pose the next frame shows.
    pub pose: Pose,
    /// The frame number `Animate` is at.
    pub frame: usize,
    /// The engine that casts the rays.
    pub engine: Engine,
    /// Pixels per C64 pixel row.
    pub scale: usize,
    /// The map from above beside the frame.
    pub show_map: bool,
    /// Columns of the last frame drawn that ran out of steps (the seed's
    /// cap, 16), and the cap that would reach their walls.
    pub out_of_steps: Option<(usize, Option<u32>)>,
    cam: Camera,
    trail: Vec<Pose>,
    /// Where the inputs since the last fragment started, and the inputs
    /// (`None` once there are more than a walk may have).
    origin: Pose,
    log: Option<Vec<Input>>,
    minimap: Option<(usize, Minimap)>,
    /// The rays of the frame drawn last (what a wall dropped on is).
    rays: Vec<preview::Ray>,
}

impl Player {
    /// Opens the world: `files` holds the bytes of each file
    /// [`World::files`] names; each is read as `preview` reads it (a bad
    /// file is an error naming it).
    pub fn open(world: &World, files: &BTreeMap<String, Vec<u8>>) -> Result<Player> {
        Player::open_with(world, files, false)
    }

    /// [`Player::open`], with a map whose outer ring has an empty square
    /// taken when `open_border` (the editor shows such a map, and says so;
    /// saving it needs `edit --allow-open-border`).
    pub fn open_with(world: &World, files: &BTreeMap<String, Vec<u8>>, open_border: bool) -> Result<Player> {
        let get = |name: &str| -> Result<&[u8]> {
            files
                .get(name)
                .map(Vec::as_slice)
                .ok_or_else(|| Error::input(Path::new(name), "the page did not load this file"))
        };
        let (map_name, size) = &world.map;
        let scene = Scene::from_bytes(
            (Path::new(map_name), get(map_name)?),
            (Path::new(&world.key), get(&world.key)?),
            Some(*size),
        )?;
        if !open_border {
            scene.check_border()?;
        }
        scene.check_pose(world.start)?;
        let mut bank = Bank::default();
        for (&n, name) in &world.textures {
            bank.add(n, Texture::from_file_bytes(Path::new(name), get(name)?)?);
        }
        let mut walls = wall_textures(&scene.map, &scene.key);
        walls.retain(|t| bank.get(*t).is_some());
        let averages = averages(&bank, &walls, &world.pens);
        Ok(Player {
            scene,
            bank,
            animations: world.animations.clone(),
            pens: world.pens,
            averages,
            start: world.start,
            pose: world.start,
            frame: 0,
            engine: Engine::default(),
            scale: 2,
            show_map: false,
            out_of_steps: None,
            cam: Camera::default(),
            trail: Vec::new(),
            origin: world.start,
            log: Some(Vec::new()),
            minimap: None,
            rays: Vec::new(),
        })
    }

    /// One pass of the main loop with the joystick `input`: `ReadJoy`, then
    /// the next frame's `Animate`.
    pub fn tick(&mut self, input: Input) {
        if self.trail.len() >= MAX_TRAIL {
            self.trail.drain(..MAX_TRAIL / 2);
        }
        self.trail.push(self.pose);
        self.pose = read_joy(&self.scene.map, self.pose, input);
        self.frame = self.frame.wrapping_add(1);
        if let Some(log) = &mut self.log {
            if log.len() < MAX_FRAMES {
                log.push(input);
            } else {
                self.log = None;
            }
        }
    }

    /// Shows what `f` asks for: the pose (`pos`, `theta`, else the start's)
    /// and the keys played from it, the scale, the engine and the map. A
    /// pose outside the map or in a wall is refused (nothing changes).
    pub fn show(&mut self, f: &Fragment) -> std::result::Result<(), String> {
        let (x, y) = f.pos.unwrap_or((self.start.x, self.start.y));
        let from = Pose {
            x,
            y,
            theta: f.theta.unwrap_or(self.start.theta),
        };
        self.scene.check_pose(from).map_err(|e| {
            e.input_problem()
                .map(ToString::to_string)
                .unwrap_or_else(|| e.to_string())
        })?;
        self.pose = from;
        self.origin = from;
        self.frame = 0;
        self.trail.clear();
        self.log = Some(Vec::new());
        for &input in f.keys.iter().flatten() {
            self.tick(input);
        }
        if let Some(s) = f.scale {
            self.scale = s as usize;
        }
        if let Some(e) = f.engine {
            self.engine = e;
        }
        self.show_map = f.map;
        Ok(())
    }

    /// The inputs since the last [`Player::show`] as a joystick script
    /// (`None`: none, or more than a walk may have).
    pub fn keys(&self) -> Option<String> {
        self.log.as_ref().filter(|l| !l.is_empty()).map(|l| keys_text(l))
    }

    /// The fragment that shows this view again: the pose the inputs started
    /// from and the inputs, or the pose alone.
    pub fn link(&self) -> String {
        let keys = self.keys();
        let p = if keys.is_some() { self.origin } else { self.pose };
        let mut l = fragment::link(
            (p.x, p.y, p.theta),
            keys.as_deref(),
            self.scale as u32,
            self.engine,
        );
        if self.show_map {
            l.push_str("&map");
        }
        l
    }

    /// The world's map and key become `map` and `key` (an edit, compiled
    /// by [`super::edit::compile`]): the frame and the map from above show
    /// them from now on. Refused, with nothing changed, when the player's
    /// square would be a wall or outside the map.
    pub fn set_map(&mut self, map: Map, key: Key) -> std::result::Result<(), String> {
        let old = std::mem::replace(&mut self.scene.map, map);
        if let Err(e) = self.scene.check_pose(self.pose) {
            self.scene.map = old;
            return Err(e
                .input_problem()
                .map(ToString::to_string)
                .unwrap_or_else(|| e.to_string()));
        }
        self.scene.key = key;
        let mut walls = wall_textures(&self.scene.map, &self.scene.key);
        walls.retain(|t| self.bank.get(*t).is_some());
        self.averages = averages(&self.bank, &walls, &self.pens);
        self.minimap = None;
        Ok(())
    }

    /// Texture `n` as RGBA pixels, 80 wide and 160 high (a C64 pixel a
    /// pixel; the page draws them twice as wide), in the world's pens; none
    /// when the world has no texture `n`.
    pub fn texture_rgba(&self, n: u8, out: &mut Vec<u8>) -> Option<(usize, usize)> {
        use crate::c64::{TEXTURE_H as TEX_H, TEXTURE_W as TEX_W};
        let t = self.bank.get(n)?;
        out.clear();
        for y in 0..TEX_H {
            for x in 0..TEX_W {
                let [r, g, b] = self.pens[t.pen(x, y) as usize & 3];
                out.extend_from_slice(&[r, g, b, 255]);
            }
        }
        Some((TEX_W, TEX_H))
    }

    /// The four pens' colours.
    pub fn pens(&self) -> [Rgb; 4] {
        self.pens
    }

    /// Texture `n`, if the world has it.
    pub fn texture(&self, n: u8) -> Option<&Texture> {
        self.bank.get(n)
    }

    /// Texture `n` is `t` from now on (a picture dropped in the editor):
    /// the frame and the map from above show it where the key names `n`.
    pub fn set_texture(&mut self, n: u8, t: Texture) {
        self.bank.add(n, t);
        self.textures_changed();
    }

    /// Texture `n` gone from the world (a drop undone in the editor): its
    /// walls are drawn as walls with no texture are.
    pub fn remove_texture(&mut self, n: u8) {
        self.bank.remove(n);
        self.textures_changed();
    }

    /// What depends on the textures, made again.
    fn textures_changed(&mut self) {
        let mut walls = wall_textures(&self.scene.map, &self.scene.key);
        walls.retain(|t| self.bank.get(*t).is_some());
        self.averages = averages(&self.bank, &walls, &self.pens);
        self.minimap = None;
    }

    /// The wall under the frame's pixel (`px`, `py`) in the frame drawn
    /// last: the column's ray's hit, when the pixel is on the rows the
    /// blaster drew it on.
    pub fn wall_at(&self, px: usize, py: usize) -> Option<preview::Wall> {
        let s = self.scale.max(1);
        if px >= 2 * crate::c64::SCREEN_W * s {
            return None;
        }
        let wall = self.rays.get(px / (2 * s))?.wall()?;
        let (top, n) = crate::blaster::line_rows(wall.hit.drawn_height);
        (top..top + n).contains(&(py / s)).then_some(wall)
    }

    /// The map as its `.map` file's bytes (what `mapmake` writes).
    pub fn map_bytes(&self) -> Vec<u8> {
        self.scene.map.to_prg().to_bytes()
    }

    /// The key as its `.key` file's bytes.
    pub fn key_bytes(&self) -> Vec<u8> {
        self.scene.key.to_prg().to_bytes()
    }

    /// The point of the map from above under the frame's pixel (`px`,
    /// `py`), in squares (x from the left, y up from the bottom line), when
    /// the map is shown and the pixel is on it.
    pub fn map_point(&mut self, px: usize, py: usize) -> Option<(f64, f64)> {
        self.look_map();
        let (_, m) = self.minimap.as_ref().filter(|_| self.show_map)?;
        let ox = 2 * crate::c64::SCREEN_W * self.scale;
        let (w, h) = (self.scene.map.size.w, self.scene.map.size.h);
        let s = m.square as f64;
        if px < ox || px >= ox + w * m.square || py >= h * m.square {
            return None;
        }
        Some(((px - ox) as f64 / s, h as f64 - py as f64 / s))
    }

    /// Moves the player to (`x`, `y`) in squares, the look kept: refused,
    /// with nothing changed, outside the map or in a wall. The view starts
    /// there (as a fragment's `pos` starts it).
    pub fn place(&mut self, x: f64, y: f64) -> std::result::Result<(), String> {
        let to = Pose {
            x: Fx::from_f64(x),
            y: Fx::from_f64(y),
            theta: self.pose.theta,
        };
        self.scene.check_pose(to).map_err(|e| {
            e.input_problem()
                .map(ToString::to_string)
                .unwrap_or_else(|| e.to_string())
        })?;
        self.pose = to;
        self.origin = to;
        self.trail.clear();
        self.log = Some(Vec::new());
        Ok(())
    }

    /// The frame's size in pixels: the screen, and the map beside it when
    /// shown.
    pub fn size(&mut self) -> (usize, usize) {
        self.look_map();
        self.look().size()
    }

    /// The map from above at this scale, drawn once a scale.
    fn look_map(&mut self) {
        if !self.show_map || self.minimap.as_ref().is_some_and(|(s, _)| *s == self.scale) {
            return;
        }
        let square = (200 * self.scale / self.scene.map.size.h).max(1);
        let m = Minimap::new(
            &self.scene.map,
            &self.scene.key,
            &self.averages,
            &self.pens,
            square,
        );
        self.minimap = Some((self.scale, m));
    }

    fn look(&self) -> Look<'_> {
        Look {
            pens: self.pens,
            scale: self.scale,
            minimap: self.minimap.as_ref().filter(|_| self.show_map).map(|(_, m)| m),
        }
    }

    /// The frame as RGBA pixels, row by row: the blaster's bitmap of the
    /// pose with the key `Animate` gives this frame, scaled as `walk`
    /// scales it, with the map from above when shown.
    pub fn render_rgba(&mut self, out: &mut Vec<u8>) {
        self.look_map();
        let key = animate(&self.scene.key, &self.animations, self.frame);
        let rays = preview::cast_keyed(&self.scene.map, &key, self.pose, &self.cam, self.engine);
        self.out_of_steps = preview::out_of_steps(&self.scene.map, self.pose, &self.cam, self.engine, &rays);
        let bitmap = preview::render(&rays, &self.bank);
        self.rays = rays;
        let look = self.look();
        let canvas = look.compose(&bitmap, self.pose, &self.cam, &self.trail);
        let mut rgba = [[0, 0, 0, 255]; 256];
        for (o, [r, g, b]) in rgba.iter_mut().zip(look.palette()) {
            *o = [r, g, b, 255];
        }
        out.resize(canvas.pixels.len() * 4, 0);
        for (o, &i) in out.chunks_exact_mut(4).zip(&canvas.pixels) {
            o.copy_from_slice(&rgba[i as usize]);
        }
    }
}
