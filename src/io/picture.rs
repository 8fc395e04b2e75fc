//! Reading a picture a row at a time. A PNG is decoded by rows, so the
//! memory it takes does not grow with its size: a 16384x16384 source and a
//! 512x512 one both pass through a few rows of buffers on their way to an
//! 80x160 texture. JPEG, GIF (its first frame), BMP, WebP and TIFF — told
//! apart by their first bytes, not by the name — are decoded whole and
//! handed out by rows the same way: a JPEG by `jpeg-decoder` (at a smaller
//! scale when it is large), the others by the `image` crate's decoders.
//! TIFF is the `tiff` feature's (the command line's; the editor's page has
//! none).
//!
//! Limits, all checked before pixel data is touched where they can be: the
//! file's size ([`MAX_INPUT_BYTES`](super::MAX_INPUT_BYTES), counted as it is read, so a pipe or
//! `/dev/zero` is bounded too), the picture's sides ([`MAX_DIMENSION`]), the
//! PNG decoder's own allocations ([`MAX_DECODER_BYTES`]) and, for a picture
//! decoded whole — every format but PNG, and an interlaced PNG, whose rows
//! come in seven passes over the whole picture — the size of the whole
//! frame ([`MAX_WHOLE_BYTES`]).

use super::bounded::{self, Counted};
use super::jpeg;
use super::source::{Source, first_bytes};
use crate::error::{Error, Result};
use std::io::{BufReader, Cursor, Read};
use std::path::{Path, PathBuf};

/// Largest accepted width or height of an input picture.
pub const MAX_DIMENSION: u32 = 16_384;
/// Largest amount of memory the PNG decoder may allocate for itself (a
/// row, at most 128 KiB, and the metadata chunks it keeps: an `eXIf` of up
/// to 2 MiB is read), whatever the picture. Text and ICC profiles it is
/// told to skip, and other chunks it skips, take nothing. A chunk's buffer
/// grows by doubling and the old copies stay resident a moment: 16 MiB here
/// let a refused 45 MiB `eXIf` peak at 66,596 KiB.
pub const MAX_DECODER_BYTES: usize = 4 << 20;
/// Largest picture decoded whole (an interlaced PNG, every other format):
/// 48 MiB, a 4096x4096 RGB picture. Each format's decoder takes more than
/// its pixels, so each has its own, smaller budget ([`whole_budget`]); this
/// bounds what the decoders may allocate.
pub const MAX_WHOLE_BYTES: usize = 48 << 20;

/// The pixels a picture of `format` may decode to, whole: what keeps the
/// process under 64 MiB with `-j 1` (docs/dither.md has the peaks). Peak
/// resident memory measured (`/usr/bin/time -f %M`, `dither -j 1 -a
/// nearest`) at 2000², 3000² and 4000² is about 14 MiB of program plus a
/// multiple of the pixel bytes: BMP 1.0, JPEG 1.7 (`jpeg-decoder`, at
/// 2773x2773 not subsampled: its planes, then the pixels), GIF 1.3,
/// TIFF 2.1, WebP 2.4. A WebP counts what its decoder holds beside its
/// pixels: an animated one its canvas and first frame (8 bytes a pixel
/// more), a lossy one with alpha its alpha plane (5 more). An interlaced
/// PNG (its frame, beside the PNG decoder's [`MAX_DECODER_BYTES`]) has
/// 30 MiB. A larger JPEG is decoded at a smaller scale instead; a larger
/// picture of another format is refused.
pub fn whole_budget(format: image::ImageFormat) -> usize {
    use image::ImageFormat as F;
    match format {
        F::Bmp => 40 << 20,
        F::Jpeg => jpeg::WHOLE_BUDGET,
        F::Gif => 32 << 20,
        F::Tiff => 18 << 20,
        F::WebP => 16 << 20,
        _ => 30 << 20,
    }
}

const PNG_SIGNATURE: &[u8; 8] = b"\x89PNG\r\n\x1a\n";

/// The channels of a decoded row, after a palette, a transparent colour
/// (`tRNS`) and depths under 8 bits are expanded, as the `image` crate's
/// decoder expands them.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Layout {
    /// One channel.
    Grey,
    /// Grey, then alpha.
    GreyAlpha,
    /// Red, green, blue.
    Rgb,
    /// Red, green, blue, alpha.
    Rgba,
}

