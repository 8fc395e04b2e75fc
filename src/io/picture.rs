//! Reading a picture a row at a time. A PNG is decoded by rows, so the
//! memory it takes does not grow with its size: a 16384x16384 source and a
//! 512x512 one both pass through a few rows of buffers on their way to an
//! 80x160 texture. JPEG, GIF (its first frame), BMP, WebP and TIFF — told
//! apart by their first bytes, not by the name — are decoded whole by the
//! `image` crate's decoders and handed out by rows the same way.
//!
//! Limits, all checked before pixel data is touched where they can be: the
//! file's size ([`MAX_INPUT_BYTES`](super::MAX_INPUT_BYTES), counted as it is read, so a pipe or
//! `/dev/zero` is bounded too), the picture's sides ([`MAX_DIMENSION`]), the
//! PNG decoder's own allocations ([`MAX_DECODER_BYTES`]) and, for a picture
//! decoded whole — every format but PNG, and an interlaced PNG, whose rows
//! come in seven passes over the whole picture — the size of the whole
//! frame ([`MAX_WHOLE_BYTES`]).

use super::bounded::{self, Counted};
use crate::error::{Error, Problem, Result};
use std::io::{BufReader, Cursor, Read};
use std::path::{Path, PathBuf};

/// Largest accepted width or height of an input picture.
pub const MAX_DIMENSION: u32 = 16_384;
/// Largest amount of memory the PNG decoder may allocate for itself (its
/// row buffers and chunks), whatever the picture.
pub const MAX_DECODER_BYTES: usize = 16 << 20;
/// Largest picture decoded whole (an interlaced PNG, every other format):
/// 48 MiB, a 4096x4096 RGB picture.
pub const MAX_WHOLE_BYTES: usize = 48 << 20;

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
    whole: Option<Vec<u8>>,
    /// What the picture is, for messages ("PNG", "JPEG", …).
    format: &'static str,
    /// Rows handed out so far.
    next: u32,
}

impl PictureRows {
    /// Opens `path` and reads its header, refusing what is not a picture
    /// of a known format or passes a limit.
    pub fn open(path: &Path) -> Result<PictureRows> {
        PictureRows::from_reader(path, Box::new(bounded::open(path)?))
    }

    /// A picture already in memory (a fuzzer's bytes), with `path` for
    /// messages.
    pub fn from_bytes(path: &Path, bytes: Vec<u8>) -> Result<PictureRows> {
        PictureRows::from_reader(path, Box::new(Cursor::new(bytes)))
    }

    fn from_reader(path: &Path, mut input: Box<dyn Read>) -> Result<PictureRows> {
        let mut start = Vec::with_capacity(16);
        (&mut input)
            .take(16)
            .read_to_end(&mut start)
            .map_err(|e| Error::io(path, e))?;
        if start.is_empty() {
            return Err(Error::input(path, "empty file, not a picture"));
        }
        if !start.starts_with(PNG_SIGNATURE) {
            return PictureRows::whole(path, start, input);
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
            format: "PNG",
            next: 0,
        };
        if interlaced && need > MAX_WHOLE_BYTES {
            return Err(Error::input(
                path,
                format!(
                    "PNG image is {width}x{height} and interlaced: decoding it whole needs {} MiB, \
                     more than the {} MiB allowed (save it without interlacing, which is read by rows)",
                    need.div_ceil(1 << 20),
                    MAX_WHOLE_BYTES >> 20
                ),
            ));
        }
        Ok(rows)
    }

