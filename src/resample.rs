//! Shrinking a picture by exact area averaging: the filter that brings a
//! source to a texture's 80x160 and a texture's source to a far wall's size.
//!
//! [`AreaAverage`] takes the source a row at a time, so a picture being
//! decoded never has to be held whole: its memory is the output's, whatever
//! the size of the source. [`area_average`] is the same filter over a
//! picture already in memory, and gives the same bytes.

use image::RgbImage;

/// For each output pixel along one axis of `from` -> `to` (to <= from):
/// the first source pixel it covers and how much of it and of each following
/// one (weights sum to 1).
fn area_weights(from: u32, to: u32) -> Vec<(usize, Vec<f32>)> {
    let scale = from as f64 / to as f64;
    (0..to)
        .map(|o| {
            let (a, b) = (o as f64 * scale, (o + 1) as f64 * scale);
            let (first, last) = (a.floor() as usize, (b.ceil() as usize).min(from as usize));
            let w = (first..last)
                .map(|i| ((b.min(i as f64 + 1.0) - a.max(i as f64)).max(0.0) / scale) as f32)
                .collect();
            (first, w)
        })
        .collect()
}

/// The area average of a picture fed to it row by row, with `C` channels a
/// pixel (1 for grey, whose three equal channels need one sum, or 3 for
/// RGB). Rows go across first, then each row is added into the (one or two)
/// output rows it falls in, in source order: the same sums in the same
/// order as a pass over the whole picture, so the bytes do not depend on
/// how the picture arrived.
pub struct AreaAverage<const C: usize> {
    source: (usize, usize),
    /// Output columns.
    w: usize,
    /// The across weights tap-major: tap `t` of column `o` is at
    /// `t·w + o`, with the byte offset of its source pixel beside it.
    /// Columns with fewer taps than the most get zero weights on the last
    /// pixel: `s + 0·p` is `s` exactly, so the sums are those of each
    /// column's own taps, and every tap is one pass over all columns —
    /// independent sums the processor can overlap, where a column at a time
    /// waits on each addition.
    across_taps: Vec<(usize, f32)>,
    wy: Vec<(usize, Vec<f32>)>,
    /// Output rows, summed so far.
    acc: Vec<[f32; C]>,
    /// One source row, reduced across.
    across: Vec<[f32; C]>,
    /// Source rows taken so far.
    row: usize,
    /// The first output row the current source row can fall in.
    lowest: usize,
}

impl<const C: usize> AreaAverage<C> {
    /// An average of a `sw`x`sh` source down to `w`x`h` (each no larger than
    /// the source's, and none zero).
    pub fn new(sw: u32, sh: u32, w: u32, h: u32) -> AreaAverage<C> {
        assert!(w > 0 && h > 0 && w <= sw && h <= sh, "{sw}x{sh} -> {w}x{h}");
        let wx = area_weights(sw, w);
        let most = wx.iter().map(|(_, t)| t.len()).max().unwrap_or(0);
        let across_taps = (0..most)
            .flat_map(|t| {
                wx.iter().map(move |(first, taps)| match taps.get(t) {
                    Some(&wt) => ((first + t) * C, wt),
                    None => ((sw as usize - 1) * C, 0.0),
                })
            })
            .collect();
        AreaAverage {
            source: (sw as usize, sh as usize),
            w: w as usize,
            across_taps,
            wy: area_weights(sh, h),
            acc: vec![[0.0; C]; w as usize * h as usize],
            across: vec![[0.0; C]; w as usize],
            row: 0,
            lowest: 0,
        }
    }

    /// Adds the next source row: `sw·C` bytes. Rows past the last are
    /// ignored.
    pub fn push(&mut self, row: &[u8]) {
        debug_assert_eq!(row.len(), self.source.0 * C);
        if self.row >= self.source.1 {
            return;
        }
        self.across.fill([0.0; C]);
        for taps in self.across_taps.chunks_exact(self.w) {
            for (o, &(at, wt)) in self.across.iter_mut().zip(taps) {
                let p = &row[at..at + C];
                for c in 0..C {
                    o[c] += wt * p[c] as f32;
                }
            }
        }
        let w = self.w;
        let y = self.row;
        // Output rows are in source order: skip those that ended above y,
        // then add into each one that covers y.
        while self.wy[self.lowest].0 + self.wy[self.lowest].1.len() <= y {
            self.lowest += 1;
        }
        for (o, (first, taps)) in self.wy.iter().enumerate().skip(self.lowest) {
            if *first > y {
                break;
            }
            let wt = taps[y - first];
            for (a, p) in self.acc[o * w..(o + 1) * w].iter_mut().zip(&self.across) {
                for c in 0..C {
                    a[c] += wt * p[c];
                }
            }
        }
        self.row += 1;
    }

