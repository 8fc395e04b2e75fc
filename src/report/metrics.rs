//! Image metrics for the dithering report: PSNR, a Gaussian blur that
//! stands in for the eye, OKLab colour difference, and shimmer.
//!
//! Images are 80x160 texture grids of linear-in-nothing 8-bit sRGB held as
//! `f64` triples, row-major. A texel is a multicolor pixel: twice as wide as
//! a row is tall, so "σ = 1 multicolor pixel" is σ = 1 texel across and
//! σ = 2 rows down (the same length on screen).

use crate::blaster::{HeightTables, line_rows, table_height};
use crate::c64::{TEXTURE_H, TEXTURE_W, VIEW_H};
use crate::dither::colour::srgb_to_oklab;

/// An 80x160 picture of sRGB triples (0..255), row-major.
pub type Grid = Vec<[f64; 3]>;

/// Sum of squared channel differences of two pictures of the same size.
pub fn squared_error(a: &Grid, b: &Grid) -> f64 {
    assert_eq!(a.len(), b.len());
    a.iter()
        .zip(b)
        .map(|(p, q)| (0..3).map(|k| (p[k] - q[k]).powi(2)).sum::<f64>())
        .sum()
}

/// PSNR in dB (peak 255) of a squared error summed over `samples` channel
/// values; infinite for no error. Pooling the error of several pictures
/// before this step keeps one perfect picture from making the mean infinite.
pub fn psnr_of(squared_error: f64, samples: usize) -> f64 {
    if squared_error == 0.0 {
        f64::INFINITY
    } else {
        10.0 * (255.0f64 * 255.0 * samples as f64 / squared_error).log10()
    }
}

fn kernel(sigma: f64) -> Vec<f64> {
    let r = (3.0 * sigma).ceil() as i64;
    let w: Vec<f64> = (-r..=r)
        .map(|i| (-(i * i) as f64 / (2.0 * sigma * sigma)).exp())
        .collect();
    let s: f64 = w.iter().sum();
    w.into_iter().map(|v| v / s).collect()
}

/// Gaussian blur of σ = `sigma_px` texels across and `2*sigma_px` rows
/// down (separable), edges mirrored.
pub fn blur(g: &Grid, sigma_px: f64) -> Grid {
    let across = blur_pass(g, &kernel(sigma_px), (1, 0));
    blur_pass(&across, &kernel(2.0 * sigma_px), (0, 1))
}

/// One separable pass of `k` along direction `(dx, dy)`, edges mirrored
/// (-1 reads 1), which keeps a pattern's statistics up to the edge.
fn blur_pass(g: &Grid, k: &[f64], (dx, dy): (i64, i64)) -> Grid {
    let (w, h) = (TEXTURE_W as i64, TEXTURE_H as i64);
    let r = (k.len() / 2) as i64;
    let mirror = |i: i64, n: i64| -> i64 {
        let i = i.abs();
        if i >= n { (2 * (n - 1) - i).max(0) } else { i }
    };
    let mut out = vec![[0.0; 3]; g.len()];
    for y in 0..h {
        for x in 0..w {
            let mut acc = [0.0; 3];
            for (i, wt) in k.iter().enumerate() {
                let o = i as i64 - r;
                let (sx, sy) = (mirror(x + o * dx, w), mirror(y + o * dy, h));
                let p = g[(sy * w + sx) as usize];
                for c in 0..3 {
                    acc[c] += wt * p[c];
                }
            }
            out[(y * w + x) as usize] = acc;
        }
    }
    out
}

/// OKLab difference ΔE_OK (Euclidean, scaled by 100 so that about 1 is
/// just noticeable).
pub fn delta_e(a: [f64; 3], b: [f64; 3]) -> f64 {
    let (p, q) = (srgb_to_oklab(a), srgb_to_oklab(b));
    100.0 * ((p[0] - q[0]).powi(2) + (p[1] - q[1]).powi(2) + (p[2] - q[2]).powi(2)).sqrt()
}

/// Mean ΔE_OK between two pictures.
pub fn mean_delta_e(a: &Grid, b: &Grid) -> f64 {
    a.iter().zip(b).map(|(p, q)| delta_e(*p, *q)).sum::<f64>() / a.len() as f64
}

/// Heights and sampling of the shimmer measure.
#[derive(Debug, Clone, Copy)]
pub struct ShimmerSpec {
    /// First height (rows).
    pub from: u32,
    /// Last height.
    pub to: u32,
    /// Height step between compared pairs (1 = consecutive heights).
    pub step: u32,
    /// Use every n-th texture column.
    pub column_step: usize,
}

impl ShimmerSpec {
    /// The smaller run of `report --quick`: every 8th height, every 4th column.
    pub const QUICK: ShimmerSpec = ShimmerSpec {
        from: 40,
        to: 400,
        step: 8,
        column_step: 4,
    };
}

impl Default for ShimmerSpec {
    fn default() -> Self {
        ShimmerSpec {
            from: 40,
            to: 400,
            step: 1,
            column_step: 2,
        }
    }
}

