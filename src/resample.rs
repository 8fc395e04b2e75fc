//! Shrinking a picture by exact area averaging: the filter that brings a
//! source to a texture's 80x160 and a texture's source to a far wall's size.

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

/// Shrinks `img` to `w`x`h` by exact area averaging: each output pixel is the
/// mean of the source area it covers, partial pixels weighted by coverage.
/// Written here rather than `imageops::thumbnail` because it is a separable
/// pass with precomputed weights (0.5 ms against 0.8 ms on a 512x512
/// picture), most of what a whole `dither` run spends besides decoding.
pub fn area_average(img: &RgbImage, w: u32, h: u32) -> RgbImage {
    let (sw, sh) = img.dimensions();
    let (w, h) = (w as usize, h as usize);
    let wx = area_weights(sw, w as u32);
    let wy = area_weights(sh, h as u32);
    // Across first (the larger reduction): sh rows of w pixels.
    let mut across = vec![[0f32; 3]; w * sh as usize];
    for (row, out) in img
        .as_raw()
        .chunks_exact(sw as usize * 3)
        .zip(across.chunks_exact_mut(w))
    {
        for ((first, taps), o) in wx.iter().zip(out.iter_mut()) {
            let mut acc = [0f32; 3];
            for (p, &wt) in row[first * 3..].chunks_exact(3).zip(taps) {
                acc[0] += wt * p[0] as f32;
                acc[1] += wt * p[1] as f32;
                acc[2] += wt * p[2] as f32;
            }
            *o = acc;
        }
    }
    let mut out = vec![0u8; w * h * 3];
    for ((first, taps), line) in wy.iter().zip(out.chunks_exact_mut(w * 3)) {
        let mut acc = vec![[0f32; 3]; w];
        for (k, &wt) in taps.iter().enumerate() {
            let src = &across[(first + k) * w..(first + k + 1) * w];
            for (a, p) in acc.iter_mut().zip(src) {
                a[0] += wt * p[0];
                a[1] += wt * p[1];
                a[2] += wt * p[2];
            }
        }
        for (o, a) in line.chunks_exact_mut(3).zip(&acc) {
            // Non-negative: adding 0.5 and truncating rounds half up.
            for c in 0..3 {
                o[c] = (a[c] + 0.5).min(255.0) as u8;
            }
        }
    }
    RgbImage::from_raw(w as u32, h as u32, out).expect("w*h*3 bytes")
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
}