impl Layout {
    /// Channels a pixel.
    pub fn channels(self) -> usize {
        match self {
            Layout::Grey => 1,
            Layout::GreyAlpha => 2,
            Layout::Rgb => 3,
            Layout::Rgba => 4,
        }
    }
}

/// A picture being decoded, a row at a time from the top.
pub struct PictureRows {
    path: PathBuf,
    /// A PNG's decoder; `None` for a picture decoded whole at once.
    reader: Option<png::Reader<BufReader<Counted>>>,
    width: u32,
    height: u32,
    layout: Layout,
    sixteen: bool,
    /// Every row: a picture decoded whole (an interlaced PNG on the first
    /// row asked for).
    whole: Option<Whole>,
    /// The row handed out last, when rows are converted one at a time.
    row: Vec<u8>,
    /// What the picture is, for messages ("PNG", "JPEG", …).
    format: &'static str,
    /// Rows handed out so far.
    next: u32,
}

impl PictureRows {
    /// Opens `path` and reads its header, refusing what is not a picture
    /// of a known format or passes a limit.
    pub fn open(path: &Path) -> Result<PictureRows> {
        use std::io::Seek;
        let (mut file, len) = bounded::open(path, super::MAX_INPUT_BYTES)?;
        let start = first_bytes(path, &mut file)?;
        // A picture decoded whole is decoded from the file itself (a
        // regular file, whose length was checked): its bytes are not held
        // in memory beside its pixels. A pipe's are read first, within the
        // limit.
        if !start.starts_with(PNG_SIGNATURE) && len > 0 && file.rewind().is_ok() {
            return PictureRows::whole(path, &start, Source::File(BufReader::new(file)));
        }
        PictureRows::from_start(path, start, Box::new(file))
    }

    /// A picture already in memory (a fuzzer's bytes), with `path` for
    /// messages.
    pub fn from_bytes(path: &Path, bytes: Vec<u8>) -> Result<PictureRows> {
        // Already in memory: decoded from there, not spooled as a pipe's.
        if !bytes.is_empty() && !bytes.starts_with(PNG_SIGNATURE) {
            let start = bytes[..bytes.len().min(16)].to_vec();
            whole_format(path, &start)?;
            return PictureRows::whole(path, &start, Source::Memory(Cursor::new(bytes)));
        }
        PictureRows::from_reader(path, Box::new(Cursor::new(bytes)))
    }

    fn from_reader(path: &Path, mut input: Box<dyn Read>) -> Result<PictureRows> {
        let start = first_bytes(path, &mut input)?;
        PictureRows::from_start(path, start, input)
    }

