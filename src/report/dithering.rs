//! The dithering experiment: every algorithm x colour distance x serpentine
//! on/off, over every source picture, timed and measured.

use super::{Input, artefacts, median};
use crate::c64::bitmap::Texture;
use crate::c64::palette::Rgb;
use crate::c64::{TEXTURE_H, TEXTURE_W};
use crate::colour::srgb_to_oklab;
use crate::display::Display;
use crate::dither::dbs::Search;
use crate::dither::{self, Distance, Method, Mode, OnePass, Settings};
use crate::far::{FarWalls, ShimmerSpec, shimmer};
use crate::metrics::{
    EYE_SIGMA, Grid, blur, flip, grid_of_image, grid_of_texture, lab, psnr_of, squared_error,
};
use crate::view::View;
use palette::Lab;
use palette::color_difference::Ciede2000;
use rayon::prelude::*;
use std::time::Instant;

/// How close a set of textures is to their sources, averaged over them.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Quality {
    /// PSNR of the pooled squared sRGB error, dB.
    pub psnr: f64,
    /// The same after the blur.
    pub psnr_blur: f64,
    /// Mean CIEDE2000 after the blur: the headline error.
    pub de2000_blur: f64,
    /// Mean ΔE_OK (x100) after the blur.
    pub de_blur: f64,
    /// Mean far-wall error ([`crate::far::far_wall_error`]), ΔE00.
    pub far_wall: f64,
    /// Mean shimmer in excess of the source's (blurred ΔE_OK x100 between
    /// walls of heights h and h+1).
    pub shimmer: f64,
    /// Mean FLIP ([`crate::metrics::flip`]) at the TV's 28 and at 56 pixels
    /// per degree: the independent judge (`None` without the `flip`
    /// feature).
    pub flip: [Option<f64>; 2],
    /// FLIP at 28 ppd of walls at 40–150 rows ([`artefacts::wall_flip`]).
    pub wall_flip: Option<f64>,
    /// Hiss: the texture's mean lightness spread where the source is flat
    /// ([`artefacts::flat_spread`], pooled over the pictures; L*).
    pub flat_spread: f64,
    /// Streaks: row-to-row over column-to-column error steps
    /// ([`artefacts::error_steps`], pooled).
    pub streaks: f64,
    /// Structure: mean SSIM of the luma the eye sees
    /// ([`artefacts::structure`]; 1 is the picture's own).
    pub structure: f64,
    /// Casts: the blurred chroma of a grey ramp's texture
    /// ([`artefacts::grey_ramp`], [`artefacts::chroma`]; `None` for an
    /// outside tool).
    pub grey_chroma: Option<f64>,
}

/// The views FLIP judges at: [`View::TV`] (the headline) and [`View::FAR`].
pub const FLIP_VIEWS: [View; 2] = [View::TV, View::FAR];

/// One dithering configuration's results, averaged over the textures.
#[derive(Debug, Clone)]
pub struct DitherRow {
    /// Algorithm (or the outside tool's label).
    pub name: String,
    /// Colour distance.
    pub distance: Distance,
    /// Serpentine scan.
    pub serpentine: bool,
    /// Median time per texture over textures of the per-texture medians, µs.
    pub time_us: f64,
    /// The error against the sources.
    pub quality: Quality,
    /// An outside tool: its time is a whole process per picture, not
    /// comparable with the in-process times, so the time plot leaves it out.
    pub outside: bool,
}

/// The sources as the metrics take them, with their own shimmer.
struct Sources {
    /// The pictures as read (the far walls are the blaster's own: no
    /// display between).
    images: Vec<image::RgbImage>,
    grids: Vec<Grid>,
    /// Each source blurred, that in OKLab and in CIELAB, and its far walls.
    blurred: Vec<Grid>,
    oklab: Vec<Vec<[f64; 3]>>,
    lab: Vec<Vec<Lab<palette::white_point::D65, f64>>>,
    far: Vec<FarWalls>,
    shimmer: Vec<f64>,
    spec: ShimmerSpec,
    /// The screen the judges see through (the far walls and the shimmer
    /// are the blaster's own).
    display: Display,
}

impl Sources {
    fn new(input: &Input, spec: ShimmerSpec) -> Sources {
        let size = (TEXTURE_W, TEXTURE_H);
        let grids: Vec<Grid> = input
            .sources
            .iter()
            .map(|(_, i)| input.display.show(&grid_of_image(i), size))
            .collect();
        let blurred: Vec<Grid> = grids.par_iter().map(|g| blur(g, EYE_SIGMA)).collect();
        Sources {
            oklab: blurred
                .par_iter()
                .map(|b| b.iter().map(|&c| srgb_to_oklab(c)).collect())
                .collect(),
            lab: blurred
                .par_iter()
                .map(|b| b.iter().map(|&c| lab(c)).collect())
                .collect(),
            far: input.sources.par_iter().map(|(_, i)| FarWalls::new(i)).collect(),
            blurred,
            grids,
            images: input.sources.iter().map(|(_, i)| i.clone()).collect(),
            shimmer: input
                .sources
                .par_iter()
                .map(|(_, img)| shimmer(|x, y| img.get_pixel(x as u32, y as u32).0.map(f64::from), spec))
                .collect(),
            spec,
            display: input.display,
        }
    }

