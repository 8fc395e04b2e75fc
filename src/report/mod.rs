//! `crazy-tools report`: speed against error, measured.
//!
//! Two experiments, both on the project's own assets (or any given):
//!
//! * [`dithering`] — every algorithm x colour distance x serpentine on/off,
//!   over every texture: median time per texture, PSNR against the 80x160
//!   source, PSNR and mean OKLab ΔE after a σ = 1 multicolor-pixel blur (how
//!   the eye sees a dither), and shimmer ([`crate::far::shimmer`]) in excess of
//!   the source's. Optionally the same pictures through ImageMagick.
//! * [`engines`] — fixed, fixed16, fixed16-dda and exact: time per frame,
//!   the error against exact over the hard cases plus a seeded random walk
//!   ([`crate::poses`]), where the worst cases are, and how the cost grows
//!   with rays x steps and with map size.
//!
//! Everything but the timings is deterministic. The library computes the
//! numbers, the Markdown ([`markdown`]) and the plots (PNG bytes, [`plot`]);
//! the CLI writes them.

pub mod artefacts;
mod axes;
pub mod dithering;
pub mod engines;
pub mod fronts;
pub mod labels;
pub mod markdown;
pub mod pairs;
pub mod plot;
pub mod sheet;
pub mod targets;
pub mod text;

use crate::c64::bitmap::Texture;
use crate::c64::palette::Rgb;
use crate::dither::dbs::Search;
use crate::dither::{Distance, Method, Mode, Settings, dither};
use crate::scene::Scene;
pub use dithering::{DitherRow, Quality};
pub use engines::{CostPoint, EngineRow, Engines};
use rayon::prelude::*;

/// What the report is run on.
pub struct Input {
    /// Source pictures, already 80x160, with names.
    pub sources: Vec<(String, image::RgbImage)>,
    /// The screen's four colours.
    pub pens: [Rgb; 4],
    /// The map and key for the engine part.
    pub scene: Scene,
    /// The smaller run CI uses.
    pub quick: bool,
    /// The distance `dbs` searches for (the judges' are fixed: FLIP at 28
    /// and 56 pixels per degree).
    pub view: crate::view::View,
    /// The screen the judges see both pictures on (`dbs` searches for the
    /// eye alone: seeing through PAL made no measurable difference,
    /// docs/dither.md).
    pub display: crate::display::Display,
    /// Results of an outside tool, when one ran (the CLI runs it).
    pub outside: Vec<OutsideResult>,
    /// Notes for the report (an outside tool skipped, and why).
    pub notes: Vec<String>,
}

/// One outside tool's output for every source, as textures.
pub struct OutsideResult {
    /// How the tool was run, for the table.
    pub label: String,
    /// Milliseconds per picture, the whole process.
    pub ms_per_picture: f64,
    /// The tool's pictures, snapped to the nearest pen.
    pub textures: Vec<Texture>,
}

/// All the numbers.
pub struct Report {
    /// Dithering rows.
    pub dither: Vec<DitherRow>,
    /// The pictures of `dither-compare.png`.
    pub compare: Vec<plot::CompareRow>,
    /// The engine experiment.
    pub engines: Engines,
    /// Textures dithered.
    pub textures: usize,
    /// Notes (skipped tools, ...).
    pub notes: Vec<String>,
    /// The heights the shimmer was measured at.
    pub shimmer: crate::far::ShimmerSpec,
    /// The distance `dbs` searched for.
    pub view: crate::view::View,
    /// The screen the judges saw through.
    pub display: crate::display::Display,
}

/// Runs both experiments; `progress` is called [`steps`] times as the work
/// goes on (the CLI draws a bar with it).
pub fn run(input: &Input, progress: &(dyn Fn() + Sync)) -> Report {
    let dither = dithering::run(input, progress);
    let compare = compare_rows(input);
    let engines = engines::run(input);
    progress();
    Report {
        dither,
        compare,
        engines,
        textures: input.sources.len(),
        notes: input.notes.clone(),
        shimmer: dithering::shimmer_spec(input.quick),
        view: input.view,
        display: input.display,
    }
}

impl Report {
    /// The rows the plots show: one per algorithm, default distance, no
    /// serpentine (plus outside tools).
    pub fn headline(&self) -> Vec<&DitherRow> {
        self.dither
            .iter()
            .filter(|r| r.distance == Distance::Srgb && !r.serpentine)
            .collect()
    }

    /// The report as Markdown (see [`markdown::markdown`]).
    pub fn markdown(&self, machine: &str, command: &str) -> String {
        markdown::markdown(self, machine, command)
    }
}

/// Three pictures (wood, marble and the smiley when the sources have them)
/// by Floyd–Steinberg, nearest, and `dbs` without and with the shimmer
/// terms.
fn compare_rows(input: &Input) -> Vec<plot::CompareRow> {
    let mut picked: Vec<&(String, image::RgbImage)> = ["wood", "marble512", "smiley"]
        .iter()
        .filter_map(|n| input.sources.iter().find(|(name, _)| name == n))
        .collect();
    for s in &input.sources {
        if picked.len() < 3 && !picked.iter().any(|p| p.0 == s.0) {
            picked.push(s);
        }
    }
    let modes = [
        ("floyd-steinberg", Mode::method(Method::FloydSteinberg)),
        ("nearest", Mode::method(Method::Nearest)),
        (
            "dbs",
            Mode::Dbs(Search {
                channel_blur: Some(input.view.opponent_sigmas()),
                ..Search::default()
            }),
        ),
        (
            "dbs W=1",
            Mode::Dbs(Search {
                shimmer_weight: 1.0,
                ..Search::default()
            }),
        ),
    ];
    picked
        .par_iter()
        .map(|(name, img)| plot::CompareRow {
            name: name.clone(),
            textures: modes
                .iter()
                .map(|(label, mode)| {
                    let s = Settings {
                        mode: *mode,
                        pens: input.pens,
                    };
                    (label.to_string(), dither(img, &s))
                })
                .collect(),
        })
        .collect()
}

/// How many times [`run`] calls its `progress`.
pub fn steps(input: &Input) -> u64 {
    dithering::steps(input) + 1
}

/// The median (upper median for an even count; 0 for none).
pub fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    if v.is_empty() { 0.0 } else { v[v.len() / 2] }
}

/// The points not dominated on both (lower is better) axes.
pub fn pareto(points: &[(f64, f64)]) -> Vec<usize> {
    (0..points.len())
        .filter(|&i| {
            !points.iter().enumerate().any(|(j, q)| {
                j != i && q.0 <= points[i].0 && q.1 <= points[i].1 && (q.0 < points[i].0 || q.1 < points[i].1)
            })
        })
        .collect()
}

/// An outside tool's 80x160 picture as a texture: each pixel its nearest
/// pen (the `nearest` algorithm).
pub fn snap(img: &image::RgbImage, pens: &[Rgb; 4]) -> Texture {
    dither(
        img,
        &Settings {
            pens: *pens,
            ..Settings::method(Method::Nearest)
        },
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn pareto_keeps_the_undominated() {
        let pts = [(1.0, 5.0), (2.0, 2.0), (3.0, 3.0), (5.0, 1.0), (2.0, 2.0)];
        assert_eq!(pareto(&pts), vec![0, 1, 3, 4]);
    }
}
