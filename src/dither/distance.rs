//! Colour distances for choosing the nearest of the four pens (the
//! conversions they use are [`crate::colour`]'s).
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

use crate::colour::{CBRT_CLOSE, LAB, LMS, cbrt_close, linear_to_oklab, row, srgb_to_linear, srgb_to_oklab};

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
    fn ties_go_to_the_lowest_index() {
        let pens = [[0.0; 3], [10.0, 0.0, 0.0], [10.0, 0.0, 0.0], [20.0, 0.0, 0.0]];
        assert_eq!(nearest([5.0, 0.0, 0.0], &pens), 0);
        assert_eq!(nearest([10.0, 0.0, 0.0], &pens), 1);
        assert_eq!(nearest([15.0, 0.0, 0.0], &pens), 1);
    }
}
