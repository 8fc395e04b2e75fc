//! Error diffusion eight rows at a time: the default `srgb` distance in
//! raster order, the same integers as [`super::diffuse`].
//!
//! Error diffusion looks serial, but a pixel waits only for its left
//! neighbour and for the pixels of the rows above that diffuse into it. Row
//! `y + 1` can therefore run `lag` columns behind row `y` (a wavefront): with
//! Floyd–Steinberg's taps, pixel `(x, y + 1)` needs `(x + 1, y)`, so a lag of
//! 2 is enough. Eight rows run side by side, one per 16-bit SIMD lane, and
//! one step of the loop chooses eight pixels with the instructions of one.
//! When a lane ends its row it goes on with the row eight below, after a
//! gap of two columns (where shares off the left and right edges land and
//! are dropped): lane `j` holds rows `j, j + 8, …, j + 152`, each row
//! `PERIOD` = 82 steps after the one before, and no lane idles but at the
//! very start and end.
//!
//! The working image is stored skewed: pixel `(x, j + 8q)` lives in lane
//! `j` of the cell for step `s = q·PERIOD + x + lag·j`, so a step reads its
//! eight pixels as one vector, and a tap `(dy, dx)` lands, for every lane,
//! in the cell for step `s + dx + lag·dy` and lane `j + dy`: one vector add,
//! `dy` lanes over. A cell has ten lanes; what lands in lanes 8 and 9 (the
//! rows below lane 7's) belongs to lanes 0 and 1 of the cell
//! `PERIOD − 8·lag` steps later, and is moved there when its step comes.
//! The cells live in a ring of [`RING`] steps and hold only shares; each
//! step reads its lanes' source pixels straight from the picture (a table
//! made once per lag says where). A lane in a gap, or before its first row
//! or after its last, has its error masked to zero, so it diffuses nothing.
//!
//! Why it is the same bytes: every share is computed by the same formula
//! from the same error, a pixel is read only after every share into it has
//! been added (the lag guarantees it), and integer addition does not care
//! about order.
//!
//! The arithmetic is 16-bit wherever it can be, to fill eight lanes of a
//! 128-bit register on baseline x86-64 (SSE2), through the `wide` crate:
//! * working values: 0..=255·64 after the clamp, and before it a source
//!   value plus shares whose weights sum to at most one, checked per kernel
//!   in [`Bands::new`] to stay inside `i16`;
//! * the nearest pen by the squared distance's linear part: with pens `P`
//!   in 8-bit levels and `v` in 1/64 units, `|v − 64P|² = |v|² + 128·h`,
//!   `h = 32·|P|² − P·v`, so the smallest `h` is the nearest pen with the
//!   same ties (the tournament of [`super::nearest_srgb`]). Red and green
//!   are stored as pairs so that one `dot` (`pmaddwd`) takes both: the even
//!   lanes' pairs in one register, the odd lanes' in another; blue is one
//!   plain register, and a `dot` with the blue factor in every other
//!   16-bit slot picks its even or odd lanes;
//! * a share `(e·w + 2^13) >> 14` as an unsigned high multiply: with
//!   `u = e + 2^14` (never negative) it equals
//!   `((u·4w + 2^15) >> 16) − w`, which is `pmulhuw` plus the rounding bit
//!   from `pmullw`.

use super::{HALF_WEIGHT, ONE, WEIGHT_BITS};
use crate::c64::bitmap::Texture;
use crate::c64::palette::Rgb;
use crate::c64::{TEXTURE_H, TEXTURE_W};
use wide::{f32x4, i16x8, i32x4, u8x16, u16x8, u32x4};

#[cfg(target_arch = "x86_64")]
mod avx2;

/// Rows side by side: one per lane of eight 16-bit lanes.
const LANES: usize = 8;
const _: () = assert!(TEXTURE_H % LANES == 0, "every lane has as many rows");
/// Steps from a lane's row to its next: the width and a gap of two
/// columns, as far as a tap reaches sideways.
const PERIOD: usize = TEXTURE_W + 2;
/// Cells kept: a power of two above the farthest ahead a step writes
/// (`PERIOD − 8·lag` plus a tap's reach); `new` checks it.
const RING: usize = 128;
/// The largest working value, 255 in 1/64 units.
const MAX: i16 = (255 * ONE) as i16;
/// The bias that makes every error non-negative for the high multiply.
const BIAS: i16 = 1 << 14;

/// One step's cell: ten lanes' red-green pairs, even lanes (0, 2, …, 8)
/// from [`EVEN`] and odd lanes from [`ODD`], then ten lanes' blue from
/// [`BLUE`].
/// (Two values of padding make it 64 bytes: a shift, not a multiply, to
/// find a cell.)
type Cell = [i16; 32];
const EVEN: usize = 0;
const ODD: usize = 10;
const BLUE: usize = 20;

/// Where lane `lane`'s red, green and blue live in a cell.
fn slots(lane: usize) -> [usize; 3] {
    let rg = if lane % 2 == 0 { EVEN } else { ODD } + 2 * (lane / 2);
    [rg, rg + 1, BLUE + lane]
}

/// Eight values of a cell from `at`: one register.
#[inline(always)]
fn get(c: &Cell, at: usize) -> i16x8 {
    i16x8::new(c[at.min(22)..][..8].try_into().expect("eight values"))
}

/// Adds `v` to eight values of a cell from `at`.
#[inline(always)]
fn add(c: &mut Cell, at: usize, v: i16x8) {
    let d: &mut [i16; 8] = (&mut c[at.min(22)..][..8]).try_into().expect("eight values");
    *d = (i16x8::new(*d) + v).to_array();
}

/// Eight lanes' values in the three registers' layout: the even lanes'
/// and the odd lanes' each twice (where their red-green pairs are), and
/// all eight (blue).
fn layout(v: [i16; LANES]) -> [i16x8; 3] {
    let twice = |j: usize| {
        i16x8::new([
            v[j],
            v[j],
            v[j + 2],
            v[j + 2],
            v[j + 4],
            v[j + 4],
            v[j + 6],
            v[j + 6],
        ])
    };
    [twice(0), twice(1), i16x8::new(v)]
}

/// `[a, b]` in all four pairs of a register.
fn pairs(a: i32, b: i32) -> i16x8 {
    let (a, b) = (a as i16, b as i16);
    i16x8::new([a, b, a, b, a, b, a, b])
}

/// The values of lane `2i + half` in the three registers' layout (given as
/// arrays): red, green, blue.
fn lane(v: &[[i16; LANES]; 3], half: usize, i: usize) -> [i16; 3] {
    [v[half][2 * i], v[half][2 * i + 1], v[2][2 * i + half]]
}

/// What each step's lanes hold, for a lag: a bit per lane that holds a
/// pixel, and where each lane's pixel starts in the source's bytes (0 for
/// a lane that holds none). Made once per lag.
struct Schedule {
    bits: Vec<u8>,
    at: Vec<[u16; LANES]>,
}

