//! `crazy-tools report`: speed against error, measured.
//!
//! Two experiments, both on the project's own assets (or any given):
//!
//! * **Dithering** — every algorithm x colour distance x serpentine on/off,
//!   over every texture: median time per texture, PSNR against the 80x160
//!   source, PSNR and mean OKLab ΔE after a σ = 1 multicolor-pixel blur (how
//!   the eye sees a dither), and shimmer ([`metrics::shimmer`]) in excess of the
//!   source's. Optionally the same pictures through ImageMagick.
//! * **The engine** — fixed, fixed16, fixed16-dda and exact: time per frame, the error
//!   against exact over the preview's hard cases plus a seeded random walk,
//!   where the worst cases are, and how the cost grows with rays x steps and
//!   with map size.
//!
//! Everything but the timings is deterministic. The library computes the
//! numbers, the Markdown and the plots (PNG bytes); the CLI writes them.

pub mod metrics;
pub mod plot;

use crate::c64::bitmap::Texture;
use crate::c64::palette::Rgb;
use crate::c64::{TEXTURE_H, TEXTURE_W};

use crate::dither::{self, Distance, Method, Settings};
use crate::fixed::Fx;
use crate::map::{Map, MapSize};
use crate::measure::{EngineError, Worst, compare};
use crate::preview::{self, Scene, Textures};
use crate::raycast::{Camera, Engine, Pose, cast_frame};
use metrics::{Grid, ShimmerSpec, blur, mean_delta_e, psnr_of, shimmer, squared_error};
use std::fmt::Write as _;
use std::time::Instant;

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
    /// PSNR of the pooled squared error, dB.
    pub psnr: f64,
    /// The same after the blur.
    pub psnr_blur: f64,
    /// Mean ΔE_OK after the blur.
    pub de_blur: f64,
    /// Mean shimmer in excess of the source's (ΔE_OK per point and height step).
    pub shimmer: f64,
    /// An outside tool: its time is a whole process per picture, not
    /// comparable with the in-process times, so the time plot leaves it out.
    pub outside: bool,
}

/// One engine's results.
#[derive(Debug, Clone)]
pub struct EngineRow {
    /// The engine.
    pub engine: Engine,
    /// Median time per frame (160 rays + blaster), µs.
    pub frame_us: f64,
    /// Error against the exact engine.
    pub error: EngineError,
}

/// A point of the cost-growth measurement.
#[derive(Debug, Clone, Copy)]
pub struct CostPoint {
    /// Map side (64 or 128).
    pub map_side: usize,
    /// The step cap.
    pub max_steps: u32,
    /// Mean ray steps per frame (sum over the 160 columns).
    pub steps_per_frame: f64,
    /// Mean µs per frame, rays only.
    pub frame_us: f64,
}

/// All the numbers.
pub struct Report {
    /// Dithering rows.
    pub dither: Vec<DitherRow>,
    /// Engine rows.
    pub engines: Vec<EngineRow>,
    /// Cost growth.
    pub cost: Vec<CostPoint>,
    /// Poses the engine errors were measured on.
    pub poses: usize,
    /// Textures dithered.
    pub textures: usize,
    /// Notes (skipped tools, ...).
    pub notes: Vec<String>,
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

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    if v.is_empty() { 0.0 } else { v[v.len() / 2] }
}

/// Error metrics of textures against their sources.
fn quality(
    sources: &[Grid],
    textures: &[Texture],
    pens: &[Rgb; 4],
    spec: ShimmerSpec,
    source_shimmer: &[f64],
) -> (f64, f64, f64, f64) {
    let (mut se, mut se_b, mut n, mut de, mut sh) = (0.0, 0.0, 0, 0.0, 0.0);
    for ((src, tex), s0) in sources.iter().zip(textures).zip(source_shimmer) {
        let g = grid_of_texture(tex, pens);
        se += squared_error(src, &g);
        let (bs, bg) = (blur(src, 1.0), blur(&g, 1.0));
        se_b += squared_error(&bs, &bg);
        de += mean_delta_e(&bs, &bg);
        n += src.len() * 3;
        sh += shimmer(|x, y| pens[tex.pen(x, y) as usize].map(f64::from), spec) - s0;
    }
    let k = sources.len().max(1) as f64;
    (psnr_of(se, n), psnr_of(se_b, n), de / k, sh / k)
}

