//! Bringing a picture to 80x160 sRGB, ready to dither: colour types,
//! transparency and resizing, a row at a time as it is decoded. (Decoding,
//! with its limits, is at the I/O edge: [`crate::io::PictureRows`].)

use crate::c64::{TEXTURE_H, TEXTURE_W};
use crate::error::Result;
use crate::io::{self, picture::Layout};
use crate::resample::{AreaAverage, area_average};
use image::RgbImage;
#[cfg(test)]
use image::{DynamicImage, GenericImageView};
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
/// the 80x160 sRGB image [`crate::dither::dither`] takes. A picture at
/// least 80x160 once fitted is read a row at a time into the area average
/// ([`AreaAverage`]), so its memory is a few rows whatever its size; a
/// smaller one (under 160 pixels on a side, so small by definition) is read
/// whole and resampled. Either way the bytes are those of decoding the whole
/// picture, converting it (`to_rgb8`, the tests' reference) and [`fit_to_texture`].
///
/// With `Crop`, rows below the kept square are not decoded at all.
pub fn read_picture(path: &Path, fit: Fit, alpha: Alpha) -> Result<RgbImage> {
    fit_picture(io::PictureRows::open(path)?, fit, alpha)
}

/// [`read_picture`] of a picture already opened (from a file or bytes).
pub fn fit_picture(mut rows: io::PictureRows, fit: Fit, alpha: Alpha) -> Result<RgbImage> {
    let (w, h) = rows.dimensions();
    let bg = match alpha {
        Alpha::Over(c) => c,
        Alpha::Ignore => [0; 3],
    };
    let pixels = Pixels {
        layout: rows.layout(),
        sixteen: rows.sixteen_bit(),
        alpha,
    };
    let (tw, th) = (TEXTURE_W as u32, TEXTURE_H as u32);
    let square = match fit {
        Fit::Stretch => (w, h),
        Fit::Crop => (w.min(h), w.min(h)),
        Fit::Pad => (w.max(h), w.max(h)),
    };
    if square.0 < tw || square.1 < th || (w, h) == (tw, th) {
        let mut img = Vec::with_capacity(w as usize * h as usize * 3);
        let mut line = vec![0; w as usize * 3];
        while let Some(row) = rows.next_row()? {
            pixels.convert::<3>(row, &mut line);
            img.extend_from_slice(&line);
        }
        let img = RgbImage::from_raw(w, h, img).expect("w*h*3 bytes");
        return Ok(fit_to_texture(img, fit, bg));
    }
    // Grey needs one sum a pixel, not three, when everything stays grey.
    let grey_bg = bg[0] == bg[1] && bg[1] == bg[2];
    let grey = pixels.grey(grey_bg || fit != Fit::Pad && pixels.opaque());
    if grey {
        stream::<1>(&mut rows, &pixels, fit, bg, square)
    } else {
        stream::<3>(&mut rows, &pixels, fit, bg, square)
    }
}

/// The streamed path of [`read_picture`]: rows converted to `C` channels,
/// placed as `fit` places them on a `square` canvas, into the average.
fn stream<const C: usize>(
    rows: &mut io::PictureRows,
    pixels: &Pixels,
    fit: Fit,
    bg: [u8; 3],
    square: (u32, u32),
) -> Result<RgbImage> {
    let (w, h) = rows.dimensions();
    let (w, h) = (w as usize, h as usize);
    let (sw, sh) = (square.0 as usize, square.1 as usize);
    let mut avg = AreaAverage::<C>::new(square.0, square.1, TEXTURE_W as u32, TEXTURE_H as u32);
    let mut line = vec![0; w * C];
    match fit {
        Fit::Stretch => {
            while let Some(row) = rows.next_row()? {
                pixels.convert::<C>(row, &mut line);
                avg.push(&line);
            }
        }
        Fit::Crop => {
            // The centred square, as `imageops::crop_imm` cuts it.
            let (x0, y0) = ((w - sw) / 2, (h - sh) / 2);
            for y in 0..y0 + sh {
                let Some(row) = rows.next_row()? else { break };
                if y >= y0 {
                    pixels.convert::<C>(row, &mut line);
                    avg.push(&line[x0 * C..(x0 + sw) * C]);
                }
            }
        }
        Fit::Pad => {
            // The picture centred on a background canvas, as
            // `imageops::replace` puts it.
            let (x0, y0) = ((sw - w) / 2, (sh - h) / 2);
            let blank = bg[..C].repeat(sw);
            let mut canvas = blank.clone();
            for _ in 0..y0 {
                avg.push(&blank);
            }
            while let Some(row) = rows.next_row()? {
                pixels.convert::<C>(row, &mut canvas[x0 * C..(x0 + w) * C]);
                avg.push(&canvas);
            }
            for _ in y0 + h..sh {
                avg.push(&blank);
            }
        }
    }
    Ok(avg.finish())
}