fn schedule(lag: usize) -> &'static Schedule {
    static MADE: [std::sync::OnceLock<Schedule>; 4] = [const { std::sync::OnceLock::new() }; 4];
    MADE[lag].get_or_init(|| {
        let pixel = |s: usize, j: usize| pixel_at(LANES, lag, s, j);
        let steps = steps(lag);
        Schedule {
            bits: (0..steps)
                .map(|s| (0..LANES).map(|j| u8::from(pixel(s, j).is_some()) << j).sum())
                .collect(),
            at: (0..steps)
                .map(|s| std::array::from_fn(|j| pixel(s, j).map_or(0, |i| 3 * i as u16)))
                .collect(),
        }
    })
}

/// The masks of every bit pattern of lanes: even lanes' pairs, odd lanes'
/// pairs, blue.
fn masks() -> &'static [[i16x8; 3]] {
    static MADE: std::sync::OnceLock<Vec<[i16x8; 3]>> = std::sync::OnceLock::new();
    MADE.get_or_init(|| {
        (0..=u8::MAX)
            .map(|b| layout(std::array::from_fn(|j| -i16::from(b >> j & 1 == 1))))
            .collect()
    })
}

/// Eight lanes' source pixels, from their byte offsets, as the three
/// registers (even lanes' red-green pairs, odd lanes', blue) in 1/64 units.
#[inline(always)]
fn pixels(raw: &[u8], at: &[u16; LANES]) -> [i16x8; 3] {
    // Four bytes a lane, one load each: the fourth (the next pixel's red,
    // or 0 past the end) is dropped below.
    let mut w = [0u32; LANES];
    for j in 0..LANES {
        let i = at[j] as usize;
        w[j] = match raw.get(i..i + 4) {
            Some(b) => u32::from_le_bytes([b[0], b[1], b[2], b[3]]),
            None => u32::from_le_bytes([raw[i], raw[i + 1], raw[i + 2], 0]),
        };
    }
    // Bytes to 16 bits: red and green of a lane side by side, blue and the
    // fourth byte.
    let words = |a: u32, b: u32| wide::bytemuck::cast::<[u32; 4], u8x16>([a, b, 0, 0]);
    let pairs = |a: usize, b: usize, c: usize, d: usize| {
        let lo: [u32; 4] = wide::bytemuck::cast(i16x8::from_u8x16_low(words(w[a], w[b])));
        let hi: [u32; 4] = wide::bytemuck::cast(i16x8::from_u8x16_low(words(w[c], w[d])));
        // [rg a, b0 a, rg b, b0 b] and the same for c, d.
        (
            u32x4::new([lo[0], lo[2], hi[0], hi[2]]),
            u32x4::new([lo[1], lo[3], hi[1], hi[3]]),
        )
    };
    let (even, blue_even) = pairs(0, 2, 4, 6);
    let (odd, blue_odd) = pairs(1, 3, 5, 7);
    // Blue and the dropped byte in each 32-bit lane: keep the low half of
    // the even lanes', shift the odd lanes' over it.
    let blue = (blue_even & u32x4::splat(0xffff)) | (blue_odd << 16);
    // (Written out: closures through array `map` were not inlined.)
    let scaled = |r: u32x4| wide::bytemuck::cast::<u32x4, i16x8>(r) << super::FRAC_BITS;
    [scaled(even), scaled(odd), scaled(blue)]
}

/// Steps for every lane's every row, at a lag.
fn steps(lag: usize) -> usize {
    steps_of(LANES, lag)
}

/// The nearest of four pens by squared sRGB distance, for eight lanes at
/// once (see the module docs for the arithmetic).
pub(super) struct Pens {
    /// `32·|P|²` of each pen.
    base: [i32x4; 4],
    /// Each pen's red and green as pairs, for `dot` with a red-green
    /// register.
    scale_rg: [i16x8; 4],
    /// Each pen's blue in the even or the odd 16-bit slots, for `dot` with
    /// the blue register: it picks the even or the odd lanes.
    scale_b: [[i16x8; 4]; 2],
    /// Each pen's colour in 1/64 units as pairs, seen as 32-bit lanes:
    /// red-green, and blue in the even or the odd slot.
    colour_rg: [i32x4; 4],
    colour_b: [[i32x4; 4]; 2],
}

impl Pens {
    pub(super) fn new(pens: &[Rgb; 4]) -> Pens {
        let p = |k: usize, c: usize| pens[k][c] as i32;
        let colour = |a: i32, b: i32| wide::bytemuck::cast::<i16x8, i32x4>(pairs(a * ONE, b * ONE));
        let each = |f: &dyn Fn(usize) -> i16x8| [f(0), f(1), f(2), f(3)];
        let each32 = |f: &dyn Fn(usize) -> i32x4| [f(0), f(1), f(2), f(3)];
        Pens {
            base: each32(&|k| i32x4::splat(32 * (p(k, 0).pow(2) + p(k, 1).pow(2) + p(k, 2).pow(2)))),
            scale_rg: each(&|k| pairs(p(k, 0), p(k, 1))),
            scale_b: [each(&|k| pairs(p(k, 2), 0)), each(&|k| pairs(0, p(k, 2)))],
            colour_rg: each32(&|k| colour(p(k, 0), p(k, 1))),
            colour_b: [each32(&|k| colour(p(k, 2), 0)), each32(&|k| colour(0, p(k, 2)))],
        }
    }
}

/// A pen chooser for eight lanes: for working values `v` (even lanes'
/// red-green, odd lanes', blue; 0..=255·64), each lane's pen (even lanes,
/// odd lanes, as 32-bit lanes) and its colour in the registers' layout.
pub(super) trait Choose {
    fn nearest(&self, v: &[i16x8; 3]) -> ([i32x4; 2], [i16x8; 3]);
}

/// Which pen won each of four lanes' tournament: pen 1 over pen 0, pen 3
/// over pen 2, and the second pair's winner over the first's (masks).
struct Winners {
    m01: i32x4,
    m23: i32x4,
    last: i32x4,
}

impl Winners {
    /// The winners' indices.
    #[inline(always)]
    fn pens(&self) -> i32x4 {
        let (one, two) = (i32x4::splat(1), i32x4::splat(2));
        self.last.select(two + (self.m23 & one), self.m01 & one)
    }

    /// The winners' entries of a per-pen table.
    #[inline(always)]
    fn pick(&self, c: &[i32x4; 4]) -> i16x8 {
        let t = self;
        wide::bytemuck::cast(t.last.select(t.m23.select(c[3], c[2]), t.m01.select(c[1], c[0])))
    }
}

/// The tournament of `nearest_srgb` over four lanes' four distances:
/// strict comparisons, ties to the lower pen.
struct Tournament {
    won: Winners,
    /// The pairs' winners' distances.
    w01: i32x4,
    w23: i32x4,
}

impl Tournament {
    #[inline(always)]
    fn of(d: &[i32x4; 4]) -> Tournament {
        let m01 = d[1].simd_lt(d[0]);
        let m23 = d[3].simd_lt(d[2]);
        let (w01, w23) = (m01.select(d[1], d[0]), m23.select(d[3], d[2]));
        let last = w23.simd_lt(w01);
        Tournament {
            won: Winners { m01, m23, last },
            w01,
            w23,
        }
    }
}