/// Runs both experiments.
pub fn run(input: &Input) -> Report {
    let q = input.quick;
    let spec = if q {
        ShimmerSpec {
            from: 40,
            to: 400,
            step: 8,
            column_step: 4,
        }
    } else {
        ShimmerSpec::default()
    };
    let sources: Vec<Grid> = input.sources.iter().map(|(_, i)| grid_of_image(i)).collect();
    let source_shimmer: Vec<f64> = {
        use rayon::prelude::*;
        input
            .sources
            .par_iter()
            .map(|(_, img)| shimmer(|x, y| img.get_pixel(x as u32, y as u32).0.map(f64::from), spec))
            .collect()
    };
    let distances: &[Distance] = if q {
        &[Distance::Srgb]
    } else {
        &[Distance::Srgb, Distance::Linear, Distance::Oklab]
    };
    let runs = if q { 3 } else { 7 };
    let mut configs = Vec::new();
    for &m in &Method::ALL {
        for &d in distances {
            for serp in [false, true] {
                configs.push((m, d, serp));
            }
        }
    }
    // Timings first and one at a time (the other core idle), then the
    // metrics in parallel.
    let mut timed: Vec<(usize, f64, Vec<Texture>)> = Vec::new();
    for (i, &(m, d, serp)) in configs.iter().enumerate() {
        let s = Settings {
            method: m,
            pens: input.pens,
            distance: d,
            serpentine: serp,
            ..Settings::default()
        };
        let mut per_texture = Vec::new();
        let mut out = Vec::new();
        for (_, img) in &input.sources {
            let mut times = Vec::with_capacity(runs);
            let mut t = Texture::default();
            for _ in 0..runs {
                let start = Instant::now();
                t = dither::dither(std::hint::black_box(img), &s);
                times.push(start.elapsed().as_secs_f64() * 1e6);
            }
            per_texture.push(median(times));
            out.push(t);
        }
        timed.push((i, median(per_texture), out));
    }
    let mut rows: Vec<DitherRow> = {
        use rayon::prelude::*;
        timed
            .par_iter()
            .map(|(i, time, textures)| {
                let (m, d, serp) = configs[*i];
                let (p, pb, de, sh) = quality(&sources, textures, &input.pens, spec, &source_shimmer);
                DitherRow {
                    name: m.name().to_string(),
                    distance: d,
                    serpentine: serp,
                    time_us: *time,
                    psnr: p,
                    psnr_blur: pb,
                    de_blur: de,
                    shimmer: sh,
                    outside: false,
                }
            })
            .collect()
    };
    let notes = input.notes.clone();
    for o in &input.outside {
        let (p, pb, de, sh) = quality(&sources, &o.textures, &input.pens, spec, &source_shimmer);
        rows.push(DitherRow {
            name: o.label.clone(),
            distance: Distance::Srgb,
            serpentine: false,
            time_us: o.ms_per_picture * 1000.0,
            psnr: p,
            psnr_blur: pb,
            de_blur: de,
            shimmer: sh,
            outside: true,
        });
    }

    let (engines, cost, poses) = engine_experiment(input);
    Report {
        dither: rows,
        engines,
        cost,
        poses,
        textures: input.sources.len(),
        notes,
    }
}

/// The preview's hard cases: axis-parallel looks, grid lines and corners,
/// near walls, the long hall, the border, every theta at the seed start.
pub fn hard_poses(map: &Map) -> Vec<Pose> {
    let p = |x: f64, y: f64, t: u8| Pose {
        x: Fx::from_f64(x),
        y: Fx::from_f64(y),
        theta: t,
    };
    let mut v = Vec::new();
    for t in 0..64u8 {
        v.push(Pose {
            theta: t,
            ..Pose::SEED_START
        });
        for (x, y) in [
            (3.0, 3.0),
            (2.0, 5.5),
            (1.05, 5.5),
            (2.5, 16.5),
            (1.01, 1.01),
            (9.0, 9.0),
            (20.0, 16.0),
        ] {
            v.push(p(x, y, t));
        }
    }
    v.retain(|q| {
        let (x, y) = (q.x.int(), q.y.int());
        x >= 0
            && y >= 0
            && (x as usize) < map.size.w
            && (y as usize) < map.size.h
            && map.at(x as usize, y as usize) == 0
    });
    v
}

