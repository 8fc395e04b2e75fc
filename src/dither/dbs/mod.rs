//! `-a dbs`: direct binary search (Analoui and Allebach 1992; Lieberman and
//! Allebach 1997), the halftoning quality reference, for four pens.
//!
//! Not in the seed: its `dither_test.m` (appendix A.2) has one-pass kernels
//! only, and it complains that dithered textures shimmer when the blaster
//! scales them. With 12,800 pixels and four pens a texture can be searched
//! for instead: start from a one-pass dither, then change pixels (and swap
//! neighbours) while the error the eye sees goes down.
//!
//! # The objective
//! A sum of quadratic terms, each `w · |B (target − V t)|²`: `t` the texture
//! in the working space, `V` a linear view of it (a selection of texture
//! pixels), `B` the eye's blur on the view's grid ([`crate::metrics::gaussian`], σ
//! texels across and 2σ rows down — the same length on screen, since a
//! multicolor pixel is twice as wide as a row is tall — with mirrored edges
//! exactly as the report's scoring blurs).
//!
//! * **static**: the texture itself against the source (weight 1): the
//!   opponent eye, one term per channel; with a shimmer weight half of
//!   it ([`STILL_MIX`]) through the one σ blur instead, and a
//!   **structure** term ([`STRUCTURE`]): the picture band-passed (the
//!   eye's luminance blur minus one twice as wide) against the source's,
//!   so the lines the jump would smooth away stay;
//! * **far views** (`--shimmer-weight W` > 0, weight `FAR_VIEWS · W`): the
//!   texture as the blaster shows a face-on wall of every height of
//!   [`WALL_HEIGHTS`](crate::far::WALL_HEIGHTS) (16..159 rows) — its
//!   height table's rows, the engine's columns — against the source
//!   area-averaged to that size, so far walls look like the picture;
//! * **the jump** (weight `JUMP · W`): the wall at every height h and at
//!   h+1, each brought back to the 80x160 grid, differenced: the
//!   texture's own flicker (against a flat wall, which no jump changes),
//!   what the report's shimmer counts, at every height instead of ten.
//!
//! Far views and jumps over 144 heights are grouped into a few separable
//! terms on the texture's grid (module `heights`, with the approximation's
//! bound). Each term's squared error is a mean per grid pixel, averaged
//! over the heights. The working space is YCbCr (ITU-R BT.601, full range, equal
//! weights): a fixed linear map of sRGB in which blurred squared error
//! tracks the report's blurred CIEDE2000 better than sRGB does. At every
//! weight a second search runs in CIELAB linearised at the picture's
//! mean colour (the sRGB → CIELAB Jacobian there), and the result with the
//! lower blurred CIEDE2000 is kept: each space wins on about half of the
//! demo's pictures, and the pair lowers the mean by a further 2.4 points of
//! the 13% gain over Floyd–Steinberg (docs/dither.md).
//!
//! # The arithmetic
//! Each term keeps `e = target − V t` and its correlation `c = Aᵀ… = BᵀB e`
//! (`BᵀB` is separable and banded: one matrix per axis). Changing pixel p by
//! `d` (the difference of two pens) changes the term by
//! `w (−2 d·(Vᵀc)_p + |d|² (VᵀBᵀBV)_pp)`: O(1) per alternative pen.
//! Swapping p and a neighbour r adds the cross term `(VᵀBᵀBV)_pr`.
//! Accepting a move updates `e` at the view pixels p appears in and `c`
//! within the band around them. The terms whose view is the texture itself
//! (the still picture, the structure, the grouped far views and jumps) keep
//! one field between them, `Σ w c`: a pixel's linear part is one read, and
//! a move spreads into one array. The Gram entries and which far views show
//! which pixel do not depend on the picture: they are built once per
//! setting (module `geometry`). Blocks nothing near has changed are
//! skipped (module `dirty`).
//!
//! # The search
//! Raster passes; at each pixel the best of the three other pens and of
//! swaps with the right and lower neighbour is taken if it lowers the
//! objective (ties: the first found, pens in order, toggles before swaps).
//! The objective falls with every accepted move, so the search ends; it
//! stops when a pass changes nothing or after `max_passes`. Serial and in a
//! fixed order: the same bytes on every machine and thread count.

