//! Error diffusion eight rows at a time: the default `srgb` distance in
//! raster order, the same integers as [`super::diffuse`].
//!
//! Error diffusion looks serial, but a pixel waits only for its left
//! neighbour and for the pixels of the rows above that diffuse into it. Row
//! `y + 1` can therefore run `LAG` columns behind row `y` (a wavefront): with
//! Floyd–Steinberg's taps, pixel `(x, y + 1)` needs `(x + 1, y)`, so a lag of
//! 2 is enough. Eight rows (a band) run side by side, one per SIMD lane, and
//! one step of the loop chooses eight pixels with the instructions of one.
//!
//! The working image is stored skewed, `cell[x + LAG·lane][channel][lane]`,
//! so that a step reads its eight cells as one vector, and a tap `(dy, dx)`
//! lands for every lane at the same step `s + dx + LAG·dy` and lane
//! `lane + dy`: one vector add, shifted `dy` lanes. Lanes 8 and 9 collect
//! what the band diffuses into the two rows below it, which become lanes 0
//! and 1 of the next band. A lane before its row starts or after it ends
//! has its error masked to zero, so it diffuses nothing.
//!
//! Why it is the same bytes: every share is computed by the same formula
//! from the same error, a pixel is read only after every share into it has
//! been added (the lag guarantees it), and integer addition does not care
//! about order.
//!
//! The arithmetic is 16-bit wherever it can be, to fill eight lanes of a
//! 128-bit register on baseline x86-64 (SSE2):
//! * working values: 0..=255·64 after the clamp, and before it a source
//!   value plus shares whose weights sum to at most one, checked per kernel
//!   in [`Bands::new`] to stay inside `i16`;
//! * the nearest pen by the squared distance's linear part: with pens `P`
//!   in 8-bit levels and `v` in 1/64 units, `|v − 64P|² = |v|² + 128·h`,
//!   `h = 32·|P|² − P·v`, so the smallest `h` is the nearest pen with the
//!   same ties; `4h + pen` keeps the pen in the two low bits, and three
//!   `min`s choose it, ties to the lower pen as [`super::nearest_srgb`];
//! * a share `(e·w + 2^13) >> 14` as an unsigned high multiply: with
//!   `u = e + 2^14` (never negative) it equals
//!   `((u·4w + 2^15) >> 16) − w`, which is `pmulhuw` plus the rounding bit
//!   from `pmullw`.

use super::{HALF_WEIGHT, ONE, WEIGHT_BITS};
use crate::c64::bitmap::Texture;
use crate::c64::palette::Rgb;
use crate::c64::{TEXTURE_H, TEXTURE_W};
use wide::{i16x8, i32x4, u16x8};

/// Rows in a band: one per lane of eight 16-bit lanes.
const LANES: usize = 8;
const _: () = assert!(TEXTURE_H % LANES == 0, "whole bands");
/// Lanes of a stored cell: the band's rows and the two below it (the
/// kernels reach two rows down).
const WIDE: usize = LANES + 2;
/// The largest working value, 255 in 1/64 units.
const MAX: i16 = (255 * ONE) as i16;
/// The bias that makes every error non-negative for the high multiply.
const BIAS: i16 = 1 << 14;

/// One plane of a stored step: a pair of 16-bit values for each of the ten
/// lanes. Plane 0 holds red and green, plane 1 blue and a zero, so that one
/// `dot` (`pmaddwd`) takes a lane's red and green and another its blue.
type Plane = [i16; 2 * WIDE];
/// One stored step, both planes.
type Cell = [Plane; 2];

/// Four lanes of a plane, starting at `lane`: one 128-bit register.
#[inline(always)]
fn get(p: &Plane, lane: usize) -> i16x8 {
    i16x8::new(p[2 * lane..][..8].try_into().expect("eight values"))
}