impl Choose for Pens {
    #[inline(always)]
    fn nearest(&self, v: &[i16x8; 3]) -> ([i32x4; 2], [i16x8; 3]) {
        let mut pens = [i32x4::ZERO; 2];
        let mut colour = [i16x8::ZERO; 3];
        for half in 0..2 {
            let mut h = self.base;
            for (k, h) in h.iter_mut().enumerate() {
                *h -= v[half].dot(self.scale_rg[k]) + v[2].dot(self.scale_b[half][k]);
            }
            let t = Tournament::of(&h).won;
            pens[half] = t.pens();
            colour[half] = t.pick(&self.colour_rg);
            colour[2] |= t.pick(&self.colour_b[half]);
        }
        (pens, colour)
    }
}

/// Decides again, by `exact` (on a lane's red, green and blue), the lanes
/// of `pens` whose `sure` mask is clear.
#[cold]
fn decide_unsure(
    pens: &mut [i32x4; 2],
    sure: &[i32x4; 2],
    v: &[[i16; LANES]; 3],
    exact: impl Fn([i16; 3]) -> i32,
) {
    for half in 0..2 {
        let (mut p, sure) = (pens[half].to_array(), sure[half].to_array());
        for i in 0..LANES / 2 {
            if sure[i] == 0 {
                p[i] = exact(lane(v, half, i));
            }
        }
        pens[half] = i32x4::new(p);
    }
}

/// Each lane's colour for pens given as indices (even lanes, odd lanes).
#[inline(always)]
fn colours_of(pens: &[i32x4; 2], colour_rg: &[i32x4; 4], colour_b: &[[i32x4; 4]; 2]) -> [i16x8; 3] {
    let (one, two) = (i32x4::splat(1), i32x4::splat(2));
    let mut out = [i16x8::ZERO; 3];
    for half in 0..2 {
        let odd = (pens[half] & one).simd_eq(one);
        let high = (pens[half] & two).simd_eq(two);
        let pick = |c: &[i32x4; 4]| {
            wide::bytemuck::cast::<i32x4, i16x8>(high.select(odd.select(c[3], c[2]), odd.select(c[1], c[0])))
        };
        out[half] = pick(colour_rg);
        out[2] |= pick(&colour_b[half]);
    }
    out
}

/// The nearest pen by squared distance in linear light, decided as
/// `colour::nearest` decides it on the f64 linear values of the working
/// value, ties to the lower pen.
///
/// Fast and exact at once: the distances are first taken in 16-bit fixed
/// point, linear light times 2^14 ([`linear_fixed`], within
/// [`LinearPens::slack`]'s measured error of the exact value; the pens'
/// values rounded, within 1/2), the squares by `pmaddwd`. A channel's
/// difference is then within `e + 1/2` of the exact scaled one, its square
/// within `2·2^14·(e + 1/2) + (e + 1/2)²`, and a distance within three of
/// those. Where a comparison the tournament relies on is closer than twice
/// that, the lane is decided again in f64 exactly as the ring loop does;
/// everywhere else the fixed-point winner is the f64 winner.
pub(super) struct LinearPens {
    /// Linear light of every working value in f64 (for the lanes decided
    /// exactly).
    exact: &'static [f64],
    /// How far a fixed-point distance can be from the exact one, scaled by
    /// 2^28.
    slack: i32,
    /// The pens in linear light: as pairs for the red-green registers,
    /// blue for every lane; and in f64.
    pen_rg: [i16x8; 4],
    pen_b: [i16x8; 4],
    pen_exact: [[f64; 3]; 4],
    colour_rg: [i32x4; 4],
    colour_b: [[i32x4; 4]; 2],
}

/// Linear light (IEC 61966-2-1) of working values `x` (0..=255·64), times
/// 2^14, in 16-bit fixed point with no table: the curve's straight foot
/// below 0.04045 as one high multiply, and above it a degree-5 polynomial
/// in `(x − 8704) / 2^14` with `pmulhw` (fitted by least squares over
/// every working value; the error is measured over all of them in
/// [`LinearPens::new`], and a test holds it under 2).
#[inline(always)]
fn linear_fixed(x: i16x8) -> i16x8 {
    const FOOT: i16 = 660; // 0.04045 · 255 · 64
    const SLOPE: i16 = 5092; // 2^14 / (255·64 · 12.92) · 2^16
    const CENTRE: i16 = 8704;
    const POLY: [i16; 6] = [4035, 16521, 19746, 4450, -1339, 910];
    // u = s·2^16 for s = (x − CENTRE)/2^14 (|s| < 1/2 above the foot), so
    // a high multiply by u multiplies by s, and u² comes out in the same
    // form. The polynomial is on the serial chain of error diffusion, so it
    // goes three multiplies deep, not Horner's five: (c0 + c1·s) +
    // s²·((c2 + c3·s) + s²·(c4 + c5·s)). (The coefficients are the least-
    // squares fit's, nudged by one or two for this order of rounding:
    // 1.63 at most.)
    let u: i16x8 = (x - i16x8::splat(CENTRE)) << 2;
    let c = |i: usize| i16x8::splat(POLY[i]);
    let u2 = u.mul_keep_high(u);
    let low = c(0) + c(1).mul_keep_high(u);
    let mid = c(2) + c(3).mul_keep_high(u);
    let high = c(4) + c(5).mul_keep_high(u);
    let acc = low + (mid + high.mul_keep_high(u2)).mul_keep_high(u2);
    let foot = x.mul_keep_high(i16x8::splat(SLOPE));
    x.simd_gt(i16x8::splat(FOOT)).select(acc, foot)
}

/// The largest error of [`linear_fixed`] over every working value, in its
/// units (2^-14), measured once.
fn linear_fixed_error() -> f64 {
    static WORST: std::sync::OnceLock<f64> = std::sync::OnceLock::new();
    *WORST.get_or_init(|| {
        let exact = super::linear_table();
        let mut worst = 0f64;
        for group in (0..exact.len()).collect::<Vec<_>>().chunks(LANES) {
            let mut x = [0i16; LANES];
            for (x, &v) in x.iter_mut().zip(group) {
                *x = v as i16;
            }
            let y = linear_fixed(i16x8::new(x)).to_array();
            for (&v, &y) in group.iter().zip(&y) {
                worst = worst.max((y as f64 - exact[v] * (1 << 14) as f64).abs());
            }
        }
        worst
    })
}

impl LinearPens {
    pub(super) fn new(pens: &[Rgb; 4]) -> LinearPens {
        let exact = super::linear_table();
        let e = linear_fixed_error() + 0.5;
        let slack = (3.0 * (2.0 * (1 << 14) as f64 * e + e * e)).ceil() as i32 + 1;
        let lin = |k: usize, c: usize| exact[pens[k][c] as usize * ONE as usize];
        let q = |k: usize, c: usize| (lin(k, c) * (1 << 14) as f64).round() as i16;
        let each = |f: &dyn Fn(usize) -> i16x8| [f(0), f(1), f(2), f(3)];
        let srgb = Pens::new(pens);
        LinearPens {
            exact,
            slack,
            pen_rg: each(&|k| pairs(q(k, 0).into(), q(k, 1).into())),
            pen_b: each(&|k| i16x8::splat(q(k, 2))),
            pen_exact: std::array::from_fn(|k| [lin(k, 0), lin(k, 1), lin(k, 2)]),
            colour_rg: srgb.colour_rg,
            colour_b: srgb.colour_b,
        }
    }
}