mod calm;
mod dirty;
mod geometry;
mod heights;
mod objective;
mod search;
mod space;
mod stencil;
pub mod tables;
mod term;

use super::Method;
use crate::c64::bitmap::Texture;
use crate::c64::palette::Rgb;
use objective::FarSources;
use search::search_core;
use space::{YCBCR, lab_jacobian, mean_colour, prefers};

/// The search's options.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Search {
    /// σ of the eye's blur, in multicolor pixels (σ texels across, 2σ rows
    /// down).
    pub blur: f64,
    /// Upper bound on raster passes.
    pub max_passes: u32,
    /// Weight of the far views and the jump (0: the static picture alone).
    pub shimmer_weight: f64,
    /// The one-pass algorithm the search starts from.
    pub start: Method,
    /// σ of the eye's blur of luminance, red–green and blue–yellow, in
    /// multicolor pixels as `blur` is ([`crate::view::View::opponent_sigmas`]);
    /// `None`: `blur` for all three. Each working space applies them to its
    /// own channels (Y, Cr, Cb; L*, a*, b*). The still search only: with
    /// a shimmer weight the still term is blurred by `blur`.
    pub channel_blur: Option<[f64; 3]>,
    /// The screen between the texture and the eye: the opponent eye's
    /// colour channels see through its chroma filters (YCbCr's Cb and Cr
    /// exactly, CIELAB's a* and b* as close stand-ins). Only with
    /// `channel_blur`.
    pub display: crate::display::Display,
    /// The still eye as contrast sensitivity with a measured tail
    /// ([`crate::csf`]) at this many pixels per degree, sampled on the
    /// screen's grid, in place of `channel_blur`'s Gaussian lobes (`None`:
    /// the lobes). The still search only, and only with `channel_blur`
    /// set (one blur for every channel has no eye to replace).
    pub csf: Option<f64>,
    /// Calm: where the source is flat and a pen is within this CIEDE2000
    /// of it, that pen, left alone by the search; and where the source is
    /// grey, grey pens only (module `calm`; 0: off).
    pub calm: f64,
    /// Weight of the row-step term: the error's steps from each row to the
    /// next, squared (0: off). Alternating rows are what a search hides its
    /// error in when its eye blurs rows more than columns: viewers call
    /// them streaks.
    pub row_steps: f64,
}

impl Search {
    /// Default σ: the report's eye ([`crate::metrics::EYE_SIGMA`]).
    pub const BLUR: f64 = 1.0;
    /// Default pass bound.
    pub const MAX_PASSES: u32 = 16;
}

impl Default for Search {
    fn default() -> Self {
        Search {
            blur: Search::BLUR,
            max_passes: Search::MAX_PASSES,
            shimmer_weight: 0.0,
            start: Method::Atkinson,
            channel_blur: Some(crate::view::View::TV.opponent_sigmas()),
            display: crate::display::Display::Rgb,
            csf: None,
            calm: 0.0,
            row_steps: 0.0,
        }
    }
}

/// The opponent eye's colour channels' weight against luminance's. At 1
/// the narrow luminance band makes the search match a grey's luminance with
/// red and blue (greybrick's blurred chroma 1.67); at 1.5 greys stay black
/// and grey (1.5 at most, `greys_stay_neutral_at_every_weight`) and on the
/// 40 demo pictures FLIP and blurred CIEDE2000 both fall a little (28 ppd
/// 0.3243 → 0.3241, 56 ppd 0.3099 → 0.3097, ΔE00 7.350 → 7.293; `cargo run
/// --release --example eye_trial -- viewtv`); at 2 and 3 FLIP rises.
pub const CHROMA_WEIGHT: f64 = 1.5;

/// The far views' weight per unit of `--shimmer-weight`. Set with
/// [`JUMP`], [`STRUCTURE`] and [`STILL_MIX`] (below).
pub const FAR_VIEWS: f64 = 5.0;