/// Adds `v` to four lanes of a plane, starting at `lane`.
#[inline(always)]
fn add(p: &mut Plane, lane: usize, v: i16x8) {
    let d: &mut [i16; 8] = (&mut p[2 * lane..][..8]).try_into().expect("eight values");
    *d = (i16x8::new(*d) + v).to_array();
}

/// A kernel ready for the band loop.
pub(super) struct Bands<const N: usize> {
    /// How many columns each row runs behind the row above.
    lag: usize,
    /// The farthest step a share lands ahead of the pixel that sends it.
    reach: usize,
    /// The next pixel's weight (it travels in a register).
    next: Share,
    /// The other taps: the step offset `dx + lag·dy`, the lane offset `dy`,
    /// and the weight.
    taps: [(usize, usize, Share); N],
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
            if dy > WIDE - LANES {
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
        let mut out = [(0, 0, Share::new(0)?); N];
        let mut reach_steps = 1;
        for (o, &(dy, dx, w)) in out.iter_mut().zip(taps) {
            let step = dx + (lag * dy) as isize;
            *o = (usize::try_from(step).ok()?, dy, Share::new(w)?);
            reach_steps = reach_steps.max(o.0);
        }
        Some(Bands {
            lag,
            reach: reach_steps,
            next: Share::new(next_w)?,
            taps: out,
        })
    }

