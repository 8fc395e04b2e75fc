//! The `oklab` pen chooser for eight lanes: linear in the cube roots of
//! LMS, the cube roots in f32 with a per-lane error bound, near ties
//! decided in f64.

use super::*;

/// The nearest pen in OKLab, deciding as `distance::nearest(linear_to_oklab(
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
/// Everywhere else `distance::nearest_oklab` decides, as the ring loop does:
/// in 265 of the smiley's 1,640 steps (callgrind, at commit cd7da4c; a
/// temporary counter gave 2.4% of its pixels and 0.4% of the demo
/// textures'). The bound is widest near black,
/// where linear light's 16-bit error of about 10^-4 becomes up to `∛δa` ≈
/// 0.05 in a cube root; a dark lane is still sure unless two pens are
/// about equally near it.
pub(in crate::dither) struct OklabPens {
    /// Linear light of every working value in f64 (for the lanes decided
    /// exactly).
    pub(super) exact: &'static [f64],
    pub(super) pens_exact: [[f64; 3]; 4],
    /// The first matrix's rows in 2^-15 units: red-green pairs, and blue
    /// in the even or the odd slot (as [`Pens`]' `scale_b`).
    pub(super) lms_rg: [i16x8; 3],
    pub(super) lms_b: [[i16x8; 3]; 2],
    /// Each pen's `|P|²` and `x` weights `2·(LABᵀ·P)·2^(−29/3)`, less
    /// pen 0's (for pens 1, 2, 3).
    pub(super) base: [f32x4; 3],
    pub(super) slope: [[f32x4; 3]; 3],
    /// The error bound's parts: `wᵢ`; `0.365·δa`; `8·δa`; `∛δa`; and the
    /// part that does not depend on the lane (the cube root's own error
    /// and the rounding).
    pub(super) weight: [f32x4; 3],
    pub(super) steep: f32x4,
    pub(super) flat_from: f32x4,
    pub(super) near_black: f32x4,
    pub(super) fixed: f32x4,
    pub(super) colour_rg: [i32x4; 4],
    pub(super) colour_b: [[i32x4; 4]; 2],
}

/// How far [`inverse_cbrt4`] may be from the exact `a^(−1/3)`,
/// relatively: the start is within 3.4%, and a Newton step takes an error
/// `ε` to `2ε² + ε³`, 2.39·10^-3 then 1.14·10^-5; this allows for the f32
/// rounding too (a test measures it).
pub(super) const INVERSE_CBRT: f64 = 1.2e-5;

/// `a^(−1/3)` for `a ≥ 0` in f32 with no division, within
/// [`INVERSE_CBRT`] relatively (for `a = 0`, a large finite value: `a·r²`
/// is then 0): a start from the exponent bits, `K − bits/3`, and two
/// Newton steps `r ← r·(4 − a·r³)/3`.
#[inline(always)]
pub(super) fn inverse_cbrt4(a: f32x4) -> f32x4 {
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
pub(super) struct PenWeights {
    pub(super) base: [f64; 3],
    pub(super) slope: [[f64; 3]; 3],
    pub(super) weight: [f64; 3],
}

impl PenWeights {
    /// For pens `pens` in a space whose points are `m·x` (OKLab: `LAB` of
    /// the cube roots; linear light: the identity).
    pub(super) fn of(pens: &[[f64; 3]; 4], m: &[[f64; 3]; 3], scale: f64) -> PenWeights {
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
    pub(super) fn rounding(&self, x_max: f64) -> f64 {
        let mag = (0..3)
            .map(|k| self.base[k].abs() + (0..3).map(|i| self.slope[k][i].abs() * x_max).sum::<f64>())
            .fold(0f64, f64::max);
        16.0 * 2f64.powi(-24) * mag + 1e-12
    }
}

impl OklabPens {
    pub(in crate::dither) fn new(pens: &[Rgb; 4]) -> OklabPens {
        let exact = crate::dither::linear_table();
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
    pub(super) fn scores(&self, lin: &[i16x8; 3], half: usize) -> ([f32x4; 4], f32x4) {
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
                crate::dither::distance::nearest_oklab(rgb.map(|x| self.exact[x as usize]), &self.pens_exact)
                    as i32
            });
            colour = colours_of(&pens, &self.colour_rg, &self.colour_b);
        }
        (pens, colour)
    }
}