/// The jump's weight per unit of `--shimmer-weight`.
///
/// The jump is measured against a flat wall (the source's mean colour,
/// which no jump changes): the texture's own flicker, which is what the
/// report's shimmer counts beyond the source's. Against the source's own
/// jump, as before, a photo's own aliasing was a target to match: at the
/// weights of then (far views 3, jump
/// 2.5, structure 2), FLIP 28 / still blurred CIEDE2000 / far walls /
/// shimmer against Floyd–Steinberg at W = 1 (`cargo run --release
/// --example wall_trial -- fs 1`, and with `DIR=assets/photos`): drawings
/// 0.985 / 0.947 / 0.921 / 0.690 against a flat wall's 0.997 / 0.949 /
/// 0.911 / 0.547; photos 0.984 / 0.617 / 0.581 / 0.764 against 0.998 /
/// 0.634 / 0.584 / 0.670. The shimmer that frees is spent on far views.
pub const JUMP: f64 = 2.7;

/// With a shimmer weight, the weight of the structure term: the picture
/// band-passed by the eye's luminance blur minus one twice as wide. It
/// brings FLIP down and costs far walls: at W = 1 on the 40 demo pictures
/// (as for [`JUMP`]), with far views 4.75 and jump 2.6, structure 3 gave
/// 1.000 / 0.937 / 0.898 / 0.678, 3.25 gave 0.997 / 0.936 / 0.900 /
/// 0.677. The photos' structure (`structure_trial`, the mean SSIM of the
/// seen luminance; Floyd–Steinberg 0.513, plain dbs 0.600): 0.385 without
/// the term and 0.450 at 2 with the weights of then (the jump against the
/// source's), 0.431 with these.
pub const STRUCTURE: f64 = 3.75;

/// With a shimmer weight, the share of the still term seen through the
/// one `blur` rather than the opponent eye.
///
/// This, [`FAR_VIEWS`], [`JUMP`] and [`STRUCTURE`] were set on the 40
/// demo pictures and the 11 photos together (`cargo run --release
/// --example wall_trial -- fs 1`, and with `DIR=assets/photos`) to meet
/// the wall setting's four targets (FLIP 28 ≤ 1.0x, still ≤ 0.95x, far
/// walls ≤ 0.9x, shimmer ≤ 0.75x Floyd–Steinberg's) on both: these give
/// drawings 0.999 / 0.939 / 0.899 / 0.673, photos 0.988 / 0.600 / 0.556 /
/// 0.737. The edge is narrow: FLIP and far walls pull against each other
/// on the drawings, shimmer on the photos against both. Far views 5, jump
/// 2.7, structure 3.5 and 0.35 of the still term through the one blur:
/// drawings 0.999 / 0.938 / 0.898 / 0.675, photos' shimmer 0.745; far
/// views 5, jump 2.8, structure 3.75, 0.4 of it: drawings 0.998 / 0.940 /
/// 0.901 / 0.660. Far views 4.5, jump 2.6, structure 3, a quarter:
/// drawings 0.998 / 0.938 / 0.900 / 0.670, photos 0.989 / 0.598 / 0.557 /
/// 0.737. With the weights of then (far views 3, jump 2.5 against
/// the source's jump, structure 2), none of the still term through the
/// one blur gave 0.983 / 0.945 / 0.922 / 0.696, a quarter 0.985 / 0.946 /
/// 0.920 / 0.691, all of it 0.995 / 0.951 / 0.915 / 0.667.
pub const STILL_MIX: f64 = 0.5;

/// What the search did.
#[derive(Debug, Clone, PartialEq)]
pub struct Stats {
    /// The objective at the start and after each pass.
    pub objective: Vec<f64>,
    /// Moves accepted in each pass.
    pub moves: Vec<usize>,
}