impl Choose for LinearPens {
    #[inline(always)]
    fn nearest(&self, v: &[i16x8; 3]) -> ([i32x4; 2], [i16x8; 3]) {
        let lin = [linear_fixed(v[0]), linear_fixed(v[1]), linear_fixed(v[2])];
        let keep = [
            i16x8::new([-1, 0, -1, 0, -1, 0, -1, 0]),
            i16x8::new([0, -1, 0, -1, 0, -1, 0, -1]),
        ];
        let (near, below) = (i32x4::splat(2 * self.slack), i32x4::splat(-2 * self.slack));
        // Farther apart than two distances' slack together: the sign is
        // the f64 sign.
        let far = |gap: i32x4| gap.simd_gt(near) | below.simd_gt(gap);
        let mut blue = self.pen_b;
        for b in &mut blue {
            *b = lin[2] - *b;
        }
        let mut pens = [i32x4::ZERO; 2];
        let mut sure = [i32x4::ZERO; 2];
        let mut colour = [i16x8::ZERO; 3];
        for half in 0..2 {
            let mut d = [i32x4::ZERO; 4];
            for (k, d) in d.iter_mut().enumerate() {
                let rg = lin[half] - self.pen_rg[k];
                *d = rg.dot(rg) + (blue[k] & keep[half]).dot(blue[k]);
            }
            let t = Tournament::of(&d);
            let (w01, w23, t) = (t.w01, t.w23, t.won);
            pens[half] = t.pens();
            // Sure where the final comparison and the winning pair's are.
            sure[half] = far(w01 - w23) & far(t.last.select(d[2] - d[3], d[0] - d[1]));
            colour[half] = t.pick(&self.colour_rg);
            colour[2] |= t.pick(&self.colour_b[half]);
        }
        if (sure[0] & sure[1]).all() {
            return (pens, colour);
        }
        decide_unsure(&mut pens, &sure, &v.map(|r| r.to_array()), |rgb| {
            super::distance::nearest(rgb.map(|c| self.exact[c as usize]), &self.pen_exact) as i32
        });
        (pens, colours_of(&pens, &self.colour_rg, &self.colour_b))
    }
}

/// The nearest pen in OKLab, deciding as `colour::nearest(linear_to_oklab(
/// linear))` decides on the f64 values.
///
/// Fast and exact at once, as [`LinearPens`], with two facts about OKLab
/// that make it cheap:
/// * a pen's squared distance is `|Lab|² − 2·P·Lab + |P|²`, and Lab is the
///   second matrix times the cube roots `x` of LMS, so the comparison of
///   two pens is *linear in `x`*: `h = |P|² − 2·(LABᵀ·P)·x` per pen, the
///   smallest `h` the nearest pen. The second matrix is never applied.
/// * LMS is linear light times a matrix of positive entries, so it is
///   taken in 16-bit fixed point: [`linear_fixed`] for linear light, one
///   `pmaddwd` per row, exact 32-bit sums (`a`, LMS times 2^29).
///
/// The cube roots are then taken in f32 with no division
/// ([`inverse_cbrt4`]: `x = a·r²`, `r ≈ a^(−1/3)`), four lanes a register,
/// and a lane is sure when its runner-up's `h` is clear of the best by
/// more than the error bound, worked out per lane from the cube root's
/// slope (the cube root is steep near black, so a fixed bound would be
/// too wide there or wrong):
/// * `a` is within `δa` of the exact value: `linear_fixed`'s measured
///   error times the row's coefficients, plus their rounding to 2^-15,
///   plus the f32 rounding;
/// * so `x` is within `0.365·δa·r²` of the exact cube root where `a ≥
///   8·δa` (the slope `⅓·a^(−2/3)` at `a − δa ≥ ⅞·a`), and within
///   `∛δa` anywhere (`∛` is subadditive); plus the cube root's own error,
///   [`INVERSE_CBRT`] relatively;
/// * an `h` difference is then within `Σ wᵢ·δxᵢ` plus the f32 rounding of
///   the sums, `wᵢ` the largest difference of two pens' `x` weights.
///
/// Everywhere else `colour::nearest_oklab` decides, as the ring loop does:
/// in 265 of the smiley's 1,640 steps (callgrind, at commit cd7da4c; a
/// temporary counter gave 2.4% of its pixels and 0.4% of the demo
/// textures'). The bound is widest near black,
/// where linear light's 16-bit error of about 10^-4 becomes up to `∛δa` ≈
/// 0.05 in a cube root; a dark lane is still sure unless two pens are
/// about equally near it.
pub(super) struct OklabPens {
    /// Linear light of every working value in f64 (for the lanes decided
    /// exactly).
    exact: &'static [f64],
    pens_exact: [[f64; 3]; 4],
    /// The first matrix's rows in 2^-15 units: red-green pairs, and blue
    /// in the even or the odd slot (as [`Pens`]' `scale_b`).
    lms_rg: [i16x8; 3],
    lms_b: [[i16x8; 3]; 2],
    /// Each pen's `|P|²` and `x` weights `2·(LABᵀ·P)·2^(−29/3)`, less
    /// pen 0's (for pens 1, 2, 3).
    base: [f32x4; 3],
    slope: [[f32x4; 3]; 3],
    /// The error bound's parts: `wᵢ`; `0.365·δa`; `8·δa`; `∛δa`; and the
    /// part that does not depend on the lane (the cube root's own error
    /// and the rounding).
    weight: [f32x4; 3],
    steep: f32x4,
    flat_from: f32x4,
    near_black: f32x4,
    fixed: f32x4,
    colour_rg: [i32x4; 4],
    colour_b: [[i32x4; 4]; 2],
}

/// How far [`inverse_cbrt4`] may be from the exact `a^(−1/3)`,
/// relatively: the start is within 3.4%, and a Newton step takes an error
/// `ε` to `2ε² + ε³`, 2.39·10^-3 then 1.14·10^-5; this allows for the f32
/// rounding too (a test measures it).
const INVERSE_CBRT: f64 = 1.2e-5;

/// `a^(−1/3)` for `a ≥ 0` in f32 with no division, within
/// [`INVERSE_CBRT`] relatively (for `a = 0`, a large finite value: `a·r²`
/// is then 0): a start from the exponent bits, `K − bits/3`, and two
/// Newton steps `r ← r·(4 − a·r³)/3`.
#[inline(always)]
fn inverse_cbrt4(a: f32x4) -> f32x4 {
    // The constant that minimises the start's worst error (found by a scan
    // over every mantissa of three octaves, the start's period).
    const K: i32 = 0x54a2_3280;
    let bits: i32x4 = wide::bytemuck::cast(a);
    // A third of the bits through f32: the start needs only 5 of them.
    // (Truncated without `trunc_int`'s overflow fix-ups: the bits of a
    // float ≥ 0 are under 2^31.)
    let third = (f32x4::from_i32x4(bits) * f32x4::splat(1.0 / 3.0)).fast_trunc_int();
    let mut r: f32x4 = wide::bytemuck::cast(i32x4::splat(K) - third);
    let a3 = a * f32x4::splat(1.0 / 3.0);
    for _ in 0..2 {
        // a/3·r and r² side by side: the chain is three multiplies deep.
        r *= f32x4::splat(4.0 / 3.0) - (a3 * r) * (r * r);
    }
    r
}

