//! Nearest and ordered dithering eight pixels at a time, with the `srgb`
//! chooser: no diffusion, so no wavefront.

use super::*;

/// The nearest pen of every pixel by squared sRGB distance, eight pixels
/// at a time, after adding `offset[y % offset.len()][x % 8]` (1/64 units)
/// to all three channels: no offset for nearest, a Bayer matrix's rows
/// for ordered dithering. The same pens as [`crate::dither::nearest_srgb`] pixel
/// by pixel: the distance's linear part holds for any value, and the
/// values stay inside `i16` for offsets under 255·64/2.
pub(in crate::dither) fn nearest(src: &image::RgbImage, pens: &[Rgb; 4], offset: &[[i16; LANES]]) -> Texture {
    const _: () = assert!(TEXTURE_W.is_multiple_of(LANES), "eight pixels never cross a row");
    let chooser = Pens::new(pens);
    let raw = src.as_raw();
    let adds: Vec<[i16x8; 3]> = offset.iter().map(|&o| layout(o)).collect();
    let mut out = vec![0u8; TEXTURE_W * TEXTURE_H];
    for (y, row) in out.chunks_exact_mut(TEXTURE_W).enumerate() {
        let add = &adds[y % adds.len()];
        for (g, o) in row.chunks_exact_mut(LANES).enumerate() {
            let first = 3 * (y * TEXTURE_W + g * LANES);
            let mut at = [0u16; LANES];
            for (j, a) in at.iter_mut().enumerate() {
                *a = (first + 3 * j) as u16;
            }
            let mut v = pixels(raw, &at);
            for r in 0..3 {
                v[r] += add[r];
            }
            let ([even, odd], _) = chooser.nearest(&v);
            let (even, odd) = (even.as_array(), odd.as_array());
            for j in 0..LANES / 2 {
                o[2 * j] = even[j] as u8;
                o[2 * j + 1] = odd[j] as u8;
            }
        }
    }
    Texture::from_pens(out)
}