/// The search from a 80x160 sRGB source; see the module docs.
pub fn search(src: &image::RgbImage, pens: &[Rgb; 4], s: &Search) -> (Texture, Stats) {
    // YCbCr holds blue–yellow (Cb) before red–green (Cr).
    let ycbcr = Search {
        channel_blur: s.channel_blur.map(|[l, rg, by]| [l, by, rg]),
        ..*s
    };
    // Search in YCbCr and in CIELAB linearised at the picture's mean
    // colour, and keep whichever the eye's measure prefers: each wins on
    // about half the pictures, and with a shimmer weight YCbCr alone can
    // turn greys red and blue (a wall term may prefer two pens close in
    // luminance to black and grey far apart; CIELAB weighs the chroma that
    // costs). The two searches are independent: side by side on two cores
    // (which cannot change either result).
    let source = crate::metrics::grid_of_image(src);
    let far = FarSources::new(src, s);
    let (ycbcr, lab) = rayon::join(
        || search_core(src, &far, pens, &ycbcr, &YCBCR, true),
        || search_core(src, &far, pens, s, &lab_jacobian(mean_colour(&source)), true),
    );
    if prefers(&source, pens, &lab.0, &ycbcr.0) {
        lab
    } else {
        ycbcr
    }
}

/// [`search`] with squared error measured after the linear map `space`.
pub fn search_in(
    src: &image::RgbImage,
    pens: &[Rgb; 4],
    s: &Search,
    space: &[[f64; 3]; 3],
) -> (Texture, Stats) {
    search_core(src, &FarSources::new(src, s), pens, s, space, true)
}

#[cfg(test)]
mod tests {
    use super::space::apply;
    use super::term::Band;
    use super::*;
    use crate::c64::{TEXTURE_H, TEXTURE_W};
    use crate::dither::Settings;
    use crate::dither::source::{Alpha, Fit};
    use crate::metrics::{self, Grid};
    use image::RgbImage;

    fn demo(name: &str) -> RgbImage {
        let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("assets")
            .join(name);
        crate::dither::source::read_picture(&path, Fit::Stretch, Alpha::Over([0; 3])).unwrap()
    }

    fn pens() -> [Rgb; 4] {
        Settings::default().pens
    }

    #[test]
    fn the_objective_never_rises_and_the_search_stops_within_its_bound() {
        for (name, w) in [("wood.png", 0.0), ("marble512.png", 0.0), ("smiley.png", 1.0)] {
            let img = demo(name);
            for max_passes in [3, Search::MAX_PASSES] {
                let s = Search {
                    max_passes,
                    shimmer_weight: w,
                    ..Search::default()
                };
                let (_, stats) = search_in(&img, &pens(), &s, &YCBCR);
                assert!(stats.moves.len() <= max_passes as usize, "{name}");
                assert_eq!(stats.objective.len(), stats.moves.len() + 1);
                for (pass, o) in stats.objective.windows(2).enumerate() {
                    assert!(
                        o[1] <= o[0] * (1.0 + 1e-12),
                        "{name} pass {pass}: {} -> {}",
                        o[0],
                        o[1]
                    );
                }
                assert!(
                    stats.moves[0] > 0 && stats.objective.last() < stats.objective.first(),
                    "{name}"
                );
                // Stopping early means a pass changed nothing.
                if stats.moves.len() < max_passes as usize {
                    assert_eq!(stats.moves.last(), Some(&0), "{name}");
                }
            }
        }
    }

    #[test]
    fn skipping_unchanged_blocks_changes_nothing() {
        // The same pens and the same moves, pass by pass, with and without
        // the skip (the static search; far views reach beyond it, `dirty`).
        for name in ["wood.png", "greybrick.png", "smiley.png", "letterK.png"] {
            let img = demo(name);
            let s = Search::default();
            let far = objective::FarSources::new(&img, &s);
            let (a, sa) = search_core(&img, &far, &pens(), &s, &YCBCR, true);
            let (b, sb) = search_core(&img, &far, &pens(), &s, &YCBCR, false);
            assert_eq!(a.pens(), b.pens(), "{name}");
            assert_eq!(sa.moves, sb.moves, "{name}");
        }
    }