/// The pens' side of a choice whose distances differ linearly in some `x`
/// (OKLab's cube roots of LMS, or linear light): each pen's `h = |P|² −
/// s·x`, with `s = 2·mᵀ·P` times a scale, less pen 0's (so pen 0's is 0):
/// for pens 1, 2, 3; and for each component of `x` the largest difference
/// of two pens' `s`, with the f32 rounding of both.
struct PenWeights {
    base: [f64; 3],
    slope: [[f64; 3]; 3],
    weight: [f64; 3],
}

impl PenWeights {
    /// For pens `pens` in a space whose points are `m·x` (OKLab: `LAB` of
    /// the cube roots; linear light: the identity).
    fn of(pens: &[[f64; 3]; 4], m: &[[f64; 3]; 3], scale: f64) -> PenWeights {
        let slope: [[f64; 3]; 4] =
            pens.map(|p| std::array::from_fn(|i| 2.0 * (0..3).map(|r| m[r][i] * p[r]).sum::<f64>() * scale));
        let base = pens.map(|p| p.iter().map(|c| c * c).sum::<f64>());
        let weight = std::array::from_fn(|i| {
            let mut w = 0f64;
            for j in 0..4 {
                for k in 0..4 {
                    w = w.max((slope[j][i] - slope[k][i]).abs());
                }
            }
            w * (1.0 + 2f64.powi(-22))
        });
        PenWeights {
            base: std::array::from_fn(|k| base[k + 1] - base[0]),
            slope: std::array::from_fn(|k| std::array::from_fn(|i| slope[k + 1][i] - slope[0][i])),
            weight,
        }
    }

    /// The f32 rounding of two `h` for cube roots up to `x_max` (three
    /// products and three differences of at most `mag` each, and the
    /// constants'), and of their difference: 16 roundings of `mag`.
    fn rounding(&self, x_max: f64) -> f64 {
        let mag = (0..3)
            .map(|k| self.base[k].abs() + (0..3).map(|i| self.slope[k][i].abs() * x_max).sum::<f64>())
            .fold(0f64, f64::max);
        16.0 * 2f64.powi(-24) * mag + 1e-12
    }
}

impl OklabPens {
    pub(super) fn new(pens: &[Rgb; 4]) -> OklabPens {
        let exact = super::linear_table();
        use crate::colour::LMS;
        let srgb = Pens::new(pens);
        let pens_exact = pens.map(|p| crate::colour::srgb_to_oklab(p.map(f64::from)));
        let m: [[i32; 3]; 3] = LMS.map(|row| row.map(|c| (c * (1 << 15) as f64).round() as i32));
        // The largest `a`: the largest linear light (white's, 2^14, and the
        // polynomial's error) through the largest rounded row.
        let e = linear_fixed_error();
        let a_max =
            ((1 << 14) as f64 + e) * m.iter().map(|r| r.iter().sum::<i32>()).max().unwrap_or(0) as f64;
        // How far `a` can be from LMS·2^29: linear light's error through
        // the rounded row, the row's rounding through linear light (at
        // most 2^14), and the f32 rounding of `a`.
        let delta_a = (0..3)
            .map(|i| {
                (0..3)
                    .map(|c| {
                        e * m[i][c] as f64
                            + (m[i][c] as f64 - LMS[i][c] * (1 << 15) as f64).abs() * (1 << 14) as f64
                    })
                    .sum::<f64>()
            })
            .fold(0f64, f64::max)
            + a_max * 2f64.powi(-24);
        let pen = PenWeights::of(&pens_exact, &crate::colour::LAB, 2f64.powf(-29.0 / 3.0));
        // The largest cube root, scaled, with its own error.
        let x_max = a_max.cbrt() * (1.0 + 1e-4);
        // The cube root's own error, `x = a·r²`: twice r's, and the
        // rounding of r² and of a·r².
        let nu = 2.0 * INVERSE_CBRT + INVERSE_CBRT * INVERSE_CBRT + 3.0 * 2f64.powi(-24);
        let fixed = (0..3).map(|i| pen.weight[i] * nu * x_max).sum::<f64>() + pen.rounding(x_max);
        let pair = |a: i32, b: i32| pairs(a, b);
        let f = |v: f64| f32x4::splat(v as f32);
        OklabPens {
            exact,
            pens_exact,
            lms_rg: std::array::from_fn(|i| pair(m[i][0], m[i][1])),
            lms_b: [
                std::array::from_fn(|i| pair(m[i][2], 0)),
                std::array::from_fn(|i| pair(0, m[i][2])),
            ],
            base: pen.base.map(f),
            slope: pen.slope.map(|s| s.map(f)),
            weight: pen.weight.map(f),
            steep: f(0.365 * delta_a),
            flat_from: f(8.0 * delta_a),
            // Rounded up: f32 of the cube root, and 10^-6 more.
            near_black: f(delta_a.cbrt() * (1.0 + 1e-6)),
            fixed: f(fixed),
            colour_rg: srgb.colour_rg,
            colour_b: srgb.colour_b,
        }
    }
}

impl OklabPens {
    /// Four lanes' (the even or the odd ones) `h` for each pen, from
    /// linear light `lin` in [`linear_fixed`]'s units, and how far the
    /// difference of two of them may be from the f64 distances' difference.
    #[inline(always)]
    fn scores(&self, lin: &[i16x8; 3], half: usize) -> ([f32x4; 4], f32x4) {
        let mut x = [f32x4::ZERO; 3];
        let mut bound = self.fixed;
        for (i, x) in x.iter_mut().enumerate() {
            let a = f32x4::from_i32x4(lin[half].dot(self.lms_rg[i]) + lin[2].dot(self.lms_b[half][i]));
            let r = inverse_cbrt4(a);
            let r2 = r * r;
            *x = a * r2;
            let dx = a.simd_ge(self.flat_from).select(self.steep * r2, self.near_black);
            bound += self.weight[i] * dx;
        }
        let mut h = [f32x4::ZERO; 4];
        for ((h, b), s) in h[1..].iter_mut().zip(&self.base).zip(&self.slope) {
            *h = *b - s[0] * x[0] - s[1] * x[1] - s[2] * x[2];
        }
        (h, bound)
    }
}

