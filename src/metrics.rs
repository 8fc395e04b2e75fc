//! Image metrics: PSNR, a Gaussian blur that stands in for the eye and
//! CIEDE2000. The report scores with them and `-a dbs` minimises what they
//! measure; the far walls and shimmer built on them are [`crate::far`]'s.
//!
//! Pictures are grids of 8-bit sRGB values held as `f64` triples,
//! row-major: 80x160 textures, or smaller far views. A texel is a multicolor
//! pixel, twice as wide as a row is tall, so "σ = 1 multicolor pixel" is
//! σ = 1 texel across and σ = 2 rows down (the same length on screen); a far
//! view's pixels are screen pixels of the same shape.

use crate::c64::bitmap::Texture;
use crate::c64::palette::Rgb;
use crate::c64::{TEXTURE_H, TEXTURE_W};
use palette::color_difference::Ciede2000;
use palette::{IntoColor, Lab, Srgb};

/// An 80x160 picture of sRGB triples (0..255), row-major.
pub type Grid = Vec<[f64; 3]>;

/// A picture's colours as a grid (sRGB 0..255), row-major.
pub fn grid_of_image(img: &image::RgbImage) -> Grid {
    img.pixels().map(|p| p.0.map(f64::from)).collect()
}

/// A texture's colours with `pens` as a grid.
pub fn grid_of_texture(t: &Texture, pens: &[Rgb; 4]) -> Grid {
    t.pens()
        .iter()
        .map(|&p| pens[p as usize].map(f64::from))
        .collect()
}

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

/// The blur of the eye at the report's viewing distance: σ = 1 multicolor
/// pixel.
pub const EYE_SIGMA: f64 = 1.0;

/// A sampled Gaussian of σ `sigma` (in samples), radius `ceil(3σ)`,
/// normalised to sum 1.
pub fn gaussian(sigma: f64) -> Vec<f64> {
    let r = (3.0 * sigma).ceil() as i64;
    let w: Vec<f64> = (-r..=r)
        .map(|i| (-(i * i) as f64 / (2.0 * sigma * sigma)).exp())
        .collect();
    let s: f64 = w.iter().sum();
    w.into_iter().map(|v| v / s).collect()
}

/// Where sample `i` of a line of `n` reads when it lies outside: edges are
/// mirrored (-1 reads 1, n reads n-2), which keeps a pattern's statistics up
/// to the edge. Offsets are at most one line's length outside.
#[inline]
pub fn mirror(i: i64, n: i64) -> i64 {
    let i = i.abs();
    if i >= n { (2 * (n - 1) - i).max(0) } else { i }
}

/// Gaussian blur of an 80x160 texture grid: σ = `sigma_px` texels across
/// and `2*sigma_px` rows down (separable), edges mirrored.
pub fn blur(g: &Grid, sigma_px: f64) -> Grid {
    blur_sized(g, TEXTURE_W, TEXTURE_H, sigma_px)
}

/// [`blur`] of a `w`x`h` grid.
pub fn blur_sized(g: &Grid, w: usize, h: usize, sigma_px: f64) -> Grid {
    assert_eq!(g.len(), w * h);
    let across = blur_pass(g, (w, h), &gaussian(sigma_px), (1, 0));
    blur_pass(&across, (w, h), &gaussian(2.0 * sigma_px), (0, 1))
}

/// One separable pass of kernel `k` (centred, odd length) over a `w`x`h`
/// grid, across when `dx` is not 0, else down; edges mirrored.
/// Written as one axpy of a whole row per tap (the rows mirror-extended
/// first), which vectorises; each output still sums its taps in kernel
/// order, so the result is the same to the bit as tap by tap.
pub fn blur_pass(g: &Grid, (w, h): (usize, usize), k: &[f64], (dx, _dy): (i64, i64)) -> Grid {
    let r = (k.len() / 2) as i64;
    let mut out = vec![[0.0; 3]; g.len()];
    if dx != 0 {
        let mut padded = vec![[0.0; 3]; w + 2 * r as usize];
        for (row, out_row) in g.chunks_exact(w).zip(out.chunks_exact_mut(w)) {
            for (i, p) in padded.iter_mut().enumerate() {
                *p = row[mirror(i as i64 - r, w as i64) as usize];
            }
            let (src, dst) = (padded.as_flattened(), out_row.as_flattened_mut());
            for (i, &wt) in k.iter().enumerate() {
                for (o, &v) in dst.iter_mut().zip(&src[3 * i..3 * i + 3 * w]) {
                    *o += wt * v;
                }
            }
        }
    } else {
        let flat = g.as_flattened();
        for (y, out_row) in out.chunks_exact_mut(w).enumerate() {
            let dst = out_row.as_flattened_mut();
            for (i, &wt) in k.iter().enumerate() {
                let sy = mirror(y as i64 + i as i64 - r, h as i64) as usize;
                for (o, &v) in dst.iter_mut().zip(&flat[3 * sy * w..3 * (sy + 1) * w]) {
                    *o += wt * v;
                }
            }
        }
    }
    out
}

