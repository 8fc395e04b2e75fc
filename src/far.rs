//! The far-view model: a texture as the blaster shows it on a face-on wall
//! a few squares away (its height tables' rows, the engine's columns), the
//! far-wall error against the source, and shimmer, how much that picture
//! jumps as the wall grows by a row (the flicker of appendix A.2).

use crate::blaster::{HeightTables, line_rows, table_height};
use crate::c64::{TEXTURE_H, TEXTURE_W, VIEW_H};
use crate::colour::srgb_to_oklab;
use crate::metrics::{EYE_SIGMA, Grid, blur, blur_sized, every_other, lab};
use crate::resample::area_average;
use palette::Lab;
use palette::color_difference::Ciede2000;

/// The wall heights (rows) of the far-wall error: a wall 4, 2.9, 2 and 1.4
/// squares away with the engine's default camera (`dbs` sees every height
/// of [`WALL_HEIGHTS`]).
pub const FAR_HEIGHTS: [u32; 4] = [40, 56, 80, 112];

/// The heights `dbs` sees a wall at (far views at h, jumps from h to
/// h+1): every wall from 16 rows (ten squares away with the default
/// camera) to the full 160.
pub const WALL_HEIGHTS: std::ops::RangeInclusive<u32> = 16..=159;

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
                    let reference: Grid = area_average(source, w as u32, h)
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
    /// Ten pairs, h = 41, 53, …, 149: a sample of the heights a wall
    /// takes (`dbs` sees every one of [`WALL_HEIGHTS`], so the sample
    /// favours none).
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
        every_other(&blur(&g, EYE_SIGMA)).map(srgb_to_oklab).collect()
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