impl Choose for OklabPens {
    #[inline(always)]
    fn nearest(&self, v: &[i16x8; 3]) -> ([i32x4; 2], [i16x8; 3]) {
        let lin = [linear_fixed(v[0]), linear_fixed(v[1]), linear_fixed(v[2])];
        let mut pens = [i32x4::ZERO; 2];
        let mut sure = [i32x4::ZERO; 2];
        let mut colour = [i16x8::ZERO; 3];
        for half in 0..2 {
            let (h, bound) = self.scores(&lin, half);
            // The tournament, ties to the lower pen (a pair's winner's `h`
            // is the pair's smaller one).
            // (`fast_min`, `minps` with no NaN fix-ups: every `h` is finite.)
            let (lo01, hi01) = (h[0].fast_min(h[1]), h[0].fast_max(h[1]));
            let (lo23, hi23) = (h[2].fast_min(h[3]), h[2].fast_max(h[3]));
            let mask = |m: f32x4| wide::bytemuck::cast::<f32x4, i32x4>(m);
            let t = Winners {
                m01: mask(h[1].simd_lt(h[0])),
                m23: mask(h[3].simd_lt(h[2])),
                last: mask(lo23.simd_lt(lo01)),
            };
            pens[half] = t.pens();
            colour[half] = t.pick(&self.colour_rg);
            colour[2] |= t.pick(&self.colour_b[half]);
            // Sure when the runner-up is farther than the bound.
            let (best, second) = (
                lo01.fast_min(lo23),
                lo01.fast_max(lo23).fast_min(hi01.fast_min(hi23)),
            );
            sure[half] = wide::bytemuck::cast((second - best).simd_gt(bound));
        }
        if !(sure[0] & sure[1]).all() {
            let lanes = [v[0].to_array(), v[1].to_array(), v[2].to_array()];
            // As the ring loop decides (`nearest_oklab` is certified to give
            // `nearest(linear_to_oklab(..))`'s pen, in a third of its time).
            decide_unsure(&mut pens, &sure, &lanes, |rgb| {
                super::distance::nearest_oklab(rgb.map(|x| self.exact[x as usize]), &self.pens_exact) as i32
            });
            colour = colours_of(&pens, &self.colour_rg, &self.colour_b);
        }
        (pens, colour)
    }
}

/// The nearest pen of every pixel by squared sRGB distance, eight pixels
/// at a time, after adding `offset[y % offset.len()][x % 8]` (1/64 units)
/// to all three channels: no offset for nearest, a Bayer matrix's rows
/// for ordered dithering. The same pens as [`super::nearest_srgb`] pixel
/// by pixel: the distance's linear part holds for any value, and the
/// values stay inside `i16` for offsets under 255·64/2.
pub(super) fn nearest(src: &image::RgbImage, pens: &[Rgb; 4], offset: &[[i16; LANES]]) -> Texture {
    const _: () = assert!(TEXTURE_W % LANES == 0, "eight pixels never cross a row");
    let chooser = Pens::new(pens);
    let raw = src.as_raw();
    let adds: Vec<[i16x8; 3]> = offset.iter().map(|&o| layout(o)).collect();
    let mut out = vec![0u8; TEXTURE_W * TEXTURE_H];
    for (y, row) in out.chunks_exact_mut(TEXTURE_W).enumerate() {
        let add = &adds[y % adds.len()];
        for (g, o) in row.chunks_exact_mut(LANES).enumerate() {
            let first = 3 * (y * TEXTURE_W + g * LANES);
            let mut at = [0u16; LANES];
            for (j, a) in at.iter_mut().enumerate() {
                *a = (first + 3 * j) as u16;
            }
            let mut v = pixels(raw, &at);
            for r in 0..3 {
                v[r] += add[r];
            }
            let ([even, odd], _) = chooser.nearest(&v);
            let (even, odd) = (even.as_array(), odd.as_array());
            for j in 0..LANES / 2 {
                o[2 * j] = even[j] as u8;
                o[2 * j + 1] = odd[j] as u8;
            }
        }
    }
    Texture::from_pens(out)
}

/// A kernel ready for the band loop.
pub(super) struct Bands<const N: usize> {
    /// How many columns each row runs behind the row above.
    lag: usize,
    /// The next pixel's weight (it travels in a register).
    next: Share,
    /// The other taps: the step offset `dx + lag·dy`, where the even-lane,
    /// odd-lane and blue registers land in that cell, and the weight.
    taps: [(usize, [usize; 3], Share); N],
    /// The weights as 14-bit integers, and each tap's step offset and rows
    /// down (for [`avx2`]'s sixteen lanes).
    #[cfg_attr(not(target_arch = "x86_64"), allow(dead_code))]
    next_w: i32,
    #[cfg_attr(not(target_arch = "x86_64"), allow(dead_code))]
    rows: [(usize, usize, i32); N],
}

/// A 14-bit weight as the high multiply uses it.
#[derive(Clone, Copy)]
struct Share {
    w: i16x8,
    w4: u16x8,
}

impl Share {
    fn new(w: i32) -> Option<Share> {
        // 4w must fit in 16 bits unsigned; every kernel's largest weight is
        // 1/2 (8192).
        (0..(1 << 14)).contains(&w).then(|| Share {
            w: i16x8::splat(w as i16),
            w4: u16x8::splat((4 * w) as u16),
        })
    }

    /// `(e·w + 2^13) >> 14` for errors `e` given biased, `u = e + 2^14`.
    #[inline(always)]
    fn of(self, u: u16x8) -> i16x8 {
        let hi = u.mul_keep_high(self.w4);
        let round = (u * self.w4) >> 15;
        wide::bytemuck::cast::<u16x8, i16x8>(hi + round) - self.w
    }
}

impl<const N: usize> Bands<N> {
    /// The band loop for these taps (`(rows down, columns right, weight)`,
    /// the next pixel's apart), or `None` if a weight or the working range
    /// does not fit its 16-bit arithmetic (the ring loop then runs).
    pub(super) fn new(next_w: i32, taps: &[(usize, isize, i32); N]) -> Option<Bands<N>> {
        // Pixel (x, y + dy) takes a share from (x − dx, y): with rows `lag`
        // columns apart, x − dx + lag·j < x + lag·(j + dy) needs
        // lag·dy > −dx. The in-row taps (dy = 0) point right.
        let mut lag = 1;
        for &(dy, dx, _) in taps {
            if dy > 2 || dx.abs() > 2 {
                return None;
            }
            if dy == 0 {
                if dx <= 0 {
                    return None;
                }
            } else {
                lag = lag.max(((-dx).div_euclid(dy as isize) + 1).max(1) as usize);
            }
        }
        // The largest working value before the clamp: a source level plus
        // every share at its largest (an error of 255·64, rounded up).
        let most = |w: i32| (255 * ONE * w + HALF_WEIGHT) >> WEIGHT_BITS;
        let reach = 255 * ONE + most(next_w) + taps.iter().map(|t| most(t.2)).sum::<i32>();
        if reach > i16::MAX as i32 {
            return None;
        }
        let mut out = [(0, [0; 3], Share::new(0)?); N];
        let mut rows = [(0, 0, 0); N];
        let mut ahead = 0;
        for ((o, r), &(dy, dx, w)) in out.iter_mut().zip(&mut rows).zip(taps) {
            let step = usize::try_from(dx + (lag * dy) as isize).ok()?;
            // The register of even lanes 0, 2, 4, 6 lands on lanes dy,
            // dy + 2, …; the odd one on 1 + dy, …; blue on dy.
            let at = [slots(dy)[0], slots(1 + dy)[0], slots(dy)[2]];
            *o = (step, at, Share::new(w)?);
            *r = (step, dy, w);
            ahead = ahead.max(step);
        }
        // Lane 0 waits for lane 7's shares a block before (lag·8 <
        // PERIOD), and the ring holds every cell a step writes.
        if lag > 3 || PERIOD <= lag * LANES || (PERIOD - LANES * lag) + ahead >= RING {
            return None;
        }
        Some(Bands {
            lag,
            next: Share::new(next_w)?,
            taps: out,
            next_w,
            rows,
        })
    }

