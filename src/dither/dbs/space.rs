//! The working spaces the search measures squared error in: YCbCr, and
//! CIELAB linearised at the picture's mean colour; and the choice between
//! the two results by the report's blurred CIEDE2000.

use crate::c64::bitmap::Texture;
use crate::c64::palette::Rgb;
use crate::metrics::{self, Grid};
use palette::color_difference::Ciede2000;

pub(super) use crate::colour::{YCBCR, apply};

/// The Jacobian of sRGB (0..255) → CIELAB at `c`, by central differences of
/// one level: distances after it are CIELAB distances near `c`.
pub(super) fn lab_jacobian(c: [f64; 3]) -> [[f64; 3]; 3] {
    let f = |c: [f64; 3]| {
        let l = metrics::lab(c);
        [l.l, l.a, l.b]
    };
    let mut j = [[0.0; 3]; 3];
    for k in 0..3 {
        let (mut a, mut b) = (c, c);
        a[k] += 1.0;
        b[k] -= 1.0;
        let (fa, fb) = (f(a), f(b));
        for r in 0..3 {
            j[r][k] = (fa[r] - fb[r]) / 2.0;
        }
    }
    j
}

/// The mean colour of a picture (as a grid, in whatever space it is).
pub(super) fn mean_colour(source: &Grid) -> [f64; 3] {
    let mut mean = [0.0; 3];
    for p in source {
        for k in 0..3 {
            mean[k] += p[k] / source.len() as f64;
        }
    }
    mean
}

/// Texture `a` is closer to `source` (sRGB 0..255, as a grid) than texture `b` as the report scores
/// (blurred CIEDE2000), on every other pixel of every other row of the
/// blurred pictures: the blur makes that a close estimate at a quarter of
/// the cost. A tie goes to `b`.
pub(super) fn prefers(source: &Grid, pens: &[Rgb; 4], a: &Texture, b: &Texture) -> bool {
    let sample =
        |g: &Grid| -> Vec<[f64; 3]> { metrics::every_other(&metrics::blur(g, metrics::EYE_SIGMA)).collect() };
    let reference: Vec<_> = sample(source).into_iter().map(metrics::lab).collect();
    let score = |t: &Texture| -> f64 {
        sample(&metrics::grid_of_texture(t, pens))
            .into_iter()
            .zip(&reference)
            .map(|(c, r)| metrics::lab(c).difference(*r))
            .sum()
    };
    score(a) < score(b)
}
