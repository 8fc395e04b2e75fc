//! The report as Markdown: prose blocks as templates, tables as [`Table`]s.

use super::{Report, pareto, targets};
use crate::measure::Worst;
use std::fmt::{self, Write as _};

/// A Markdown table: a header, an alignment per column, rows of cells.
pub struct Table {
    head: Vec<&'static str>,
    right: Vec<bool>,
    rows: Vec<Vec<String>>,
}

impl Table {
    /// A table with these columns; a name ending in `>` is right-aligned
    /// (the `>` is not shown).
    pub fn new(columns: &[&'static str]) -> Table {
        Table {
            head: columns.iter().map(|c| c.trim_end_matches('>')).collect(),
            right: columns.iter().map(|c| c.ends_with('>')).collect(),
            rows: Vec::new(),
        }
    }

    /// Adds a row (as many cells as columns).
    pub fn row(&mut self, cells: Vec<String>) {
        debug_assert_eq!(cells.len(), self.head.len());
        self.rows.push(cells);
    }
}

impl fmt::Display for Table {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        writeln!(f, "| {} |", self.head.join(" | "))?;
        let rule: Vec<&str> = self
            .right
            .iter()
            .map(|&r| if r { "---:" } else { "---" })
            .collect();
        writeln!(f, "| {} |", rule.join(" | "))?;
        for r in &self.rows {
            writeln!(f, "| {} |", r.join(" | "))?;
        }
        Ok(())
    }
}

const INTRO: &str = "# crazy-tools report

Made by `{command}` on {machine}. Times are medians and vary from run to run; everything else is deterministic.
";

const PAL_NOTE: &str = " The judges (PSNR, FLIP and the blurred errors) see source and texture alike through a PAL decoder (`--display pal`: U and V low-passed to 1.3 MHz against the 7.88 MHz dot clock, and the delay line's average of each line's chroma with the line before's); the far walls and the shimmer are the blaster's own.";

const DITHER_INTRO: &str = "## Dithering

{textures} textures (80x160), each dithered by every configuration; `dbs` searches for the eye at {view}.{display} Columns:

* **time** — median µs per texture, in process (median over textures of the median of repeated runs; `dbs` runs once per texture);
* **PSNR** — of the pooled squared sRGB error against the 80x160 source, dB;
* **FLIP 28** and **FLIP 56** — the headline, an independent judge: FLIP (Andersson et al., HPG 2020; NVIDIA's reference code through the `nv-flip` crate), the mean per-pixel error in [0, 1] of source against texture, each texel shown two pixels wide (160x160), seen at 28 pixels per degree (a PAL TV at about 2 m, `--view tv`) and at 56 (the same TV at about 4 m, `--view far`); lower is better;
* **ΔE00 blur** — the search's own measure: the mean CIEDE2000 between source and texture after a Gaussian blur of σ = 1 multicolor pixel (1 texel across, 2 rows down) applied to both in sRGB values, roughly how the eye sees a dither; **PSNR blur** and **ΔE_OK blur** (OKLab x100) are the same comparison in other units;
* **far wall** — the texture as the blaster shows a face-on wall 40, 56, 80 and 112 rows high (its height tables' rows, the engine's columns) against the source area-averaged to that size, both blurred: the mean ΔE00 (`far::far_wall_error`);
* **shimmer** — for the heights h = {heights} rows, a sample of the heights a wall takes (`dbs` sees every one from 16 to 159): the wall at h and at h+1 brought back to 80x160 (nearest) and blurred: the mean OKLab ΔE (x100) between the two, minus the same for the undithered source (`far::shimmer`). 0 means no more flicker than the picture itself.

**Pareto-best** (srgb distance, raster order): for time against blurred error (in process only): {best_time}; for shimmer against blurred error: {best_shimmer}.

![error against time](dither-error-vs-time.png)

![shimmer against error](dither-shimmer-vs-error.png)
";

const DBS_INTRO: &str = "### The search against its shimmer weight and its eye

`-a dbs --shimmer-weight W`: the static error, the far-wall error and the shimmer as W rises (W = 0 is the still picture alone), and the still search with other eyes, beside Floyd–Steinberg (FS) and as ratios to its figures. `dither-compare.png` shows three demo textures by each, full size and as far walls of 56 and 40 rows.

![comparison](dither-compare.png)

The weight as two fronts: FLIP at 28 pixels per degree, and the far-wall error, against shimmer, every weight beside the one-pass methods a wall setting competes with; the green lines are the wall setting's targets (below).

![the weight's front](dither-weight-front.png)

![far walls against shimmer](dither-far-front.png)

The still search's eye as a front: FLIP at 28 pixels per degree against blurred CIEDE2000 for plain `dbs` with the opponent eye at several distances (`dbs view=PPD`, `--view PPD`) and with one blur of several σ (`dbs blur=S`, `--blur S`), beside the one-pass methods; the green lines are plain `dbs`'s targets. A narrow eye wins FLIP at 28 ppd, a wide one the blurred error.

![the eye's front](dither-eye-front.png)
";

const ARTEFACTS_INTRO: &str = "### What viewers penalise

Blind viewers penalised hiss in calm areas, horizontal streaks, lost shapes and colour casts in greys (`src/report/artefacts.rs`). FLIP of walls: FLIP at 28 ppd of the wall the blaster draws at 40–150 rows against the picture at that size (lower is better). Flat spread: the texture's lightness spread (L*) in 5x5 windows where the picture's is below 2 (hiss; lower is calmer). Streaks: the error's steps from row to row over those from column to column (above Floyd–Steinberg's: streaks). Structure: SSIM of the luma an eye at 28 ppd sees (higher keeps more). Greys: a grey ramp's blurred chroma (0 is neutral).
";

const TARGETS_INTRO: &str = "### Against the targets

Plain `dbs` ({plain}), the demo list's wall setting ({wall}) and the calm setting ({calm}: `{calm_options}`), each held to another row's figure on the same pictures (Floyd–Steinberg's, the best one-pass method's, Atkinson's) or to a number. FLIP of walls: FLIP 28 of the wall the blaster draws at 40–150 rows against the picture at that size; flat spread: the texture's lightness spread (L*) in 5x5 windows where the picture's is below 2; streaks: error steps from row to row over those from column to column; structure: SSIM of the luma the eye sees; greys: a grey ramp's blurred chroma.
";

const ENGINE_INTRO: &str = "## The engine

Error against `--engine exact` over {poses} poses (near-axis: the columns whose ray has a component of at most 1.0, where the seed's 1/d saturates): the preview's hard cases (axis-parallel looks, positions on grid lines and corners, walls nearer than a quarter square, the long hall, the border, every theta) and a seeded random walk through the demo map. Height error is relative, `|h - h_exact| / h_exact`; texture error in columns. Time: one frame (160 rays + blaster), median.
";

const WORST_INTRO: &str = "Where the worst cases are (look at one with `crazy-tools preview --pos X,Y --theta T --dump-rays rays.csv`):
";

const COST_INTRO: &str = "### Cost against work

Rays only, fixed engine, a seeded walk; the step cap varied, on the demo map and on it tiled to 128x128. Time per ray step should stay flat: the cost grows as the work does.

![cost](engine-cost.png)
";

/// `template` with each `{name}` replaced by its value.
fn fill(template: &str, values: &[(&str, &str)]) -> String {
    let mut s = template.to_string();
    for (k, v) in values {
        s = s.replace(&format!("{{{k}}}"), v);
    }
    s
}

fn db(v: f64) -> String {
    if v.is_finite() {
        format!("{v:.2}")
    } else {
        "inf".into()
    }
}

/// A FLIP mean, or "-" where the judge was not built in.
fn judge(v: Option<f64>) -> String {
    v.map_or_else(|| "-".into(), |v| format!("{v:.4}"))
}

fn worst(w: &Option<Worst>) -> String {
    match w {
        Some(w) if w.value > 0.0 => format!(
            "`--pos {},{} --theta {}` column {}",
            w.pose.x, w.pose.y, w.pose.theta, w.column
        ),
        _ => "- (no error)".into(),
    }
}

/// The report as Markdown. `machine` describes the computer; `command`
/// is what was run.
pub fn markdown(r: &Report, machine: &str, command: &str) -> String {
    let mut s = fill(INTRO, &[("command", command), ("machine", machine)]);
    let head = r.headline();
    let inproc: Vec<_> = head.iter().filter(|r| !r.outside).collect();
    let pts_time: Vec<(f64, f64)> = inproc
        .iter()
        .map(|r| (r.time_us, r.quality.de2000_blur))
        .collect();
    let pts_sh: Vec<(f64, f64)> = head
        .iter()
        .map(|r| (r.quality.shimmer, r.quality.de2000_blur))
        .collect();
    let best_time: Vec<&str> = pareto(&pts_time)
        .iter()
        .map(|&i| inproc[i].name.as_str())
        .collect();
    let best_shimmer: Vec<&str> = pareto(&pts_sh).iter().map(|&i| head[i].name.as_str()).collect();
    let _ = writeln!(
        s,
        "\n{}",
        fill(
            DITHER_INTRO,
            &[
                ("textures", &r.textures.to_string()),
                ("view", &r.view.to_string()),
                (
                    "display",
                    match r.display {
                        crate::display::Display::Rgb => "",
                        crate::display::Display::Pal => PAL_NOTE,
                    },
                ),
                ("best_time", &best_time.join(", ")),
                ("best_shimmer", &best_shimmer.join(", ")),
                (
                    "heights",
                    &r.shimmer
                        .heights()
                        .map(|h| h.to_string())
                        .collect::<Vec<_>>()
                        .join(", ")
                ),
            ],
        )
    );
    let mut t = Table::new(&[
        "algorithm",
        "distance",
        "serpentine",
        "time µs>",
        "FLIP 28>",
        "FLIP 56>",
        "PSNR dB>",
        "ΔE00 blur>",
        "PSNR blur dB>",
        "ΔE_OK blur>",
        "far wall>",
        "shimmer>",
    ]);
    for d in &r.dither {
        let q = &d.quality;
        t.row(vec![
            d.name.clone(),
            d.distance.name().into(),
            if d.serpentine { "yes" } else { "no" }.into(),
            format!("{:.1}", d.time_us),
            judge(q.flip[0]),
            judge(q.flip[1]),
            db(q.psnr),
            format!("{:.3}", q.de2000_blur),
            db(q.psnr_blur),
            format!("{:.2}", q.de_blur),
            format!("{:.3}", q.far_wall),
            format!("{:.3}", q.shimmer),
        ]);
    }
    s += &t.to_string();
    let refs: Vec<&super::DitherRow> = r.dither.iter().collect();
    let fs = targets::reference(&refs);
    let dbs: Vec<_> = r.dither.iter().filter(|d| d.name.starts_with("dbs")).collect();
    if let (Some(fs), false) = (fs, dbs.is_empty()) {
        let _ = writeln!(s, "\n{DBS_INTRO}");
        let mut t = Table::new(&[
            "algorithm",
            "time ms>",
            "FLIP 28>",
            "vs FS>",
            "FLIP 56>",
            "vs FS>",
            "ΔE00 blur>",
            "vs FS>",
            "far wall>",
            "vs FS>",
            "shimmer>",
            "vs FS>",
        ]);
        // A figure and its ratio to Floyd–Steinberg's.
        let both = |m: targets::Measure, d: &super::DitherRow| match (m.of(d), m.of(fs)) {
            (Some(a), Some(b)) => [format!("{a:.4}"), format!("{:.3}x", a / b)],
            (a, _) => [a.map_or_else(|| "-".into(), |a| format!("{a:.4}")), "-".into()],
        };
        for d in std::iter::once(fs).chain(dbs) {
            let mut cells = vec![d.name.clone(), format!("{:.2}", d.time_us / 1000.0)];
            for m in [
                targets::Measure::Flip28,
                targets::Measure::Flip56,
                targets::Measure::De2000,
                targets::Measure::FarWall,
                targets::Measure::Shimmer,
            ] {
                cells.extend(both(m, d));
            }
            t.row(cells);
        }
        s += &t.to_string();
    }
    // What blind viewers penalised (report::artefacts), for the one-pass
    // methods (srgb, raster order) and every search row.
    let viewers: Vec<&super::DitherRow> = r
        .dither
        .iter()
        .filter(|d| !d.outside && !d.serpentine && d.distance == crate::dither::Distance::Srgb)
        .collect();
    if viewers.iter().any(|d| d.name.starts_with("dbs")) {
        let _ = writeln!(s, "\n{ARTEFACTS_INTRO}");
        let mut t = Table::new(&[
            "algorithm",
            "FLIP of walls>",
            "flat spread>",
            "streaks>",
            "structure>",
            "greys>",
        ]);
        for d in viewers {
            let q = &d.quality;
            let opt = |v: Option<f64>, p: usize| v.map_or_else(|| "-".into(), |v| format!("{v:.p$}"));
            t.row(vec![
                d.name.clone(),
                opt(q.wall_flip, 4),
                format!("{:.2}", q.flat_spread),
                format!("{:.3}", q.streaks),
                format!("{:.4}", q.structure),
                opt(q.grey_chroma, 2),
            ]);
        }
        s += &t.to_string();
    }
    let standings = targets::standings(&refs);
    if !standings.is_empty() {
        let _ = writeln!(
            s,
            "\n{}",
            fill(
                TARGETS_INTRO,
                &[
                    ("plain", targets::PLAIN),
                    ("wall", targets::WALL),
                    ("calm", targets::CALM),
                    ("calm_options", super::dithering::CALM_OPTIONS),
                ]
            )
        );
        let mut t = Table::new(&[
            "row",
            "measure",
            "target",
            "measured>",
            "held to",
            "limit>",
            "met",
        ]);
        for st in &standings {
            let (lo, hi) = st.limits;
            let limit = match (lo.is_finite(), hi.is_finite()) {
                (true, true) => format!("{lo:.4}–{hi:.4}"),
                (true, false) => format!("≥ {lo:.4}"),
                _ => format!("≤ {hi:.4}"),
            };
            t.row(vec![
                st.target.row.into(),
                st.target.measure.name().into(),
                st.target.bound.words(),
                format!("{:.4}", st.value),
                st.against
                    .as_ref()
                    .map_or_else(|| "-".into(), |(n, v)| format!("{n} {v:.4}")),
                limit,
                if st.met() { "yes" } else { "**no**" }.into(),
            ]);
        }
        s += &t.to_string();
    }
    for n in &r.notes {
        let _ = writeln!(s, "\nNote: {n}");
    }
    let _ = writeln!(
        s,
        "\n{}",
        fill(ENGINE_INTRO, &[("poses", &r.engines.poses.to_string())])
    );
    let mut t = Table::new(&[
        "engine",
        "frame µs>",
        "different square>",
        "near-axis different square>",
        "height mean>",
        "height p99>",
        "height worst>",
        "tex mean>",
        "tex p99>",
        "tex worst>",
        "tex off > 1>",
    ]);
    for row in &r.engines.rows {
        let e = &row.error;
        t.row(vec![
            row.engine.name().into(),
            format!("{:.1}", row.frame_us),
            format!("{:.3}%", 100.0 * e.mismatch_share()),
            format!("{:.2}%", 100.0 * e.near_axis_share()),
            format!("{:.3}%", 100.0 * e.height_mean()),
            format!("{:.2}%", 100.0 * e.height_quantile(0.99)),
            format!("{:.2}%", 100.0 * e.height_quantile(1.0)),
            format!("{:.2}", e.tex_mean()),
            e.tex_quantile(0.99).to_string(),
            e.tex_quantile(1.0).to_string(),
            format!("{:.1}%", 100.0 * e.tex_over_one()),
        ]);
    }
    s += &t.to_string();
    let _ = writeln!(s, "\n{WORST_INTRO}");
    for row in &r.engines.rows {
        let e = &row.error;
        let _ = writeln!(
            s,
            "* {}: worst height at {}; worst texture column at {}; first different square at {}.",
            row.engine.name(),
            worst(&e.worst_height),
            worst(&e.worst_tex),
            worst(&e.first_mismatch)
        );
    }
    let _ = writeln!(s, "\n{COST_INTRO}");
    let mut t = Table::new(&[
        "map",
        "max steps>",
        "steps per frame>",
        "µs per frame>",
        "ns per step>",
    ]);
    for c in &r.engines.cost {
        t.row(vec![
            format!("{0}x{0}", c.map_side),
            c.max_steps.to_string(),
            format!("{:.0}", c.steps_per_frame),
            format!("{:.2}", c.frame_us),
            format!("{:.2}", 1000.0 * c.frame_us / c.steps_per_frame.max(1.0)),
        ]);
    }
    s += &t.to_string();
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn tables_align_and_templates_fill() {
        let mut t = Table::new(&["name", "n>"]);
        t.row(vec!["a".into(), "1".into()]);
        assert_eq!(t.to_string(), "| name | n |\n| --- | ---: |\n| a | 1 |\n");
        assert_eq!(fill("x {a} y {b}", &[("a", "1"), ("b", "2")]), "x 1 y 2");
    }
}
