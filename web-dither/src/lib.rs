//! The editor's dither (`crazy-tools edit`): a picture dropped on the page
//! decoded by the library's bounded reader and dithered by the library,
//! behind plain WebAssembly exports for `crazy.js`, as `web/` is for the
//! engine. Its bytes are those `crazy-tools dither` makes of the same file
//! with the same options and colours
//! ([`crazy_tools::site::edit::dither_picture`]).
//!
//! One buffer and one text, as the engine's: the page asks for a buffer
//! ([`crazy_dither_buffer`]), writes the options and the picture into it
//! and calls [`crazy_dither`]; the texture's `.bitmap` file is then at
//! [`crazy_dither_bytes`], or the message in the text.
//!
//! `unsafe` here is only `#[unsafe(no_mangle)]`, which is how a Rust
//! function keeps its name as a WebAssembly export (the linker refuses a
//! duplicate name); no block of unsafe code is run: pointers go out as
//! numbers for the page to read and write the module's memory through.
#![allow(unsafe_code)]

use crazy_tools::c64::bitmap::texture_file_bytes;
use crazy_tools::dither::options::Options;
use crazy_tools::site::edit;
use std::cell::RefCell;
use std::path::Path;

/// The most bytes of options the buffer starts with.
const MAX_OPTIONS: usize = 4096;

#[derive(Default)]
struct State {
    buffer: Vec<u8>,
    bytes: Vec<u8>,
    text: String,
    /// The last picture as the dither read it, and its pens.
    source: Option<(image::RgbImage, [[u8; 3]; 4])>,
    /// Its blurred ΔE00 against the last texture.
    error: f64,
    /// The source as RGBA pixels, for the page.
    rgba: Vec<u8>,
}

thread_local! {
    static STATE: RefCell<State> = RefCell::new(State::default());
}

fn with<T>(f: impl FnOnce(&mut State) -> T) -> T {
    STATE.with_borrow_mut(f)
}

/// The interface's version: the page refuses a module it does not know.
#[unsafe(no_mangle)]
pub extern "C" fn crazy_dither_abi() -> u32 {
    1
}

/// A fresh buffer of `len` bytes (zeros): its address, or 0 when `len` is
/// more than a picture the editor takes (16 MiB) and its options.
#[unsafe(no_mangle)]
pub extern "C" fn crazy_dither_buffer(len: u32) -> usize {
    with(|s| {
        if len as usize > edit::MAX_PICTURE + MAX_OPTIONS {
            return 0;
        }
        s.buffer = vec![0; len as usize];
        s.buffer.as_mut_ptr() as usize
    })
}

/// The buffer is `options_len` bytes of a texture-list line's options
/// (`-a dbs --shimmer-weight 1`; none: `dither`'s defaults), then a picture
/// file's bytes (PNG, JPEG, GIF, BMP, WebP): dithered in the pens
/// `pen0`..`pen3` (each `0xRRGGBB`). 0 with the texture's `.bitmap` file in
/// the bytes and the extension its format is saved under in the text, or
/// -1 with the message in the text.
#[unsafe(no_mangle)]
pub extern "C" fn crazy_dither(options_len: u32, pen0: u32, pen1: u32, pen2: u32, pen3: u32) -> i32 {
    with(|s| {
        let pens = [pen0, pen1, pen2, pen3].map(|p| [(p >> 16) as u8, (p >> 8) as u8, p as u8]);
        match run(s, options_len as usize, pens) {
            Ok(ext) => {
                s.text = ext.to_string();
                0
            }
            Err(e) => {
                s.bytes.clear();
                s.text = e;
                -1
            }
        }
    })
}

/// The buffer's first `options_len` bytes as options, and the rest.
fn split(s: &mut State, options_len: usize) -> Result<(Options, Vec<u8>), String> {
    if options_len > MAX_OPTIONS.min(s.buffer.len()) {
        return Err("the options are longer than the buffer".into());
    }
    let mut head = std::mem::take(&mut s.buffer);
    let rest = head.split_off(options_len);
    let chosen = std::str::from_utf8(&head).map_err(|e| format!("the options are not UTF-8: {e}"))?;
    let tokens: Vec<&str> = chosen.split_whitespace().collect();
    let options = Options::parse(&tokens).map_err(|(_, e)| format!("the options: {e}"))?;
    Ok((options, rest))
}

fn run(s: &mut State, options_len: usize, pens: [[u8; 3]; 4]) -> Result<&'static str, String> {
    s.source = None;
    let (options, picture) = split(s, options_len)?;
    let d =
        edit::dither_picture(Path::new("the picture"), picture, &options, pens).map_err(|e| e.to_string())?;
    s.bytes = texture_file_bytes(&d.texture);
    s.error = edit::blurred_error(&d.source, &d.texture, &pens);
    s.source = Some((d.source, pens));
    Ok(d.ext)
}

/// The last picture dithered again: the buffer is a texture-list line's
/// options; 0 with the `.bitmap` file in the bytes, or -1 with the message
/// in the text (no picture yet, options that do not fit together).
#[unsafe(no_mangle)]
pub extern "C" fn crazy_dither_again(options_len: u32) -> i32 {
    with(|s| {
        let r = split(s, options_len as usize).and_then(|(options, _)| {
            let (source, pens) = s.source.as_ref().ok_or("no picture dithered yet")?;
            let t = edit::dither_again(source, &options, *pens)?;
            Ok((texture_file_bytes(&t), edit::blurred_error(source, &t, pens)))
        });
        match r {
            Ok((bytes, error)) => {
                s.bytes = bytes;
                s.error = error;
                0
            }
            Err(e) => {
                s.bytes.clear();
                s.text = e;
                -1
            }
        }
    })
}

/// The blurred ΔE00 of the last texture against its picture (the search's
/// measure, as `sheet` prints it).
#[unsafe(no_mangle)]
pub extern "C" fn crazy_dither_error() -> f64 {
    with(|s| s.error)
}

/// The last picture as the dither read it, 80x160 RGBA pixels: their
/// address (0: none yet).
#[unsafe(no_mangle)]
pub extern "C" fn crazy_dither_source() -> usize {
    with(|s| {
        let Some((src, _)) = &s.source else { return 0 };
        s.rgba = src.pixels().flat_map(|p| [p.0[0], p.0[1], p.0[2], 255]).collect();
        s.rgba.as_ptr() as usize
    })
}

/// The texture's `.bitmap` file [`crazy_dither`] made: its address.
#[unsafe(no_mangle)]
pub extern "C" fn crazy_dither_bytes() -> usize {
    with(|s| s.bytes.as_ptr() as usize)
}

/// Its length (6,402; 0 after a failure).
#[unsafe(no_mangle)]
pub extern "C" fn crazy_dither_bytes_len() -> u32 {
    with(|s| s.bytes.len() as u32)
}

/// The text's address (UTF-8).
#[unsafe(no_mangle)]
pub extern "C" fn crazy_dither_text() -> usize {
    with(|s| s.text.as_ptr() as usize)
}

/// The text's length in bytes.
#[unsafe(no_mangle)]
pub extern "C" fn crazy_dither_text_len() -> u32 {
    with(|s| s.text.len() as u32)
}

/// The text becomes the methods the editor's panel shows a picture by, as
/// texture-list options, one a line ([`edit::PANEL`]).
#[unsafe(no_mangle)]
pub extern "C" fn crazy_dither_panel() -> i32 {
    with(|s| {
        s.text = edit::PANEL.join("\n");
        0
    })
}
