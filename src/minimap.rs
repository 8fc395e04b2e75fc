//! The map from above (`mapmake --png`, `walk --minimap`): each wall square
//! in its texture's average colour (the mean of its x-side and y-side
//! textures' averages, as the C64 shows them: pens through the palette),
//! the floor dark, and for a pose the player, the look direction and the
//! field of view's two edge rays out to the first wall; for a walk the path
//! so far. North (high y, the text map's top line) is up.
//!
//! Drawn as palette indexes ([`Canvas`]) so a walk's frames and its minimap
//! share one small palette: the four pens, the GIF's transparent index,
//! the marks, then one colour per map value.

use crate::blaster::Bank;
use crate::c64::bitmap::Texture;
use crate::c64::palette::Rgb;
use crate::canvas::{Canvas, TRANSPARENT, pens_palette};
use crate::map::{KEY_ENTRIES, Key, Map};
use crate::raycast::{Camera, Pose};
use std::collections::{BTreeMap, BTreeSet};

/// Empty squares.
pub const FLOOR: Rgb = [48, 48, 48];
/// The path walked so far.
pub const PATH: Rgb = [255, 200, 0];
/// The player.
pub const PLAYER: Rgb = [255, 255, 255];
/// The field of view's edge rays and the look direction.
pub const VIEW: Rgb = [0, 220, 80];

const I_FLOOR: u8 = TRANSPARENT + 1;
const I_PATH: u8 = TRANSPARENT + 2;
const I_PLAYER: u8 = TRANSPARENT + 3;
const I_VIEW: u8 = TRANSPARENT + 4;
const I_WALLS: u8 = TRANSPARENT + 5;

/// A texture's average colour as the C64 shows it: the mean of its
/// pixels' colours through `pens`, per sRGB channel, rounded.
pub fn average_colour(t: &Texture, pens: &[Rgb; 4]) -> Rgb {
    let mut sum = [0u64; 3];
    for &p in t.pens() {
        for (s, c) in sum.iter_mut().zip(pens[p as usize]) {
            *s += u64::from(c);
        }
    }
    let n = t.pens().len() as u64;
    sum.map(|s| ((s + n / 2) / n) as u8)
}

/// The textures the walls of `map` show, either side (0, no texture, left
/// out): what a picture of it needs.
pub fn wall_textures(map: &Map, key: &Key) -> BTreeSet<u8> {
    let mut out = BTreeSet::new();
    for v in map
        .cells
        .iter()
        .map(|&v| v as usize)
        .filter(|&v| v != 0 && v < KEY_ENTRIES)
    {
        out.insert(key.x[v]);
        out.insert(key.y[v]);
    }
    out.remove(&0);
    out
}

/// The average colour ([`average_colour`]) of each of `numbers` that
/// `textures` has.
pub fn averages(textures: &Bank, numbers: &BTreeSet<u8>, pens: &[Rgb; 4]) -> BTreeMap<u8, Rgb> {
    numbers
        .iter()
        .filter_map(|&n| textures.get(n).map(|t| (n, average_colour(t, pens))))
        .collect()
}

/// The colour of map value `v`'s squares: the mean of its two sides'
/// texture averages (one side alone when the other has no texture here).
pub fn value_colour(v: u8, key: &Key, averages: &BTreeMap<u8, Rgb>) -> Option<Rgb> {
    let i = v as usize;
    if i >= KEY_ENTRIES {
        return None;
    }
    let sides: Vec<Rgb> = [key.x[i], key.y[i]]
        .iter()
        .filter_map(|t| averages.get(t).copied())
        .collect();
    match sides[..] {
        [a] => Some(a),
        [a, b] => Some(std::array::from_fn(|c| {
            (u16::from(a[c]) + u16::from(b[c])).div_ceil(2) as u8
        })),
        _ => None,
    }
}

/// The map drawn from above, ready for marks (`mapmake --png` draws it
/// alone, `walk --minimap` beside each frame).
#[derive(Debug, Clone)]
pub struct Minimap {
    /// The squares (no marks).
    pub canvas: Canvas,
    /// Pixels per square.
    pub square: usize,
    /// The palette the indexes mean (pens first).
    pub palette: Vec<Rgb>,
    /// The map drawn (the marks stop at its walls).
    map: Map,
}

impl Minimap {
    /// Draws `map` with `square` pixels a square; wall colours from
    /// `key` and the texture `averages`, a value without one in grey.
    pub fn new(
        map: &Map,
        key: &Key,
        averages: &BTreeMap<u8, Rgb>,
        pens: &[Rgb; 4],
        square: usize,
    ) -> Minimap {
        let s = square.max(1);
        let mut palette = pens_palette(pens);
        palette.extend([FLOOR, PATH, PLAYER, VIEW]);
        let mut index_of = [I_FLOOR; 256];
        let mut seen: BTreeMap<Rgb, u8> = BTreeMap::new();
        for v in 1..=255u8 {
            if !map.cells.contains(&v) {
                continue;
            }
            let c = value_colour(v, key, averages).unwrap_or([128, 128, 128]);
            let next = I_WALLS as usize + seen.len();
            index_of[v as usize] = *seen.entry(c).or_insert_with(|| {
                palette.push(c);
                next as u8
            });
        }
        let (w, h) = (map.size.w, map.size.h);
        let mut canvas = Canvas::new(w * s, h * s, I_FLOOR);
        for y in 0..h {
            for x in 0..w {
                let v = map.at(x, y);
                if v != 0 {
                    canvas.fill(x * s, (h - 1 - y) * s, s, s, index_of[v as usize]);
                }
            }
        }
        Minimap {
            canvas,
            square: s,
            palette,
            map: map.clone(),
        }
    }