/// A seeded random walk through free squares: turn or step forward.
pub fn random_walk(map: &Map, n: usize, seed: u64) -> Vec<Pose> {
    let mut z = seed | 1;
    let mut next = move || {
        z ^= z << 13;
        z ^= z >> 7;
        z ^= z << 17;
        z
    };
    let mut pose = Pose::SEED_START;
    let mut out = Vec::with_capacity(n);
    while out.len() < n {
        let r = next();
        if r % 3 == 0 {
            let turn = (r >> 8) % 7;
            pose.theta = ((pose.theta as u64 + 61 + turn) % 64) as u8;
        } else {
            let step = 16 + ((r >> 8) % 64) as i32; // 1/16 to 5/16 square
            let (dx, dy) = (
                crate::fixed::COS(pose.theta as usize).raw(),
                crate::fixed::SIN(pose.theta as usize).raw(),
            );
            let nx = pose.x.raw() + dx * step / 16384;
            let ny = pose.y.raw() + dy * step / 16384;
            let free = nx > 0 && ny > 0 && map.at((nx >> 8) as usize, (ny >> 8) as usize) == 0;
            if free {
                pose.x = Fx(nx);
                pose.y = Fx(ny);
            } else {
                pose.theta = (pose.theta + 16) % 64;
            }
        }
        out.push(pose);
    }
    out
}

fn engine_experiment(input: &Input) -> (Vec<EngineRow>, Vec<CostPoint>, usize) {
    let q = input.quick;
    let scene = &input.scene;
    let cam = Camera::default();
    let mut poses = hard_poses(&scene.map);
    poses.extend(random_walk(&scene.map, if q { 200 } else { 1000 }, 64));
    // A texture for every number so the blaster does real work.
    let mut textures = Textures::default();
    let pens: Vec<u8> = (0..TEXTURE_W * TEXTURE_H)
        .map(|i| ((i * 7 + i / 80) % 4) as u8)
        .collect();
    for n in 1..=236 {
        textures.add(n, Texture::from_pens(pens.clone()));
    }
    let timing_poses: Vec<Pose> = poses.iter().step_by(if q { 8 } else { 2 }).copied().collect();
    let mut rows = Vec::new();
    for engine in [Engine::Fixed, Engine::Fixed16, Engine::Fixed16Dda, Engine::Exact] {
        let mut bitmap = crate::c64::bitmap::ScreenBitmap::default();
        let mut times = Vec::new();
        for &p in &timing_poses {
            let start = Instant::now();
            let rays = preview::cast(scene, p, &cam, engine);
            preview::render_into(&mut bitmap, &rays, &textures);
            std::hint::black_box(&bitmap);
            times.push(start.elapsed().as_secs_f64() * 1e6);
        }
        let error = compare(&scene.map, &poses, &cam, engine, Engine::Exact);
        rows.push(EngineRow {
            engine,
            frame_us: median(times),
            error,
        });
    }
    // Cost growth: step caps on the demo map, and the demo map tiled to 128x128.
    let big = tile(&scene.map);
    let mut cost = Vec::new();
    let walk = random_walk(&scene.map, if q { 50 } else { 300 }, 7);
    for (side, m) in [(64, &scene.map), (128, &big)] {
        for max_steps in [2u32, 4, 8, 16, 32, 64] {
            let c = Camera { max_steps, ..cam };
            let mut steps = 0u64;
            let start = Instant::now();
            for &p in &walk {
                let cols = cast_frame(m, p, &c, Engine::Fixed);
                steps += cols.iter().map(|c| c.steps as u64).sum::<u64>();
            }
            let us = start.elapsed().as_secs_f64() * 1e6 / walk.len() as f64;
            cost.push(CostPoint {
                map_side: side,
                max_steps,
                steps_per_frame: steps as f64 / walk.len() as f64,
                frame_us: us,
            });
        }
    }
    (rows, cost, poses.len())
}

