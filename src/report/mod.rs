//! `crazy-tools report`: speed against error, measured.
//!
//! Two experiments, both on the project's own assets (or any given):
//!
//! * [`dithering`] — every algorithm x colour distance x serpentine on/off,
//!   over every texture: median time per texture, PSNR against the 80x160
//!   source, PSNR and mean OKLab ΔE after a σ = 1 multicolor-pixel blur (how
//!   the eye sees a dither), and shimmer ([`crate::metrics::shimmer`]) in excess of
//!   the source's. Optionally the same pictures through ImageMagick.
//! * [`engines`] — fixed, fixed16, fixed16-dda and exact: time per frame,
//!   the error against exact over the hard cases plus a seeded random walk
//!   ([`crate::poses`]), where the worst cases are, and how the cost grows
//!   with rays x steps and with map size.
//!
//! Everything but the timings is deterministic. The library computes the
//! numbers, the Markdown ([`markdown`]) and the plots (PNG bytes, [`plot`]);
//! the CLI writes them.

pub mod dithering;
pub mod engines;
pub mod markdown;
pub mod plot;

use crate::c64::bitmap::Texture;
use crate::c64::palette::Rgb;
use crate::dither::{Distance, Method, Settings, dither};
use crate::scene::Scene;
pub use dithering::{DitherRow, Quality};
pub use engines::{CostPoint, EngineRow, Engines};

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
    /// The engine experiment.
    pub engines: Engines,
    /// Textures dithered.
    pub textures: usize,
    /// Notes (skipped tools, ...).
    pub notes: Vec<String>,
}

/// Runs both experiments.
pub fn run(input: &Input) -> Report {
    Report {
        dither: dithering::run(input),
        engines: engines::run(input),
        textures: input.sources.len(),
        notes: input.notes.clone(),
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