/// CIELAB (D65) of an sRGB colour (0..255).
pub fn lab(c: [f64; 3]) -> Lab<palette::white_point::D65, f64> {
    Srgb::new(c[0] / 255.0, c[1] / 255.0, c[2] / 255.0)
        .into_linear()
        .into_color()
}

/// CIEDE2000 colour difference ΔE00 of two sRGB colours (0..255): 1 is
/// about a just-noticeable difference (`palette`'s implementation, checked
/// against Sharma, Wu and Dalal's test data in this module's tests).
pub fn ciede2000(a: [f64; 3], b: [f64; 3]) -> f64 {
    lab(a).difference(lab(b))
}

/// Mean ΔE00 between two pictures of the same size.
pub fn mean_ciede2000(a: &Grid, b: &Grid) -> f64 {
    assert_eq!(a.len(), b.len());
    a.iter().zip(b).map(|(p, q)| ciede2000(*p, *q)).sum::<f64>() / a.len().max(1) as f64
}

/// The indices of the (2r+1)² window centred at (x, y) on a `w` x `h`
/// grid, clipped to the grid, row by row.
pub fn window(
    (w, h): (usize, usize),
    (x, y): (usize, usize),
    r: usize,
) -> impl Iterator<Item = usize> + Clone {
    let xs = x.saturating_sub(r)..(x + r + 1).min(w);
    (y.saturating_sub(r)..(y + r + 1).min(h)).flat_map(move |yy| xs.clone().map(move |xx| yy * w + xx))
}

/// The mean and standard deviation of `v` over the indices `at`: two
/// passes, so a window of equal values has a spread of 0 exactly.
pub fn mean_and_spread(v: &[f64], at: impl Iterator<Item = usize> + Clone) -> (f64, f64) {
    let n = at.clone().count().max(1) as f64;
    let mean = at.clone().map(|i| v[i]).sum::<f64>() / n;
    (mean, (at.map(|i| (v[i] - mean).powi(2)).sum::<f64>() / n).sqrt())
}

/// Mean blurred ΔE00 — the report's headline error: both pictures blurred
/// by the eye ([`EYE_SIGMA`]) in sRGB values, then compared.
pub fn blurred_ciede2000(a: &Grid, b: &Grid, (w, h): (usize, usize)) -> f64 {
    mean_ciede2000(&blur_sized(a, w, h, EYE_SIGMA), &blur_sized(b, w, h, EYE_SIGMA))
}

/// Every other pixel of every other row of an 80x160 grid, row-major: on
/// a blurred picture, a close estimate of a mean over all of it at a
/// quarter of the cost (the shimmer measure and `dbs`' choice of working
/// space sample this way).
pub fn every_other(g: &Grid) -> impl Iterator<Item = [f64; 3]> + '_ {
    (0..TEXTURE_H)
        .step_by(2)
        .flat_map(|y| (0..TEXTURE_W).step_by(2).map(move |x| y * TEXTURE_W + x))
        .map(|i| g[i])
}