/// The map repeated 2x2 into a 128x128 map (its own borders stay inside).
pub fn tile(m: &Map) -> Map {
    let (w, h) = (m.size.w, m.size.h);
    let size = MapSize { w: 2 * w, h: 2 * h };
    let cells = (0..size.w * size.h)
        .map(|i| m.at((i % size.w) % w, (i / size.w) % h))
        .collect();
    Map { size, cells }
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

fn engine_name(e: Engine) -> String {
    use clap::ValueEnum;
    e.to_possible_value()
        .map(|v| v.get_name().to_string())
        .unwrap_or_default()
}

fn distance_name(d: Distance) -> &'static str {
    match d {
        Distance::Srgb => "srgb",
        Distance::Linear => "linear",
        Distance::Oklab => "oklab",
    }
}

fn fmt_db(v: f64) -> String {
    if v.is_finite() {
        format!("{v:.2}")
    } else {
        "inf".into()
    }
}

fn fmt_worst(w: &Option<Worst>) -> String {
    match w {
        Some(w) if w.value > 0.0 => format!(
            "`--pos {},{} --theta {}` column {}",
            w.pose.x, w.pose.y, w.pose.theta, w.column
        ),
        _ => "- (no error)".into(),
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

    /// The report as Markdown. `machine` describes the computer; `command`
    /// is what was run.
    pub fn markdown(&self, machine: &str, command: &str) -> String {
        let mut s = String::new();
        let _ = writeln!(s, "# crazy-tools report\n");
        let _ = writeln!(
            s,
            "Made by `{command}` on {machine}. Times are medians and vary from run to run; everything else is deterministic.\n"
        );
        let _ = writeln!(s, "## Dithering\n");
        let _ = writeln!(
            s,
            "{} textures (80x160), each dithered by every configuration. Columns:\n",
            self.textures
        );
        let _ = writeln!(
            s,
            "* **time** — median µs per texture, in process (median over textures of the median of repeated runs);"
        );
        let _ = writeln!(
            s,
            "* **PSNR** — of the pooled squared sRGB error against the 80x160 source, dB;"
        );
        let _ = writeln!(
            s,
            "* **PSNR blur / ΔE blur** — the same, and the mean OKLab ΔE (x100), after a Gaussian blur of σ = 1 multicolor pixel (1 texel across, 2 rows down) applied to both: roughly how the eye sees a dither;"
        );
        let _ = writeln!(
            s,
            "* **shimmer** — the texture scaled through the blaster's height tables to every height from 40 to 400 rows: the mean OKLab ΔE (x100) of what a fixed point of the wall shows at one height and the next, minus the same for the undithered source (see `src/report/metrics.rs`). 0 means no more flicker than the picture itself.\n"
        );
        let head = self.headline();
        let inproc: Vec<&&DitherRow> = head.iter().filter(|r| !r.outside).collect();
        let pts_time: Vec<(f64, f64)> = inproc.iter().map(|r| (r.time_us, r.de_blur)).collect();
        let pts_sh: Vec<(f64, f64)> = head.iter().map(|r| (r.shimmer, r.de_blur)).collect();
        let best_t: Vec<&str> = pareto(&pts_time)
            .iter()
            .map(|&i| inproc[i].name.as_str())
            .collect();
        let best_s: Vec<&str> = pareto(&pts_sh).iter().map(|&i| head[i].name.as_str()).collect();
        let _ = writeln!(
            s,
            "**Pareto-best** (srgb distance, raster order): for time against blurred error (in process only): {}; for shimmer against blurred error: {}.\n",
            best_t.join(", "),
            best_s.join(", ")
        );
        let _ = writeln!(
            s,
            "![error against time](dither-error-vs-time.png)\n\n![shimmer against error](dither-shimmer-vs-error.png)\n"
        );
        let _ = writeln!(
            s,
            "| algorithm | distance | serpentine | time µs | PSNR dB | PSNR blur dB | ΔE blur | shimmer |"
        );
        let _ = writeln!(s, "| --- | --- | --- | ---: | ---: | ---: | ---: | ---: |");
        for r in &self.dither {
            let _ = writeln!(
                s,
                "| {} | {} | {} | {:.1} | {} | {} | {:.2} | {:.3} |",
                r.name,
                distance_name(r.distance),
                if r.serpentine { "yes" } else { "no" },
                r.time_us,
                fmt_db(r.psnr),
                fmt_db(r.psnr_blur),
                r.de_blur,
                r.shimmer
            );
        }
        for n in &self.notes {
            let _ = writeln!(s, "\nNote: {n}");
        }
        let _ = writeln!(s, "\n## The engine\n");
        let _ = writeln!(
            s,
            "Error against `--engine exact` over {} poses: the preview's hard cases (axis-parallel looks, positions on grid lines and corners, walls nearer than a quarter square, the long hall, the border, every theta) and a seeded random walk through the demo map. Height error is relative, `|h - h_exact| / h_exact`; texture error in columns. Time: one frame (160 rays + blaster), median.\n",
            self.poses
        );
        let _ = writeln!(
            s,
            "| engine | frame µs | different square | height mean | height p99 | height worst | tex mean | tex p99 | tex worst | tex off > 1 |"
        );
        let _ = writeln!(
            s,
            "| --- | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: |"
        );
        for r in &self.engines {
            let e = &r.error;
            let _ = writeln!(
                s,
                "| {} | {:.1} | {:.3}% | {:.3}% | {:.2}% | {:.2}% | {:.2} | {} | {} | {:.1}% |",
                engine_name(r.engine),
                r.frame_us,
                100.0 * e.mismatch_share(),
                100.0 * e.height_mean(),
                100.0 * e.height_quantile(0.99),
                100.0 * e.height_quantile(1.0),
                e.tex_mean(),
                e.tex_quantile(0.99),
                e.tex_quantile(1.0),
                100.0 * e.tex_over_one()
            );
        }
        let _ = writeln!(
            s,
            "\nWhere the worst cases are (look at one with `crazy-tools preview --pos X,Y --theta T --dump-rays rays.csv`):\n"
        );
        for r in &self.engines {
            let e = &r.error;
            let _ = writeln!(
                s,
                "* {}: worst height at {}; worst texture column at {}; first different square at {}.",
                engine_name(r.engine),
                fmt_worst(&e.worst_height),
                fmt_worst(&e.worst_tex),
                fmt_worst(&e.first_mismatch)
            );
        }
        let _ = writeln!(s, "\n### Cost against work\n");
        let _ = writeln!(
            s,
            "Rays only, fixed engine, a seeded walk; the step cap varied, on the demo map and on it tiled to 128x128. Time per ray step should stay flat: the cost grows as the work does.\n"
        );
        let _ = writeln!(s, "![cost](engine-cost.png)\n");
        let _ = writeln!(
            s,
            "| map | max steps | steps per frame | µs per frame | ns per step |"
        );
        let _ = writeln!(s, "| --- | ---: | ---: | ---: | ---: |");
        for c in &self.cost {
            let _ = writeln!(
                s,
                "| {0}x{0} | {1} | {2:.0} | {3:.2} | {4:.2} |",
                c.map_side,
                c.max_steps,
                c.steps_per_frame,
                c.frame_us,
                1000.0 * c.frame_us / c.steps_per_frame.max(1.0)
            );
        }
        s
    }
}

/// Snaps an outside tool's 80x160 picture to the nearest pen.
pub fn snap(img: &image::RgbImage, pens: &[Rgb; 4]) -> Texture {
    let pal = pens.map(|p| p.map(f64::from));
    Texture::from_pens(
        img.pixels()
            .map(|p| crate::dither::colour::nearest(p.0.map(f64::from), &pal) as u8)
            .collect(),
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
