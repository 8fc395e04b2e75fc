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
mod cells;
mod linear;
mod nearest;
mod oklab;
mod srgb;
#[cfg(test)]
mod testing;
mod wavefront;

use cells::*;
pub(super) use linear::LinearPens;
use linear::*;
pub(super) use nearest::nearest;
pub(super) use oklab::OklabPens;
// The AVX2 path's OKLab pieces (unused where there is no AVX2 path).
#[cfg_attr(not(target_arch = "x86_64"), allow(unused_imports))]
use oklab::*;
use srgb::*;
pub(super) use srgb::{Choose, Pens};
use wavefront::*;

/// Rows side by side: one per lane of eight 16-bit lanes.
const LANES: usize = 8;
const _: () = assert!(TEXTURE_H.is_multiple_of(LANES), "every lane has as many rows");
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
            // A layout bug fails here, loudly, not as shares in the wrong
            // lanes (`get` and `add` clamp their index for speed).
            assert!(
                at.iter().all(|&a| a <= LAST_AT),
                "tap ({dy}, {dx}) lands outside a cell: {at:?}"
            );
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

#[cfg(test)]
mod tests {
    use super::testing::{BOUND_PENS, assert_within_bounds};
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
