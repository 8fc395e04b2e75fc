//! The report's plots, drawn with `plotters` into PNG bytes.
//!
//! `plotters` draws the lines, markers and grids; every word (titles, axis
//! names, tick labels, point labels, the legend) is drawn afterwards by
//! [`super::text`] with the embedded DejaVu Sans, by the font's own
//! metrics. `plotters` is built without system font lookup (no C
//! libraries) and is given the same font, registered once: the report
//! draws the same on every machine.

use super::{CostPoint, DitherRow, labels, pareto};
use crate::c64::bitmap::Texture;
use crate::c64::palette::Rgb;
use crate::error::{Error, Result};
use crate::far::{far_view, far_width};
use plotters::prelude::*;
use std::path::Path;
use std::sync::OnceLock;

use super::axes::{AXIS_PX, ChartText, TITLE_ROOM, Ticks};

const W: u32 = 900;
const H: u32 = 560;

/// Registers the embedded font with `plotters`, once. In WebAssembly
/// `plotters` has no font registry (it would ask the browser's canvas), so
/// there the report's plots are refused: the site draws no plots.
pub(crate) fn font() -> Result<()> {
    static DONE: OnceLock<bool> = OnceLock::new();
    #[cfg(not(target_arch = "wasm32"))]
    let ok = *DONE.get_or_init(|| {
        plotters::style::register_font("sans-serif", FontStyle::Normal, super::text::FONT).is_ok()
    });
    #[cfg(target_arch = "wasm32")]
    let ok = *DONE.get_or_init(|| false);
    if ok {
        Ok(())
    } else {
        Err(plot_err("the embedded font could not be read"))
    }
}

pub(crate) fn plot_err(e: impl std::fmt::Display) -> Error {
    Error::input(Path::new("plot"), format!("drawing the plot failed: {e}"))
}

/// The size of a scatter plot's point labels, pixels.
const LABEL_PX: f32 = 14.0;

/// A target drawn on a front: a green line at `x` (upright) or at `y`
/// (across), labelled.
#[derive(Debug, Clone)]
pub struct Guide {
    /// Where an upright line stands.
    pub x: Option<f64>,
    /// Where a line across lies.
    pub y: Option<f64>,
    /// Its label ("target: ≤ 0.95x floyd-steinberg").
    pub label: String,
}

const GUIDE: RGBColor = RGBColor(0, 150, 0);

