//! Generates the demo's source textures in `assets/` (run once, commit the
//! PNGs): `cargo run --release --example gen_assets`.
//!
//! Everything is computed from fixed seeds, so the same program always writes
//! the same pixels. The pictures are painted in tones around Crazy's screen
//! colours (black, red, blue, light grey) so that dithering has work to do.

use image::{Rgb, RgbImage};
use std::path::Path;

/// splitmix64: a tiny, well-known deterministic generator.
struct Rng(u64);
impl Rng {
    fn next(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        z ^ (z >> 31)
    }
    fn f(&mut self) -> f64 {
        (self.next() >> 11) as f64 / (1u64 << 53) as f64
    }
}

fn hash2(x: i64, y: i64, seed: u64) -> f64 {
    let mut r = Rng((x as u64).wrapping_mul(0x1234_5677) ^ (y as u64).wrapping_mul(0x9876_5431) ^ seed);
    r.next();
    r.f()
}

/// Smooth value noise in 0..1.
fn noise(x: f64, y: f64, seed: u64) -> f64 {
    let (xi, yi) = (x.floor() as i64, y.floor() as i64);
    let (fx, fy) = (x - x.floor(), y - y.floor());
    let s = |t: f64| t * t * (3.0 - 2.0 * t);
    let (a, b) = (hash2(xi, yi, seed), hash2(xi + 1, yi, seed));
    let (c, d) = (hash2(xi, yi + 1, seed), hash2(xi + 1, yi + 1, seed));
    let top = a + (b - a) * s(fx);
    let bot = c + (d - c) * s(fx);
    top + (bot - top) * s(fy)
}

fn fbm(x: f64, y: f64, seed: u64) -> f64 {
    let mut v = 0.0;
    let mut amp = 0.5;
    let mut f = 1.0;
    for o in 0..4 {
        v += amp * noise(x * f, y * f, seed + o);
        amp *= 0.5;
        f *= 2.0;
    }
    v / 0.9375
}

fn mix(a: [f64; 3], b: [f64; 3], t: f64) -> [f64; 3] {
    std::array::from_fn(|i| a[i] + (b[i] - a[i]) * t.clamp(0.0, 1.0))
}

fn px(c: [f64; 3]) -> Rgb<u8> {
    Rgb(c.map(|v| v.round().clamp(0.0, 255.0) as u8))
}

/// An image in "screen" coordinates: u, v in 0..1 over a square on screen
/// (a texture pixel is twice as wide as tall).
fn paint(w: u32, h: u32, f: impl Fn(f64, f64) -> [f64; 3]) -> RgbImage {
    RgbImage::from_fn(w, h, |x, y| {
        px(f((x as f64 + 0.5) / w as f64, (y as f64 + 0.5) / h as f64))
    })
}

const RED: [f64; 3] = [192.0, 49.0, 29.0];
const DARK_RED: [f64; 3] = [110.0, 30.0, 20.0];
const BLUE: [f64; 3] = [30.0, 40.0, 160.0];
const GREY: [f64; 3] = [187.0, 187.0, 187.0];
const BLACK: [f64; 3] = [0.0; 3];

fn bricks(
    seed: u64,
    brick: [f64; 3],
    mortar: [f64; 3],
    rows: f64,
    cols: f64,
) -> impl Fn(f64, f64) -> [f64; 3] {
    move |u, v| {
        let row = (v * rows).floor();
        let shift = if row as i64 % 2 == 0 { 0.0 } else { 0.5 };
        let cu = u * cols + shift;
        let (fu, fv) = (cu - cu.floor(), v * rows - row);
        let edge = fu.min(1.0 - fu) / cols.recip().min(1.0) * 0.5;
        let in_mortar = fu < 0.06 || fv < 0.08;
        let tone = hash2(cu.floor() as i64, row as i64, seed);
        let grain = fbm(u * 24.0, v * 24.0, seed);
        if in_mortar {
            mix(mortar, BLACK, grain * 0.4)
        } else {
            let base = mix(brick, mix(brick, GREY, 0.35), tone * 0.6);
            mix(base, BLACK, grain * 0.45 + (0.1 - edge.min(0.1)))
        }
    }
}