/// FLIP (Andersson et al., "FLIP: A Difference Evaluator for Alternating
/// Images", HPG 2020), NVIDIA's reference code through the `nv-flip`
/// crate: the mean per-pixel error in [0, 1] between `reference` and
/// `test`, pictures of `w`x`h` texels, each texel shown two hires pixels
/// wide (as the C64 shows a multicolor pixel), seen at `view`. `None` when
/// the crate is left out (the `flip` feature).
pub fn flip(reference: &Grid, test: &Grid, (w, h): (usize, usize), view: crate::view::View) -> Option<f64> {
    #[cfg(feature = "flip")]
    {
        assert!(reference.len() == w * h && test.len() == w * h);
        let doubled = |g: &Grid| -> Vec<u8> {
            let mut out = Vec::with_capacity(g.len() * 6);
            for p in g {
                let rgb = p.map(|v| v.round().clamp(0.0, 255.0) as u8);
                out.extend_from_slice(&rgb);
                out.extend_from_slice(&rgb);
            }
            out
        };
        let (iw, ih) = (2 * w as u32, h as u32);
        let r = nv_flip::FlipImageRgb8::with_data(iw, ih, &doubled(reference));
        let t = nv_flip::FlipImageRgb8::with_data(iw, ih, &doubled(test));
        let map = nv_flip::flip(r, t, view.ppd as f32).to_vec();
        Some(map.iter().map(|&v| f64::from(v)).sum::<f64>() / map.len() as f64)
    }
    #[cfg(not(feature = "flip"))]
    {
        let _ = (reference, test, w, h, view);
        None
    }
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

    /// Sharma, Wu and Dalal (2005), "The CIEDE2000 color-difference
    /// formula: implementation notes, supplementary test data and
    /// mathematical observations", table 1: L*a*b* pairs and ΔE00.
    const SHARMA: [([f64; 3], [f64; 3], f64); 34] = [
        ([50.0000, 2.6772, -79.7751], [50.0000, 0.0000, -82.7485], 2.0425),
        ([50.0000, 3.1571, -77.2803], [50.0000, 0.0000, -82.7485], 2.8615),
        ([50.0000, 2.8361, -74.0200], [50.0000, 0.0000, -82.7485], 3.4412),
        ([50.0000, -1.3802, -84.2814], [50.0000, 0.0000, -82.7485], 1.0000),
        ([50.0000, -1.1848, -84.8006], [50.0000, 0.0000, -82.7485], 1.0000),
        ([50.0000, -0.9009, -85.5211], [50.0000, 0.0000, -82.7485], 1.0000),
        ([50.0000, 0.0000, 0.0000], [50.0000, -1.0000, 2.0000], 2.3669),
        ([50.0000, -1.0000, 2.0000], [50.0000, 0.0000, 0.0000], 2.3669),
        ([50.0000, 2.4900, -0.0010], [50.0000, -2.4900, 0.0009], 7.1792),
        ([50.0000, 2.4900, -0.0010], [50.0000, -2.4900, 0.0010], 7.1792),
        ([50.0000, 2.4900, -0.0010], [50.0000, -2.4900, 0.0011], 7.2195),
        ([50.0000, 2.4900, -0.0010], [50.0000, -2.4900, 0.0012], 7.2195),
        ([50.0000, -0.0010, 2.4900], [50.0000, 0.0009, -2.4900], 4.8045),
        ([50.0000, -0.0010, 2.4900], [50.0000, 0.0010, -2.4900], 4.8045),
        ([50.0000, -0.0010, 2.4900], [50.0000, 0.0011, -2.4900], 4.7461),
        ([50.0000, 2.5000, 0.0000], [50.0000, 0.0000, -2.5000], 4.3065),
        ([50.0000, 2.5000, 0.0000], [73.0000, 25.0000, -18.0000], 27.1492),
        ([50.0000, 2.5000, 0.0000], [61.0000, -5.0000, 29.0000], 22.8977),
        ([50.0000, 2.5000, 0.0000], [56.0000, -27.0000, -3.0000], 31.9030),
        ([50.0000, 2.5000, 0.0000], [58.0000, 24.0000, 15.0000], 19.4535),
        ([50.0000, 2.5000, 0.0000], [50.0000, 3.1736, 0.5854], 1.0000),
        ([50.0000, 2.5000, 0.0000], [50.0000, 3.2972, 0.0000], 1.0000),
        ([50.0000, 2.5000, 0.0000], [50.0000, 1.8634, 0.5757], 1.0000),
        ([50.0000, 2.5000, 0.0000], [50.0000, 3.2592, 0.3350], 1.0000),
        ([60.2574, -34.0099, 36.2677], [60.4626, -34.1751, 39.4387], 1.2644),
        ([63.0109, -31.0961, -5.8663], [62.8187, -29.7946, -4.0864], 1.2630),
        ([61.2901, 3.7196, -5.3901], [61.4292, 2.2480, -4.9620], 1.8731),
        ([35.0831, -44.1164, 3.7933], [35.0232, -40.0716, 1.5901], 1.8645),
        ([22.7233, 20.0904, -46.6940], [23.0331, 14.9730, -42.5619], 2.0373),
        ([36.4612, 47.8580, 18.3852], [36.2715, 50.5065, 21.2231], 1.4146),
        ([90.8027, -2.0831, 1.4410], [91.1528, -1.6435, 0.0447], 1.4441),
        ([90.9257, -0.5406, -0.9208], [88.6381, -0.8985, -0.7239], 1.5381),
        ([6.7747, -0.2908, -2.4247], [5.8714, -0.0985, -2.2286], 0.6377),
        ([2.0776, 0.0795, -1.1350], [0.9033, -0.0636, -0.5514], 0.9082),
    ];

    #[test]
    fn ciede2000_reproduces_sharmas_test_data() {
        for (i, (a, b, want)) in SHARMA.iter().enumerate() {
            let la: Lab<palette::white_point::D65, f64> = Lab::new(a[0], a[1], a[2]);
            let lb = Lab::new(b[0], b[1], b[2]);
            let got = la.difference(lb);
            // The published values have four decimals.
            assert!((got - want).abs() < 1e-4, "pair {}: {got} vs {want}", i + 1);
            assert!((lb.difference(la) - want).abs() < 1e-4, "pair {} reversed", i + 1);
        }
        assert_eq!(ciede2000([10.0, 200.0, 30.0], [10.0, 200.0, 30.0]), 0.0);
        assert!((ciede2000([0.0; 3], [255.0; 3]) - 100.0).abs() < 1e-3);
    }
}
