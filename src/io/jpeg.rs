//! A JPEG, decoded whole by `jpeg-decoder` (built platform-independent:
//! the same bytes on every CPU and in the editor's page), within bounds
//! checked before any pixel: its metadata, its kind (lossless refused,
//! progressive bounded by its pixels), its sides and its end. One too large
//! to decode whole is decoded at a smaller scale, by the DCT's own scaling.
//! [`picture`](super::picture) hands its rows out as it does every other
//! format's.

use super::source::Source;
use crate::error::{Error, Result};
use std::io::{BufReader, Read, Seek};
use std::path::Path;

/// The pixels a JPEG may decode to whole (counted as RGB at least): at
/// 2773x2773, not subsampled, it peaked at 53,128 KiB (its planes, then the
/// pixels; docs/dither.md). [`whole_budget`](super::whole_budget) gives it.
pub const WHOLE_BUDGET: usize = 22 << 20;

/// The largest JPEG file decoded at full scale; a larger one is decoded by
/// scale whatever its pixels. The bound of `image`'s JPEG decoder, which
/// read the whole file into memory first; `jpeg-decoder`, which decodes
/// every JPEG now, reads as it decodes, so this no longer bounds memory: it
/// keeps a large file's texture what it was.
pub const MAX_WHOLE_JPEG_FILE: u64 = 8 << 20;

/// The most bytes of metadata (APPn and comment segments) a JPEG may have
/// before its picture: its decoder keeps every ICC profile chunk it reads
/// (60 MB of them peaked at 68,776 KiB); a camera's EXIF, ICC profile and
/// XMP take a few hundred KiB.
pub const MAX_JPEG_METADATA: u64 = 4 << 20;

/// The largest progressive JPEG, in pixels (1870x1870): its decoder keeps
/// every coefficient of the whole picture before the first pixel, about 11
/// bytes a pixel at any scale (peaks of 62,668 KiB at 2048x2048, 93,332 at
/// 2773x2773, 145,324 at 4000x4000, before this bound). A CMYK one keeps
/// four planes, so it may have three quarters of this.
pub const MAX_PROGRESSIVE_JPEG_PIXELS: u64 = 3_500_000;

/// The pixels a JPEG decoded at a smaller scale may take (a JPEG past its
/// [`whole_budget`](super::whole_budget), or whose file passes
/// [`MAX_WHOLE_JPEG_FILE`]).
pub const SCALED_JPEG_BYTES: usize = 12 << 20;

/// A JPEG's pixels: 8-bit grey or RGB (CMYK turned into RGB), rows from
/// the top.
pub(super) struct Decoded {
    pub width: u32,
    pub height: u32,
    /// One channel, not three.
    pub grey: bool,
    pub pixels: Vec<u8>,
}

