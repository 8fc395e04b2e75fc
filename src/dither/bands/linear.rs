//! The `linear` pen chooser for eight lanes: linear light in 16-bit fixed
//! point, certified by its measured error, near ties decided in f64.

use super::*;

/// The nearest pen by squared distance in linear light, decided as
/// `distance::nearest` decides it on the f64 linear values of the working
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
pub(in crate::dither) struct LinearPens {
    /// Linear light of every working value in f64 (for the lanes decided
    /// exactly).
    pub(super) exact: &'static [f64],
    /// How far a fixed-point distance can be from the exact one, scaled by
    /// 2^28.
    pub(super) slack: i32,
    /// The pens in linear light: as pairs for the red-green registers,
    /// blue for every lane; and in f64.
    pub(super) pen_rg: [i16x8; 4],
    pub(super) pen_b: [i16x8; 4],
    pub(super) pen_exact: [[f64; 3]; 4],
    pub(super) colour_rg: [i32x4; 4],
    pub(super) colour_b: [[i32x4; 4]; 2],
}

/// Linear light (IEC 61966-2-1) of working values `x` (0..=255·64), times
/// 2^14, in 16-bit fixed point with no table: the curve's straight foot
/// below 0.04045 as one high multiply, and above it a degree-5 polynomial
/// in `(x − 8704) / 2^14` with `pmulhw` (fitted by least squares over
/// every working value; the error is measured over all of them in
/// [`LinearPens::new`], and a test holds it under 2).
#[inline(always)]
pub(super) fn linear_fixed(x: i16x8) -> i16x8 {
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
pub(super) fn linear_fixed_error() -> f64 {
    static WORST: std::sync::OnceLock<f64> = std::sync::OnceLock::new();
    *WORST.get_or_init(|| {
        let exact = crate::dither::linear_table();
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
    pub(in crate::dither) fn new(pens: &[Rgb; 4]) -> LinearPens {
        let exact = crate::dither::linear_table();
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
            crate::dither::distance::nearest(rgb.map(|c| self.exact[c as usize]), &self.pen_exact) as i32
        });
        (pens, colours_of(&pens, &self.colour_rg, &self.colour_b))
    }
}