    /// Dithers `src` (80x160) by the nearest pen in OKLab: sixteen rows at a
    /// time where the processor has AVX2 and FMA ([`avx2`]), eight
    /// elsewhere ([`OklabPens`]); the same pens either way.
    pub(super) fn dither_oklab(&self, src: &image::RgbImage, pens: &[Rgb; 4]) -> Texture {
        #[cfg(target_arch = "x86_64")]
        if let Some(t) = avx2::Sixteen::oklab(pens).and_then(|c| avx2::dither(self, src, &c)) {
            return t;
        }
        self.dither(src, &OklabPens::new(pens))
    }

    /// Dithers `src` (80x160) by the nearest pen in linear light: sixteen
    /// rows at a time where the processor has AVX2 and FMA ([`avx2`]),
    /// eight elsewhere ([`LinearPens`]); the same pens either way.
    pub(super) fn dither_linear(&self, src: &image::RgbImage, pens: &[Rgb; 4]) -> Texture {
        #[cfg(target_arch = "x86_64")]
        if let Some(t) = avx2::Sixteen::linear(pens).and_then(|c| avx2::dither(self, src, &c)) {
            return t;
        }
        self.dither(src, &LinearPens::new(pens))
    }

    /// Dithers `src` (80x160), each pen chosen by `chooser`.
    pub(super) fn dither(&self, src: &image::RgbImage, chooser: &impl Choose) -> Texture {
        let lag = self.lag;
        let steps = steps(lag);
        // Lanes 8 and 9 of a cell are lanes 0 and 1 this many steps on.
        let fold = PERIOD - LANES * lag;
        let Schedule { bits, at } = schedule(lag);
        let masks = masks();
        let (zero, max, bias) = (i16x8::ZERO, i16x8::splat(MAX), i16x8::splat(BIAS));
        let raw = src.as_raw();
        let mut ring = [[0i16; 32]; RING];
        // (Stored by index into a cleared vector: pushing measured 6% more
        // instructions than the clearing costs.)
        let mut chosen: Vec<[i32x4; 2]> = vec![[i32x4::ZERO; 2]; steps];
        // Registers: even lanes' red-green, odd lanes', blue.
        let mut carry = [zero; 3];
        for s in 0..steps {
            let cell = &mut ring[s % RING];
            let x = [get(cell, EVEN), get(cell, ODD), get(cell, BLUE)];
            let source = pixels(raw, &at[s]);
            // Lanes 8 and 9 onto lanes 0 and 1, then the cell is clear for
            // the step RING on.
            let below = [cell[8], cell[9], cell[18], cell[19], cell[28], cell[29]];
            *cell = [0; 32];
            let later = &mut ring[(s + fold) % RING];
            later[0] += below[0];
            later[1] += below[1];
            later[10] += below[2];
            later[11] += below[3];
            later[20] += below[4];
            later[21] += below[5];
            let mut v = [zero; 3];
            for r in 0..3 {
                v[r] = (x[r] + source[r] + carry[r]).max(zero).min(max);
            }
            let [even, odd, blue] = masks[bits[s] as usize];
            let (pens_at, sel) = chooser.nearest(&v);
            chosen[s] = pens_at;
            // The error, biased non-negative for `Share::of`; lanes without
            // a pixel have an error of 0, whose every share is 0.
            let mut u = [u16x8::ZERO; 3];
            for (r, mask) in [even, odd, blue].into_iter().enumerate() {
                u[r] = wide::bytemuck::cast(((v[r] - sel[r]) & mask) + bias);
            }
            for r in 0..3 {
                carry[r] = self.next.of(u[r]);
            }
            for &(step, at, w) in &self.taps {
                let cell = &mut ring[(s + step) % RING];
                for r in 0..3 {
                    add(cell, at[r], w.of(u[r]));
                }
            }
        }
        unskew(LANES, lag, |s, j| chosen[s][j % 2].as_array()[j / 2] as u8)
    }
}

/// Steps for every lane's every row, `lanes` rows side by side at a lag.
fn steps_of(lanes: usize, lag: usize) -> usize {
    (TEXTURE_H / lanes - 1) * PERIOD + lag * (lanes - 1) + TEXTURE_W
}

/// The pixel (its index in the texture) that lane `j` of `lanes` holds at
/// step `s`, at a lag: row `j + lanes·q`, column `x`, if `s − lag·j =
/// q·PERIOD + x`; none in a gap, before its first row or after its last.
fn pixel_at(lanes: usize, lag: usize, s: usize, j: usize) -> Option<usize> {
    let z = s.checked_sub(lag * j)?;
    let (q, x) = (z / PERIOD, z % PERIOD);
    (x < TEXTURE_W && q < TEXTURE_H / lanes).then_some((q * lanes + j) * TEXTURE_W + x)
}