/// Decodes the JPEG in `source` (`path` names it in messages): whole when
/// its decoded pixels fit [`WHOLE_BUDGET`] (counted as RGB at least) and
/// its file [`MAX_WHOLE_JPEG_FILE`], else at the largest of 1, 1/2, 1/4
/// and 1/8 scale whose pixels fit [`SCALED_JPEG_BYTES`]: the texture is
/// 80x160, and a 4000x3000 photo at 1/2 is still 25 times its size each
/// way. Its header is read first, as it streams: `sides` may refuse its
/// size, and a progressive JPEG past [`MAX_PROGRESSIVE_JPEG_PIXELS`] and one
/// whose last scan has no end are refused before any pixel. The decoder
/// allocates at most `max_buffer` bytes.
pub(super) fn decode(
    path: &Path,
    source: &mut Source,
    sides: impl FnOnce(u32, u32) -> Result<()>,
    max_buffer: usize,
) -> Result<Decoded> {
    use jpeg_decoder::PixelFormat as P;
    let header = "corrupt JPEG header";
    let rewind = |source: &mut Source| source.rewind().map_err(|e| Error::io(path, e));
    let metadata = jpeg_metadata(&mut *source).map_err(|e| Error::io(path, e))?;
    if metadata > MAX_JPEG_METADATA {
        return Err(Error::input(
            path,
            format!(
                "{:.1} MiB of metadata (APPn and comment segments) before its picture: more than the \
                 {} MiB a JPEG may have; save it without its metadata, or as a PNG",
                metadata as f64 / f64::from(1 << 20),
                MAX_JPEG_METADATA >> 20
            ),
        ));
    }
    rewind(source)?;
    let mut d = jpeg_decoder::Decoder::new(BufReader::new(&mut *source));
    d.read_info().map_err(|e| jpeg_fail(path, header, e))?;
    let info = d.info().ok_or_else(|| Error::input(path, header))?;
    let (width, height) = (u32::from(info.width), u32::from(info.height));
    let pixels = u64::from(width) * u64::from(height);
    if info.coding_process == jpeg_decoder::CodingProcess::Lossless {
        // Its decoder holds 16-bit planes and a 16-bit copy (about 15
        // bytes a pixel, whatever the precision), ignores the scale,
        // and says RGB24 of a 12-bit one: refused before any pixel.
        return Err(Error::input(
            path,
            "a lossless JPEG: not read (its decoder's memory is not bounded by the picture's \
             size here); save it as a PNG",
        ));
    }
    // The bytes a pixel as decoded: CMYK is turned into RGB in place once
    // decoded. The same file is read again below, to the same header.
    let (grey, bytes) = match info.pixel_format {
        P::L8 => (true, 1u64),
        P::RGB24 => (false, 3),
        P::CMYK32 => (false, 4),
        _ => return Err(Error::input(path, "a 16-bit JPEG: not read; save it as a PNG")),
    };
    // Every component's coefficients are kept: a CMYK one holds four
    // planes (1870x1870 of them peaked at 64,936 KiB), so it may have
    // three quarters of the pixels.
    let components = bytes.max(3);
    if info.coding_process == jpeg_decoder::CodingProcess::DctProgressive
        && pixels * components > MAX_PROGRESSIVE_JPEG_PIXELS * 3
    {
        let cmyk = if components == 4 { "CMYK " } else { "" };
        return Err(Error::input(
            path,
            format!(
                "progressive {cmyk}JPEG of {width}x{height}: more than the {:.1} megapixels a progressive \
                 {cmyk}JPEG may have (its decoder keeps every coefficient, about 11 bytes a pixel); save it \
                 as a baseline JPEG or a PNG, or make it smaller",
                (MAX_PROGRESSIVE_JPEG_PIXELS * 3 / components) as f64 / 1e6,
            ),
        ));
    }
    sides(width, height)?;
    drop(d);
    rewind(source)?;
    if !jpeg_ends(source).map_err(|e| Error::io(path, e))? {
        // The decoder fills a cut-off scan with grey and says nothing.
        return Err(Error::input(
            path,
            "truncated JPEG: its last scan has no end-of-image marker",
        ));
    }
    rewind(source)?;
    let file = source.len();
    let fail = |e| jpeg_fail(path, "corrupt or truncated JPEG", e);
    let mut d = jpeg_decoder::Decoder::new(BufReader::new(source));
    d.set_max_decoding_buffer_size(max_buffer);
    d.read_info().map_err(fail)?;
    let side = |s: u32, eighths: u32| (s * eighths).div_ceil(8);
    let eighths = if pixels * components <= WHOLE_BUDGET as u64 && file <= MAX_WHOLE_JPEG_FILE {
        8
    } else {
        let budget = SCALED_JPEG_BYTES as u64;
        [8, 4, 2, 1]
            .into_iter()
            .find(|&k| u64::from(side(width, k)) * u64::from(side(height, k)) * bytes <= budget)
            .unwrap_or(1)
    };
    // Sides of at most 16384 (checked): they fit u16.
    let (w, h) = d
        .scale(side(width, eighths) as u16, side(height, eighths) as u16)
        .map_err(fail)?;
    let mut data = d.decode().map_err(fail)?;
    let (w, h) = (u32::from(w), u32::from(h));
    if data.len() as u64 != u64::from(w) * u64::from(h) * bytes {
        return Err(Error::input(path, "JPEG decoded to fewer bytes than its size"));
    }
    if bytes == 4 {
        cmyk_to_rgb(&mut data);
    }
    Ok(Decoded {
        width: w,
        height: h,
        grey,
        pixels: data,
    })
}

