//! Bringing a decoded picture to 80x160 sRGB, ready to dither: colour
//! types, transparency and resizing. (Decoding, with its limits, is at the
//! I/O edge: [`crate::io::decode_png`].)

use crate::c64::{TEXTURE_H, TEXTURE_W};
use crate::error::Result;
use crate::io;
use crate::resample::area_average;
use image::{DynamicImage, GenericImageView, RgbImage};
use std::path::Path;

crate::named::named_enum! {
    /// How an image that is not 80x160 becomes one. The target is square on
    /// screen: multicolor pixels are twice as wide as they are tall, so a
    /// square picture fills an 80x160 texture.
    #[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
    pub enum Fit {
        #[default]
        Stretch => "stretch", "Scale each axis on its own to 80x160, as the seed's `convert -resize 80x160!` did (the default)";
        Crop => "crop", "Keep the aspect ratio, fill the texture and cut off what sticks out (centred)";
        Pad => "pad", "Keep the aspect ratio, fit inside and fill the rest with colour 0 (the background pen)";
    }
}

/// What happens to transparency.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Alpha {
    /// Composite over this colour (crazy-tools' default: the background pen's
    /// RGB, so transparent areas become background).
    Over([u8; 3]),
    /// Drop the alpha channel, as Octave's `imread` does (`--compat seed`).
    Ignore,
}

/// Reads, decodes and fits one picture: the whole path from a PNG file to
/// the 80x160 sRGB image [`crate::dither::dither`] takes (reading and
/// decoding, with their limits, are [`io`]'s).
pub fn read_picture(path: &Path, fit: Fit, alpha: Alpha) -> Result<RgbImage> {
    let bytes = io::read(path)?;
    let img = io::decode_png(path, &bytes)?;
    let bg = match alpha {
        Alpha::Over(c) => c,
        Alpha::Ignore => [0; 3],
    };
    let rgb = match img {
        // Moved, not copied.
        DynamicImage::ImageRgb8(i) => i,
        img => to_rgb8(&img, alpha),
    };
    Ok(fit_to_texture(rgb, fit, bg))
}

/// 8-bit sRGB of any decoded PNG: grey is copied to all three channels, a
/// palette is expanded (the decoder does it), 16-bit values become
/// `round(v/257)`, and alpha is handled as `alpha` says.
pub fn to_rgb8(img: &DynamicImage, alpha: Alpha) -> RgbImage {
    // The common cases without an RGBA detour (a copy and 1 MB of page
    // faults for a 512x512 picture).
    match img {
        DynamicImage::ImageRgb8(i) => return i.clone(),
        DynamicImage::ImageLuma8(_) => return img.to_rgb8(),
        _ => {}
    }
    let (w, h) = img.dimensions();
    let rgba: Vec<[u8; 4]> = match img {
        DynamicImage::ImageLuma16(_)
        | DynamicImage::ImageLumaA16(_)
        | DynamicImage::ImageRgb16(_)
        | DynamicImage::ImageRgba16(_) => img
            .to_rgba16()
            .pixels()
            // round(v / 257) without floats: v/257 is never exactly x.5.
            .map(|p| p.0.map(|v| ((v as u32 + 128) / 257) as u8))
            .collect(),
        _ => img.to_rgba8().pixels().map(|p| p.0).collect(),
    };
    let mut out = RgbImage::new(w, h);
    for (o, p) in out.pixels_mut().zip(rgba) {
        o.0 = match alpha {
            Alpha::Ignore => [p[0], p[1], p[2]],
            Alpha::Over(bg) => {
                let a = p[3] as u32;
                std::array::from_fn(|i| ((p[i] as u32 * a + bg[i] as u32 * (255 - a) + 127) / 255) as u8)
            }
        };
    }
    out
}

/// Brings `img` to 80x160 as `fit` says; `bg` fills the padding. An image
/// that is already 80x160 is returned as it is. A picture at least 80x160 is
/// shrunk by area averaging (each output pixel the mean of the source area it
/// covers); one smaller on either axis is resampled with a Catmull–Rom cubic.
pub fn fit_to_texture(img: RgbImage, fit: Fit, bg: [u8; 3]) -> RgbImage {
    let (tw, th) = (TEXTURE_W as u32, TEXTURE_H as u32);
    let (w, h) = img.dimensions();
    if (w, h) == (tw, th) {
        return img;
    }
    let filter = image::imageops::FilterType::CatmullRom;
    let squared = match fit {
        Fit::Stretch => img,
        Fit::Crop => {
            let side = w.min(h);
            image::imageops::crop_imm(&img, (w - side) / 2, (h - side) / 2, side, side).to_image()
        }
        Fit::Pad => {
            let side = w.max(h);
            let mut canvas = RgbImage::from_pixel(side, side, image::Rgb(bg));
            image::imageops::replace(
                &mut canvas,
                &img,
                ((side - w) / 2) as i64,
                ((side - h) / 2) as i64,
            );
            canvas
        }
    };
    let (sw, sh) = squared.dimensions();
    if sw >= tw && sh >= th {
        // Shrinking: area averaging is the right filter.
        area_average(&squared, tw, th)
    } else {
        image::imageops::resize(&squared, tw, th, filter)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sixteen_bit_rounds_like_octave_means() {
        let img =
            DynamicImage::ImageRgb16(image::ImageBuffer::from_raw(1, 1, vec![128u16, 129, 65535]).unwrap());
        assert_eq!(to_rgb8(&img, Alpha::Ignore).get_pixel(0, 0).0, [0, 1, 255]);
    }

    #[test]
    fn alpha_composites_over_the_background() {
        let img = DynamicImage::ImageRgba8(
            image::ImageBuffer::from_raw(2, 1, vec![255, 255, 255, 0, 200, 0, 0, 255]).unwrap(),
        );
        let out = to_rgb8(&img, Alpha::Over([10, 20, 30]));
        assert_eq!(out.get_pixel(0, 0).0, [10, 20, 30]);
        assert_eq!(out.get_pixel(1, 0).0, [200, 0, 0]);
        assert_eq!(to_rgb8(&img, Alpha::Ignore).get_pixel(0, 0).0, [255, 255, 255]);
    }

    #[test]
    fn fits_give_80x160() {
        for fit in [Fit::Stretch, Fit::Crop, Fit::Pad] {
            let out = fit_to_texture(RgbImage::new(300, 100), fit, [0; 3]);
            assert_eq!(out.dimensions(), (80, 160));
        }
    }
}
