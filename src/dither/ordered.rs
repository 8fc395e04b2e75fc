//! Nearest and ordered dithering: no error travels, so every pixel is
//! chosen alone; the Bayer matrices.

use super::*;

/// [`pointwise`] with the seed's squared sRGB distance, eight pixels side
/// by side: the same pens and the same ties as [`nearest_srgb`].
pub(super) fn pointwise_srgb(src: &image::RgbImage, t: &OnePass, pens: &[Rgb; 4]) -> Texture {
    // Eight pixels at a time ([`bands::nearest`]), with each row's
    // thresholds repeated to eight columns (the sides divide eight).
    let offsets: Vec<[i16; 8]> = match bayer_thresholds(t) {
        None => vec![[0; 8]],
        Some((n, thresholds)) => (0..n)
            .map(|y| std::array::from_fn(|x| thresholds[y * n + x % n] as i16))
            .collect(),
    };
    bands::nearest(src, pens, &offsets)
}

/// Ordered dithering's thresholds: the side n of the Bayer matrix and each
/// cell's offset in working units (one step of a four-level ramp times the
/// strength); `None` for the other methods.
pub(super) fn bayer_thresholds(t: &OnePass) -> Option<(usize, Vec<i32>)> {
    let strength = t.strength.get();
    t.method.bayer_order().map(|o| {
        let (n, m) = bayer_matrix(o);
        let amplitude = 255.0 / 3.0 * strength * ONE as f64;
        let t: Vec<i32> = m
            .iter()
            .map(|&v| (amplitude * ((v as f64 + 0.5) / (n * n) as f64 - 0.5)).round() as i32)
            .collect();
        (n, t)
    })
}

/// Nearest and ordered dithering: no error travels, so every pixel is
/// chosen on its own (no serial chain). The working value and threshold are
/// those `diffuse` would use with no kernel.
pub(super) fn pointwise(src: &image::RgbImage, t: &OnePass, choose: impl Fn([i32; 4]) -> usize) -> Texture {
    let bayer = bayer_thresholds(t);
    let out: Vec<u8> = src
        .pixels()
        .enumerate()
        .map(|(i, p)| {
            let (x, y) = (i % TEXTURE_W, i / TEXTURE_W);
            let mut v = [p[0] as i32 * ONE, p[1] as i32 * ONE, p[2] as i32 * ONE, 0];
            if let Some((n, t)) = &bayer {
                // n is a power of two: masks, not divisions.
                let dv = t[(y & (n - 1)) * n + (x & (n - 1))];
                v = [v[0] + dv, v[1] + dv, v[2] + dv, 0];
            }
            choose(v) as u8
        })
        .collect();
    Texture::from_pens(out)
}

/// The Bayer index matrix of side `2^order`, row-major, values 0..side².
pub fn bayer_matrix(order: usize) -> (usize, Vec<u32>) {
    let mut m = vec![0u32];
    let mut n = 1;
    for _ in 0..order {
        let mut next = vec![0u32; 4 * n * n];
        for y in 0..n {
            for x in 0..n {
                let v = 4 * m[y * n + x];
                next[y * 2 * n + x] = v;
                next[y * 2 * n + x + n] = v + 2;
                next[(y + n) * 2 * n + x] = v + 3;
                next[(y + n) * 2 * n + x + n] = v + 1;
            }
        }
        m = next;
        n *= 2;
    }
    (n, m)
}