/// The bytes of a JPEG's APPn and comment segments before its first scan
/// or its end, walked segment by segment from its start (each step reads
/// at least a byte of the bounded input, so the walk ends). Where the
/// segments stop making sense the decoder is left to say what is wrong.
fn jpeg_metadata(input: &mut impl Read) -> std::io::Result<u64> {
    let mut r = BufReader::new(input);
    let mut total = 0u64;
    let walk = |r: &mut BufReader<_>, total: &mut u64| -> std::io::Result<()> {
        let mut two = [0u8; 2];
        r.read_exact(&mut two)?;
        loop {
            let mut b = [0u8; 1];
            r.read_exact(&mut b)?;
            if b[0] != 0xff {
                return Ok(());
            }
            // Fill bytes (FF) may come before a marker's code.
            let code = loop {
                r.read_exact(&mut b)?;
                if b[0] != 0xff {
                    break b[0];
                }
            };
            match code {
                0x01 | 0xd0..=0xd8 => continue,
                0xd9 | 0xda => return Ok(()),
                _ => {}
            }
            r.read_exact(&mut two)?;
            let len = u64::from(u16::from_be_bytes(two));
            if (0xe0..=0xef).contains(&code) || code == 0xfe {
                *total += len;
            }
            std::io::copy(&mut r.by_ref().take(len.saturating_sub(2)), &mut std::io::sink())?;
        }
    };
    match walk(&mut r, &mut total) {
        Err(e) if e.kind() != std::io::ErrorKind::UnexpectedEof => Err(e),
        _ => Ok(total),
    }
}

/// Whether a JPEG's last scan (after its last start-of-scan marker,
/// `FF DA`) reaches the end-of-image marker `FF D9`. Inside a scan a data
/// byte `FF` is always followed by `00` or a restart marker, so the first
/// `FF D9` after the scan starts is its end. Read once, in chunks.
fn jpeg_ends(input: &mut impl Read) -> std::io::Result<bool> {
    let (mut scan, mut ended, mut last) = (false, false, 0u8);
    let mut buf = [0u8; 64 * 1024];
    loop {
        let n = match input.read(&mut buf) {
            Ok(0) => return Ok(scan && ended),
            Ok(n) => n,
            Err(e) if e.kind() == std::io::ErrorKind::Interrupted => continue,
            Err(e) => return Err(e),
        };
        for &b in &buf[..n] {
            if last == 0xff && b == 0xda {
                (scan, ended) = (true, false);
            } else if last == 0xff && b == 0xd9 && scan {
                ended = true;
            }
            last = b;
        }
    }
}

/// `jpeg-decoder`'s CMYK (0 is no ink: it undoes Adobe's inverted
/// samples) as RGB, in place: each channel `(255 - ink) * (255 - black) /
/// 255`, rounded (zune-jpeg, `image`'s decoder, which read the smaller
/// JPEGs before, turned it the same way to within the unit test's 3).
fn cmyk_to_rgb(data: &mut Vec<u8>) {
    let n = data.len() / 4;
    for i in 0..n {
        let [c, m, y, k] = [data[4 * i], data[4 * i + 1], data[4 * i + 2], data[4 * i + 3]];
        let mix = |ink: u8| {
            let t = u32::from(255 - ink) * u32::from(255 - k) + 128;
            (((t >> 8) + t) >> 8) as u8
        };
        data[3 * i..3 * i + 3].copy_from_slice(&[mix(c), mix(m), mix(y)]);
    }
    data.truncate(3 * n);
}