    /// The average, once every source row is in (rows never pushed count
    /// as black).
    pub fn finish(self) -> RgbImage {
        let (w, h) = (self.w as u32, self.wy.len() as u32);
        let mut out = Vec::with_capacity(self.acc.len() * 3);
        for a in &self.acc {
            for c in 0..3 {
                // Non-negative: adding 0.5 and truncating rounds half up.
                out.push((a[c.min(C - 1)] + 0.5).min(255.0) as u8);
            }
        }
        RgbImage::from_raw(w, h, out).expect("w*h*3 bytes")
    }
}

/// Shrinks `img` to `w`x`h` by exact area averaging: each output pixel is the
/// mean of the source area it covers, partial pixels weighted by coverage.
/// Written here rather than `imageops::thumbnail` because it is a separable
/// pass with precomputed weights (0.5 ms against 0.8 ms on a 512x512
/// picture), most of what a whole `dither` run spends besides decoding.
pub fn area_average(img: &RgbImage, w: u32, h: u32) -> RgbImage {
    let (sw, sh) = img.dimensions();
    let mut avg = AreaAverage::<3>::new(sw, sh, w, h);
    for row in img.as_raw().chunks_exact(sw as usize * 3) {
        avg.push(row);
    }
    avg.finish()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn area_average_of_an_exact_multiple_is_the_block_mean() {
        let img = RgbImage::from_fn(160, 320, |x, y| {
            image::Rgb([(x % 2 * 100) as u8, (y % 2 * 50) as u8, 7])
        });
        let out = area_average(&img, 80, 160);
        assert!(
            out.pixels().all(|p| p.0 == [50, 25, 7]),
            "{:?}",
            out.get_pixel(0, 0)
        );
        // Weights cover the source exactly once.
        for (from, to) in [(512u32, 80u32), (513, 160), (81, 80)] {
            let total: f32 = area_weights(from, to).iter().flat_map(|(_, w)| w).sum();
            assert!((total - to as f32).abs() < 1e-3, "{from}->{to}: {total}");
        }
    }

    /// The filter as it was first written: a whole pass across into a
    /// buffer of every source row, then a whole pass down. The streaming
    /// one must give its bytes.
    fn two_passes(img: &RgbImage, w: u32, h: u32) -> RgbImage {
        let (sw, sh) = img.dimensions();
        let (w, h) = (w as usize, h as usize);
        let wx = area_weights(sw, w as u32);
        let wy = area_weights(sh, h as u32);
        let mut across = vec![[0f32; 3]; w * sh as usize];
        for (row, out) in img
            .as_raw()
            .chunks_exact(sw as usize * 3)
            .zip(across.chunks_exact_mut(w))
        {
            for ((first, taps), o) in wx.iter().zip(out.iter_mut()) {
                let mut acc = [0f32; 3];
                for (p, &wt) in row[first * 3..].chunks_exact(3).zip(taps) {
                    for c in 0..3 {
                        acc[c] += wt * p[c] as f32;
                    }
                }
                *o = acc;
            }
        }
        let mut out = vec![0u8; w * h * 3];
        for ((first, taps), line) in wy.iter().zip(out.chunks_exact_mut(w * 3)) {
            let mut acc = vec![[0f32; 3]; w];
            for (k, &wt) in taps.iter().enumerate() {
                for (a, p) in acc.iter_mut().zip(&across[(first + k) * w..(first + k + 1) * w]) {
                    for c in 0..3 {
                        a[c] += wt * p[c];
                    }
                }
            }
            for (o, a) in line.chunks_exact_mut(3).zip(&acc) {
                for c in 0..3 {
                    o[c] = (a[c] + 0.5).min(255.0) as u8;
                }
            }
        }
        RgbImage::from_raw(w as u32, h as u32, out).unwrap()
    }

    #[test]
    fn streaming_gives_the_two_pass_bytes_and_grey_needs_one_channel() {
        let mut rng = crate::rng::Rng::new(7);
        for (sw, sh, w, h) in [
            (512, 512, 80, 160),
            (81, 161, 80, 160),
            (1000, 163, 80, 160),
            (80, 160, 80, 160),
            (97, 1234, 13, 7),
        ] {
            let img = RgbImage::from_fn(sw, sh, |_, _| {
                image::Rgb([rng.below(256) as u8, rng.below(256) as u8, rng.below(256) as u8])
            });
            assert_eq!(
                area_average(&img, w, h),
                two_passes(&img, w, h),
                "{sw}x{sh} -> {w}x{h}"
            );
            let grey = RgbImage::from_fn(sw, sh, |x, y| image::Rgb([img.get_pixel(x, y).0[1]; 3]));
            let mut one = AreaAverage::<1>::new(sw, sh, w, h);
            for row in grey.rows() {
                one.push(&row.map(|p| p.0[0]).collect::<Vec<_>>());
            }
            assert_eq!(one.finish(), two_passes(&grey, w, h), "grey {sw}x{sh}");
        }
    }
}