/// How a decoded row becomes 8-bit sRGB: exactly what `to_rgb8` does to
/// a whole picture, a row at a time.
struct Pixels {
    layout: Layout,
    sixteen: bool,
    alpha: Alpha,
}

impl Pixels {
    /// Whether every pixel comes out grey (three equal channels), given
    /// whether any background that shows is grey.
    fn grey(&self, grey_background: bool) -> bool {
        match self.layout {
            Layout::Grey | Layout::GreyAlpha => grey_background,
            Layout::Rgb | Layout::Rgba => false,
        }
    }

    /// Whether the background never shows through a pixel.
    fn opaque(&self) -> bool {
        matches!(self.alpha, Alpha::Ignore) || matches!(self.layout, Layout::Grey | Layout::Rgb)
    }

    /// Converts one raw row into `out`, `C` channels a pixel: 3 for RGB,
    /// 1 for the one channel of a picture [`Pixels::grey`] said is grey.
    fn convert<const C: usize>(&self, raw: &[u8], out: &mut [u8]) {
        let n = self.layout.channels();
        match (self.layout, self.sixteen) {
            // The common cases, without a detour through RGBA.
            (Layout::Rgb, false) if C == 3 => out.copy_from_slice(raw),
            (Layout::Grey, false) if C == 1 => out.copy_from_slice(raw),
            (Layout::Grey, false) => {
                for (o, &v) in out.chunks_exact_mut(C).zip(raw) {
                    o.fill(v);
                }
            }
            (_, false) => {
                for (o, p) in out.chunks_exact_mut(C).zip(raw.chunks_exact(n)) {
                    self.put::<C>(o, std::array::from_fn(|c| p[c.min(n - 1)]), n);
                }
            }
            (_, true) => {
                for (o, p) in out.chunks_exact_mut(C).zip(raw.chunks_exact(2 * n)) {
                    // round(v / 257) without floats: v/257 is never exactly x.5.
                    let at = |c: usize| {
                        let v = u16::from_be_bytes([p[2 * c], p[2 * c + 1]]);
                        ((v as u32 + 128) / 257) as u8
                    };
                    self.put::<C>(o, std::array::from_fn(|c| at(c.min(n - 1))), n);
                }
            }
        }
    }

    /// One pixel out, from its first four samples as read (`n` of them
    /// real: grey is spread to three, a missing alpha is opaque).
    fn put<const C: usize>(&self, out: &mut [u8], s: [u8; 4], n: usize) {
        let (rgb, a) = match n {
            1 => ([s[0]; 3], 255),
            2 => ([s[0]; 3], s[1]),
            3 => ([s[0], s[1], s[2]], 255),
            _ => ([s[0], s[1], s[2]], s[3]),
        };
        let px = match self.alpha {
            Alpha::Ignore => rgb,
            Alpha::Over(bg) => {
                let a = a as u32;
                std::array::from_fn(|i| ((rgb[i] as u32 * a + bg[i] as u32 * (255 - a) + 127) / 255) as u8)
            }
        };
        out.copy_from_slice(&px[..C]);
    }
}