/// **Shimmer**: how much a wall's picture jumps when the player steps
/// closer, the flicker the seed complains of in appendix A.2.
///
/// The picture is scaled through the blaster's own height tables (with the
/// seed's quirks) to every height h from `from` to `to`. A fixed set of 160
/// points down the wall, at fractions `(j + 0.5)/160` of its height, is
/// looked at in each texture column: at height h a point falls on screen row
/// `80 - h/2 + f·h` and shows the texture row that row's table entry names.
/// Shimmer is the mean OKLab ΔE between what a point shows at h and at
/// h + step, over all points on screen at both heights, all columns and all
/// h. Pixel-replicated scaling shimmers even for a smooth picture (rows drop
/// in and out), so the report gives the excess of a texture's shimmer over
/// its undithered source's, scaled the same way.
pub fn shimmer(colour_at: impl Fn(usize, usize) -> [f64; 3], spec: ShimmerSpec) -> f64 {
    // OKLab of every texel once: the inner loop is then a 3-D distance.
    let lab: Vec<[f64; 3]> = (0..TEXTURE_W * TEXTURE_H)
        .map(|i| srgb_to_oklab(colour_at(i % TEXTURE_W, i / TEXTURE_W)))
        .collect();
    let tables = HeightTables::get();
    let rows_at = |h: u32| -> Vec<Option<usize>> {
        let (top, n) = line_rows(h);
        let th = table_height(h);
        (0..VIEW_H)
            .map(|j| {
                let r = (80.0 - (h / 2) as f64 + (j as f64 + 0.5) / VIEW_H as f64 * h as f64).floor();
                let r = r as i64;
                (r >= top as i64 && r < (top + n) as i64).then(|| tables.row(th, r as usize) as usize)
            })
            .collect()
    };
    let (mut sum, mut count) = (0.0, 0usize);
    let mut prev = rows_at(spec.from);
    let mut h = spec.from;
    while h + spec.step <= spec.to {
        let next = rows_at(h + spec.step);
        for (a, b) in prev.iter().zip(&next) {
            if let (Some(ra), Some(rb)) = (a, b) {
                if ra == rb {
                    count += TEXTURE_W.div_ceil(spec.column_step);
                    continue;
                }
                for u in (0..TEXTURE_W).step_by(spec.column_step) {
                    let (p, q) = (lab[ra * TEXTURE_W + u], lab[rb * TEXTURE_W + u]);
                    sum += ((p[0] - q[0]).powi(2) + (p[1] - q[1]).powi(2) + (p[2] - q[2]).powi(2)).sqrt();
                    count += 1;
                }
            }
        }
        prev = next;
        h += spec.step;
    }
    100.0 * sum / count.max(1) as f64
}

#[cfg(test)]
mod tests {
    use super::*;

    fn grid(f: impl Fn(usize, usize) -> [f64; 3]) -> Grid {
        (0..TEXTURE_W * TEXTURE_H)
            .map(|i| f(i % TEXTURE_W, i / TEXTURE_W))
            .collect()
    }

    #[test]
    fn psnr_of_a_picture_against_itself_is_infinite() {
        let g = grid(|x, y| [x as f64, y as f64, 7.0]);
        assert_eq!(psnr_of(squared_error(&g, &g), g.len() * 3), f64::INFINITY);
    }

    #[test]
    fn a_known_offset_gives_a_known_psnr() {
        let a = grid(|x, _| [x as f64, 100.0, 50.0]);
        let b = grid(|x, _| [x as f64 + 5.0, 105.0, 55.0]);
        // MSE = 25: PSNR = 10 log10(65025/25) = 34.151 dB.
        let p = psnr_of(squared_error(&a, &b), a.len() * 3);
        assert!((p - 34.1514).abs() < 1e-3, "{p}");
    }

    #[test]
    fn blur_keeps_flat_pictures_and_the_mean() {
        let flat = grid(|_, _| [10.0, 20.0, 30.0]);
        for (p, q) in blur(&flat, 1.0).iter().zip(&flat) {
            assert!((0..3).all(|k| (p[k] - q[k]).abs() < 1e-9));
        }
        let checker = grid(|x, y| if (x + y) % 2 == 0 { [0.0; 3] } else { [200.0; 3] });
        let b = blur(&checker, 1.0);
        assert!(
            b.iter().all(|p| (p[0] - 100.0).abs() < 20.0),
            "a checkerboard blurs to grey"
        );
    }

    #[test]
    fn a_flat_picture_does_not_shimmer_and_stripes_do() {
        let spec = ShimmerSpec {
            from: 40,
            to: 120,
            step: 1,
            column_step: 1,
        };
        assert_eq!(shimmer(|_, _| [90.0, 20.0, 200.0], spec), 0.0);
        let stripes = shimmer(|_, y| if y % 2 == 0 { [0.0; 3] } else { [255.0; 3] }, spec);
        assert!(stripes > 10.0, "{stripes}");
    }
}