    /// A picture whose first bytes, `start`, were read from `input`.
    fn from_start(path: &Path, start: Vec<u8>, input: Box<dyn Read>) -> Result<PictureRows> {
        if !start.starts_with(PNG_SIGNATURE) {
            whole_format(path, &start)?;
            // A pipe's picture is spooled to an unnamed temporary file
            // (within the input limit), not to memory: a Vec grown to
            // 64 MiB would hold up to twice that beside the pixels.
            let mut spool = tempfile::tempfile().map_err(|e| Error::io(path, e))?;
            std::io::copy(
                &mut Counted::new(Box::new(Cursor::new(start.clone()).chain(input))),
                &mut spool,
            )
            .map_err(|e| bounded::read_error(path, e))?;
            use std::io::Seek;
            spool.rewind().map_err(|e| Error::io(path, e))?;
            return PictureRows::whole(path, &start, Source::File(BufReader::new(spool)));
        }
        let counted = Counted::new(Box::new(Cursor::new(start).chain(input)));
        let mut decoder = png::Decoder::new_with_limits(
            BufReader::new(counted),
            png::Limits {
                bytes: MAX_DECODER_BYTES,
            },
        );
        decoder.set_ignore_text_chunk(true);
        decoder.set_ignore_iccp_chunk(true);
        let header = |e| fail(path, "corrupt PNG header", e);
        let info = decoder.read_header_info().map_err(header)?;
        let (width, height) = (info.width, info.height);
        check_sides(path, "PNG", width, height)?;
        // What the `image` crate asks for: palettes, `tRNS` and low depths
        // expanded, 16 bits kept.
        decoder.set_transformations(png::Transformations::EXPAND);
        let reader = decoder.read_info().map_err(header)?;
        let (colour, depth) = reader.output_color_type();
        let layout = match colour {
            png::ColorType::Grayscale => Layout::Grey,
            png::ColorType::GrayscaleAlpha => Layout::GreyAlpha,
            png::ColorType::Rgb => Layout::Rgb,
            png::ColorType::Rgba => Layout::Rgba,
            // EXPAND turns a palette into RGB or RGBA.
            png::ColorType::Indexed => {
                return Err(Error::input(path, "palette PNG the decoder did not expand"));
            }
        };
        let sixteen = depth == png::BitDepth::Sixteen;
        let interlaced = reader.info().interlaced;
        let need = reader.output_buffer_size().unwrap_or(usize::MAX);
        let rows = PictureRows {
            path: path.to_path_buf(),
            reader: Some(reader),
            width,
            height,
            layout,
            sixteen,
            whole: None,
            row: Vec::new(),
            format: "PNG",
            next: 0,
        };
        let budget = whole_budget(image::ImageFormat::Png);
        if interlaced && need > budget {
            return Err(Error::input(
                path,
                format!(
                    "PNG image is {width}x{height} and interlaced: decoding it whole needs {} MiB, \
                     more than the {} MiB allowed (save it without interlacing, which is read by rows)",
                    need.div_ceil(1 << 20),
                    budget >> 20
                ),
            ));
        }
        Ok(rows)
    }