/// 8-bit sRGB of any decoded PNG: grey is copied to all three channels, a
/// palette is expanded (the decoder does it), 16-bit values become
/// `round(v/257)`, and alpha is handled as `alpha` says. (The reference
/// [`read_picture`]'s rows are checked against.)
#[cfg(test)]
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

    /// A PNG of random pixels in the given colour type, depth and
    /// interlacing, written with the `png` crate, and the name it is under.
    fn random_png(
        dir: &Path,
        (w, h): (u32, u32),
        colour: png::ColorType,
        depth: png::BitDepth,
        rng: &mut crate::rng::Rng,
    ) -> std::path::PathBuf {
        let path = dir.join(format!("{w}x{h}-{colour:?}-{depth:?}.png"));
        let mut out = Vec::new();
        let mut enc = png::Encoder::new(&mut out, w, h);
        enc.set_color(colour);
        enc.set_depth(depth);
        if colour == png::ColorType::Indexed {
            let palette: Vec<u8> = (0..256 * 3).map(|_| rng.below(256) as u8).collect();
            enc.set_palette(palette);
            enc.set_trns((0..200).map(|_| rng.below(256) as u8).collect::<Vec<_>>());
        }
        if colour == png::ColorType::Grayscale && depth == png::BitDepth::Eight {
            // A transparent grey: tRNS makes it grey with alpha.
            enc.set_trns(vec![0, 17]);
        }
        let mut writer = enc.write_header().unwrap();
        let bits = depth as usize
            * match colour {
                png::ColorType::Grayscale | png::ColorType::Indexed => 1,
                png::ColorType::GrayscaleAlpha => 2,
                png::ColorType::Rgb => 3,
                png::ColorType::Rgba => 4,
            };
        let row = (w as usize * bits).div_ceil(8);
        // Smooth areas and noise, so averages and alpha both matter.
        let data: Vec<u8> = (0..row * h as usize)
            .map(|i| {
                if i % 7 < 3 {
                    rng.below(256) as u8
                } else {
                    (i / row) as u8
                }
            })
            .collect();
        writer.write_image_data(&data).unwrap();
        writer.finish().unwrap();
        std::fs::write(&path, &out).unwrap();
        path
    }

    #[test]
    fn rows_as_read_give_the_bytes_of_the_whole_picture() {
        use png::{BitDepth as D, ColorType as T};
        let dir = tempfile::tempdir().unwrap();
        let mut rng = crate::rng::Rng::new(19);
        let kinds = [
            (T::Grayscale, D::One),
            (T::Grayscale, D::Four),
            (T::Grayscale, D::Eight),
            (T::Grayscale, D::Sixteen),
            (T::GrayscaleAlpha, D::Eight),
            (T::GrayscaleAlpha, D::Sixteen),
            (T::Rgb, D::Eight),
            (T::Rgb, D::Sixteen),
            (T::Rgba, D::Eight),
            (T::Rgba, D::Sixteen),
            (T::Indexed, D::Eight),
            (T::Indexed, D::Two),
        ];
        let sizes = [(80, 160), (300, 200), (161, 400), (50, 300), (7, 5), (1000, 170)];
        let mut checked = 0;
        for (colour, depth) in kinds {
            for size in sizes {
                let path = random_png(dir.path(), size, colour, depth, &mut rng);
                let whole = image::open(&path).unwrap();
                for alpha in [
                    Alpha::Ignore,
                    Alpha::Over([0; 3]),
                    Alpha::Over([200, 30, 90]),
                    Alpha::Over([99; 3]),
                ] {
                    for fit in [Fit::Stretch, Fit::Crop, Fit::Pad] {
                        let bg = match alpha {
                            Alpha::Over(c) => c,
                            Alpha::Ignore => [0; 3],
                        };
                        let want = fit_to_texture(to_rgb8(&whole, alpha), fit, bg);
                        let got = read_picture(&path, fit, alpha).unwrap();
                        assert!(got == want, "{} {fit:?} {alpha:?}", path.display());
                        checked += 1;
                    }
                }
            }
        }
        assert_eq!(checked, 12 * 6 * 4 * 3);
    }

    /// An interlaced (Adam7) 8-bit RGB PNG of `rgb`, written by hand: the
    /// `png` crate does not write interlaced pictures. The pixel data goes
    /// in stored (uncompressed) deflate blocks.
    pub(crate) fn adam7_png(w: u32, h: u32, rgb: &[u8]) -> Vec<u8> {
        fn crc(bytes: &[u8]) -> u32 {
            let mut c = !0u32;
            for &b in bytes {
                c ^= b as u32;
                for _ in 0..8 {
                    c = if c & 1 == 1 {
                        0xedb8_8320 ^ (c >> 1)
                    } else {
                        c >> 1
                    };
                }
            }
            !c
        }
        fn chunk(out: &mut Vec<u8>, kind: &[u8; 4], data: &[u8]) {
            out.extend((data.len() as u32).to_be_bytes());
            let body = [&kind[..], data].concat();
            out.extend(&body);
            out.extend(crc(&body).to_be_bytes());
        }
        let mut raw = Vec::new();
        for (x0, y0, dx, dy) in [
            (0, 0, 8, 8),
            (4, 0, 8, 8),
            (0, 4, 4, 8),
            (2, 0, 4, 4),
            (0, 2, 2, 4),
            (1, 0, 2, 2),
            (0, 1, 1, 2),
        ] {
            if x0 >= w {
                continue;
            }
            for y in (y0..h).step_by(dy) {
                raw.push(0); // filter: none
                for x in (x0..w).step_by(dx) {
                    let i = (y * w + x) as usize * 3;
                    raw.extend(&rgb[i..i + 3]);
                }
            }
        }
        let mut z = vec![0x78, 0x01];
        let blocks: Vec<&[u8]> = raw.chunks(65535).collect();
        for (i, b) in blocks.iter().enumerate() {
            z.push((i + 1 == blocks.len()) as u8);
            z.extend((b.len() as u16).to_le_bytes());
            z.extend((!(b.len() as u16)).to_le_bytes());
            z.extend(*b);
        }
        let (mut a, mut b) = (1u32, 0u32);
        for &v in &raw {
            a = (a + v as u32) % 65521;
            b = (b + a) % 65521;
        }
        z.extend(((b << 16) | a).to_be_bytes());
        let mut out = PNG_SIGNATURE_FOR_TESTS.to_vec();
        let ihdr = [&w.to_be_bytes()[..], &h.to_be_bytes(), &[8, 2, 0, 0, 1]].concat();
        chunk(&mut out, b"IHDR", &ihdr);
        chunk(&mut out, b"IDAT", &z);
        chunk(&mut out, b"IEND", &[]);
        out
    }

    const PNG_SIGNATURE_FOR_TESTS: &[u8; 8] = b"\x89PNG\r\n\x1a\n";

    #[test]
    fn interlaced_pictures_are_read_whole_within_their_limit() {
        let dir = tempfile::tempdir().unwrap();
        let mut rng = crate::rng::Rng::new(3);
        for (w, h) in [(300, 200), (81, 161), (50, 20), (3, 1)] {
            let rgb: Vec<u8> = (0..w * h * 3)
                .map(|i| {
                    if i % 5 == 0 {
                        rng.below(256) as u8
                    } else {
                        (i / 97) as u8
                    }
                })
                .collect();
            let path = dir.path().join(format!("adam7-{w}x{h}.png"));
            std::fs::write(&path, adam7_png(w, h, &rgb)).unwrap();
            let whole = image::open(&path).unwrap();
            assert_eq!(whole.to_rgb8().as_raw(), &rgb, "the test's encoder");
            for fit in [Fit::Stretch, Fit::Crop, Fit::Pad] {
                let want = fit_to_texture(to_rgb8(&whole, Alpha::Ignore), fit, [0; 3]);
                assert!(
                    read_picture(&path, fit, Alpha::Ignore).unwrap() == want,
                    "{w}x{h} {fit:?}"
                );
            }
        }
        // 3240x3240 RGB is just over the 30 MiB an interlaced PNG may take
        // (io::whole_budget).
        assert_eq!(io::whole_budget(image::ImageFormat::Png), 30 << 20);
        let path = dir.path().join("big-adam7.png");
        let (w, h) = (3240, 3240);
        std::fs::write(&path, adam7_png(w, h, &vec![9; (w * h * 3) as usize])).unwrap();
        let e = read_picture(&path, Fit::Stretch, Alpha::Ignore)
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("interlaced") && e.contains("31 MiB") && e.contains("30 MiB"),
            "{e}"
        );
    }
}
