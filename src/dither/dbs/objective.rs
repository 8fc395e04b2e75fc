//! Building the objective: which terms, on which grids, with which weights
//! and targets.

use super::heights::{EXACT_BELOW, Shapes};
use super::space::mean_colour;
use super::term::{Band, Part, Term};
use super::{CHROMA_WEIGHT, FAR_VIEWS, JUMP, STILL_MIX, STRUCTURE, Search};
use crate::c64::{TEXTURE_H, TEXTURE_W};
use crate::display::Display;
use crate::far::{WALL_HEIGHTS, far_cols, far_rows, far_width};
use crate::metrics::gaussian;

/// The eye's blur of a colour channel (σ `sigma` texels across, 2σ rows
/// down) after `display`'s chroma filters.
fn seen_through(display: Display, sigma: f64) -> (Band, Band) {
    if display == Display::Rgb {
        return (Band::gram(TEXTURE_W, sigma), Band::gram(TEXTURE_H, 2.0 * sigma));
    }
    (
        Band::gram_after(TEXTURE_W, &gaussian(sigma), &display.chroma_across()),
        Band::gram_after(TEXTURE_H, &gaussian(2.0 * sigma), &display.chroma_down()),
    )
}

/// The still eye of [`crate::csf`] at `ppd`: for each channel (luminance
/// weight 1, the colour channels [`CHROMA_WEIGHT`]), a term per blur of
/// its mixture, σ on the screen's pixels across (a texel two of them) and
/// down (a row one), made by `term(bands, weight, mask)`.
fn csf_eye(ppd: f64, term: &dyn Fn((Band, Band), f64, [f64; 3]) -> Term) -> Vec<Term> {
    let mut terms = Vec::new();
    for (k, alpha) in crate::csf::alphas().into_iter().enumerate() {
        let mut mask = [0.0; 3];
        mask[k] = 1.0;
        let channel = if k == 0 { 1.0 } else { CHROMA_WEIGHT };
        for (w, sigma) in crate::csf::components(alpha, ppd) {
            if w < 1e-4 {
                continue;
            }
            let bands = (Band::gram_screen(TEXTURE_W, sigma), Band::gram(TEXTURE_H, sigma));
            terms.push(term(bands, channel * w, mask));
        }
    }
    terms
}

/// The source area-averaged to each exact far view's size (walls below
/// [`EXACT_BELOW`] rows), none without a shimmer weight: the same in every
/// working space, so the two searches of a picture share them.
pub(super) struct FarSources(Vec<image::RgbImage>);

impl FarSources {
    pub(super) fn new(src: &image::RgbImage, s: &Search) -> FarSources {
        if s.shimmer_weight == 0.0 {
            return FarSources(Vec::new());
        }
        let exact = WALL_HEIGHTS.clone().filter(|&h| h < EXACT_BELOW);
        FarSources(
            exact
                .map(|h| crate::resample::area_average(src, far_width(h) as u32, h))
                .collect(),
        )
    }
}