    /// A picture in a format other than PNG: read to its end (within
    /// [`MAX_INPUT_BYTES`](super::MAX_INPUT_BYTES)) and decoded whole within [`MAX_WHOLE_BYTES`].
    fn whole(path: &Path, start: Vec<u8>, input: Box<dyn Read>) -> Result<PictureRows> {
        use image::ImageFormat as F;
        // The format, its name, and what a header and a body it refuses
        // are called.
        let (format, name, header, body) = match image::guess_format(&start) {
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
            Ok(F::Tiff) => (
                F::Tiff,
                "TIFF",
                "corrupt TIFF header",
                "corrupt or truncated TIFF",
            ),
            _ => {
                return Err(Error::input_at(
                    path,
                    "byte 0",
                    "not a picture crazy-tools reads (PNG, JPEG, GIF, BMP, WebP or TIFF)",
                ));
            }
        };
        let mut bytes = Vec::new();
        Counted::new(Box::new(Cursor::new(start).chain(input)))
            .read_to_end(&mut bytes)
            .map_err(|e| bounded::read_error(path, e))?;
        let corrupt = |what: &'static str, e: image::ImageError| match e {
            image::ImageError::Limits(_) => Error::input(
                path,
                format!(
                    "decoding this {name} needs more than the {} MiB a picture decoded whole may take",
                    MAX_WHOLE_BYTES >> 20
                ),
            ),
            e => Error::problem(
                path,
                None,
                Problem::Picture {
                    what,
                    source: Box::new(e),
                },
            ),
        };
        let reader = |bounded: bool| {
            let mut r = image::ImageReader::with_format(Cursor::new(&bytes[..]), format);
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
        };
        let (width, height) = reader(false).into_dimensions().map_err(|e| corrupt(header, e))?;
        check_sides(path, name, width, height)?;
        if format == F::Jpeg && !jpeg_ends(&bytes) {
            // The decoder fills a cut-off scan with grey and says nothing.
            return Err(Error::input(
                path,
                "truncated JPEG: its last scan has no end-of-image marker",
            ));
        }
        let img = reader(true).decode().map_err(|e| corrupt(body, e))?;
        use image::DynamicImage as D;
        let (layout, sixteen, data) = match img {
            D::ImageLuma8(i) => (Layout::Grey, false, i.into_raw()),
            D::ImageLumaA8(i) => (Layout::GreyAlpha, false, i.into_raw()),
            D::ImageRgb8(i) => (Layout::Rgb, false, i.into_raw()),
            D::ImageRgba8(i) => (Layout::Rgba, false, i.into_raw()),
            // 16 bits and floats as 16-bit RGBA, big-endian as a PNG's rows.
            other => {
                let raw = other.to_rgba16().into_raw();
                (
                    Layout::Rgba,
                    true,
                    raw.iter().flat_map(|v| v.to_be_bytes()).collect(),
                )
            }
        };
        Ok(PictureRows {
            path: path.to_path_buf(),
            reader: None,
            width,
            height,
            layout,
            sixteen,
            whole: Some(data),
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
            self.whole = Some(frame);
        }
        if let Some(frame) = &self.whole {
            return Ok(frame.get(y * n..(y + 1) * n));
        }
        let Some(reader) = self.reader.as_mut() else {
            return Ok(None);
        };
        match reader.next_row().map_err(pixels)? {
            Some(row) => Ok(Some(row.data())),
            None => Err(Error::problem(
                &self.path,
                None,
                Problem::Picture {
                    what: "corrupt or truncated PNG",
                    source: format!("{} rows of {}", y, self.height).into(),
                },
            )),
        }
    }
}

/// Whether a JPEG's last scan (after its last start-of-scan marker,
/// `FF DA`) reaches the end-of-image marker `FF D9`. Inside a scan a data
/// byte `FF` is always followed by `00` or a restart marker, so the first
/// `FF D9` after the scan starts is its end.
fn jpeg_ends(bytes: &[u8]) -> bool {
    let Some(scan) = bytes.windows(2).rposition(|w| w == [0xff, 0xda]) else {
        return false;
    };
    bytes[scan..].windows(2).any(|w| w == [0xff, 0xd9])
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
        png::DecodingError::LimitsExceeded => Error::input(
            path,
            format!(
                "decoding it needs more than the {} MiB allowed",
                MAX_DECODER_BYTES >> 20
            ),
        ),
        source => Error::problem(
            path,
            None,
            Problem::Picture {
                what,
                source: Box::new(source),
            },
        ),
    }
}