fn stones(seed: u64, a: [f64; 3], b: [f64; 3]) -> impl Fn(f64, f64) -> [f64; 3] {
    let mut r = Rng(seed);
    let pts: Vec<(f64, f64, f64)> = (0..22).map(|_| (r.f(), r.f(), r.f())).collect();
    move |u, v| {
        let (mut d1, mut d2, mut t) = (9.0f64, 9.0f64, 0.0);
        for &(x, y, tone) in &pts {
            for (ox, oy) in [(0.0, 0.0), (1.0, 0.0), (-1.0, 0.0), (0.0, 1.0), (0.0, -1.0)] {
                let d = ((u - x - ox).powi(2) + (v - y - oy).powi(2)).sqrt();
                if d < d1 {
                    d2 = d1;
                    d1 = d;
                    t = tone;
                } else if d < d2 {
                    d2 = d;
                }
            }
        }
        let crack = ((d2 - d1) * 40.0).clamp(0.0, 1.0);
        let g = fbm(u * 16.0, v * 16.0, seed);
        mix(BLACK, mix(a, b, t * 0.8 + g * 0.4), 0.25 + 0.75 * crack)
    }
}

fn face(happy: bool, skin: [f64; 3], bg: [f64; 3]) -> impl Fn(f64, f64) -> [f64; 3] {
    move |u, v| {
        let (x, y) = (u - 0.5, v - 0.5);
        let r = (x * x + y * y).sqrt();
        if r > 0.42 {
            return mix(bg, BLACK, v * 0.5);
        }
        if r > 0.39 {
            return BLACK;
        }
        let eye = |ex: f64| ((x - ex).powi(2) + ((y + 0.12) * 0.8).powi(2)).sqrt() < 0.06;
        if eye(-0.14) || eye(0.14) {
            return BLACK;
        }
        let mouth_y = if happy {
            0.2 - 1.4 * x * x
        } else {
            0.1 + 1.4 * x * x
        };
        if x.abs() < 0.22 && (y - mouth_y).abs() < 0.03 {
            return BLACK;
        }
        mix(skin, GREY, (0.35 - r).max(0.0) * 1.5 - y * 0.3)
    }
}

/// 5x7 capitals, one string per row, `#` set.
const FONT: [(char, [&str; 7]); 26] = [
    (
        'A',
        [" ### ", "#   #", "#   #", "#####", "#   #", "#   #", "#   #"],
    ),
    (
        'B',
        ["#### ", "#   #", "#   #", "#### ", "#   #", "#   #", "#### "],
    ),
    (
        'C',
        [" ### ", "#   #", "#    ", "#    ", "#    ", "#   #", " ### "],
    ),
    (
        'D',
        ["#### ", "#   #", "#   #", "#   #", "#   #", "#   #", "#### "],
    ),
    (
        'E',
        ["#####", "#    ", "#    ", "#### ", "#    ", "#    ", "#####"],
    ),
    (
        'F',
        ["#####", "#    ", "#    ", "#### ", "#    ", "#    ", "#    "],
    ),
    (
        'G',
        [" ### ", "#   #", "#    ", "# ###", "#   #", "#   #", " ####"],
    ),
    (
        'H',
        ["#   #", "#   #", "#   #", "#####", "#   #", "#   #", "#   #"],
    ),
    (
        'I',
        [" ### ", "  #  ", "  #  ", "  #  ", "  #  ", "  #  ", " ### "],
    ),
    (
        'J',
        ["  ###", "   # ", "   # ", "   # ", "   # ", "#  # ", " ##  "],
    ),
    (
        'K',
        ["#   #", "#  # ", "# #  ", "##   ", "# #  ", "#  # ", "#   #"],
    ),
    (
        'L',
        ["#    ", "#    ", "#    ", "#    ", "#    ", "#    ", "#####"],
    ),
    (
        'M',
        ["#   #", "## ##", "# # #", "# # #", "#   #", "#   #", "#   #"],
    ),
    (
        'N',
        ["#   #", "#   #", "##  #", "# # #", "#  ##", "#   #", "#   #"],
    ),
    (
        'O',
        [" ### ", "#   #", "#   #", "#   #", "#   #", "#   #", " ### "],
    ),
    (
        'P',
        ["#### ", "#   #", "#   #", "#### ", "#    ", "#    ", "#    "],
    ),
    (
        'Q',
        [" ### ", "#   #", "#   #", "#   #", "# # #", "#  # ", " ## #"],
    ),
    (
        'R',
        ["#### ", "#   #", "#   #", "#### ", "# #  ", "#  # ", "#   #"],
    ),
    (
        'S',
        [" ####", "#    ", "#    ", " ### ", "    #", "    #", "#### "],
    ),
    (
        'T',
        ["#####", "  #  ", "  #  ", "  #  ", "  #  ", "  #  ", "  #  "],
    ),
    (
        'U',
        ["#   #", "#   #", "#   #", "#   #", "#   #", "#   #", " ### "],
    ),
    (
        'V',
        ["#   #", "#   #", "#   #", "#   #", "#   #", " # # ", "  #  "],
    ),
    (
        'W',
        ["#   #", "#   #", "#   #", "# # #", "# # #", "# # #", " # # "],
    ),
    (
        'X',
        ["#   #", "#   #", " # # ", "  #  ", " # # ", "#   #", "#   #"],
    ),
    (
        'Y',
        ["#   #", "#   #", " # # ", "  #  ", "  #  ", "  #  ", "  #  "],
    ),
    (
        'Z',
        ["#####", "    #", "   # ", "  #  ", " #   ", "#    ", "#####"],
    ),
];

