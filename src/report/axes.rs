//! The words of a chart: `plotters` draws its lines and grids with empty
//! labels, recording where the ticks go ([`Ticks`]); [`ChartText`] then
//! draws the title, the axes' names and the tick labels with
//! [`super::text`], by the font's own metrics.

/// The size of titles, axis names and tick labels, pixels.
const TITLE_PX: f32 = 21.0;
pub(super) const AXIS_PX: f32 = 13.0;
const TICK_PX: f32 = 12.0;
/// Room above the plot for its title.
pub(super) const TITLE_ROOM: u32 = 45;

/// The text of a chart, drawn by [`super::text`] once `plotters` has drawn
/// the lines: its title, the axes' names and the tick labels. (`plotters`
/// is given empty labels: its glyph drawing spaces letters unevenly.)
pub(super) struct ChartText {
    pub(super) title: String,
    pub(super) x_name: String,
    pub(super) y_name: String,
    /// The plot's pixel area, x and y ranges.
    pub(super) area: (std::ops::Range<i32>, std::ops::Range<i32>),
    /// Tick labels: the pixel on the axis and the text.
    pub(super) x_ticks: Vec<(i32, String)>,
    pub(super) y_ticks: Vec<(i32, String)>,
}

/// The values `plotters` put ticks at, recorded by a label formatter
/// (it may ask more than once): sorted, each once.
#[derive(Default)]
pub(super) struct Ticks(std::cell::RefCell<Vec<f64>>);

impl Ticks {
    pub(super) fn record(&self, v: &f64) -> String {
        self.0.borrow_mut().push(*v);
        String::new()
    }

    /// Each value at its pixel, all with the fewest decimals (at most 6)
    /// that write every one of them exactly (ticks are round numbers).
    pub(super) fn labels(&self, pixel: impl Fn(f64) -> i32) -> Vec<(i32, String)> {
        let mut v = self.0.borrow().clone();
        v.sort_by(f64::total_cmp);
        v.dedup();
        let exact = |d: i32| {
            let k = 10f64.powi(d);
            v.iter()
                .all(|&x| ((x * k).round() / k - x).abs() <= 1e-9 * x.abs().max(1.0))
        };
        let decimals = (0..=6).find(|&d| exact(d)).unwrap_or(6) as usize;
        v.into_iter()
            .map(|x| (pixel(x), format!("{x:.decimals$}")))
            .collect()
    }
}

impl ChartText {
    pub(super) fn draw(&self, img: &mut image::RgbImage) {
        use super::text::{draw, size};
        let ink = [0u8; 3];
        let (xr, yr) = &self.area;
        let (tw, _) = size(&self.title, TITLE_PX);
        draw(
            img,
            &self.title,
            TITLE_PX,
            ((img.width() as i32 - tw as i32) / 2, 12),
            ink,
        );
        for (x, t) in &self.x_ticks {
            let (w, _) = size(t, TICK_PX);
            draw(img, t, TICK_PX, (x - w as i32 / 2, yr.end + 6), ink);
        }
        for (y, t) in &self.y_ticks {
            let (w, h) = size(t, TICK_PX);
            draw(img, t, TICK_PX, (xr.start - 6 - w as i32, y - h as i32 / 2), ink);
        }
        let (w, _) = size(&self.x_name, AXIS_PX);
        let mid = (xr.start + xr.end) / 2;
        draw(img, &self.x_name, AXIS_PX, (mid - w as i32 / 2, yr.end + 26), ink);
        // The y axis's name reads upwards: drawn level, then turned.
        let (w, h) = size(&self.y_name, AXIS_PX);
        let mut level = image::RgbImage::from_pixel(w.max(1), h.max(1), image::Rgb([255; 3]));
        draw(&mut level, &self.y_name, AXIS_PX, (0, 0), ink);
        let turned = image::imageops::rotate270(&level);
        let (x0, y0) = (xr.start - 58, (yr.start + yr.end) / 2 - w as i32 / 2);
        for (x, y, p) in turned.enumerate_pixels() {
            let (px, py) = (x0 + x as i32, y0 + y as i32);
            if px >= 0 && py >= 0 && (px as u32) < img.width() && (py as u32) < img.height() {
                let q = img.get_pixel_mut(px as u32, py as u32);
                for (a, b) in q.0.iter_mut().zip(p.0) {
                    *a = (*a).min(b);
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn labels(values: &[f64]) -> Vec<String> {
        let t = Ticks::default();
        for v in values.iter().chain(values) {
            t.record(v);
        }
        t.labels(|_| 0).into_iter().map(|(_, s)| s).collect()
    }

    #[test]
    fn tick_labels_have_the_decimals_they_need_and_each_appears_once() {
        assert_eq!(labels(&[2.0, 1.5, 2.5]), ["1.5", "2.0", "2.5"]);
        assert_eq!(labels(&[0.0, 200.0, 400.0]), ["0", "200", "400"]);
        assert_eq!(labels(&[0.25, 0.5, 0.75]), ["0.25", "0.50", "0.75"]);
        assert_eq!(labels(&[7.0]), ["7"]);
    }
}