    /// A picture in a format other than PNG, decoded whole within
    /// [`MAX_WHOLE_BYTES`] from `source` (the file, or a pipe's bytes read
    /// within [`MAX_INPUT_BYTES`](super::MAX_INPUT_BYTES)).
    fn whole(path: &Path, start: &[u8], mut source: Source) -> Result<PictureRows> {
        use image::ImageFormat as F;
        let (format, name, header, body) = whole_format(path, start)?;
        let corrupt = |what: &'static str, e: image::ImageError| match e {
            image::ImageError::Limits(_) => Error::input(
                path,
                format!(
                    "decoding this {name} needs more than the {} MiB a picture decoded whole may take",
                    MAX_WHOLE_BYTES >> 20
                ),
            ),
            e => Error::picture(path, what, e),
        };
        let rewind = |source: &mut Source| {
            use std::io::Seek;
            source.rewind().map_err(|e| Error::io(path, e))
        };
        fn reader(
            source: &mut Source,
            format: image::ImageFormat,
            bounded: bool,
        ) -> image::ImageReader<&mut Source> {
            let mut r = image::ImageReader::with_format(source, format);
            if bounded {
                let mut limits = image::Limits::default();
                limits.max_image_width = Some(MAX_DIMENSION);
                limits.max_image_height = Some(MAX_DIMENSION);
                limits.max_alloc = Some(MAX_WHOLE_BYTES as u64);
                r.limits(limits);
            } else {
                // Only the header is read with this one, to name the size.
                r.no_limits();
            }
            r
        }
        // A TIFF's strips may be JPEGs of any size whatever the TIFF's own
        // (a tester's 80x160 TIFF held a 16384x16384 JPEG: 817 MB).
        #[cfg(feature = "tiff")]
        if format == F::Tiff {
            let compression = tiff::decoder::Decoder::new(BufReader::new(&mut source))
                .and_then(|mut d| d.get_tag_u32(tiff::tags::Tag::Compression))
                .unwrap_or(1);
            rewind(&mut source)?;
            if matches!(compression, 6 | 7) {
                return Err(Error::input(
                    path,
                    "a TIFF whose pixels are JPEG-compressed: its JPEGs are not bounded by the TIFF's size; \
                     save it with other compression, or as a PNG",
                ));
            }
        }
        if format == F::Jpeg {
            let sides = |w, h| check_sides(path, "JPEG", w, h);
            let j = jpeg::decode(path, &mut source, sides, MAX_WHOLE_BYTES)?;
            return Ok(PictureRows {
                path: path.to_path_buf(),
                reader: None,
                width: j.width,
                height: j.height,
                layout: if j.grey { Layout::Grey } else { Layout::Rgb },
                sixteen: false,
                whole: Some(Whole::Bytes(j.pixels)),
                row: Vec::new(),
                format: "JPEG",
                next: 0,
            });
        }
        let (width, height) = reader(&mut source, format, false)
            .into_dimensions()
            .map_err(|e| corrupt(header, e))?;
        check_sides(path, name, width, height)?;
        rewind(&mut source)?;
        // A GIF's first frame that is not the whole screen (moved, or
        // larger than it) is decoded apart and then placed: its pixels count
        // too.
        // What a WebP's decoder holds beside its pixels: a lossy one's
        // alpha plane is decoded apart (as a lossless RGBA picture, then its
        // plane: 5 bytes a pixel; a 2048x2048 one peaked at 66,248 KiB when
        // only its pixels counted); an animated one's first frame is
        // decoded onto a canvas (RGBA) from a frame of its own (RGBA, at
        // most the canvas: 8 bytes a pixel; 2048x2048 peaked at 84,608 KiB).
        let (apart, why) = match format {
            F::Gif => {
                let n = gif_frame_apart(&mut source).map_err(|e| corrupt(header, e))?;
                rewind(&mut source)?;
                let why = " with its first frame apart from its screen (that frame counts too)";
                (n, if n > 0 { why } else { "" })
            }
            F::WebP => {
                let mut d = image_webp::WebPDecoder::new(&mut source).map_err(|e| {
                    corrupt(
                        header,
                        image::ImageError::Decoding(image::error::DecodingError::new(F::WebP.into(), e)),
                    )
                })?;
                let (animated, lossy_alpha) = (d.is_animated(), d.is_lossy() && d.has_alpha());
                rewind(&mut source)?;
                let pixels = u64::from(width) * u64::from(height);
                let n = if animated { 8 * pixels } else { 0 } + if lossy_alpha { 5 * pixels } else { 0 };
                let why = match (animated, lossy_alpha) {
                    (true, true) => {
                        " and animated, lossy with alpha (its canvas, first frame and alpha plane count beside \
                         its pixels)"
                    }
                    (true, false) => " and animated (its canvas and first frame count beside its pixels)",
                    (false, true) => " and lossy with alpha (its alpha plane, decoded apart, counts too)",
                    (false, false) => "",
                };
                (n, why)
            }
            _ => (0, ""),
        };
        let decoder = reader(&mut source, format, true)
            .into_decoder()
            .map_err(|e| corrupt(header, e))?;
        let need = image::ImageDecoder::total_bytes(&decoder) + apart;
        let budget = whole_budget(format) as u64;
        if need > budget {
            return Err(Error::input(
                path,
                format!(
                    "{name} image is {width}x{height}{why}: decoding it whole takes {} MiB of pixels, more than \
                     the {} MiB a {name} may (its decoder's own buffers come on top, and the whole stays under \
                     64 MiB); make it smaller, or save it as a PNG, which is read by rows",
                    need.div_ceil(1 << 20),
                    budget >> 20
                ),
            ));
        }
        let img = image::DynamicImage::from_decoder(decoder).map_err(|e| corrupt(body, e))?;
        drop(source);
        use image::DynamicImage as D;
        let (layout, sixteen, data) = match img {
            D::ImageLuma8(i) => (Layout::Grey, false, Whole::Bytes(i.into_raw())),
            D::ImageLumaA8(i) => (Layout::GreyAlpha, false, Whole::Bytes(i.into_raw())),
            D::ImageRgb8(i) => (Layout::Rgb, false, Whole::Bytes(i.into_raw())),
            D::ImageRgba8(i) => (Layout::Rgba, false, Whole::Bytes(i.into_raw())),
            // 16 bits and floats as 16-bit RGBA, big-endian as a PNG's
            // rows, a row at a time (a copy of the whole would double it).
            other => (Layout::Rgba, true, Whole::Image(other)),
        };
        Ok(PictureRows {
            path: path.to_path_buf(),
            reader: None,
            width,
            height,
            layout,
            sixteen,
            whole: Some(data),
            row: Vec::new(),
            format: name,
            next: 0,
        })
    }

    /// What the picture is: "PNG", "JPEG", "GIF", "BMP", "WebP" or "TIFF".
    pub fn format(&self) -> &'static str {
        self.format
    }

    /// Width and height in pixels.
    pub fn dimensions(&self) -> (u32, u32) {
        (self.width, self.height)
    }

    /// The channels of each row.
    pub fn layout(&self) -> Layout {
        self.layout
    }

    /// Whether samples are 16 bits (big-endian, as PNG stores them) rather
    /// than 8.
    pub fn sixteen_bit(&self) -> bool {
        self.sixteen
    }

    /// Bytes in one row.
    pub fn row_bytes(&self) -> usize {
        self.width as usize * self.layout.channels() * if self.sixteen { 2 } else { 1 }
    }

    /// The next row, top first; `None` after the last.
    pub fn next_row(&mut self) -> Result<Option<&[u8]>> {
        if self.next >= self.height {
            return Ok(None);
        }
        let path = &self.path;
        let pixels = |e| fail(path, "corrupt or truncated PNG", e);
        let y = self.next as usize;
        self.next += 1;
        let n = self.row_bytes();
        // An interlaced PNG is decoded whole on the first row asked for.
        if let Some(reader) = self.reader.as_mut().filter(|r| r.info().interlaced)
            && self.whole.is_none()
        {
            let mut frame = vec![0; reader.output_buffer_size().unwrap_or(0)];
            reader.next_frame(&mut frame).map_err(pixels)?;
            self.whole = Some(Whole::Bytes(frame));
        }
        match &self.whole {
            Some(Whole::Bytes(frame)) => return Ok(frame.get(y * n..(y + 1) * n)),
            Some(Whole::Image(img)) => {
                let row = img.crop_imm(0, y as u32, self.width, 1).to_rgba16();
                self.row.clear();
                self.row.extend(row.as_raw().iter().flat_map(|v| v.to_be_bytes()));
                return Ok(Some(&self.row));
            }
            None => {}
        }
        let Some(reader) = self.reader.as_mut() else {
            return Ok(None);
        };
        match reader.next_row().map_err(pixels)? {
            Some(row) => Ok(Some(row.data())),
            None => Err(Error::picture(
                &self.path,
                "corrupt or truncated PNG",
                format!("{} rows of {}", y, self.height),
            )),
        }
    }
}