fn letter(rows: [&'static str; 7]) -> impl Fn(f64, f64) -> [f64; 3] {
    move |u, v| {
        // Glyph box: 0.15..0.85 across, 0.12..0.88 down.
        let gx = ((u - 0.15) / 0.7 * 5.0).floor();
        let gy = ((v - 0.12) / 0.76 * 7.0).floor();
        let on = (0.0..5.0).contains(&gx)
            && (0.0..7.0).contains(&gy)
            && rows[gy as usize].as_bytes()[gx as usize] == b'#';
        let frame = !(0.04..0.96).contains(&u) || !(0.03..0.97).contains(&v);
        if frame {
            BLACK
        } else if on {
            GREY
        } else {
            mix(RED, DARK_RED, fbm(u * 10.0, v * 10.0, 77) * 0.8)
        }
    }
}

fn main() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("assets");
    std::fs::create_dir_all(&dir).unwrap();
    let save = |name: &str, img: RgbImage| img.save(dir.join(name)).unwrap();
    let t = |f: &dyn Fn(f64, f64) -> [f64; 3]| paint(80, 160, f);

    save("redbrick.png", t(&bricks(1, RED, GREY, 8.0, 2.5)));
    save("greybrick.png", t(&bricks(2, GREY, BLACK, 10.0, 3.0)));
    save("bluestone.png", t(&stones(3, BLUE, GREY)));
    save("greystone.png", t(&stones(4, [90.0; 3], GREY)));
    save("redstone.png", t(&stones(5, DARK_RED, RED)));
    save("gradient.png", t(&|u, v| mix(mix(BLUE, RED, u), GREY, v)));
    save("smiley.png", t(&face(true, RED, BLUE)));
    save("frowny.png", t(&face(false, BLUE, RED)));
    save("darkbrick.png", t(&bricks(6, [40.0; 3], BLUE, 6.0, 2.0)));
    save(
        "wood.png",
        t(&|u, v| {
            let ring = ((u * 9.0 + fbm(u * 3.0, v * 12.0, 9) * 3.0) * std::f64::consts::PI).sin() * 0.5 + 0.5;
            mix(DARK_RED, mix(RED, GREY, 0.3), ring)
        }),
    );
    save(
        "logo.png",
        t(&|u, v| {
            // A round "C" with a two-bar flag, in the spirit of a maker's logo.
            let (x, y) = (u - 0.45, v - 0.5);
            let r = (x * x + y * y).sqrt();
            let ring = (0.18..0.34).contains(&r) && !(x > 0.0 && y.abs() < 0.09);
            let flag = (0.06..0.3).contains(&x) && (0.01..0.08).contains(&y.abs());
            if ring {
                BLUE
            } else if flag {
                if y < 0.0 { BLUE } else { RED }
            } else {
                mix(GREY, [230.0; 3], v)
            }
        }),
    );
    save(
        "checker.png",
        t(&|u, v| {
            if ((u * 4.0).floor() + (v * 4.0).floor()) as i64 % 2 == 0 {
                GREY
            } else {
                BLUE
            }
        }),
    );
    // A larger photo-like picture, resized by `dither` itself (512x512).
    save(
        "marble512.png",
        paint(512, 512, |u, v| {
            let t = (u * 6.0 + fbm(u * 4.0, v * 4.0, 11) * 5.0).sin() * 0.5 + 0.5;
            mix(mix(GREY, [245.0; 3], fbm(u * 8.0, v * 8.0, 12)), BLUE, t.powi(3))
        }),
    );
    for (c, rows) in FONT {
        save(&format!("letter{c}.png"), t(&letter(rows)));
    }
    save("space.png", t(&letter(["     "; 7])));
}