    #[test]
    fn the_calm_eye_falls_stops_and_keeps_its_pins() {
        // The eye with a tail, calm pins and the row-step term: the
        // objective never rises, the search ends within its bound, every
        // held pixel is its pen, and with the skip off the same pens.
        let s = Search {
            csf: Some(13.0),
            calm: 20.0,
            row_steps: 0.025,
            ..Search::default()
        };
        for name in ["greybrick.png", "smiley.png"] {
            let img = demo(name);
            let (t, stats) = search_in(&img, &pens(), &s, &YCBCR);
            assert!(stats.moves.len() <= s.max_passes as usize);
            for o in stats.objective.windows(2) {
                assert!(o[1] <= o[0] * (1.0 + 1e-12), "{name}: {} -> {}", o[0], o[1]);
            }
            let allowed = calm::allowed(&img, &pens(), true);
            let pins: Vec<Option<u8>> = calm::pins(&img, &pens(), s.calm)
                .into_iter()
                .zip(&allowed)
                .map(|(pin, ok)| pin.filter(|&pen| ok[pen as usize]))
                .collect();
            for (p, ok) in allowed.iter().enumerate() {
                assert!(
                    ok[t.pens()[p] as usize],
                    "{name}: pixel {p} has a pen its grey forbids"
                );
            }
            let held = pins.iter().filter(|p| p.is_some()).count();
            assert!(held > 0, "{name}: nothing held");
            for (p, pin) in pins.iter().enumerate() {
                if let Some(pen) = pin {
                    assert_eq!(t.pens()[p], *pen, "{name}: pixel {p}");
                }
            }
            let far = objective::FarSources::new(&img, &s);
            let (a, _) = search_core(&img, &far, &pens(), &s, &YCBCR, true);
            let (b, _) = search_core(&img, &far, &pens(), &s, &YCBCR, false);
            assert_eq!(a.pens(), b.pens(), "{name}");
        }
    }

    #[test]
    fn the_row_step_term_lowers_the_steps_it_counts() {
        // Against the same search without it, on a photo-like drawing:
        // the error's summed squared row steps fall.
        let img = demo("marble512.png");
        let steps = |t: &Texture| {
            let p = t.pens();
            let work = |c: [u8; 3]| apply(&YCBCR, c.map(f64::from));
            let e: Vec<[f64; 3]> = img
                .pixels()
                .zip(p)
                .map(|(s, &k)| {
                    let (a, b) = (work(s.0), work(pens()[k as usize]));
                    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
                })
                .collect();
            (0..TEXTURE_W * (TEXTURE_H - 1))
                .map(|i| {
                    (0..3)
                        .map(|k| (e[i + TEXTURE_W][k] - e[i][k]).powi(2))
                        .sum::<f64>()
                })
                .sum::<f64>()
        };
        let base = Search {
            csf: Some(13.0),
            ..Search::default()
        };
        let with = Search {
            row_steps: 0.05,
            ..base
        };
        let (a, b) = (
            search_in(&img, &pens(), &base, &YCBCR).0,
            search_in(&img, &pens(), &with, &YCBCR).0,
        );
        assert!(steps(&b) < 0.9 * steps(&a), "{} {}", steps(&b), steps(&a));
    }

    #[test]
    fn the_objective_kept_by_the_fields_is_the_blurred_error() {
        // The incremental fields agree with the objective computed afresh:
        // one blur for every channel, and one for each.
        let img = demo("greystone.png");
        let s = Search {
            channel_blur: None,
            ..Search::default()
        };
        let (t, stats) = search_in(&img, &pens(), &s, &YCBCR);
        let work = |c: [f64; 3]| apply(&YCBCR, c);
        let src: Grid = img.pixels().map(|p| work(p.0.map(f64::from))).collect();
        let tex: Grid = t
            .pens()
            .iter()
            .map(|&p| work(pens()[p as usize].map(f64::from)))
            .collect();
        let e: Grid = src
            .iter()
            .zip(&tex)
            .map(|(a, b)| [a[0] - b[0], a[1] - b[1], a[2] - b[2]])
            .collect();
        let b = metrics::blur(&e, s.blur);
        let fresh = b
            .iter()
            .map(|v| v[0] * v[0] + v[1] * v[1] + v[2] * v[2])
            .sum::<f64>()
            / 12800.0;
        let kept = *stats.objective.last().unwrap();
        assert!((fresh - kept).abs() < 1e-9 * fresh, "{fresh} vs {kept}");
    }

