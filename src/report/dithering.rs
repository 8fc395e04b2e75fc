//! The dithering experiment: every algorithm x colour distance x serpentine
//! on/off, over every source picture, timed and measured.

use super::{Input, median};
use crate::c64::bitmap::Texture;
use crate::c64::palette::Rgb;
use crate::dither::{self, Distance, Method, Mode, Settings, Textbook};
use crate::metrics::{Grid, ShimmerSpec, blur, mean_delta_e, psnr_of, shimmer, squared_error};
use rayon::prelude::*;
use std::time::Instant;

/// How close a set of textures is to their sources, averaged over them.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Quality {
    /// PSNR of the pooled squared sRGB error, dB.
    pub psnr: f64,
    /// The same after the blur.
    pub psnr_blur: f64,
    /// Mean ΔE_OK (x100) after the blur.
    pub de_blur: f64,
    /// Mean shimmer in excess of the source's (ΔE_OK per point and height step).
    pub shimmer: f64,
}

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
    grids: Vec<Grid>,
    shimmer: Vec<f64>,
    spec: ShimmerSpec,
}

fn grid_of_image(img: &image::RgbImage) -> Grid {
    img.pixels().map(|p| p.0.map(f64::from)).collect()
}

fn grid_of_texture(t: &Texture, pens: &[Rgb; 4]) -> Grid {
    t.pens()
        .iter()
        .map(|&p| pens[p as usize].map(f64::from))
        .collect()
}

impl Sources {
    fn new(input: &Input, spec: ShimmerSpec) -> Sources {
        Sources {
            grids: input.sources.iter().map(|(_, i)| grid_of_image(i)).collect(),
            shimmer: input
                .sources
                .par_iter()
                .map(|(_, img)| shimmer(|x, y| img.get_pixel(x as u32, y as u32).0.map(f64::from), spec))
                .collect(),
            spec,
        }
    }

    /// The error metrics of `textures` against the sources.
    fn quality(&self, textures: &[Texture], pens: &[Rgb; 4]) -> Quality {
        let (mut se, mut se_b, mut n, mut de, mut sh) = (0.0, 0.0, 0, 0.0, 0.0);
        for ((src, tex), s0) in self.grids.iter().zip(textures).zip(&self.shimmer) {
            let g = grid_of_texture(tex, pens);
            se += squared_error(src, &g);
            let (bs, bg) = (blur(src, 1.0), blur(&g, 1.0));
            se_b += squared_error(&bs, &bg);
            de += mean_delta_e(&bs, &bg);
            n += src.len() * 3;
            sh += shimmer(|x, y| pens[tex.pen(x, y) as usize].map(f64::from), self.spec) - s0;
        }
        let k = self.grids.len().max(1) as f64;
        Quality {
            psnr: psnr_of(se, n),
            psnr_blur: psnr_of(se_b, n),
            de_blur: de / k,
            shimmer: sh / k,
        }
    }
}

/// Runs the experiment: timings first and one at a time (the other core
/// idle), then the metrics in parallel; outside tools' results last.
pub fn run(input: &Input) -> Vec<DitherRow> {
    let q = input.quick;
    let spec = if q {
        ShimmerSpec::QUICK
    } else {
        ShimmerSpec::default()
    };
    let sources = Sources::new(input, spec);
    let distances: &[Distance] = if q { &[Distance::Srgb] } else { &Distance::ALL };
    let runs = if q { 3 } else { 7 };
    let mut configs = Vec::new();
    for m in Method::ALL {
        for &distance in distances {
            for serpentine in [false, true] {
                configs.push(Textbook {
                    method: m,
                    distance,
                    serpentine,
                    ..Textbook::default()
                });
            }
        }
    }
    let timed: Vec<(f64, Vec<Texture>)> = configs
        .iter()
        .map(|&t| {
            let s = Settings {
                mode: Mode::Textbook(t),
                pens: input.pens,
            };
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
            (median(per_texture), out)
        })
        .collect();
    let mut rows: Vec<DitherRow> = configs
        .par_iter()
        .zip(&timed)
        .map(|(t, (time, textures))| DitherRow {
            name: t.method.name().to_string(),
            distance: t.distance,
            serpentine: t.serpentine,
            time_us: *time,
            quality: sources.quality(textures, &input.pens),
            outside: false,
        })
        .collect();
    for o in &input.outside {
        rows.push(DitherRow {
            name: o.label.clone(),
            distance: Distance::Srgb,
            serpentine: false,
            time_us: o.ms_per_picture * 1000.0,
            quality: sources.quality(&o.textures, &input.pens),
            outside: true,
        });
    }
    rows
}