    /// The pixel of 8.8 map position (x, y), relative to the picture.
    fn pixel(&self, x: f64, y: f64) -> (i64, i64) {
        let s = self.square as f64;
        (
            (x * s).floor() as i64,
            ((self.map.size.h as f64 - y) * s).floor() as i64,
        )
    }

    /// Draws the marks onto `out` (a copy of [`Minimap::canvas`] at `(ox,
    /// oy)` in it): the `path` walked so far, then for `pose` the field of
    /// view's edge rays and the look direction out to the first wall, then
    /// the player.
    pub fn mark(&self, out: &mut Canvas, (ox, oy): (usize, usize), pose: Pose, cam: &Camera, path: &[Pose]) {
        let put = |out: &mut Canvas, (x, y): (i64, i64), c| out.put(x + ox as i64, y + oy as i64, c);
        for p in path {
            put(out, self.pixel(p.x.to_f64(), p.y.to_f64()), I_PATH);
        }
        let (px, py) = (pose.x.to_f64(), pose.y.to_f64());
        for column in [0, 80, 159] {
            let (dx, dy) = cam.ray(pose.theta, column);
            let (dx, dy) = (dx.to_f64(), dy.to_f64());
            let len = dx.hypot(dy);
            if len == 0.0 {
                continue;
            }
            // A pixel at a time, to the first wall or the map's edge.
            let step = 0.5 / self.square as f64 / len;
            // Half-pixel steps: the map's width and height together bound
            // its diagonal.
            let (w, h) = (self.map.size.w, self.map.size.h);
            let bound = (w + h) * self.square * 2 + 1;
            for i in 1..bound {
                let (x, y) = (px + dx * step * i as f64, py + dy * step * i as f64);
                let (sx, sy) = (x.floor(), y.floor());
                if sx < 0.0 || sy < 0.0 || sx >= w as f64 || sy >= h as f64 {
                    break;
                }
                if self.map.at(sx as usize, sy as usize) != 0 {
                    break;
                }
                put(out, self.pixel(x, y), I_VIEW);
            }
        }
        let (cx, cy) = self.pixel(px, py);
        let r = self.square as i64 / 3;
        for y in -r..=r {
            for x in -r..=r {
                put(out, (cx + x, cy + y), I_PLAYER);
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::fixed::Fx;
    use crate::map::MapSize;

    #[test]
    fn squares_have_their_textures_average_colour_and_north_is_up() {
        let pens: [Rgb; 4] = [[0, 0, 0], [200, 0, 0], [0, 0, 150], [180, 180, 180]];
        // Half pen 1, half pen 3: (100+90, 0+90, 0+90) rounded.
        let t = Texture::from_pens((0..80 * 160).map(|i| if i % 2 == 0 { 1 } else { 3 }).collect());
        assert_eq!(average_colour(&t, &pens), [190, 90, 90]);
        let mut key = Key::default();
        key.x[1] = 7;
        key.y[1] = 7;
        key.x[2] = 7;
        key.y[2] = 8;
        let averages = BTreeMap::from([(7, [190, 90, 90]), (8, [0, 0, 150])]);
        assert_eq!(value_colour(2, &key, &averages), Some([95, 45, 120]));
        let size = MapSize { w: 4, h: 3 };
        // Row 0 (south) has value 2 at x = 1, row 2 (north) value 1 at x = 3.
        let mut cells = vec![0; 12];
        cells[1] = 2;
        cells[2 * 4 + 3] = 1;
        let map = Map { size, cells };
        let p = Minimap::new(&map, &key, &averages, &pens, 5);
        let rgb = p.canvas.to_rgb(&p.palette);
        assert_eq!((rgb.width(), rgb.height()), (20, 15));
        assert_eq!(rgb.get_pixel(5 + 2, 2 * 5 + 2).0, [95, 45, 120]);
        assert_eq!(rgb.get_pixel(3 * 5, 0).0, [190, 90, 90]);
        assert_eq!(rgb.get_pixel(0, 0).0, FLOOR);
        let mut out = p.canvas.clone();
        let pose = Pose {
            x: Fx::from_f64(1.5),
            y: Fx::from_f64(1.5),
            theta: 0,
        };
        p.mark(&mut out, (0, 0), pose, &Camera::default(), &[]);
        let rgb = out.to_rgb(&p.palette);
        assert_eq!(rgb.get_pixel(7, 7).0, PLAYER);
        // The look line runs east to the map's edge (no wall on row 1).
        assert_eq!(rgb.get_pixel(18, 7).0, VIEW);
    }
}