/// A scatter of `rows` at (x(r), y(r)), labelled, Pareto front in red,
/// with `guides` (the targets' bounds: the axes reach them).
#[allow(clippy::too_many_arguments)]
pub(super) fn scatter(
    title: &str,
    xlabel: &str,
    ylabel: &str,
    rows: &[&DitherRow],
    all: &[(f64, f64)],
    guides: &[Guide],
    x: impl Fn(&DitherRow) -> f64,
    y: impl Fn(&DitherRow) -> f64,
) -> Result<Vec<u8>> {
    font()?;
    let mut buf = vec![0u8; (W * H * 3) as usize];
    let mut placed = Vec::with_capacity(rows.len());
    let mut guide_labels = Vec::new();
    let text;
    {
        let root = BitMapBackend::with_buffer(&mut buf, (W, H)).into_drawing_area();
        root.fill(&WHITE).map_err(plot_err)?;
        let pts: Vec<(f64, f64)> = rows.iter().map(|r| (x(r), y(r))).collect();
        let xs = all
            .iter()
            .chain(&pts)
            .map(|p| p.0)
            .chain(guides.iter().filter_map(|g| g.x));
        let ys = all
            .iter()
            .chain(&pts)
            .map(|p| p.1)
            .chain(guides.iter().filter_map(|g| g.y));
        let (x0, x1) = xs.fold((f64::MAX, f64::MIN), |(a, b), v| (a.min(v), b.max(v)));
        let (y0, y1) = ys.fold((f64::MAX, f64::MIN), |(a, b), v| (a.min(v), b.max(v)));
        let pad_y = ((y1 - y0) * 0.08).max(1e-3);
        let front = pareto(&pts);
        let mut chart = ChartBuilder::on(&root);
        chart
            .margin(15)
            .margin_top(TITLE_ROOM)
            .x_label_area_size(45)
            .y_label_area_size(60);
        let pad_x = ((x1 - x0) * 0.08).max(1e-3);
        let mut c = chart
            .build_cartesian_2d(x0 - pad_x..x1 + pad_x * 3.0, y0 - pad_y..y1 + pad_y)
            .map_err(plot_err)?;
        let (xt, yt) = (Ticks::default(), Ticks::default());
        c.configure_mesh()
            .x_label_formatter(&|v| xt.record(v))
            .y_label_formatter(&|v| yt.record(v))
            .draw()
            .map_err(plot_err)?;
        let (y_lo, x_lo) = (y0 - pad_y, x0 - pad_x);
        text = ChartText {
            title: title.to_string(),
            x_name: xlabel.to_string(),
            y_name: ylabel.to_string(),
            area: c.plotting_area().get_pixel_range(),
            x_ticks: xt.labels(|v| c.backend_coord(&(v, y_lo)).0),
            y_ticks: yt.labels(|v| c.backend_coord(&(x_lo, v)).1),
        };
        c.draw_series(
            all.iter()
                .map(|&p| Circle::new(p, 2, RGBColor(190, 190, 190).filled())),
        )
        .map_err(plot_err)?;
        let (x_hi, y_hi) = (x1 + pad_x * 3.0, y1 + pad_y);
        for g in guides {
            let line = match (g.x, g.y) {
                (Some(gx), _) => vec![(gx, y_lo), (gx, y_hi)],
                (None, Some(gy)) => vec![(x_lo, gy), (x_hi, gy)],
                (None, None) => continue,
            };
            c.draw_series([PathElement::new(line, GUIDE.stroke_width(2))])
                .map_err(plot_err)?;
        }
        for (i, &p) in pts.iter().enumerate() {
            let col = if front.contains(&i) { RED } else { BLUE };
            c.draw_series([Circle::new(p, 5, col.filled())])
                .map_err(plot_err)?;
        }
        // Labels beside their markers, over no other label or marker.
        let at: Vec<(i32, i32)> = pts.iter().map(|p| c.backend_coord(p)).collect();
        let sizes: Vec<(i32, i32)> = rows
            .iter()
            .map(|r| {
                let (w, h) = super::text::size(&r.name, LABEL_PX);
                (w as i32, h as i32)
            })
            .collect();
        let mut markers: Vec<labels::Rect> = at.iter().map(|&p| labels::marker(p, 5)).collect();
        markers.extend(all.iter().map(|p| labels::marker(c.backend_coord(p), 2)));
        let (xr, yr) = c.plotting_area().get_pixel_range();
        let area = labels::Rect {
            x0: xr.start,
            y0: yr.start,
            x1: xr.end,
            y1: yr.end,
        };
        // A guide's label: an upright line's at its top, to the right; a
        // line across's at its right end, above it.
        for g in guides {
            let (w, h) = super::text::size(&g.label, LABEL_PX);
            let (w, h) = (w as i32, h as i32);
            let (lx, ly) = match (g.x, g.y) {
                (Some(gx), _) => (c.backend_coord(&(gx, y_hi)).0 + 4, area.y0 + 4),
                (None, Some(gy)) => (area.x1 - w - 4, c.backend_coord(&(x_lo, gy)).1 - h - 3),
                (None, None) => continue,
            };
            markers.push(labels::Rect {
                x0: lx,
                y0: ly,
                x1: lx + w,
                y1: ly + h,
            });
            guide_labels.push((g.label.clone(), (lx, ly)));
        }
        let boxes = labels::place(&at, &sizes, 5, &markers, &area);
        for ((r, b), &(px, py)) in rows.iter().zip(&boxes).zip(&at) {
            // A label set off from its marker gets a line to it.
            let (cx, cy) = ((b.x0 + b.x1) / 2, (b.y0 + b.y1) / 2);
            if (cx - px).abs() > (b.x1 - b.x0) / 2 + 10 || (cy - py).abs() > (b.y1 - b.y0) / 2 + 10 {
                let to = (cx.clamp(b.x0, b.x1 - 1), if cy > py { b.y0 } else { b.y1 - 1 });
                root.draw(&PathElement::new(vec![(px, py), to], RGBColor(150, 150, 150)))
                    .map_err(plot_err)?;
            }
            placed.push((r.name.clone(), (b.x0, b.y0)));
        }
        root.present().map_err(plot_err)?;
    }
    let mut img = image::RgbImage::from_raw(W, H, buf).expect("plot buffer size");
    text.draw(&mut img);
    for (name, at) in &placed {
        super::text::draw(&mut img, name, LABEL_PX, *at, [0; 3]);
    }
    for (name, at) in &guide_labels {
        super::text::draw(&mut img, name, LABEL_PX, *at, [0, 120, 0]);
    }
    Ok(crate::io::encode_png(&img))
}

