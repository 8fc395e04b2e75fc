//! Colour distances for choosing the nearest of the four pens.
//!
//! * `srgb` — squared distance of the 8-bit sRGB values, the seed's rule
//!   (`d0 = (r-R)^2 + (g-G)^2 + (b-B)^2` in `dither_test.m`). The default:
//!   bit-exact with the seed's choices, the fastest, and with four widely
//!   spaced pens it rarely picks differently from the perceptual spaces
//!   (`crazy-tools report` measures how often and at what cost).
//! * `linear` — squared distance in linear light (IEC 61966-2-1 transfer
//!   curve), closer to how much light the eye gets from a dithered area.
//! * `oklab` — squared distance in Björn Ottosson's OKLab (2020), a perceptual
//!   space with a cheap transform.
//!
//! The error that is diffused is always the sRGB difference, whatever space
//! chooses the pen, so the space changes only which pen wins.

crate::named::named_enum! {
    /// How the nearest pen is chosen.
    #[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
    pub enum Distance {
        #[default]
        Srgb => "srgb", "Squared 8-bit sRGB difference (the seed's)";
        Linear => "linear", "Squared difference in linear light";
        Oklab => "oklab", "Squared difference in OKLab";
    }
}

/// sRGB 0..255 to linear 0..1 (IEC 61966-2-1).
pub fn srgb_to_linear(v: f64) -> f64 {
    let c = (v / 255.0).clamp(0.0, 1.0);
    if c <= 0.04045 {
        c / 12.92
    } else {
        ((c + 0.055) / 1.055).powf(2.4)
    }
}

/// OKLab's first matrix (Ottosson 2020): linear sRGB to LMS cone
/// responses. Every entry is positive, so LMS grows with each channel.
pub const LMS: [[f64; 3]; 3] = [
    [0.412_221_470_8, 0.536_332_536_3, 0.051_445_992_9],
    [0.211_903_498_2, 0.680_699_545_1, 0.107_396_956_6],
    [0.088_302_461_9, 0.281_718_837_6, 0.629_978_700_5],
];

/// OKLab's second matrix: the cube roots of LMS to L, a, b.
pub const LAB: [[f64; 3]; 3] = [
    [0.210_454_255_3, 0.793_617_785_0, -0.004_072_046_8],
    [1.977_998_495_1, -2.428_592_205_0, 0.450_593_709_9],
    [0.025_904_037_1, 0.782_771_766_2, -0.808_675_766_0],
];

/// One row of a matrix times a vector, left to right.
#[inline(always)]
fn row(m: &[f64; 3], [a, b, c]: [f64; 3]) -> f64 {
    m[0] * a + m[1] * b + m[2] * c
}

/// Linear-light RGB (0..1) to OKLab (Ottosson 2020).
pub fn linear_to_oklab(linear: [f64; 3]) -> [f64; 3] {
    let lms = LMS.map(|m| row(&m, linear).cbrt());
    LAB.map(|m| row(&m, lms))
}

/// sRGB 0..255 to OKLab.
pub fn srgb_to_oklab(c: [f64; 3]) -> [f64; 3] {
    linear_to_oklab(c.map(srgb_to_linear))
}

impl Distance {
    /// `c` (sRGB 0..255) in this distance's space.
    #[inline]
    pub fn to_space(self, c: [f64; 3]) -> [f64; 3] {
        match self {
            Distance::Srgb => c,
            Distance::Linear => c.map(srgb_to_linear),
            Distance::Oklab => srgb_to_oklab(c),
        }
    }
}

/// A cube root within [`CBRT_CLOSE`] of `f64::cbrt`, relatively, for
/// `x ≥ 0`, with no library call: a start from the exponent bits (within
/// 4%) and two Halley steps, each cubing the relative error.
#[inline]
pub fn cbrt_close(x: f64) -> f64 {
    if x == 0.0 {
        return 0.0;
    }
    // A third of the bits, plus the bias's two thirds: 2^(e/3) roughly.
    let mut y = f64::from_bits(x.to_bits() / 3 + 0x2a9f_7893_782d_a1ce);
    for _ in 0..2 {
        let y3 = y * y * y;
        y *= (y3 + 2.0 * x) / (2.0 * y3 + x);
    }
    y
}

/// How far [`cbrt_close`] may be from the correctly rounded cube root,
/// relatively: measured at 6.3·10^-15 on a million values over the whole
/// range (a test holds it under 10^-14); this is over a thousand times
/// that.
pub const CBRT_CLOSE: f64 = 1e-11;

