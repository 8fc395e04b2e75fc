//! Reading a PNG a row at a time, so that the memory a picture takes does
//! not grow with its size: a 16384x16384 source and a 512x512 one both pass
//! through a few rows of buffers on their way to an 80x160 texture.
//!
//! Limits, all checked before pixel data is touched where they can be: the
//! file's size ([`MAX_INPUT_BYTES`], counted as it is read, so a pipe or
//! `/dev/zero` is bounded too), the picture's sides ([`MAX_DIMENSION`]), the
//! decoder's own allocations ([`MAX_DECODER_BYTES`]) and, for the one kind
//! of PNG that cannot be read by rows — an interlaced one, whose rows come in
//! seven passes over the whole picture — the size of the whole frame
//! ([`MAX_WHOLE_BYTES`]).

use super::{MAX_INPUT_BYTES, goes_on};
use crate::error::{Error, Problem, Result};
use std::io::{BufReader, Cursor, Read, Seek};
use std::path::{Path, PathBuf};

/// Largest accepted width or height of an input picture.
pub const MAX_DIMENSION: u32 = 16_384;
/// Largest amount of memory the PNG decoder may allocate for itself (its
/// row buffers and chunks), whatever the picture.
pub const MAX_DECODER_BYTES: usize = 16 << 20;
/// Largest picture decoded whole (an interlaced PNG): 48 MiB, a 4096x4096
/// RGB picture.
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

/// A PNG being decoded, a row at a time from the top.
pub struct PngRows {
    path: PathBuf,
    reader: png::Reader<BufReader<Counted>>,
    width: u32,
    height: u32,
    layout: Layout,
    sixteen: bool,
    /// An interlaced picture, decoded whole on the first row asked for.
    whole: Option<Vec<u8>>,
    /// Rows handed out so far.
    next: u32,
}

impl PngRows {
    /// Opens `path` and reads its header, refusing what is not a PNG or
    /// passes a limit.
    pub fn open(path: &Path) -> Result<PngRows> {
        let meta = std::fs::metadata(path).map_err(|e| Error::io(path, e))?;
        if meta.is_dir() {
            return Err(Error::input(path, "is a directory, not a file"));
        }
        if meta.len() > MAX_INPUT_BYTES {
            return Err(super::too_big(path, format!("file is {} bytes", meta.len())));
        }
        let file = std::fs::File::open(path).map_err(|e| Error::io(path, e))?;
        PngRows::from_reader(path, Box::new(file))
    }

    /// A PNG already in memory (a fuzzer's bytes), with `path` for messages.
    pub fn from_bytes(path: &Path, bytes: Vec<u8>) -> Result<PngRows> {
        PngRows::from_reader(path, Box::new(Cursor::new(bytes)))
    }

    fn from_reader(path: &Path, mut input: Box<dyn Read>) -> Result<PngRows> {
        let mut start = Vec::with_capacity(8);
        (&mut input)
            .take(8)
            .read_to_end(&mut start)
            .map_err(|e| Error::io(path, e))?;
        if start.is_empty() {
            return Err(Error::input(path, "empty file, not a PNG image"));
        }
        if start != PNG_SIGNATURE {
            let what = if start.starts_with(b"\xff\xd8\xff") {
                " (it looks like a JPEG)"
            } else if start.starts_with(b"GIF8") {
                " (it looks like a GIF)"
            } else {
                ""
            };
            return Err(Error::input_at(path, "byte 0", format!("not a PNG image{what}")));
        }
        let counted = Counted {
            inner: Box::new(Cursor::new(start).chain(input)),
            read: 0,
        };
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
        if width > MAX_DIMENSION || height > MAX_DIMENSION {
            return Err(Error::input(
                path,
                format!("image is {width}x{height}, larger than the {MAX_DIMENSION}x{MAX_DIMENSION} allowed"),
            ));
        }
        if width == 0 || height == 0 {
            return Err(Error::input(
                path,
                format!("image is {width}x{height}, it has no pixels"),
            ));
        }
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
        let rows = PngRows {
            path: path.to_path_buf(),
            reader,
            width,
            height,
            layout,
            sixteen,
            whole: None,
            next: 0,
        };
        if rows.reader.info().interlaced {
            let need = rows.reader.output_buffer_size().unwrap_or(usize::MAX);
            if need > MAX_WHOLE_BYTES {
                return Err(Error::input(
                    path,
                    format!(
                        "image is {width}x{height} and interlaced: decoding it whole needs {} MiB, \
                         more than the {} MiB allowed (save it without interlacing, which is read by rows)",
                        need.div_ceil(1 << 20),
                        MAX_WHOLE_BYTES >> 20
                    ),
                ));
            }
        }
        Ok(rows)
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
        if self.reader.info().interlaced {
            if self.whole.is_none() {
                let mut frame = vec![0; self.reader.output_buffer_size().unwrap_or(0)];
                self.reader.next_frame(&mut frame).map_err(pixels)?;
                self.whole = Some(frame);
            }
            let n = self.row_bytes();
            let frame = self.whole.as_deref().unwrap_or_default();
            return Ok(frame.get(y * n..(y + 1) * n));
        }
        match self.reader.next_row().map_err(pixels)? {
            Some(row) => Ok(Some(row.data())),
            None => Err(Error::problem(
                &self.path,
                None,
                Problem::Png {
                    what: "corrupt or truncated PNG",
                    source: format!("{} rows of {}", y, self.height).into(),
                },
            )),
        }
    }
}

/// One line for a decoder error: the read limit, an I/O error, or what
/// `what` names.
fn fail(path: &Path, what: &'static str, e: png::DecodingError) -> Error {
    match e {
        png::DecodingError::IoError(e) if goes_on(&e) => super::too_big(path, "it goes on".into()),
        png::DecodingError::IoError(e) if e.kind() != std::io::ErrorKind::UnexpectedEof => Error::io(path, e),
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
            Problem::Png {
                what,
                source: Box::new(source),
            },
        ),
    }
}

/// A file read through a count that stops one byte past
/// [`MAX_INPUT_BYTES`], for a file whose size the file system does not
/// know. The decoder never seeks (it asks for `Seek` for animations), so
/// seeking is refused rather than made to work on a pipe.
struct Counted {
    inner: Box<dyn Read>,
    read: u64,
}

impl Read for Counted {
    fn read(&mut self, buf: &mut [u8]) -> std::io::Result<usize> {
        let room = (MAX_INPUT_BYTES + 1 - self.read).min(buf.len() as u64) as usize;
        let n = self.inner.read(&mut buf[..room])?;
        self.read += n as u64;
        if self.read > MAX_INPUT_BYTES {
            return Err(super::goes_on_error());
        }
        Ok(n)
    }
}

impl Seek for Counted {
    fn seek(&mut self, _: std::io::SeekFrom) -> std::io::Result<u64> {
        Err(std::io::Error::new(
            std::io::ErrorKind::Unsupported,
            "a picture is read from the start to the end",
        ))
    }
}
