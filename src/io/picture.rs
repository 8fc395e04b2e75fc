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
use crate::error::{Error, Problem, Result};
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
/// [`whole_budget`], or whose file passes [`MAX_WHOLE_JPEG_FILE`]).
pub const SCALED_JPEG_BYTES: usize = 12 << 20;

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
        F::Jpeg => 22 << 20,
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
            e => Error::problem(
                path,
                None,
                Problem::Picture {
                    what,
                    source: Box::new(e),
                },
            ),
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
            return PictureRows::jpeg(path, &mut source);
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

    /// A JPEG, decoded by `jpeg-decoder` (built platform-independent: the
    /// same bytes on every CPU and in the editor's page): whole when its
    /// decoded pixels fit [`whole_budget`] (counted as RGB at least) and its
    /// file [`MAX_WHOLE_JPEG_FILE`], else at the largest of 1, 1/2, 1/4 and
    /// 1/8 scale whose pixels fit [`SCALED_JPEG_BYTES`] (the DCT's own
    /// scaling): the texture is 80x160, and a 4000x3000 photo at 1/2 is
    /// still 25 times its size each way. Its header is read first, as it
    /// streams: a progressive JPEG past [`MAX_PROGRESSIVE_JPEG_PIXELS`] and
    /// one whose last scan has no end are refused before any pixel.
    fn jpeg(path: &Path, source: &mut Source) -> Result<PictureRows> {
        use jpeg_decoder::PixelFormat as P;
        use std::io::Seek;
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
        // Every component's coefficients are kept: a CMYK one holds four
        // planes (1870x1870 of them peaked at 64,936 KiB), so it may have
        // three quarters of the pixels.
        let components = if info.pixel_format == jpeg_decoder::PixelFormat::CMYK32 {
            4
        } else {
            3
        };
        if info.coding_process == jpeg_decoder::CodingProcess::DctProgressive
            && pixels * components > MAX_PROGRESSIVE_JPEG_PIXELS * 3
        {
            return Err(Error::input(
                path,
                format!(
                    "progressive {}JPEG of {width}x{height}: more than the {:.1} megapixels a progressive \
                     {}JPEG may have (its decoder keeps every coefficient, about 11 bytes a pixel); save it \
                     as a baseline JPEG or a PNG, or make it smaller",
                    if components == 4 { "CMYK " } else { "" },
                    (MAX_PROGRESSIVE_JPEG_PIXELS * 3 / components) as f64 / 1e6,
                    if components == 4 { "CMYK " } else { "" },
                ),
            ));
        }
        check_sides(path, "JPEG", width, height)?;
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
        d.set_max_decoding_buffer_size(MAX_WHOLE_BYTES);
        d.read_info().map_err(fail)?;
        // CMYK is turned into RGB in place once decoded.
        let (layout, bytes) = match d.info().map(|i| i.pixel_format) {
            Some(P::L8) => (Layout::Grey, 1),
            Some(P::RGB24) => (Layout::Rgb, 3),
            Some(P::CMYK32) => (Layout::Rgb, 4),
            _ => {
                return Err(Error::input(path, "a 16-bit JPEG: not read; save it as a PNG"));
            }
        };
        let side = |s: u32, eighths: u32| (s * eighths).div_ceil(8);
        let eighths = if pixels * bytes.max(3) <= whole_budget(image::ImageFormat::Jpeg) as u64
            && file <= MAX_WHOLE_JPEG_FILE
        {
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
        Ok(PictureRows {
            path: path.to_path_buf(),
            reader: None,
            width: w,
            height: h,
            layout,
            sixteen: false,
            whole: Some(Whole::Bytes(data)),
            row: Vec::new(),
            format: "JPEG",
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
fn jpeg_fail(path: &Path, what: &'static str, e: jpeg_decoder::Error) -> Error {
    Error::problem(
        path,
        None,
        Problem::Picture {
            what,
            source: Box::new(e),
        },
    )
}

/// The first bytes of a picture, enough to tell its format.
fn first_bytes(path: &Path, input: &mut impl Read) -> Result<Vec<u8>> {
    let mut start = Vec::with_capacity(16);
    input
        .take(16)
        .read_to_end(&mut start)
        .map_err(|e| Error::io(path, e))?;
    if start.is_empty() {
        return Err(Error::input(path, "empty file, not a picture"));
    }
    Ok(start)
}

/// Where a picture decoded whole is read from.
enum Source {
    /// A regular file, read by the decoder itself.
    File(BufReader<std::fs::File>),
    /// Bytes read from a pipe or handed in (a fuzzer's).
    Memory(Cursor<Vec<u8>>),
}

impl Source {
    /// Its length in bytes (a file's, as the file system knows it).
    fn len(&self) -> u64 {
        match self {
            Source::File(f) => f.get_ref().metadata().map_or(u64::MAX, |m| m.len()),
            Source::Memory(m) => m.get_ref().len() as u64,
        }
    }
}

impl Read for Source {
    fn read(&mut self, buf: &mut [u8]) -> std::io::Result<usize> {
        match self {
            Source::File(f) => f.read(buf),
            Source::Memory(m) => m.read(buf),
        }
    }
}

impl std::io::BufRead for Source {
    fn fill_buf(&mut self) -> std::io::Result<&[u8]> {
        match self {
            Source::File(f) => f.fill_buf(),
            Source::Memory(m) => m.fill_buf(),
        }
    }
    fn consume(&mut self, n: usize) {
        match self {
            Source::File(f) => f.consume(n),
            Source::Memory(m) => m.consume(n),
        }
    }
}

impl std::io::Seek for Source {
    fn seek(&mut self, to: std::io::SeekFrom) -> std::io::Result<u64> {
        match self {
            Source::File(f) => f.seek(to),
            Source::Memory(m) => m.seek(to),
        }
    }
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
                let p = Path::new("c.jpg");
                let mut rows = PictureRows::from_bytes(p, cmyk_jpeg(32, 16, ink, ycck)).unwrap();
                assert_eq!((rows.dimensions(), rows.layout()), ((32, 16), Layout::Rgb));
                let row = rows.next_row().unwrap().unwrap().to_vec();
                for px in row.chunks(3) {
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
        let big = cmyk_jpeg(2600, 2600, [0, 255, 255, 0], false);
        let mut rows = PictureRows::from_bytes(Path::new("big.jpg"), big).unwrap();
        assert_eq!(rows.dimensions(), (1300, 1300));
        assert!(
            rows.next_row()
                .unwrap()
                .unwrap()
                .chunks(3)
                .all(|p| p[0] > 250 && p[1] < 5)
        );
    }
}