    /// Dithers `src` (80x160) with the squared sRGB distance.
    pub(super) fn dither(&self, src: &image::RgbImage, pens: &[Rgb; 4]) -> Texture {
        let lag = self.lag;
        let steps = TEXTURE_W + lag * (LANES - 1);
        // Every step a share can land on, and lane 9's last column.
        let len = (steps + self.reach).max(TEXTURE_W + lag * (WIDE - 1));
        // `4h + pen` = `128·|P|² + pen − 4·P·v`, the dot products in 16-bit
        // pairs (4·255 at most).
        let base: [i32x4; 4] = std::array::from_fn(|k| {
            i32x4::splat(128 * pens[k].iter().map(|&c| c as i32 * c as i32).sum::<i32>() + k as i32)
        });
        let pair = |a: i32, b: i32| {
            i16x8::new([
                a as i16, b as i16, a as i16, b as i16, a as i16, b as i16, a as i16, b as i16,
            ])
        };
        let scale: [[i16x8; 4]; 2] = [
            std::array::from_fn(|k| pair(4 * pens[k][0] as i32, 4 * pens[k][1] as i32)),
            std::array::from_fn(|k| pair(4 * pens[k][2] as i32, 0)),
        ];
        // Each pen's colour as a plane's pair, seen as one 32-bit lane.
        let colour: [[i32x4; 4]; 2] = [
            std::array::from_fn(|k| {
                wide::bytemuck::cast(pair(pens[k][0] as i32 * ONE, pens[k][1] as i32 * ONE))
            }),
            std::array::from_fn(|k| wide::bytemuck::cast(pair(pens[k][2] as i32 * ONE, 0))),
        ];
        // Lane j holds a pixel of its row for steps lag·j .. lag·j + 79.
        let masks: Vec<[i16x8; 2]> = (0..steps)
            .map(|s| {
                std::array::from_fn(|half| {
                    let on = |j: usize| -i16::from((lag * j..lag * j + TEXTURE_W).contains(&s));
                    let j = 4 * half;
                    pair(0, 0)
                        | i16x8::new([
                            on(j),
                            on(j),
                            on(j + 1),
                            on(j + 1),
                            on(j + 2),
                            on(j + 2),
                            on(j + 3),
                            on(j + 3),
                        ])
                })
            })
            .collect();
        let (zero, max, bias) = (i16x8::ZERO, i16x8::splat(MAX), i16x8::splat(BIAS));
        let (one, two) = (i32x4::splat(1), i32x4::splat(2));
        let raw = src.as_raw();
        let mut cells: Vec<Cell> = vec![[[0; 2 * WIDE]; 2]; len];
        let mut chosen: Vec<[i32x4; 2]> = vec![[i32x4::ZERO; 2]; steps];
        // Shares the last band left in the two rows below it.
        let mut below = [[[0i16; 3]; TEXTURE_W]; 2];
        let mut out = vec![0u8; TEXTURE_W * TEXTURE_H];
        for top in (0..TEXTURE_H).step_by(LANES) {
            cells.fill([[0; 2 * WIDE]; 2]);
            let unit = ONE as i16;
            for j in 0..LANES {
                let row = &raw[(top + j) * TEXTURE_W * 3..][..TEXTURE_W * 3];
                for (cell, p) in cells[lag * j..][..TEXTURE_W].iter_mut().zip(row.chunks_exact(3)) {
                    cell[0][2 * j] = p[0] as i16 * unit;
                    cell[0][2 * j + 1] = p[1] as i16 * unit;
                    cell[1][2 * j] = p[2] as i16 * unit;
                }
            }
            for (j, b) in below.iter().enumerate() {
                for (cell, b) in cells[lag * j..][..TEXTURE_W].iter_mut().zip(b) {
                    cell[0][2 * j] += b[0];
                    cell[0][2 * j + 1] += b[1];
                    cell[1][2 * j] += b[2];
                }
            }
            // Registers: plane 0 lanes 0-3, 4-7, then plane 1's.
            let mut carry = [zero; 4];
            for s in 0..steps {
                let cell = &cells[s];
                let mut v = [zero; 4];
                for r in 0..4 {
                    v[r] = (get(&cell[r / 2], 4 * (r % 2)) + carry[r]).max(zero).min(max);
                }
                let mut u = [u16x8::ZERO; 4];
                for half in 0..2 {
                    let mut h = [i32x4::ZERO; 4];
                    for k in 0..4 {
                        h[k] = base[k] - (v[half].dot(scale[0][k]) + v[2 + half].dot(scale[1][k]));
                    }
                    // The tournament of `nearest_srgb`: strict comparisons,
                    // ties to the lower pen.
                    let m01 = h[1].simd_lt(h[0]);
                    let m23 = h[3].simd_lt(h[2]);
                    let last = m23.select(h[3], h[2]).simd_lt(m01.select(h[1], h[0]));
                    chosen[s][half] = last.select(two + (m23 & one), m01 & one);
                    for (p, c) in colour.iter().enumerate() {
                        let sel = last.select(m23.select(c[3], c[2]), m01.select(c[1], c[0]));
                        let r = 2 * p + half;
                        // The error, biased non-negative for `Share::of`;
                        // masked lanes have an error of 0, whose every
                        // share is 0.
                        let e = (v[r] - wide::bytemuck::cast::<i32x4, i16x8>(sel)) & masks[s][half];
                        u[r] = wide::bytemuck::cast(e + bias);
                    }
                }
                for r in 0..4 {
                    carry[r] = self.next.of(u[r]);
                }
                for &(step, dy, w) in &self.taps {
                    // At most two rows down (`new` refuses more): tells
                    // the compiler the lanes stay inside the plane.
                    let dy = dy.min(2);
                    let cell = &mut cells[s + step];
                    for r in 0..4 {
                        add(&mut cell[r / 2], 4 * (r % 2) + dy, w.of(u[r]));
                    }
                }
            }
            for (j, row) in out[top * TEXTURE_W..]
                .chunks_exact_mut(TEXTURE_W)
                .take(LANES)
                .enumerate()
            {
                for (x, o) in row.iter_mut().enumerate() {
                    *o = chosen[x + lag * j][j / 4].as_array()[j % 4] as u8;
                }
            }
            for (j, b) in below.iter_mut().enumerate() {
                let lane = LANES + j;
                for (x, b) in b.iter_mut().enumerate() {
                    let cell = &cells[x + lag * lane];
                    *b = [cell[0][2 * lane], cell[0][2 * lane + 1], cell[1][2 * lane]];
                }
            }
        }
        Texture::from_pens(out)
    }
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