/// Blurred error against time per texture, one point per algorithm (grey:
/// every other configuration); red points are Pareto-best.
pub fn error_vs_time(rows: &[&DitherRow], all: &[DitherRow]) -> Result<Vec<u8>> {
    // Outside tools are timed as whole processes: off this plot's scale.
    let rows: Vec<&DitherRow> = rows.iter().copied().filter(|r| !r.outside).collect();
    let rows = &rows[..];
    let all: Vec<(f64, f64)> = all
        .iter()
        .filter(|r| !r.outside)
        .map(|r| (r.time_us.log10(), r.quality.de2000_blur))
        .collect();
    // dbs takes a hundred times longer than one pass: a log axis.
    scatter(
        "Blurred error against time (red: Pareto-best; grey: every other configuration)",
        "log10 µs per 80x160 texture",
        "mean CIEDE2000 after σ=1 blur",
        rows,
        &all,
        &[],
        |r| r.time_us.log10(),
        |r| r.quality.de2000_blur,
    )
}

/// The shimmer axis's name.
pub(super) const SHIMMER_AXIS: &str = "shimmer: blurred ΔE_OK x100 per height step, beyond the source's";

/// Shimmer against blurred error, one point per algorithm.
pub fn shimmer_vs_error(rows: &[&DitherRow], all: &[DitherRow]) -> Result<Vec<u8>> {
    let all: Vec<(f64, f64)> = all
        .iter()
        .map(|r| (r.quality.shimmer, r.quality.de2000_blur))
        .collect();
    scatter(
        "Shimmer against blurred error (red: Pareto-best; grey: every other configuration)",
        SHIMMER_AXIS,
        "mean CIEDE2000 after σ=1 blur",
        rows,
        &all,
        &[],
        |r| r.quality.shimmer,
        |r| r.quality.de2000_blur,
    )
}

