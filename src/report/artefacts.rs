//! What blind viewers penalised in four-pen textures (the team's issue 34;
//! `calm-textures.md` in the project's notes), measured on a texture and
//! its source, both 80x160 sRGB grids:
//!
//! - **hiss**, "even grey or black speckle that turns a calm area into
//!   hiss": [`flat_spread`], the texture's lightness spread where the
//!   source is flat;
//! - **streaks**, "horizontal streaking that breaks shapes":
//!   [`error_steps`], how much the error changes from row to row against
//!   from column to column;
//! - **structure** kept, "shapes readable from a distance": [`structure`],
//!   SSIM of the lightness both show the eye;
//! - **far walls that look like the picture**: [`wall_flip`], FLIP of the
//!   wall as the blaster draws it at 40–150 rows;
//! - **casts**, "red or purple in grey scenes": [`chroma`] of a texture
//!   made from [`grey_ramp`].

use crate::c64::{TEXTURE_H, TEXTURE_W};
use crate::far::{far_view, far_width};
use crate::metrics::{Grid, blur, flip, lab, mean_and_spread, window};
use crate::resample::area_average;
use crate::view::View;

/// Half the side of the square window of [`flat_spread`]: 5x5 texels.
pub const FLAT_RADIUS: usize = 2;

/// The source's lightness spread (standard deviation of CIELAB L* in the
/// window) below which a window counts as flat: about two just-noticeable
/// steps of lightness.
pub const FLAT_LIMIT: f64 = 2.0;

/// The wall heights of [`wall_flip`] (rows): a wall 4 squares away to one
/// nearly filling the view.
pub const WALL_FLIP_HEIGHTS: [u32; 6] = [40, 62, 84, 106, 128, 150];

fn lightness(g: &Grid) -> Vec<f64> {
    g.iter().map(|&c| lab(c).l).collect()
}

/// The standard deviation of `v` (an 80x160 grid) in the window centred
/// at (x, y).
fn window_spread(v: &[f64], x: usize, y: usize) -> f64 {
    mean_and_spread(v, window((TEXTURE_W, TEXTURE_H), (x, y), FLAT_RADIUS)).1
}

/// Hiss: over every window of the source whose lightness spread is below
/// [`FLAT_LIMIT`], the sum of the texture's lightness spread in the same
/// window, and how many windows (pool them over pictures: a picture with
/// no flat area adds nothing). Windows lie wholly inside the texture.
pub fn flat_spread(src: &Grid, tex: &Grid) -> (f64, usize) {
    let (ls, lt) = (lightness(src), lightness(tex));
    let (mut sum, mut n) = (0.0, 0);
    for y in FLAT_RADIUS..TEXTURE_H - FLAT_RADIUS {
        for x in FLAT_RADIUS..TEXTURE_W - FLAT_RADIUS {
            if window_spread(&ls, x, y) < FLAT_LIMIT {
                sum += window_spread(&lt, x, y);
                n += 1;
            }
        }
    }
    (sum, n)
}

/// Streaks: the error `texture − source` in CIELAB, and the summed size
/// (ΔE76) of its steps from each row to the next and from each column to
/// the next: `[rows, columns]`. A search that hides its error in
/// alternating rows has a large first; their ratio is the streak measure
/// (pooled over pictures).
pub fn error_steps(src: &Grid, tex: &Grid) -> [f64; 2] {
    let e: Vec<[f64; 3]> = src
        .iter()
        .zip(tex)
        .map(|(&s, &t)| {
            let (a, b) = (lab(t), lab(s));
            [a.l - b.l, a.a - b.a, a.b - b.b]
        })
        .collect();
    let step = |p: [f64; 3], q: [f64; 3]| {
        ((p[0] - q[0]).powi(2) + (p[1] - q[1]).powi(2) + (p[2] - q[2]).powi(2)).sqrt()
    };
    let (mut rows, mut cols) = (0.0, 0.0);
    for y in 0..TEXTURE_H {
        for x in 0..TEXTURE_W {
            let p = e[y * TEXTURE_W + x];
            if y + 1 < TEXTURE_H {
                rows += step(p, e[(y + 1) * TEXTURE_W + x]);
            }
            if x + 1 < TEXTURE_W {
                cols += step(p, e[y * TEXTURE_W + x + 1]);
            }
        }
    }
    // Per step: there are 80x159 row steps and 79x160 column steps.
    [
        rows / (TEXTURE_W * (TEXTURE_H - 1)) as f64,
        cols / ((TEXTURE_W - 1) * TEXTURE_H) as f64,
    ]
}

/// BT.601 luma of an 80x160 grid blurred by the opponent eye's luminance
/// σ at `view`, shown 160x160 (a texel two pixels across).
fn seen(g: &Grid, view: View) -> image::GrayImage {
    let b = blur(g, view.opponent_sigmas()[0]);
    image::GrayImage::from_fn(2 * TEXTURE_W as u32, TEXTURE_H as u32, |x, y| {
        let c = b[y as usize * TEXTURE_W + x as usize / 2];
        image::Luma([(0.299 * c[0] + 0.587 * c[1] + 0.114 * c[2])
            .round()
            .clamp(0.0, 255.0) as u8])
    })
}