    /// The objective's terms for `img` with setting `s` in YCbCr, at
    /// texture `t`.
    fn ycbcr_objective(img: &RgbImage, s: &Search, t: &[u8]) -> Vec<term::Term> {
        let work = |c: [f64; 3]| apply(&YCBCR, c);
        let pw = pens().map(|p| work(p.map(f64::from)));
        let to_work =
            |img: &RgbImage| -> Vec<[f64; 3]> { img.pixels().map(|p| work(p.0.map(f64::from))).collect() };
        let far = objective::FarSources::new(img, s);
        objective::objective(img, &far, s, &to_work, t, &pw)
    }

    #[test]
    fn the_crosses_by_column_and_row_are_each_pixels_own_bit_for_bit() {
        // Geometry takes every term's (VᵀBᵀBV)_pr from its column and row
        // factors: the same bits as summing them at each pixel, far views
        // and jumps included.
        let img = demo("wood.png");
        let s = Search {
            shimmer_weight: 1.0,
            ..Search::default()
        };
        let t = vec![1u8; TEXTURE_W * TEXTURE_H];
        let terms = ycbcr_objective(&img, &s, &t);
        for term in &terms {
            let c = term.crosses();
            for (dx, dy) in [(0, 0), (1, 0), (0, 1)] {
                let mut row = vec![0.0; TEXTURE_W - dx];
                for y in 0..TEXTURE_H - dy {
                    c.row_at(y, dx, dy, &mut row);
                    for (x, a) in row.iter().enumerate() {
                        let (p, r) = (y * TEXTURE_W + x, (y + dy) * TEXTURE_W + x + dx);
                        let want = term.cross(p, r).to_bits();
                        assert_eq!(c.at_xy(x, y, dx, dy).to_bits(), want, "pixel {p}, {r}");
                        assert_eq!(a.to_bits(), want, "row {y}: pixel {p}, {r}");
                    }
                }
            }
        }
    }

    #[test]
    fn the_kept_objective_is_the_results_own_with_the_wall_terms() {
        // The search keeps the objective as the sum of its moves' changes,
        // through the shared field and the far views' own: it equals the
        // objective of the finished texture built afresh, far views, jump
        // and structure included.
        let img = demo("smiley.png");
        let s = Search {
            shimmer_weight: 1.0,
            ..Search::default()
        };
        let (t, stats) = search_in(&img, &pens(), &s, &YCBCR);
        let terms = ycbcr_objective(&img, &s, t.pens());
        let fresh: f64 = terms.iter().map(term::Term::value).sum();
        let kept = *stats.objective.last().unwrap();
        assert!(stats.moves.iter().sum::<usize>() > 0);
        assert!((fresh - kept).abs() < 1e-9 * fresh, "{fresh} vs {kept}");
    }

    #[test]
    fn the_stencil_spreads_what_its_terms_spread_one_by_one() {
        let img = demo("greybrick.png");
        let s = Search {
            shimmer_weight: 1.0,
            ..Search::default()
        };
        let mut terms = ycbcr_objective(&img, &s, &[0; 12800]);
        let identity: Vec<usize> = (0..terms.len()).filter(|&i| terms[i].identity).collect();
        let st = stencil::Stencil::build(&terms, &identity).expect("a stencil at W = 1");
        // The eye's three, the one blur, the structure's three.
        assert_eq!((identity.len(), st.terms.len()), (13, 7));
        // Not the still eye alone: three one-channel terms are cheaper apart.
        let still: Vec<usize> = identity.iter().copied().take(3).collect();
        assert!(stencil::Stencil::build(&terms, &still).is_none());
        let d = [0.7, -0.3, 0.2];
        for p in [40 * 80 + 40, 12 * 80 + 6, 147 * 80 + 73] {
            assert!(st.reaches(p));
            let (mut a, mut b) = (vec![[0.0; 3]; 12800], vec![[0.0; 3]; 12800]);
            st.spread(&mut a, p, d);
            for &i in &st.terms {
                let (dm, w) = (terms[i].masked(d), terms[i].weight);
                terms[i].spread(&mut b, p, dm, w);
            }
            let top = b.iter().flatten().fold(0.0f64, |m, v| m.max(v.abs()));
            let worst = a
                .iter()
                .flatten()
                .zip(b.iter().flatten())
                .fold(0.0f64, |m, (x, y)| m.max((x - y).abs()));
            assert!(top > 0.0 && worst <= 1e-12 * top, "{p}: {worst} of {top}");
        }
        assert!(!st.reaches(5 * 80 + 40) && !st.reaches(40 * 80 + 2));
    }