/// The objective's terms for source `src` (see `dbs`' module docs): the
/// static term, and with a shimmer weight the far views and the jump;
/// `far` is `src` at the exact far views' sizes, `work` takes a picture
/// to the working space, `t` is the start texture and `pw` the pens in the
/// working space.
pub(super) fn objective(
    src: &image::RgbImage,
    far: &FarSources,
    s: &Search,
    work: &dyn Fn(&image::RgbImage) -> Vec<[f64; 3]>,
    t: &[u8],
    pw: &[[f64; 3]; 4],
) -> Vec<Term> {
    let source = work(src);
    let identity = |n: usize| (0..n).collect::<Vec<_>>();
    let n_static = (TEXTURE_W * TEXTURE_H) as f64;
    const ALL: [f64; 3] = [1.0; 3];
    // A term whose view is the texture itself, with `BᵀB = ax ⊗ ay`.
    let whole = |bands: (Band, Band), weight: f64, target: Vec<[f64; 3]>, mask: [f64; 3]| {
        let view = vec![Part::new(1.0, identity(TEXTURE_W), identity(TEXTURE_H))];
        Term::with_bands((TEXTURE_W, TEXTURE_H), bands, weight, view, target, t, pw, mask)
    };
    // The eye's blur of σ texels across, 2σ rows down.
    let blur = |sigma: f64| (Band::gram(TEXTURE_W, sigma), Band::gram(TEXTURE_H, 2.0 * sigma));
    // The still picture: one term for an eye that blurs every channel
    // alike, one per channel for the opponent eye. With a shimmer weight,
    // STILL_MIX of it through the one blur: FLIP prefers the eye, and the
    // blurred CIEDE2000 (which the far views and the jump pull against)
    // the one blur.
    let one_blur = |weight: f64| whole(blur(s.blur), weight / n_static, source.clone(), ALL);
    let mut terms: Vec<Term> = match s.channel_blur {
        None => vec![one_blur(1.0)],
        Some(sigmas) => {
            let share = if s.shimmer_weight > 0.0 {
                1.0 - STILL_MIX
            } else {
                1.0
            };
            let mut eye: Vec<Term> = match s.csf {
                Some(ppd) => csf_eye(ppd, &|bands, weight, mask| {
                    whole(bands, share * weight / n_static, source.clone(), mask)
                }),
                None => (0..3)
                    .map(|k| {
                        let mut mask = [0.0; 3];
                        mask[k] = 1.0;
                        let weight = if k == 0 { 1.0 } else { CHROMA_WEIGHT };
                        let bands = if k == 0 {
                            blur(sigmas[k])
                        } else {
                            seen_through(s.display, sigmas[k])
                        };
                        whole(bands, share * weight / n_static, source.clone(), mask)
                    })
                    .collect(),
            };
            if share < 1.0 {
                eye.push(one_blur(1.0 - share));
            }
            eye
        }
    };
    if s.row_steps > 0.0 {
        // |D e|², D the step from each row to the next: Dᵀ D is the
        // second difference down (1 at the ends), nothing across.
        let n = TEXTURE_H;
        let mut dd = vec![0.0; n * n];
        for y in 0..n - 1 {
            dd[y * n + y] += 1.0;
            dd[(y + 1) * n + y + 1] += 1.0;
            dd[y * n + y + 1] -= 1.0;
            dd[(y + 1) * n + y] -= 1.0;
        }
        let mut id = vec![0.0; TEXTURE_W * TEXTURE_W];
        for x in 0..TEXTURE_W {
            id[x * TEXTURE_W + x] = 1.0;
        }
        let bands = (
            Band::from_dense(TEXTURE_W, &id, 0.0),
            Band::from_dense(n, &dd, 0.0),
        );
        terms.push(whole(bands, s.row_steps / n_static, source.clone(), ALL));
    }
    if s.shimmer_weight == 0.0 {
        return terms;
    }
    // Structure: the picture band-passed (the eye's luminance blur minus
    // one twice as wide) against the source's, a quadratic stand-in for
    // SSIM's structure term (Pang et al. 2008): the lines the jump would
    // smooth away. `|(B1 − B2) e|²` is three separable terms. Every
    // channel: on luminance alone it matched a grey's lines with red and
    // blue (a grey ramp's chroma 1.57).
    let s1 = s.channel_blur.map_or(s.blur, |c| c[0]);
    let s2 = 2.0 * s1;
    let cross = (
        Band::cross_gram(TEXTURE_W, s1, s2),
        Band::cross_gram(TEXTURE_H, 2.0 * s1, 2.0 * s2),
    );
    for (bands, k) in [(blur(s1), 1.0), (cross, -2.0), (blur(s2), 1.0)] {
        terms.push(whole(bands, STRUCTURE * k / n_static, source.clone(), ALL));
    }
    // Far views and the jump over every wall height (`heights`): walls
    // below EXACT_BELOW rows a term each on their own grid, the rest
    // grouped on the texture's.
    let shapes = Shapes::get(s.blur);
    let total = WALL_HEIGHTS.clone().count() as f64;
    let exact = WALL_HEIGHTS.clone().filter(|&h| h < EXACT_BELOW);
    for (h, picture) in exact.zip(&far.0) {
        let w = far_width(h);
        let target = work(picture);
        let n = (w * h as usize) as f64;
        terms.push(Term::new(
            (w, h as usize),
            s.blur,
            s.shimmer_weight * FAR_VIEWS / (total * n),
            vec![Part::new(1.0, far_cols(w), far_rows(h))],
            target,
            t,
            pw,
            ALL,
        ));
    }
    for ((kron, _), target) in shapes.far.iter().zip(shapes.far_targets(&source)) {
        let bands = (kron.ax.clone(), kron.ay.clone());
        terms.push(whole(
            bands,
            s.shimmer_weight * FAR_VIEWS * kron.share,
            target,
            ALL,
        ));
    }
    // The jump against a flat wall (the source's mean, which every jump
    // maps to nothing): the texture's own flicker, as the report's
    // shimmer counts it (see JUMP).
    let flat = vec![mean_colour(&source); source.len()];
    for kron in &shapes.jump {
        let bands = (kron.ax.clone(), kron.ay.clone());
        let weight = s.shimmer_weight * JUMP * kron.share / n_static;
        terms.push(whole(bands, weight, flat.clone(), ALL));
    }
    terms
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::metrics::mirror;

    /// The mirrored-edge filter with kernel `k` over `n` samples, dense.
    fn dense(n: usize, k: &[f64]) -> Vec<f64> {
        let kr = (k.len() / 2) as i64;
        let mut b = vec![0.0; n * n];
        for q in 0..n {
            for (o, &w) in k.iter().enumerate() {
                b[q * n + mirror(q as i64 + o as i64 - kr, n as i64) as usize] += w;
            }
        }
        b
    }

    fn product(n: usize, a: &[f64], b: &[f64]) -> Vec<f64> {
        let mut m = vec![0.0; n * n];
        for i in 0..n {
            for k in 0..n {
                for j in 0..n {
                    m[i * n + j] += a[i * n + k] * b[k * n + j];
                }
            }
        }
        m
    }

    #[test]
    fn the_eye_through_the_display_is_the_eye_after_the_display() {
        let sigma = crate::view::View::TV.opponent_sigmas()[2];
        // Without a display the bands are the eye's own.
        let (ax, ay) = seen_through(Display::Rgb, sigma);
        let (bx, by) = (Band::gram(TEXTURE_W, sigma), Band::gram(TEXTURE_H, 2.0 * sigma));
        assert_eq!((ax.r, ay.r), (bx.r, by.r));
        assert!(ax.m == bx.m && ay.m == by.m);
        // With PAL: BᵀB for B = (eye) · (display), each stage mirrored at
        // the edges, built densely.
        let (px, py) = seen_through(Display::Pal, sigma);
        for (n, band, eye, display) in [
            (TEXTURE_W, &px, gaussian(sigma), Display::Pal.chroma_across()),
            (
                TEXTURE_H,
                &py,
                gaussian(2.0 * sigma),
                Display::Pal.chroma_down().to_vec(),
            ),
        ] {
            let b = product(n, &dense(n, &eye), &dense(n, &display));
            let mut bt = vec![0.0; n * n];
            for i in 0..n {
                for j in 0..n {
                    bt[i * n + j] = b[j * n + i];
                }
            }
            let m = product(n, &bt, &b);
            for i in 0..n {
                for j in 0..n {
                    assert!((band.at(i, j) - m[i * n + j]).abs() < 1e-12, "{n}: ({i}, {j})");
                }
            }
        }
    }
}