/// The format of a picture decoded whole, told from its first bytes: the
/// format, its name, and what a header and a body it refuses are called.
/// Anything else is refused here, before a pipe is read.
fn whole_format(
    path: &Path,
    start: &[u8],
) -> Result<(image::ImageFormat, &'static str, &'static str, &'static str)> {
    use image::ImageFormat as F;
    // The format, its name, and what a header and a body it refuses
    // are called.
    Ok(match image::guess_format(start) {
        Ok(F::Jpeg) => (
            F::Jpeg,
            "JPEG",
            "corrupt JPEG header",
            "corrupt or truncated JPEG",
        ),
        Ok(F::Gif) => (F::Gif, "GIF", "corrupt GIF header", "corrupt or truncated GIF"),
        Ok(F::Bmp) => (F::Bmp, "BMP", "corrupt BMP header", "corrupt or truncated BMP"),
        Ok(F::WebP) => (
            F::WebP,
            "WebP",
            "corrupt WebP header",
            "corrupt or truncated WebP",
        ),
        #[cfg(feature = "tiff")]
        Ok(F::Tiff) => (
            F::Tiff,
            "TIFF",
            "corrupt TIFF header",
            "corrupt or truncated TIFF",
        ),
        #[cfg(not(feature = "tiff"))]
        Ok(F::Tiff) => {
            return Err(Error::input(
                path,
                "a TIFF: this build of the library reads none (its `tiff` feature is off); \
                 `crazy-tools dither` reads TIFF, or save it as a PNG",
            ));
        }
        _ if start.starts_with(&crate::c64::TEXTURE_LOAD.to_le_bytes()) => {
            return Err(Error::input_at(
                path,
                "byte 0",
                "a .bitmap texture (load address $8000), not a picture: `dither --decode FILE -o x.png` \
                 turns it into one",
            ));
        }
        _ => {
            return Err(Error::input_at(
                path,
                "byte 0",
                if cfg!(feature = "tiff") {
                    "not a picture crazy-tools reads (PNG, JPEG, GIF, BMP, WebP or TIFF)"
                } else {
                    "not a picture crazy-tools reads (PNG, JPEG, GIF, BMP or WebP)"
                },
            ));
        }
    })
}