    /// The error metrics of `textures` against the sources.
    fn quality(&self, textures: &[Texture], grey: Option<&Texture>, pens: &[Rgb; 4]) -> Quality {
        let (mut se, mut se_b, mut n, mut de, mut de00, mut far, mut sh) = (0.0, 0.0, 0, 0.0, 0.0, 0.0, 0.0);
        let mut flips = [Some(0.0); 2];
        let (mut wall_flip, mut flat, mut flat_n, mut steps, mut structure) =
            (Some(0.0), 0.0, 0, [0.0; 2], 0.0);
        for (i, (src, tex)) in self.grids.iter().zip(textures).enumerate() {
            let g = self
                .display
                .show(&grid_of_texture(tex, pens), (TEXTURE_W, TEXTURE_H));
            let colour = |x: usize, y: usize| pens[tex.pen(x, y) as usize].map(f64::from);
            se += squared_error(src, &g);
            let bg = blur(&g, EYE_SIGMA);
            se_b += squared_error(&self.blurred[i], &bg);
            let count = bg.len() as f64;
            de += 100.0
                * bg.iter()
                    .zip(&self.oklab[i])
                    .map(|(&c, r)| {
                        let p = srgb_to_oklab(c);
                        ((p[0] - r[0]).powi(2) + (p[1] - r[1]).powi(2) + (p[2] - r[2]).powi(2)).sqrt()
                    })
                    .sum::<f64>()
                / count;
            de00 += bg
                .iter()
                .zip(&self.lab[i])
                .map(|(&c, r)| lab(c).difference(*r))
                .sum::<f64>()
                / count;
            far += self.far[i].error(colour);
            n += src.len() * 3;
            sh += shimmer(colour, self.spec) - self.shimmer[i];
            for (sum, view) in flips.iter_mut().zip(FLIP_VIEWS) {
                let f = flip(src, &g, (TEXTURE_W, TEXTURE_H), view);
                *sum = sum.zip(f).map(|(a, b)| a + b);
            }
            let wf = artefacts::wall_flip(&self.images[i], colour);
            wall_flip = wall_flip.zip(wf).map(|(a, b)| a + b);
            let (fs, fn_) = artefacts::flat_spread(src, &g);
            (flat, flat_n) = (flat + fs, flat_n + fn_);
            let [r, c] = artefacts::error_steps(src, &g);
            steps = [steps[0] + r, steps[1] + c];
            structure += artefacts::structure(src, &g, View::TV);
        }
        let k = self.grids.len().max(1) as f64;
        Quality {
            psnr: psnr_of(se, n),
            psnr_blur: psnr_of(se_b, n),
            de2000_blur: de00 / k,
            de_blur: de / k,
            far_wall: far / k,
            shimmer: sh / k,
            flip: flips.map(|f| f.map(|v| v / k)),
            wall_flip: wall_flip.map(|v| v / k),
            flat_spread: flat / flat_n.max(1) as f64,
            streaks: steps[0] / steps[1].max(f64::MIN_POSITIVE),
            structure: structure / k,
            grey_chroma: grey.map(|t| artefacts::chroma(&grid_of_texture(t, pens))),
        }
    }
}

/// The shimmer weights of the report's `dbs` rows.
pub const DBS_WEIGHTS: [f64; 4] = [0.0, 0.5, 1.0, 2.0];

/// The heights the shimmer is measured at: four pairs with `--quick`, ten
/// otherwise.
pub fn shimmer_spec(quick: bool) -> ShimmerSpec {
    if quick {
        ShimmerSpec::QUICK
    } else {
        ShimmerSpec::default()
    }
}