/// Frame time against ray steps per frame, one line per map size.
pub fn engine_cost(points: &[CostPoint]) -> Result<Vec<u8>> {
    font()?;
    let mut buf = vec![0u8; (W * H * 3) as usize];
    let text;
    let legend_at;
    let mut legend = Vec::new();
    {
        let root = BitMapBackend::with_buffer(&mut buf, (W, H)).into_drawing_area();
        root.fill(&WHITE).map_err(plot_err)?;
        let xmax = points.iter().map(|p| p.steps_per_frame).fold(1.0, f64::max);
        let ymax = points.iter().map(|p| p.frame_us).fold(1.0, f64::max);
        let mut c = ChartBuilder::on(&root)
            .margin(15)
            .margin_top(TITLE_ROOM)
            .x_label_area_size(45)
            .y_label_area_size(60)
            .build_cartesian_2d(0.0..xmax * 1.05, 0.0..ymax * 1.1)
            .map_err(plot_err)?;
        let (xt, yt) = (Ticks::default(), Ticks::default());
        c.configure_mesh()
            .x_label_formatter(&|v| xt.record(v))
            .y_label_formatter(&|v| yt.record(v))
            .draw()
            .map_err(plot_err)?;
        text = ChartText {
            title: "Engine: time per frame against ray steps (rays only)".into(),
            x_name: "ray steps per frame (sum over 160 columns)".into(),
            y_name: "µs per frame".into(),
            area: c.plotting_area().get_pixel_range(),
            x_ticks: xt.labels(|v| c.backend_coord(&(v, 0.0)).0),
            y_ticks: yt.labels(|v| c.backend_coord(&(0.0, v)).1),
        };
        for (side, col) in [(64usize, BLUE), (128, RED)] {
            let pts: Vec<(f64, f64)> = points
                .iter()
                .filter(|p| p.map_side == side)
                .map(|p| (p.steps_per_frame, p.frame_us))
                .collect();
            c.draw_series(LineSeries::new(pts.clone(), col.stroke_width(2)))
                .map_err(plot_err)?;
            c.draw_series(pts.into_iter().map(|p| Circle::new(p, 4, col.filled())))
                .map_err(plot_err)?;
            legend.push((format!("{side}x{side} map"), col));
        }
        // The legend in the upper left: the lines rise to the right, so it
        // is empty there.
        let (xr, yr) = c.plotting_area().get_pixel_range();
        let (lx, ly) = (xr.start + 12, yr.start + 12);
        let rows = legend.len() as i32;
        root.draw(&Rectangle::new(
            [(lx, ly), (lx + 130, ly + 10 + 20 * rows)],
            WHITE.filled(),
        ))
        .map_err(plot_err)?;
        root.draw(&Rectangle::new(
            [(lx, ly), (lx + 130, ly + 10 + 20 * rows)],
            BLACK,
        ))
        .map_err(plot_err)?;
        for (k, (_, col)) in legend.iter().enumerate() {
            let y = ly + 15 + 20 * k as i32;
            root.draw(&PathElement::new(
                vec![(lx + 8, y), (lx + 32, y)],
                col.stroke_width(2),
            ))
            .map_err(plot_err)?;
        }
        root.present().map_err(plot_err)?;
        legend_at = (lx + 40, ly + 7);
    }
    let mut img = image::RgbImage::from_raw(W, H, buf).expect("plot buffer size");
    text.draw(&mut img);
    for (k, (label, _)) in legend.iter().enumerate() {
        let (x, y) = legend_at;
        super::text::draw(&mut img, label, AXIS_PX, (x, y + 20 * k as i32), [0; 3]);
    }
    Ok(crate::io::encode_png(&img))
}

/// One row of `dither-compare.png`: a source and its textures, labelled.
pub struct CompareRow {
    /// The picture's name.
    pub name: String,
    /// The textures, each with its algorithm's label.
    pub textures: Vec<(String, Texture)>,
}

/// The heights of the far walls `dither-compare.png` shows.
pub const COMPARE_HEIGHTS: [u32; 2] = [56, 40];