/// The RGBA bytes of a GIF's first frame when it is decoded apart from the
/// screen (not at 0,0 or not the screen's size), else 0.
fn gif_frame_apart(source: &mut Source) -> std::result::Result<u64, image::ImageError> {
    let mut options = gif::DecodeOptions::new();
    options.set_color_output(gif::ColorOutput::Indexed);
    let mut d = options.read_info(BufReader::new(source)).map_err(|e| {
        image::ImageError::Decoding(image::error::DecodingError::new(
            image::ImageFormat::Gif.into(),
            e,
        ))
    })?;
    let (sw, sh) = (d.width(), d.height());
    let frame = d.next_frame_info().map_err(|e| {
        image::ImageError::Decoding(image::error::DecodingError::new(
            image::ImageFormat::Gif.into(),
            e,
        ))
    })?;
    Ok(match frame {
        Some(f) if (f.left, f.top, f.width, f.height) != (0, 0, sw, sh) => {
            u64::from(f.width) * u64::from(f.height) * 4
        }
        _ => 0,
    })
}

/// A picture's pixels decoded whole.
enum Whole {
    /// Rows as they are handed out (8-bit, or an interlaced PNG's frame).
    Bytes(Vec<u8>),
    /// 16-bit or floating-point samples, each row converted when asked for.
    Image(image::DynamicImage),
}

/// Refuses a picture larger than [`MAX_DIMENSION`] a side, or empty.
fn check_sides(path: &Path, format: &str, width: u32, height: u32) -> Result<()> {
    if width > MAX_DIMENSION || height > MAX_DIMENSION {
        return Err(Error::input(
            path,
            format!(
                "{format} image is {width}x{height}, larger than the {MAX_DIMENSION}x{MAX_DIMENSION} allowed"
            ),
        ));
    }
    if width == 0 || height == 0 {
        return Err(Error::input(
            path,
            format!("{format} image is {width}x{height}, it has no pixels"),
        ));
    }
    Ok(())
}

/// One line for a PNG decoder error: the read limit, an I/O error, or what
/// `what` names.
fn fail(path: &Path, what: &'static str, e: png::DecodingError) -> Error {
    match e {
        png::DecodingError::IoError(e) if e.kind() != std::io::ErrorKind::UnexpectedEof => {
            bounded::read_error(path, e)
        }
        // Only the metadata the decoder keeps can pass the limit (a row
        // takes 128 KiB at most).
        png::DecodingError::LimitsExceeded => Error::input(
            path,
            format!(
                "its metadata (an eXIf chunk) needs more than the {} MiB the PNG decoder may take; \
                 save it without the metadata",
                MAX_DECODER_BYTES >> 20
            ),
        ),
        source => Error::picture(path, what, source),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Without the `tiff` feature (the editor's page's build) a TIFF is
    /// told by its first bytes and refused with one line, before it is
    /// read; `.ci/run` runs this with `--no-default-features`.
    #[cfg(not(feature = "tiff"))]
    #[test]
    fn a_tiff_is_refused_by_a_build_without_tiff() {
        let mut tiff = b"II*\0\x08\0\0\0".to_vec();
        tiff.resize(64, 0);
        let e = PictureRows::from_bytes(Path::new("p.tif"), tiff).err().unwrap();
        assert!(
            e.to_string().contains("p.tif") && e.to_string().contains("this build of the library reads none"),
            "{e}"
        );
    }

    /// With it, the same bytes are a TIFF, refused as a corrupt one.
    #[cfg(feature = "tiff")]
    #[test]
    fn a_tiff_is_read_as_a_tiff_with_the_feature() {
        let mut tiff = b"II*\0\x08\0\0\0".to_vec();
        tiff.resize(64, 0);
        let e = PictureRows::from_bytes(Path::new("p.tif"), tiff).err().unwrap();
        assert!(e.to_string().contains("TIFF"), "{e}");
        assert!(!e.to_string().contains("reads none"), "{e}");
    }
}