/// Runs the experiment: timings first and one at a time (the other core
/// idle), then the metrics in parallel; outside tools' results last.
/// `progress` is told of each configuration timed and each one measured
/// (`total` is [`steps`]).
pub fn run(input: &Input, progress: &(dyn Fn() + Sync)) -> Vec<DitherRow> {
    let q = input.quick;
    let spec = shimmer_spec(q);
    let sources = Sources::new(input, spec);
    let runs = if q { 3 } else { 7 };
    let configs = configs(q, input.view);
    let ramp = artefacts::grey_ramp();
    let timed: Vec<(f64, Vec<Texture>, Texture)> = configs
        .iter()
        .map(|&(mode, _)| {
            let s = Settings {
                mode,
                pens: input.pens,
            };
            // The search takes milliseconds: one run is a steady time.
            let runs = if matches!(mode, Mode::Dbs(_)) { 1 } else { runs };
            let mut per_texture = Vec::new();
            let mut out = Vec::new();
            for (_, img) in &input.sources {
                let mut times = Vec::with_capacity(runs);
                let mut tex = Texture::default();
                for _ in 0..runs {
                    let start = Instant::now();
                    tex = dither::dither(std::hint::black_box(img), &s);
                    times.push(start.elapsed().as_secs_f64() * 1e6);
                }
                per_texture.push(median(times));
                out.push(tex);
            }
            progress();
            (median(per_texture), out, dither::dither(&ramp, &s))
        })
        .collect();
    let mut rows: Vec<DitherRow> = configs
        .par_iter()
        .zip(&timed)
        .map(|((mode, name), (time, textures, grey))| {
            let quality = sources.quality(textures, Some(grey), &input.pens);
            progress();
            let (distance, serpentine) = match mode {
                Mode::OnePass(t) => (t.distance, t.serpentine),
                Mode::Dbs(_) | Mode::Seed(_) => (Distance::Srgb, false),
            };
            let name = name.clone();
            DitherRow {
                name,
                distance,
                serpentine,
                time_us: *time,
                quality,
                outside: false,
            }
        })
        .collect();
    for o in &input.outside {
        progress();
        rows.push(DitherRow {
            name: o.label.clone(),
            distance: Distance::Srgb,
            serpentine: false,
            time_us: o.ms_per_picture * 1000.0,
            quality: sources.quality(&o.textures, None, &input.pens),
            outside: true,
        });
    }
    rows
}

/// The calm setting (issue 34), as a texture list's line says it: the eye
/// with a measured tail at `near`'s 13 ppd, flat areas within 20 CIEDE2000
/// of a pen held to it, and the row-step term at 0.025. Set on the tuning
/// half of the photos (`cargo run --release --example calm_trial`,
/// docs/dither.md); the report's row "dbs calm".
pub const CALM_OPTIONS: &str = "-a dbs --eye csf --view near --calm 20 --row-steps 0.025";

/// The eyes of the report's other still `dbs` rows: the opponent eye at
/// these distances (pixels per degree: `near`, two between, `far`)...
pub const EYE_VIEWS: [f64; 4] = [13.0, 20.0, 40.0, 56.0];

/// ... and one blur for every channel at these σ (texels; `--blur`).
pub const EYE_BLURS: [f64; 3] = [0.25, 0.5, 1.0];

/// The configurations with their rows' names: every one-pass algorithm x
/// distance x serpentine (srgb only when `quick`), `dbs` at each of
/// [`DBS_WEIGHTS`] ("dbs W=1"), the calm setting ([`CALM_OPTIONS`], "dbs
/// calm"), then still `dbs` with the eyes of
/// [`EYE_VIEWS`] ("dbs view=13") and [`EYE_BLURS`] ("dbs blur=0.5"): the
/// still search's front of FLIP against blurred CIEDE2000.
fn configs(quick: bool, view: View) -> Vec<(Mode, String)> {
    let distances: &[Distance] = if quick { &[Distance::Srgb] } else { &Distance::ALL };
    let mut configs = Vec::new();
    for m in Method::ALL {
        for &distance in distances {
            for serpentine in [false, true] {
                let mode = Mode::OnePass(OnePass {
                    method: m,
                    distance,
                    serpentine,
                    ..OnePass::default()
                });
                configs.push((mode, m.name().to_string()));
            }
        }
    }
    for w in DBS_WEIGHTS {
        let s = Search {
            shimmer_weight: w,
            channel_blur: Some(view.opponent_sigmas()),
            ..Search::default()
        };
        configs.push((Mode::Dbs(s), format!("dbs W={w}")));
    }
    let tokens: Vec<&str> = CALM_OPTIONS.split_whitespace().collect();
    let calm = crate::dither::options::Options::parse(&tokens)
        .and_then(|o| o.mode().map_err(|e| (0, e)))
        .expect("CALM_OPTIONS are a list line's options");
    configs.push((calm, super::targets::CALM.to_string()));
    for ppd in EYE_VIEWS {
        let s = Search {
            channel_blur: Some(View { ppd }.opponent_sigmas()),
            ..Search::default()
        };
        configs.push((Mode::Dbs(s), format!("dbs view={ppd}")));
    }
    for blur in EYE_BLURS {
        let s = Search {
            blur,
            channel_blur: None,
            ..Search::default()
        };
        configs.push((Mode::Dbs(s), format!("dbs blur={blur}")));
    }
    configs
}

/// How many times [`run`] calls `progress`.
pub fn steps(input: &Input) -> u64 {
    2 * configs(input.quick, input.view).len() as u64 + input.outside.len() as u64
}
