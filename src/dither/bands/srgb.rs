//! The `srgb` pen chooser for eight lanes: the squared distance's linear
//! part by `pmaddwd`, and the tournament the other choosers share.

use super::*;

/// The nearest of four pens by squared sRGB distance, for eight lanes at
/// once (see the module docs for the arithmetic).
pub(in crate::dither) struct Pens {
    /// `32·|P|²` of each pen.
    pub(super) base: [i32x4; 4],
    /// Each pen's red and green as pairs, for `dot` with a red-green
    /// register.
    pub(super) scale_rg: [i16x8; 4],
    /// Each pen's blue in the even or the odd 16-bit slots, for `dot` with
    /// the blue register: it picks the even or the odd lanes.
    pub(super) scale_b: [[i16x8; 4]; 2],
    /// Each pen's colour in 1/64 units as pairs, seen as 32-bit lanes:
    /// red-green, and blue in the even or the odd slot.
    pub(super) colour_rg: [i32x4; 4],
    pub(super) colour_b: [[i32x4; 4]; 2],
}

impl Pens {
    pub(in crate::dither) fn new(pens: &[Rgb; 4]) -> Pens {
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
pub(in crate::dither) trait Choose {
    fn nearest(&self, v: &[i16x8; 3]) -> ([i32x4; 2], [i16x8; 3]);
}

/// Which pen won each of four lanes' tournament: pen 1 over pen 0, pen 3
/// over pen 2, and the second pair's winner over the first's (masks).
pub(super) struct Winners {
    pub(super) m01: i32x4,
    pub(super) m23: i32x4,
    pub(super) last: i32x4,
}

impl Winners {
    /// The winners' indices.
    #[inline(always)]
    pub(super) fn pens(&self) -> i32x4 {
        let (one, two) = (i32x4::splat(1), i32x4::splat(2));
        self.last.select(two + (self.m23 & one), self.m01 & one)
    }

    /// The winners' entries of a per-pen table.
    #[inline(always)]
    pub(super) fn pick(&self, c: &[i32x4; 4]) -> i16x8 {
        let t = self;
        wide::bytemuck::cast(t.last.select(t.m23.select(c[3], c[2]), t.m01.select(c[1], c[0])))
    }
}

/// The tournament of `nearest_srgb` over four lanes' four distances:
/// strict comparisons, ties to the lower pen.
pub(super) struct Tournament {
    pub(super) won: Winners,
    /// The pairs' winners' distances.
    pub(super) w01: i32x4,
    pub(super) w23: i32x4,
}

impl Tournament {
    #[inline(always)]
    pub(super) fn of(d: &[i32x4; 4]) -> Tournament {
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
pub(super) fn decide_unsure(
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
pub(super) fn colours_of(
    pens: &[i32x4; 2],
    colour_rg: &[i32x4; 4],
    colour_b: &[[i32x4; 4]; 2],
) -> [i16x8; 3] {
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