/// Structure: the mean SSIM (Wang et al. 2004, as the `image-compare`
/// crate computes it, 8x8 windows) of the luma source and texture show an
/// eye at `view` (1: the same picture). Higher keeps more of the source's
/// edges and mid-frequency texture.
pub fn structure(src: &Grid, tex: &Grid, view: View) -> f64 {
    image_compare::gray_similarity_structure(
        &image_compare::Algorithm::MSSIMSimple,
        &seen(src, view),
        &seen(tex, view),
    )
    .map_or(0.0, |s| s.score)
}

/// FLIP at 28 pixels per degree between the texture as the blaster draws
/// a face-on wall at each of [`WALL_FLIP_HEIGHTS`] and the source
/// area-averaged to that wall's size, the mean over the heights (`None`
/// without the FLIP judge).
pub fn wall_flip(source: &image::RgbImage, colour_at: impl Fn(usize, usize) -> [f64; 3]) -> Option<f64> {
    let mut sum = 0.0;
    for h in WALL_FLIP_HEIGHTS {
        let w = far_width(h);
        let reference: Grid = area_average(source, w as u32, h)
            .pixels()
            .map(|p| p.0.map(f64::from))
            .collect();
        sum += flip(&reference, &far_view(&colour_at, h), (w, h as usize), View::TV)?;
    }
    Some(sum / WALL_FLIP_HEIGHTS.len() as f64)
}

/// A grey ramp, black at the top to (187, 187, 187) at the bottom: the
/// picture whose texture must stay neutral.
pub fn grey_ramp() -> image::RgbImage {
    image::RgbImage::from_fn(TEXTURE_W as u32, TEXTURE_H as u32, |_, y| {
        let v = (y * 187 / (TEXTURE_H as u32 - 1)) as u8;
        image::Rgb([v, v, v])
    })
}

/// The mean CIELAB chroma of `g` after the report's blur: a neutral
/// picture's texture should keep it near 0.
pub fn chroma(g: &Grid) -> f64 {
    let b = blur(g, crate::metrics::EYE_SIGMA);
    b.iter()
        .map(|&c| {
            let l = lab(c);
            (l.a * l.a + l.b * l.b).sqrt()
        })
        .sum::<f64>()
        / b.len() as f64
}

#[cfg(test)]
mod tests {
    use super::*;

    fn grid(f: impl Fn(usize, usize) -> [f64; 3]) -> Grid {
        (0..TEXTURE_H)
            .flat_map(|y| (0..TEXTURE_W).map(move |x| (x, y)))
            .map(|(x, y)| f(x, y))
            .collect()
    }

    #[test]
    fn a_flat_source_counts_every_window_and_its_hiss() {
        let flat = grid(|_, _| [128.0; 3]);
        let (sum, n) = flat_spread(&flat, &flat);
        assert_eq!(n, (TEXTURE_W - 4) * (TEXTURE_H - 4));
        assert_eq!(sum, 0.0);
        // A checkerboard of black and white: each window holds 12 or 13
        // of each, a spread of about 50 L*.
        let check = grid(|x, y| [if (x + y) % 2 == 0 { 0.0 } else { 255.0 }; 3]);
        let (sum, n) = flat_spread(&flat, &check);
        assert!((sum / n as f64 - 50.0).abs() < 0.5, "{}", sum / n as f64);
        // No flat window in the checkerboard itself.
        assert_eq!(flat_spread(&check, &flat).1, 0);
    }

    #[test]
    fn alternating_rows_are_streaks_and_columns_are_not() {
        let grey = grid(|_, _| [100.0; 3]);
        let rows = grid(|_, y| [if y % 2 == 0 { 60.0 } else { 140.0 }; 3]);
        let cols = grid(|x, _| [if x % 2 == 0 { 60.0 } else { 140.0 }; 3]);
        let [r, c] = error_steps(&grey, &rows);
        assert!(r > 25.0 && c == 0.0, "{r} {c}");
        let [r, c] = error_steps(&grey, &cols);
        assert!(c > 25.0 && r == 0.0, "{r} {c}");
        assert_eq!(error_steps(&rows, &rows), [0.0, 0.0]);
    }

    #[test]
    fn structure_is_one_for_the_picture_and_less_for_noise() {
        let pic = grid(|x, y| [(x * 3) as f64, (y + 40) as f64, ((x * y) % 200) as f64]);
        assert!((structure(&pic, &pic, View::TV) - 1.0).abs() < 1e-9);
        let flat = grid(|_, _| [120.0; 3]);
        assert!(structure(&pic, &flat, View::TV) < 0.5);
    }

    #[test]
    fn greys_have_no_chroma_and_colours_do() {
        let g: Grid = grey_ramp().pixels().map(|p| p.0.map(f64::from)).collect();
        assert!(chroma(&g) < 1e-3, "{}", chroma(&g));
        let red = grid(|_, _| [200.0, 40.0, 40.0]);
        assert!(chroma(&red) > 50.0);
    }

    #[cfg(feature = "flip")]
    #[test]
    fn a_wall_of_the_picture_itself_scores_near_nothing() {
        let img = image::RgbImage::from_pixel(80, 160, image::Rgb([90, 90, 90]));
        let f = wall_flip(&img, |_, _| [90.0; 3]).unwrap();
        assert!(f < 1e-6, "{f}");
        let g = wall_flip(&img, |x, y| [if (x + y) % 2 == 0 { 0.0 } else { 200.0 }; 3]).unwrap();
        assert!(g > 0.1, "{g}");
    }
}