/// `dither-compare.png`: a row per picture, a column per algorithm; each
/// cell the texture at full size (multicolor pixels two screen pixels wide)
/// and as the blaster draws face-on walls of [`COMPARE_HEIGHTS`] rows.
pub fn compare(rows: &[CompareRow], pens: &[Rgb; 4]) -> Result<Vec<u8>> {
    font()?;
    const PAD: u32 = 12;
    const LABEL: u32 = 22;
    let far_w: u32 = COMPARE_HEIGHTS
        .iter()
        .map(|&h| 2 * far_width(h) as u32)
        .max()
        .unwrap_or(0);
    let cell_w = 160 + PAD + far_w;
    let columns = rows.iter().map(|r| r.textures.len()).max().unwrap_or(0) as u32;
    let (w, h) = (
        PAD + columns * (cell_w + PAD),
        LABEL + rows.len() as u32 * (160 + LABEL + PAD) + PAD,
    );
    let mut canvas = image::RgbImage::from_pixel(w, h, image::Rgb([255, 255, 255]));
    let mut labels = Vec::new();
    for (i, row) in rows.iter().enumerate() {
        let top = LABEL + i as u32 * (160 + LABEL + PAD);
        for (j, (label, t)) in row.textures.iter().enumerate() {
            let left = PAD + j as u32 * (cell_w + PAD);
            labels.push((format!("{} — {label}", row.name), left, top));
            for y in 0..160u32 {
                for x in 0..160u32 {
                    let p = pens[t.pen(x as usize / 2, y as usize) as usize];
                    canvas.put_pixel(left + x, top + y, image::Rgb(p));
                }
            }
            let mut y0 = top;
            for &fh in &COMPARE_HEIGHTS {
                let view = far_view(|x, y| pens[t.pen(x, y) as usize].map(f64::from), fh);
                let fw = far_width(fh);
                for (k, c) in view.iter().enumerate() {
                    let (vx, vy) = ((k % fw) as u32, (k / fw) as u32);
                    let rgb = image::Rgb(c.map(|v| v as u8));
                    for dx in 0..2 {
                        canvas.put_pixel(left + 160 + PAD + 2 * vx + dx, y0 + vy, rgb);
                    }
                }
                y0 += fh + PAD;
            }
        }
    }
    for (text, x, y) in &labels {
        super::text::draw(
            &mut canvas,
            text,
            15.0,
            (*x as i32, (*y + 3) as i32 - LABEL as i32),
            [0; 3],
        );
    }
    Ok(crate::io::encode_png(&canvas))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Every chart's title, axis names and tick labels are drawn by
    /// report::text: the engine plot's x-axis name has no gap inside
    /// "160" (plotters' drawing left one as wide as a space there).
    #[test]
    fn chart_text_is_drawn_by_the_fonts_metrics() {
        let points: Vec<CostPoint> = [
            (64usize, 300.0, 3.0),
            (64, 1000.0, 6.0),
            (128, 310.0, 3.1),
            (128, 1010.0, 6.2),
        ]
        .iter()
        .map(|&(map_side, steps_per_frame, frame_us)| CostPoint {
            map_side,
            max_steps: 16,
            steps_per_frame,
            frame_us,
        })
        .collect();
        let png = engine_cost(&points).unwrap();
        let img = image::load_from_memory(&png).unwrap().to_rgb8();
        // The title is centred: as much ink left of the middle as right.
        let inked = |x: u32, y0: u32, y1: u32| (y0..y1).any(|y| img.get_pixel(x, y).0[0] < 128);
        let cols: Vec<u32> = (0..W).filter(|&x| inked(x, 8, 40)).collect();
        let (l, r) = (cols[0], *cols.last().unwrap());
        assert!(((l + r) / 2).abs_diff(W / 2) <= 2, "title spans {l}..{r}");
        // The x axis's name inks the columns report::text inks for it.
        let relative = |cols: Vec<u32>| cols.iter().map(|&c| c - cols[0]).collect::<Vec<u32>>();
        let plot = relative((0..W).filter(|&x| inked(x, H - 36, H)).collect());
        let name = "ray steps per frame (sum over 160 columns)";
        let (w, h) = crate::report::text::size(name, AXIS_PX);
        let mut alone = image::RgbImage::from_pixel(w + 4, h + 4, image::Rgb([255; 3]));
        crate::report::text::draw(&mut alone, name, AXIS_PX, (2, 2), [0; 3]);
        let own = relative(
            (0..alone.width())
                .filter(|&x| (0..alone.height()).any(|y| alone.get_pixel(x, y).0[0] < 128))
                .collect(),
        );
        assert_eq!(plot, own, "the x-axis name is not report::text's");
    }
}
