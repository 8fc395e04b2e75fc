//! Image metrics: PSNR, a Gaussian blur that stands in for the eye,
//! CIEDE2000 and OKLab colour differences, the far-wall error and shimmer.
//! The report scores with them and `-a dbs` minimises what they measure.
//!
//! Pictures are grids of 8-bit sRGB values held as `f64` triples,
//! row-major: 80x160 textures, or smaller far views. A texel is a multicolor
//! pixel, twice as wide as a row is tall, so "σ = 1 multicolor pixel" is
//! σ = 1 texel across and σ = 2 rows down (the same length on screen); a far
//! view's pixels are screen pixels of the same shape.

use crate::blaster::{HeightTables, line_rows, table_height};
use crate::c64::{TEXTURE_H, TEXTURE_W, VIEW_H};
use crate::dither::colour::srgb_to_oklab;
use palette::color_difference::Ciede2000;
use palette::{IntoColor, Lab, Srgb};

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

/// One separable pass of `k` along direction `(dx, dy)`, edges mirrored.
/// Written as one axpy of a whole row per tap (the rows mirror-extended
/// first), which vectorises; each output still sums its taps in kernel
/// order, so the result is the same to the bit as tap by tap.
fn blur_pass(g: &Grid, (w, h): (usize, usize), k: &[f64], (dx, _dy): (i64, i64)) -> Grid {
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

/// Mean blurred ΔE00 — the report's headline error: both pictures blurred
/// by the eye ([`EYE_SIGMA`]) in sRGB values, then compared.
pub fn blurred_ciede2000(a: &Grid, b: &Grid, (w, h): (usize, usize)) -> f64 {
    mean_ciede2000(&blur_sized(a, w, h, EYE_SIGMA), &blur_sized(b, w, h, EYE_SIGMA))
}

/// The wall heights (rows) of the far-wall error and of `dbs`'s far views:
/// a wall 4, 2.9, 2 and 1.4 squares away with the engine's default camera.
pub const FAR_HEIGHTS: [u32; 4] = [40, 56, 80, 112];

/// Screen columns a face-on wall of height `h` rows spans: a wall square is
/// square, and a screen column (a multicolor pixel) is two rows wide.
pub fn far_width(h: u32) -> usize {
    (h as usize / 2).max(1)
}

/// The texture row each screen row of a wall of height `h` (≤ 160) shows:
/// the blaster's own table, quirks included.
pub fn far_rows(h: u32) -> Vec<usize> {
    let tables = HeightTables::get();
    let (top, n) = line_rows(h);
    let th = table_height(h);
    (0..n).map(|i| tables.row(th, top + i) as usize).collect()
}

/// The texture column each of the `w` screen columns of a face-on wall
/// shows: the column under each screen column's centre, as the engines'
/// `tex_x = floor(frac * 80)` gives it.
pub fn far_cols(w: usize) -> Vec<usize> {
    (0..w)
        .map(|c| ((2 * c + 1) * TEXTURE_W / (2 * w)).min(TEXTURE_W - 1))
        .collect()
}

/// The texture as the blaster shows a face-on wall of height `h`: a
/// `far_width(h)` x h grid.
pub fn far_view(colour_at: impl Fn(usize, usize) -> [f64; 3], h: u32) -> Grid {
    let cols = far_cols(far_width(h));
    far_rows(h)
        .into_iter()
        .flat_map(|y| cols.iter().map(move |&x| (x, y)).collect::<Vec<_>>())
        .map(|(x, y)| colour_at(x, y))
        .collect()
}

/// **Far-wall error**: the mean, over [`FAR_HEIGHTS`], of the blurred ΔE00
/// between the texture as the blaster shows it at that height
/// ([`far_view`]) and the source area-averaged to the same size. How much
/// a far wall looks like the picture.
pub fn far_wall_error(source: &image::RgbImage, colour_at: impl Fn(usize, usize) -> [f64; 3]) -> f64 {
    FarWalls::new(source).error(colour_at)
}

/// A source's side of [`far_wall_error`], computed once for scoring many
/// textures: each far wall's reference, blurred, in CIELAB.
pub struct FarWalls {
    references: Vec<Vec<Lab<palette::white_point::D65, f64>>>,
}

impl FarWalls {
    /// The references of `source`.
    pub fn new(source: &image::RgbImage) -> FarWalls {
        FarWalls {
            references: FAR_HEIGHTS
                .iter()
                .map(|&h| {
                    let w = far_width(h);
                    let reference: Grid = crate::dither::source::area_average(source, w as u32, h)
                        .pixels()
                        .map(|p| p.0.map(f64::from))
                        .collect();
                    blur_sized(&reference, w, h as usize, EYE_SIGMA)
                        .into_iter()
                        .map(lab)
                        .collect()
                })
                .collect(),
        }
    }

    /// [`far_wall_error`] of a texture against these references.
    pub fn error(&self, colour_at: impl Fn(usize, usize) -> [f64; 3]) -> f64 {
        let mut sum = 0.0;
        for (&h, reference) in FAR_HEIGHTS.iter().zip(&self.references) {
            let view = blur_sized(&far_view(&colour_at, h), far_width(h), h as usize, EYE_SIGMA);
            sum += view
                .into_iter()
                .zip(reference)
                .map(|(c, r)| lab(c).difference(*r))
                .sum::<f64>()
                / reference.len() as f64;
        }
        sum / FAR_HEIGHTS.len() as f64
    }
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

/// The heights h of the shimmer measure's pairs (h, h+1).
#[derive(Debug, Clone, Copy)]
pub struct ShimmerSpec {
    /// First height (rows).
    pub from: u32,
    /// Last height h (the pair is h, h+1; at most 159).
    pub to: u32,
    /// Step between pairs.
    pub step: u32,
}

impl ShimmerSpec {
    /// The smaller run of `report --quick`: four pairs, h = 41, 77, 113, 149.
    pub const QUICK: ShimmerSpec = ShimmerSpec {
        from: 41,
        to: 149,
        step: 36,
    };

    /// The heights h.
    pub fn heights(self) -> impl Iterator<Item = u32> {
        (self.from..=self.to.min(VIEW_H as u32 - 1)).step_by(self.step as usize)
    }
}

impl Default for ShimmerSpec {
    /// Ten pairs, h = 41, 53, …, 149: odd heights, which `dbs` does not
    /// optimise (it takes the even ones), so the measure sees more than
    /// what was optimised.
    fn default() -> Self {
        ShimmerSpec {
            from: 41,
            to: 149,
            step: 12,
        }
    }
}

/// A face-on wall of height `h` (< 160) brought back to the texture's
/// 80x160 grid, nearest: the texture column and row each grid point shows.
pub fn wall_on_texture_grid(h: u32) -> (Vec<usize>, Vec<usize>) {
    let (w, rows) = (far_width(h), far_rows(h));
    let cols = far_cols(w);
    (
        (0..TEXTURE_W).map(|x| cols[x * w / TEXTURE_W]).collect(),
        (0..TEXTURE_H).map(|y| rows[y * h as usize / TEXTURE_H]).collect(),
    )
}

/// **Shimmer**: how much a far wall's picture jumps when the player steps
/// closer by one row of height, the flicker the seed complains of in
/// appendix A.2.
///
/// For each height h of `spec`, the texture as the blaster shows a face-on
/// wall at h and at h+1 (its height tables' rows, the engine's columns:
/// [`far_view`]) is brought back to the 80x160 grid (nearest,
/// [`wall_on_texture_grid`]); both are blurred by the eye ([`EYE_SIGMA`]),
/// and shimmer is the mean OKLab ΔE (x100) between them over the grid (every
/// other row and column of it: the blur makes that a close estimate, at a
/// quarter of the colour conversions) and the pairs. Scaling by dropping rows makes even a smooth picture jump a
/// little, so the report gives a texture's shimmer in excess of its
/// undithered source's. Fine dither patterns alias when rows drop, and the
/// blur sees that as a change of colour.
pub fn shimmer(colour_at: impl Fn(usize, usize) -> [f64; 3], spec: ShimmerSpec) -> f64 {
    let view = |h: u32| -> Vec<[f64; 3]> {
        let (cols, rows) = wall_on_texture_grid(h);
        let g: Grid = rows
            .iter()
            .flat_map(|&y| cols.iter().map(move |&x| (x, y)))
            .map(|(x, y)| colour_at(x, y))
            .collect();
        let b = blur(&g, EYE_SIGMA);
        (0..TEXTURE_H)
            .step_by(2)
            .flat_map(|y| (0..TEXTURE_W).step_by(2).map(move |x| y * TEXTURE_W + x))
            .map(|i| srgb_to_oklab(b[i]))
            .collect()
    };
    let (mut sum, mut pairs) = (0.0, 0);
    for h in spec.heights() {
        let (a, b) = (view(h), view(h + 1));
        sum += a
            .iter()
            .zip(&b)
            .map(|(p, q)| ((p[0] - q[0]).powi(2) + (p[1] - q[1]).powi(2) + (p[2] - q[2]).powi(2)).sqrt())
            .sum::<f64>()
            / a.len() as f64;
        pairs += 1;
    }
    100.0 * sum / pairs.max(1) as f64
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

    #[test]
    fn far_views_sample_the_blasters_rows_and_centred_columns() {
        assert_eq!(far_cols(40), (0..40).map(|c| 2 * c + 1).collect::<Vec<_>>());
        assert_eq!(far_cols(80), (0..80).collect::<Vec<_>>());
        for h in FAR_HEIGHTS {
            let rows = far_rows(h);
            assert_eq!(rows.len(), h as usize);
            assert_eq!((rows[0], *rows.last().unwrap()), (0, 159), "h = {h}");
            assert!(rows.windows(2).all(|w| w[0] < w[1]), "h = {h}");
        }
        let v = far_view(|x, y| [x as f64, y as f64, 0.0], 40);
        assert_eq!((v.len(), v[0], v[21]), (800, [2.0, 0.0, 0.0], [6.0, 4.0, 0.0]));
        // A flat picture has no far-wall error.
        let flat = image::RgbImage::from_pixel(80, 160, image::Rgb([30, 60, 90]));
        assert!(far_wall_error(&flat, |_, _| [30.0, 60.0, 90.0]) < 1e-9);
    }

    #[test]
    fn a_flat_picture_does_not_shimmer_and_stripes_do() {
        let spec = ShimmerSpec::QUICK;
        assert_eq!(shimmer(|_, _| [90.0, 20.0, 200.0], spec), 0.0);
        // One-row stripes alias into bands that move as rows drop.
        let stripes = shimmer(|_, y| if y % 2 == 0 { [0.0; 3] } else { [255.0; 3] }, spec);
        assert!(stripes > 10.0, "{stripes}");
        // Broad bands move little.
        let bands = shimmer(|_, y| if y / 40 % 2 == 0 { [0.0; 3] } else { [255.0; 3] }, spec);
        assert!(bands < stripes / 4.0, "{bands} vs {stripes}");
    }
}