/// The texture from the pens each step chose, `pen(step, lane)`: the
/// inverse of [`pixel_at`], row `j + lanes·q`, column `x` being lane `j`'s
/// at step `q·PERIOD + lag·j + x`. (Always inlined: a closure
/// from [`avx2`]'s code compiled for AVX2 is not inlined into a function
/// compiled without, and a call a pixel cost 12 µs a texture.)
#[inline(always)]
fn unskew(lanes: usize, lag: usize, pen: impl Fn(usize, usize) -> u8) -> Texture {
    let mut out = vec![0u8; TEXTURE_W * TEXTURE_H];
    for (y, row) in out.chunks_exact_mut(TEXTURE_W).enumerate() {
        let (q, j) = (y / lanes, y % lanes);
        let first = q * PERIOD + lag * j;
        for (x, o) in row.iter_mut().enumerate() {
            *o = pen(first + x, j);
        }
    }
    Texture::from_pens(out)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::dither::{Strength, fixed_taps, kernel};

    /// The lag and whether the bands take it, for a kernel's taps.
    fn plan(k: &kernel::Kernel, strength: f64) -> Option<usize> {
        let (next, taps) = fixed_taps(k, Strength::new(strength).unwrap());
        macro_rules! with_taps {
            ($($n:literal)+) => {
                match taps.len() {
                    $($n => Bands::<$n>::new(next, &taps.try_into().unwrap()).map(|b| b.lag),)+
                    _ => None,
                }
            };
        }
        with_taps!(1 2 3 4 5 6 7 8 9 10 11)
    }

    #[test]
    fn every_textbook_kernel_runs_in_bands_with_the_lag_its_taps_need() {
        // Floyd–Steinberg and Sierra lite reach one column back one row
        // down (lag 2); the five-wide kernels two back (lag 3).
        let want = [
            ("floyd-steinberg", 2),
            ("sierra-lite", 2),
            ("stucki", 3),
            ("jarvis-judice-ninke", 3),
            ("burkes", 3),
            ("sierra", 3),
            ("two-row-sierra", 3),
            ("atkinson", 2),
        ];
        for (name, lag) in want {
            let k = kernel::ALL.iter().find(|k| k.name == name).unwrap();
            for strength in [1.0, 0.5, 0.0] {
                assert_eq!(plan(k, strength), Some(lag), "{name} at {strength}");
            }
        }
    }

    #[test]
    fn a_weight_too_big_for_the_high_multiply_is_refused() {
        // 4w must fit 16 bits unsigned: w = 2^14 (a whole error) does not.
        assert!(Share::new(16383).is_some() && Share::new(16384).is_none());
        assert!(Bands::new(16384, &[(1, 0, 0)]).is_none());
        // A tap into a visited pixel (left, same row) cannot be banded.
        assert!(Bands::new(0, &[(0, -1, 100)]).is_none());
    }

    #[test]
    fn fixed_point_linear_light_is_within_two_of_the_exact_curve() {
        let exact = crate::dither::linear_table();
        let mut worst = 0f64;
        for (x, &l) in exact.iter().enumerate() {
            let y = linear_fixed(i16x8::splat(x as i16)).as_array()[0];
            worst = worst.max((y as f64 - l * (1 << 14) as f64).abs());
        }
        assert!(worst < 2.0, "worst error {worst}");
        // The slack the bands use follows from it.
        let e = worst + 0.5;
        let want = (3.0 * (2.0 * (1 << 14) as f64 * e + e * e)).ceil() as i32 + 1;
        let pens = crate::dither::Settings::default().pens;
        assert_eq!(LinearPens::new(&pens).slack, want);
    }

    #[test]
    fn the_inverse_cube_root_is_within_its_bound() {
        // The start's error repeats every three octaves: every 7th
        // mantissa of three of them, then every integer `a` below 2^16
        // and powers of two up to the largest `a`.
        let mut worst = 0f64;
        let mut check = |a: f32| {
            let r = inverse_cbrt4(f32x4::splat(a)).as_array()[0] as f64;
            worst = worst.max((r * (a as f64).cbrt() - 1.0).abs());
        };
        for m in (0..3u32 << 23).step_by(7) {
            check(f32::from_bits((150 << 23) + m));
        }
        for a in 1..1 << 16 {
            check(a as f32);
        }
        for e in 0..30 {
            check((1u32 << e) as f32);
        }
        assert!(worst < INVERSE_CBRT, "worst {worst:e}");
        assert!(worst > INVERSE_CBRT / 2.0, "the bound is close: worst {worst:e}");
        let zero = f32x4::ZERO;
        let r = inverse_cbrt4(zero);
        assert_eq!((zero * r * r).as_array()[0], 0.0, "a = 0 gives x = 0");
    }

    /// The claim the fast OKLab and linear paths rest on: for any working
    /// values, a difference of two f32 `h` is within the lane's bound of
    /// the f64 distances' difference (pens `pens` in the space `to_space`
    /// takes linear light to). `scores` gives eight lanes' `h` and bounds
    /// for their values; they are random, and first every grey (black's
    /// steep cube root among them).
    pub(super) fn assert_within_bounds(
        pens: &[[f64; 3]; 4],
        to_space: impl Fn([f64; 3]) -> [f64; 3],
        mut scores: impl FnMut(&[[i16; 3]; 8]) -> ([[f32; 8]; 4], [f32; 8]),
    ) {
        let exact = crate::dither::linear_table();
        let mut seed = 0x2545_f491_4f6c_dd1d_u64;
        let mut next = move || {
            seed ^= seed << 13;
            seed ^= seed >> 7;
            seed ^= seed << 17;
            (seed % exact.len() as u64) as i16
        };
        let mut worst = 0f64;
        for round in 0..40_000 {
            let c: [[i16; 3]; 8] = std::array::from_fn(|j| {
                let i = round * 8 + j;
                if i < exact.len() {
                    [i as i16; 3]
                } else {
                    [next(), next(), next()]
                }
            });
            let (h, bound) = scores(&c);
            for (j, c) in c.iter().enumerate() {
                let at = to_space(c.map(|x| exact[x as usize]));
                let d = pens.map(|p| (0..3).map(|k| (at[k] - p[k]).powi(2)).sum::<f64>());
                let b = bound[j] as f64;
                for p in 0..4 {
                    for q in 0..4 {
                        let err = ((h[p][j] - h[q][j]) as f64 - (d[p] - d[q])).abs();
                        assert!(err <= b, "{c:?}: pens {p}, {q}: {err:e} > {b:e}");
                        worst = worst.max(err / b);
                    }
                }
            }
        }
        // The bound is not idle: some error comes within a tenth of it.
        assert!(worst > 0.1, "worst error {worst} of the bound");
    }

    /// Two pen sets for the bound tests: the default and four near greys.
    pub(super) const BOUND_PENS: [[Rgb; 4]; 2] = [
        [[0, 0, 0], [129, 51, 56], [46, 44, 155], [178, 178, 178]],
        [[0, 0, 0], [10, 10, 10], [20, 20, 20], [30, 30, 30]],
    ];

    #[test]
    fn every_oklab_comparison_is_within_its_lanes_bound() {
        assert_eq!(BOUND_PENS[0], crate::dither::Settings::default().pens);
        for pens in BOUND_PENS {
            let o = OklabPens::new(&pens);
            assert_within_bounds(&o.pens_exact, crate::colour::linear_to_oklab, |c| {
                // The registers' layout: red-green pairs of the even lanes,
                // of the odd lanes, then blue; lane 2i + half is lane i of
                // a half's scores.
                let pair = |half: usize| i16x8::new(std::array::from_fn(|s| c[2 * (s / 2) + half][s % 2]));
                let lin = [pair(0), pair(1), i16x8::new(c.map(|c| c[2]))].map(linear_fixed);
                let (mut h, mut bound) = ([[0f32; 8]; 4], [0f32; 8]);
                for half in 0..2 {
                    let (hh, b) = o.scores(&lin, half);
                    for i in 0..LANES / 2 {
                        for k in 0..4 {
                            h[k][2 * i + half] = hh[k].as_array()[i];
                        }
                        bound[2 * i + half] = b.as_array()[i];
                    }
                }
                (h, bound)
            });
        }
    }

    #[test]
    fn the_high_multiply_is_the_rounded_share() {
        for w in [0, 1, 1024, 3072, 5120, 7168, 8192, 12345, 16383] {
            let s = Share::new(w).unwrap();
            for e in (-255 * ONE..=255 * ONE)
                .step_by(7)
                .chain([-255 * ONE, 255 * ONE, -1, 0, 1])
            {
                let u = u16x8::splat((e + BIAS as i32) as u16);
                let want = (e * w + HALF_WEIGHT) >> WEIGHT_BITS;
                assert_eq!(s.of(u).as_array()[0] as i32, want, "e {e} w {w}");
            }
        }
    }
}