/// `jpeg-decoder`'s refusal of `path` as the error `what` names.
/// The file ending early is said in the tool's words (the decoder passes
/// on `read_exact`'s "failed to fill whole buffer"), another read error as
/// one.
fn jpeg_fail(path: &Path, what: &'static str, e: jpeg_decoder::Error) -> Error {
    match e {
        jpeg_decoder::Error::Io(e) if e.kind() == std::io::ErrorKind::UnexpectedEof => {
            Error::input(path, format!("{what}: the file ends inside a segment"))
        }
        jpeg_decoder::Error::Io(e) => Error::io(path, e),
        e => Error::picture(path, what, e),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A `w`x`h` JPEG of one CMYK colour (ink amounts), written as
    /// Photoshop writes one (Adobe's inverted samples; `ycck`: as YCCK).
    fn cmyk_jpeg(w: u16, h: u16, ink: [u8; 4], ycck: bool) -> Vec<u8> {
        let px: Vec<u8> = (0..usize::from(w) * usize::from(h)).flat_map(|_| ink).collect();
        let mut out = Vec::new();
        let kind = if ycck {
            jpeg_encoder::ColorType::CmykAsYcck
        } else {
            jpeg_encoder::ColorType::Cmyk
        };
        jpeg_encoder::Encoder::new(&mut out, 90)
            .encode(&px, w, h, kind)
            .unwrap();
        out
    }

    fn decoded(bytes: Vec<u8>) -> Decoded {
        let mut source = Source::Memory(std::io::Cursor::new(bytes));
        decode(Path::new("c.jpg"), &mut source, |_, _| Ok(()), 48 << 20).unwrap()
    }

    /// A CMYK (or YCCK) JPEG is read as RGB, each channel `(255 - ink) *
    /// (255 - black) / 255`; one too large to decode whole is decoded by
    /// scale, as an RGB one is (it was refused while `image`'s decoder took
    /// the small ones).
    #[test]
    fn a_cmyk_jpeg_is_read_as_rgb_at_any_size() {
        for (ink, rgb) in [
            ([0, 255, 255, 0], [255, 0, 0]),
            ([0, 0, 0, 255], [0, 0, 0]),
            ([0, 0, 0, 0], [255, 255, 255]),
            ([128, 0, 64, 0], [127, 255, 191]),
            ([0, 0, 0, 128], [127, 127, 127]),
        ] {
            for ycck in [false, true] {
                let d = decoded(cmyk_jpeg(32, 16, ink, ycck));
                assert_eq!(
                    (d.width, d.height, d.grey, d.pixels.len()),
                    (32, 16, false, 32 * 16 * 3)
                );
                for px in d.pixels.chunks(3) {
                    for (got, want) in px.iter().zip(rgb) {
                        assert!(
                            got.abs_diff(want) <= 3,
                            "{ink:?} (YCCK {ycck}): {px:?}, not {rgb:?}"
                        );
                    }
                }
            }
        }
        // 2600x2600 at 4 bytes a pixel is past the 22 MiB decoded whole: at
        // 1/2, 6.8 MB, within the 12 MiB decoded by scale.
        let d = decoded(cmyk_jpeg(2600, 2600, [0, 255, 255, 0], false));
        assert_eq!((d.width, d.height), (1300, 1300));
        assert!(d.pixels.chunks(3).all(|p| p[0] > 250 && p[1] < 5));
    }

    /// The sides are checked after the header and before any pixel: what
    /// the caller's check says is the answer.
    #[test]
    fn the_callers_sides_check_decides() {
        let mut source = Source::Memory(std::io::Cursor::new(cmyk_jpeg(32, 16, [0; 4], false)));
        let e = decode(
            Path::new("c.jpg"),
            &mut source,
            |w, h| Err(Error::input(Path::new("c.jpg"), format!("{w}x{h} refused"))),
            48 << 20,
        )
        .err()
        .unwrap();
        assert!(e.to_string().contains("32x16 refused"), "{e}");
    }
}