    #[test]
    fn a_picture_made_of_the_pens_comes_back_unchanged() {
        let p = pens();
        let img = RgbImage::from_fn(80, 160, |x, y| {
            image::Rgb(p[((x / 3 + y / 5 + x * y / 40) % 4) as usize])
        });
        // (With the shimmer terms zero static error is no longer the
        // optimum: far views of it can do better.)
        let (t, stats) = search(&img, &p, &Search::default());
        let want: Vec<u8> = (0..12800u32)
            .map(|i| ((i % 80 / 3 + i / 80 / 5 + (i % 80) * (i / 80) / 40) % 4) as u8)
            .collect();
        assert!(t.pens() == want.as_slice(), "the texture changed");
        assert_eq!(stats.moves, [0], "zero error is optimal: nothing to change");
    }

    #[test]
    fn a_flat_colour_halfway_between_two_pens_is_an_even_fine_mix() {
        let p: [Rgb; 4] = [[0, 0, 0], [254, 254, 254], [255, 0, 0], [0, 0, 255]];
        let img = RgbImage::from_pixel(80, 160, image::Rgb([127, 127, 127]));
        let (t, _) = search(&img, &p, &Search::default());
        let count = |k: u8| t.pens().iter().filter(|&&q| q == k).count();
        let (black, white) = (count(0), count(1));
        assert_eq!(black + white, 12800, "only the two pens");
        assert!(
            (black as f64 / 6400.0 - 1.0).abs() <= 0.02,
            "{black} black, {white} white"
        );
        for row in t.pens().chunks(80) {
            let longest = row.chunk_by(|a, b| a == b).map(<[u8]>::len).max().unwrap();
            assert!(longest <= 3, "a run of {longest}: {row:?}");
        }
    }