/// [`nearest`] in OKLab for linear light `linear`, choosing as
/// `nearest(linear_to_oklab(linear), pens)` does, faster: the OKLab value
/// is first taken with [`cbrt_close`]; it is within `e` of the exact one
/// in every component (the cube roots are at most about 1, and the second
/// matrix's rows sum to at most 4.9 in absolute value), so each distance is
/// within `e·Σ(2|c − p| + e)` of its f64 value. Where the nearest two are
/// closer than their bounds together, the exact path decides.
#[inline]
pub fn nearest_oklab(linear: [f64; 3], pens: &[[f64; 3]; 4]) -> usize {
    let lms = [
        cbrt_close(row(&LMS[0], linear)),
        cbrt_close(row(&LMS[1], linear)),
        cbrt_close(row(&LMS[2], linear)),
    ];
    let c = [row(&LAB[0], lms), row(&LAB[1], lms), row(&LAB[2], lms)];
    // Each component within e of the exact one (and 10^-15 more for the
    // rounding of either computation).
    let e = 4.9 * CBRT_CLOSE * 1.1 + 1e-15;
    let mut d = [0.0; 4];
    let mut bound = [0.0; 4];
    for k in 0..4 {
        let q = [c[0] - pens[k][0], c[1] - pens[k][1], c[2] - pens[k][2]];
        d[k] = q[0] * q[0] + q[1] * q[1] + q[2] * q[2];
        bound[k] = e * (2.0 * (q[0].abs() + q[1].abs() + q[2].abs()) + 3.0 * e) + 1e-15;
    }
    let best = closest(d);
    let sure = (0..4).all(|k| k == best || d[k] - d[best] > bound[k] + bound[best]);
    if sure {
        best
    } else {
        nearest(linear_to_oklab(linear), pens)
    }
}

/// Index of the nearest of `pens` (already in the space) to `c` (in the same
/// space); a tie goes to the lowest index, as the seed's `d0 < mindist`.
#[inline]
pub fn nearest(c: [f64; 3], pens: &[[f64; 3]; 4]) -> usize {
    closest(pens.map(|p| {
        (c[0] - p[0]) * (c[0] - p[0]) + (c[1] - p[1]) * (c[1] - p[1]) + (c[2] - p[2]) * (c[2] - p[2])
    }))
}

/// The pen with the smallest of four distances; a tie goes to the lowest
/// index. The one pen choice of every algorithm (the fixed-point loop
/// computes its distances in integers and comes here too).
#[inline]
pub fn closest<T: PartialOrd + Copy>(d: [T; 4]) -> usize {
    // A tournament of strict comparisons, written so it compiles to selects
    // rather than branches (the winner is data-dependent noise when
    // dithering, so branches mispredict); ties keep the lower index.
    let (a, da) = if d[1] < d[0] { (1, d[1]) } else { (0, d[0]) };
    let (b, db) = if d[3] < d[2] { (3, d[3]) } else { (2, d[2]) };
    if db < da { b } else { a }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn oklab_of_white_and_black() {
        let w = srgb_to_oklab([255.0; 3]);
        assert!(
            (w[0] - 1.0).abs() < 1e-4 && w[1].abs() < 1e-4 && w[2].abs() < 1e-4,
            "{w:?}"
        );
        assert_eq!(srgb_to_oklab([0.0; 3]), [0.0; 3]);
    }

    #[test]
    fn the_close_cube_root_is_within_its_bound() {
        let mut seed = 0x9e37_79b9_7f4a_7c15_u64;
        let mut worst = 0f64;
        for i in 0..1_000_000 {
            seed ^= seed << 13;
            seed ^= seed >> 7;
            seed ^= seed << 17;
            // Every exponent from 2^-60 to 2^4, and uniform in 0..1.
            let x = if i % 2 == 0 {
                (seed >> 11) as f64 / (1u64 << 53) as f64
            } else {
                f64::from_bits((seed >> 12) | ((1023 - 60 + (seed % 64)) << 52))
            };
            let exact = x.cbrt();
            if exact > 0.0 {
                worst = worst.max(((cbrt_close(x) - exact) / exact).abs());
            }
        }
        assert!(worst < 1e-14, "worst relative error {worst:e}");
        assert_eq!(cbrt_close(0.0), 0.0);
        assert!(worst * 1000.0 <= CBRT_CLOSE);
    }

    #[test]
    fn ties_go_to_the_lowest_index() {
        let pens = [[0.0; 3], [10.0, 0.0, 0.0], [10.0, 0.0, 0.0], [20.0, 0.0, 0.0]];
        assert_eq!(nearest([5.0, 0.0, 0.0], &pens), 0);
        assert_eq!(nearest([10.0, 0.0, 0.0], &pens), 1);
        assert_eq!(nearest([15.0, 0.0, 0.0], &pens), 1);
    }
}