    #[test]
    fn the_shimmer_weight_brings_far_walls_closer_to_the_picture() {
        let p = pens();
        fn colours(t: &Texture, p: [Rgb; 4]) -> impl Fn(usize, usize) -> [f64; 3] + '_ {
            move |x, y| p[t.pen(x, y) as usize].map(f64::from)
        }
        // Every picture of the demo, as the Makefile dithers it.
        let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("assets");
        let mut names: Vec<String> = std::fs::read_dir(dir)
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .filter(|n| n.ends_with(".png"))
            .collect();
        names.sort();
        assert!(names.len() >= 40);
        use rayon::prelude::*;
        let rows: Vec<[f64; 4]> = names
            .par_iter()
            .map(|name| {
                let img = demo(name);
                let (still, _) = search(&img, &p, &Search::default());
                let moving = search(
                    &img,
                    &p,
                    &Search {
                        shimmer_weight: 1.0,
                        ..Search::default()
                    },
                )
                .0;
                let spec = crate::far::ShimmerSpec::default();
                [
                    crate::far::far_wall_error(&img, colours(&still, p)),
                    crate::far::far_wall_error(&img, colours(&moving, p)),
                    crate::far::shimmer(colours(&still, p), spec),
                    crate::far::shimmer(colours(&moving, p), spec),
                ]
            })
            .collect();
        let sum = |k: usize| rows.iter().map(|r| r[k]).sum::<f64>();
        let (far_still, far_moving, still_sum, moving_sum) = (sum(0), sum(1), sum(2), sum(3));
        assert!(
            far_moving < far_still,
            "far-wall error {far_moving} with W = 1, {far_still} with 0"
        );
        assert!(
            moving_sum < 0.9 * still_sum,
            "shimmer {moving_sum} with W = 1, {still_sum} with 0"
        );
    }

    /// Neutral stays neutral: a grey ramp, and the demo's grey brick, with
    /// the default pens (black, red, blue, light grey) in the default
    /// palette's colours and in Pepto's, at every shimmer weight: the mean
    /// blurred CIELAB chroma of the texture stays within 1.5 of the
    /// picture's own (red and blue are not mixed into greys; with Pepto's
    /// pens at W = 1 the ramp's was 1.99 before the grey rule).
    #[test]
    fn greys_stay_neutral_at_every_weight() {
        use crate::c64::palette::PEPTO;
        let pepto = [PEPTO[0], PEPTO[2], PEPTO[6], PEPTO[15]];
        for p in [pens(), pepto] {
            greys_stay_neutral_with(p);
        }
    }

    fn greys_stay_neutral_with(p: [Rgb; 4]) {
        let chroma = |g: &Grid| -> f64 {
            let b = metrics::blur(g, 1.0);
            b.iter()
                .map(|&c| {
                    let l = metrics::lab(c);
                    (l.a * l.a + l.b * l.b).sqrt()
                })
                .sum::<f64>()
                / b.len() as f64
        };
        let ramp = RgbImage::from_fn(80, 160, |_, y| {
            let v = (y * 187 / 159) as u8;
            image::Rgb([v, v, v])
        });
        for (name, img) in [("a grey ramp", ramp), ("greybrick.png", demo("greybrick.png"))] {
            let own = chroma(&img.pixels().map(|q| q.0.map(f64::from)).collect());
            for w in [0.0, 0.5, 1.0, 2.0] {
                let s = Search {
                    shimmer_weight: w,
                    ..Search::default()
                };
                let t = search(&img, &p, &s).0;
                let g: Grid = t.pens().iter().map(|&k| p[k as usize].map(f64::from)).collect();
                let c = chroma(&g);
                assert!(
                    c <= own + 1.5,
                    "{name} at W = {w} with {p:?}: chroma {c:.2}, the picture's {own:.2}"
                );
            }
        }
    }

    #[test]
    fn the_cross_band_is_the_symmetric_part_of_two_blurs_product() {
        // Dense B1 and B2 (the mirrored rule); (B1ᵀB2 + B2ᵀB1)/2 entry
        // by entry. In the interior B1ᵀB2 is symmetric already, so the
        // structure term's `sym(X) ⊗ sym(Y)` equals `sym(X ⊗ Y)` there.
        for (n, s1, s2) in [(80usize, 0.5, 1.0), (160, 1.0, 2.0)] {
            let (b1, b2) = (Band::blur_matrix(n, s1), Band::blur_matrix(n, s2));
            let band = Band::cross_gram(n, s1, s2);
            for i in 0..n {
                for j in 0..n {
                    let ij: f64 = (0..n).map(|q| b1[q * n + i] * b2[q * n + j]).sum();
                    let ji: f64 = (0..n).map(|q| b1[q * n + j] * b2[q * n + i]).sum();
                    assert!((band.at(i, j) - (ij + ji) / 2.0).abs() < 1e-12, "n {n} ({i},{j})");
                    if i.min(j) > 12 && i.max(j) + 12 < n {
                        assert!((ij - ji).abs() < 1e-12, "interior ({i},{j})");
                    }
                }
            }
        }
    }

    #[test]
    fn the_band_is_the_gram_matrix_of_the_mirrored_blur() {
        // Dense B from the same rule, BᵀB compared entry by entry.
        for (n, sigma) in [(80usize, 1.0), (20, 2.0), (160, 2.0)] {
            let b = Band::blur_matrix(n, sigma);
            // A blur keeps a flat line flat: each output's weights sum to 1.
            for q in 0..n {
                assert!((b[q * n..(q + 1) * n].iter().sum::<f64>() - 1.0).abs() < 1e-12);
            }
            let band = Band::gram(n, sigma);
            for i in 0..n {
                for j in 0..n {
                    let want: f64 = (0..n).map(|q| b[q * n + i] * b[q * n + j]).sum();
                    assert!((band.at(i, j) - want).abs() < 1e-12, "n {n} ({i},{j})");
                }
            }
        }
    }
}
