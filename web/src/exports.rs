//! The WebAssembly exports: numbers in, numbers out; state in one
//! thread-local (the page has one thread).
//!
//! `unsafe` here is only `#[unsafe(no_mangle)]`, which is how a Rust
//! function keeps its name as a WebAssembly export. The attribute is unsafe
//! because two items of one name would clash at link time; every name here
//! starts with `crazy_` and is defined once, and the linker refuses a
//! duplicate. No block of unsafe code is run: pointers go out as numbers
//! for the page to read and write the module's memory through
//! (`WebAssembly.Memory`), never come back in.
#![allow(unsafe_code)]

use super::{State, input};
use std::cell::RefCell;

thread_local! {
    static STATE: RefCell<State> = RefCell::new(State::default());
}

fn with<T>(f: impl FnOnce(&mut State) -> T) -> T {
    STATE.with_borrow_mut(f)
}

/// 0, or -1 with the message in the text.
fn status(s: &mut State, r: Result<(), String>) -> i32 {
    answer(s, r.map(|()| None))
}

/// 0 with the answer (if any) in the text, or -1 with the message there.
fn answer(s: &mut State, r: Result<Option<String>, String>) -> i32 {
    match r {
        Ok(text) => {
            if let Some(t) = text {
                s.text = t;
            }
            0
        }
        Err(e) => {
            s.text = e;
            -1
        }
    }
}

/// The interface's version: the page refuses a module it does not know.
#[unsafe(no_mangle)]
pub extern "C" fn crazy_abi() -> u32 {
    1
}

/// A fresh buffer of `len` bytes (zeros) for the page to write into: its
/// address, or 0 when `len` is more than a buffer may hold.
#[unsafe(no_mangle)]
pub extern "C" fn crazy_buffer(len: u32) -> usize {
    with(|s| s.buffer(len as usize).map_or(0, |b| b.as_mut_ptr() as usize))
}

/// The text's address (UTF-8; see [`crazy_text_len`]).
#[unsafe(no_mangle)]
pub extern "C" fn crazy_text() -> usize {
    with(|s| s.text.as_ptr() as usize)
}

/// The text's length in bytes.
#[unsafe(no_mangle)]
pub extern "C" fn crazy_text_len() -> u32 {
    with(|s| s.text.len() as u32)
}

/// Reads the buffer as `world.txt`; the text names its files.
#[unsafe(no_mangle)]
pub extern "C" fn crazy_world() -> i32 {
    with(|s| {
        let r = s.world();
        status(s, r)
    })
}

/// Takes the buffer as file `i` of the world's list.
#[unsafe(no_mangle)]
pub extern "C" fn crazy_file(i: u32) -> i32 {
    with(|s| {
        let r = s.file(i as usize);
        status(s, r)
    })
}

/// Opens the world from its files; the text names the engines.
#[unsafe(no_mangle)]
pub extern "C" fn crazy_start() -> i32 {
    with(|s| {
        let r = s.start();
        status(s, r)
    })
}

/// Shows the fragment in the buffer (see `crazy_tools::site::fragment`).
#[unsafe(no_mangle)]
pub extern "C" fn crazy_fragment() -> i32 {
    with(|s| {
        let r = s.fragment();
        status(s, r)
    })
}

/// One pass of the main loop with the joystick: `move_by` 1 forward, -1
/// back; `turn` 1 left, -1 right.
#[unsafe(no_mangle)]
pub extern "C" fn crazy_tick(move_by: i32, turn: i32) {
    with(|s| {
        if let Some(p) = &mut s.player {
            p.tick(input(move_by, turn));
        }
    })
}

/// Draws the frame: the RGBA pixels' address ([`crazy_width`] x
/// [`crazy_height`]), or 0 before the world is loaded.
#[unsafe(no_mangle)]
pub extern "C" fn crazy_render() -> usize {
    with(|s| {
        let State { player, pixels, .. } = s;
        match player {
            Some(p) => {
                p.render_rgba(pixels);
                pixels.as_ptr() as usize
            }
            None => 0,
        }
    })
}

/// The frame's width in pixels.
#[unsafe(no_mangle)]
pub extern "C" fn crazy_width() -> u32 {
    with(|s| s.player.as_mut().map_or(0, |p| p.size().0 as u32))
}

/// The frame's height in pixels.
#[unsafe(no_mangle)]
pub extern "C" fn crazy_height() -> u32 {
    with(|s| s.player.as_mut().map_or(0, |p| p.size().1 as u32))
}

/// The text becomes `x y theta frame engine short reach` (x and y raw 8.8;
/// short: columns of the last frame that ran out of steps, reach: the cap
/// that reaches their walls).
#[unsafe(no_mangle)]
pub extern "C" fn crazy_status() -> i32 {
    with(|s| {
        let r = s.status().map(Some);
        answer(s, r)
    })
}

/// The text becomes the fragment that shows this view again.
#[unsafe(no_mangle)]
pub extern "C" fn crazy_link() -> i32 {
    with(|s| {
        let r = s.player().map(|p| Some(p.link()));
        answer(s, r)
    })
}

/// The text becomes the inputs since the last fragment, as `walk`'s
/// joystick script (empty: none).
#[unsafe(no_mangle)]
pub extern "C" fn crazy_keys() -> i32 {
    with(|s| {
        let r = s.player().map(|p| Some(p.keys().unwrap_or_default()));
        answer(s, r)
    })
}

/// The last fragment had `bare` (1) or not (0).
#[unsafe(no_mangle)]
pub extern "C" fn crazy_bare() -> i32 {
    with(|s| i32::from(s.bare))
}

/// The last fragment had `still` (1) or not (0).
#[unsafe(no_mangle)]
pub extern "C" fn crazy_still() -> i32 {
    with(|s| i32::from(s.still))
}

/// Shows or hides the map from above.
#[unsafe(no_mangle)]
pub extern "C" fn crazy_toggle_map() {
    with(|s| {
        if let Some(p) = &mut s.player {
            p.show_map = !p.show_map;
        }
    })
}

/// The engine is engine `i` of the list `crazy_start` gave (modulo its
/// length).
#[unsafe(no_mangle)]
pub extern "C" fn crazy_set_engine(i: u32) {
    use crazy_tools::named::Named;
    let all = crazy_tools::raycast::Engine::all();
    with(|s| {
        if let Some(p) = &mut s.player {
            p.engine = all[i as usize % all.len()];
        }
    })
}

/// Reads the buffer as the editor's symbol table; the text lists its
/// symbols (`CHAR VALUE X Y` a line, the character as its code).
#[unsafe(no_mangle)]
pub extern "C" fn crazy_symbols() -> i32 {
    with(|s| {
        let r = s.symbols();
        status(s, r)
    })
}

/// Compiles the buffer as the edited text map with the symbol table and
/// walks it; the text is the border's first gap (`X Y`) or empty.
#[unsafe(no_mangle)]
pub extern "C" fn crazy_edit_map() -> i32 {
    with(|s| {
        let r = s.edit_map();
        status(s, r)
    })
}

/// The map's `.map` file as the player has it now: its address (see
/// [`crazy_bytes_len`]).
#[unsafe(no_mangle)]
pub extern "C" fn crazy_map_file() -> usize {
    with(|s| {
        s.bytes = s.player.as_ref().map(|p| p.map_bytes()).unwrap_or_default();
        s.bytes.as_ptr() as usize
    })
}

/// The key's `.key` file as the player has it now: its address.
#[unsafe(no_mangle)]
pub extern "C" fn crazy_key_file() -> usize {
    with(|s| {
        s.bytes = s.player.as_ref().map(|p| p.key_bytes()).unwrap_or_default();
        s.bytes.as_ptr() as usize
    })
}

/// Texture `n`'s RGBA pixels (80 x 160), their address; 0 when the world
/// has no texture `n`.
#[unsafe(no_mangle)]
pub extern "C" fn crazy_texture(n: u32) -> usize {
    with(|s| {
        let State { player, bytes, .. } = s;
        match player.as_ref().zip(u8::try_from(n).ok()) {
            Some((p, n)) if p.texture_rgba(n, bytes).is_some() => bytes.as_ptr() as usize,
            _ => 0,
        }
    })
}

/// The length of the bytes the last of [`crazy_map_file`],
/// [`crazy_key_file`], [`crazy_texture`] and [`crazy_texture_file`] gave.
#[unsafe(no_mangle)]
pub extern "C" fn crazy_bytes_len() -> u32 {
    with(|s| s.bytes.len() as u32)
}

/// The text becomes the map square under the frame's pixel (`px`, `py`),
/// `X Y` in squares (fractions; y up from the bottom line); -1 when the
/// pixel is not on the map from above.
#[unsafe(no_mangle)]
pub extern "C" fn crazy_map_point(px: u32, py: u32) -> i32 {
    with(|s| {
        let r = s
            .player()
            .and_then(|p| {
                p.map_point(px as usize, py as usize)
                    .ok_or_else(|| "not on the map".to_string())
            })
            .map(|(x, y)| Some(format!("{x} {y}")));
        answer(s, r)
    })
}

/// Moves the player to (`x`, `y`) squares, given in 256ths: refused (-1,
/// the text says why) outside the map or in a wall.
#[unsafe(no_mangle)]
pub extern "C" fn crazy_place(x: i32, y: i32) -> i32 {
    with(|s| {
        let r = s
            .player()
            .and_then(|p| p.place(f64::from(x) / 256.0, f64::from(y) / 256.0));
        status(s, r)
    })
}

/// The page is the editor's: from now on a world whose map has an open
/// border is opened too (the page says so; the editor's server refuses to
/// save it without `--allow-open-border`).
#[unsafe(no_mangle)]
pub extern "C" fn crazy_edit_mode() {
    with(|s| s.editing = true)
}

/// Reads the buffer as the editor's texture list; the text is its `default`
/// line's options (empty: it has none).
#[unsafe(no_mangle)]
pub extern "C" fn crazy_list() -> i32 {
    with(|s| {
        let r = s.list();
        status(s, r)
    })
}

/// Pen `i`'s colour (0..3), `0xRRGGBB`; 0 before the world is loaded.
#[unsafe(no_mangle)]
pub extern "C" fn crazy_pen(i: u32) -> u32 {
    with(|s| {
        s.player.as_ref().map_or(0, |p| {
            let [r, g, b] = p.pens()[i as usize % 4];
            u32::from_be_bytes([0, r, g, b])
        })
    })
}

/// Takes the buffer (a `.bitmap` file) as texture `n` from now on.
#[unsafe(no_mangle)]
pub extern "C" fn crazy_add_texture(n: u32) -> i32 {
    with(|s| {
        let r = s.add_texture(n);
        status(s, r)
    })
}

/// Texture `n` is gone from the world (the editor's undo of a drop).
#[unsafe(no_mangle)]
pub extern "C" fn crazy_remove_texture(n: u32) -> i32 {
    with(|s| {
        let r = s.remove_texture(n);
        status(s, r)
    })
}

/// The lowest texture number neither the list nor the world has; 0 when
/// none is free.
#[unsafe(no_mangle)]
pub extern "C" fn crazy_free_texture() -> u32 {
    with(|s| s.free_texture().unwrap_or(0))
}

/// Every symbol of map value `value` is textured `x` on its x side and `y`
/// on its y side; the text is the symbol table now (compile the map again
/// to see it).
#[unsafe(no_mangle)]
pub extern "C" fn crazy_retexture(value: u32, x: u32, y: u32) -> i32 {
    with(|s| {
        let r = s.retexture(value, x, y);
        status(s, r)
    })
}

/// The buffer is `NAME OPTIONS`: the list gets the line `n NAME OPTIONS`;
/// the text is the list now.
#[unsafe(no_mangle)]
pub extern "C" fn crazy_add_line(n: u32) -> i32 {
    with(|s| {
        let r = s.add_line(n);
        status(s, r)
    })
}

/// The text becomes the wall under the frame's pixel (`px`, `py`) in the
/// frame drawn last: `X Y SIDE TEXTURE VALUE` (the square, y up from the
/// bottom line; `x` or `y`; the texture shown, the map value); -1 when no
/// wall is there.
#[unsafe(no_mangle)]
pub extern "C" fn crazy_wall(px: u32, py: u32) -> i32 {
    with(|s| {
        let r = s.player().and_then(|p| {
            p.wall_at(px as usize, py as usize)
                .map(|w| {
                    let side = match w.hit.side {
                        crazy_tools::map::Side::X => "x",
                        crazy_tools::map::Side::Y => "y",
                    };
                    Some(format!(
                        "{} {} {side} {} {}",
                        w.hit.map_x, w.hit.map_y, w.texture, w.hit.value
                    ))
                })
                .ok_or_else(|| "no wall there".to_string())
        });
        answer(s, r)
    })
}

/// Texture `n`'s `.bitmap` file as the world has it now: its address (see
/// [`crazy_bytes_len`]); 0 when the world has no texture `n`.
#[unsafe(no_mangle)]
pub extern "C" fn crazy_texture_file(n: u32) -> usize {
    with(|s| {
        let t = s
            .player
            .as_ref()
            .zip(u8::try_from(n).ok())
            .and_then(|(p, n)| p.texture(n))
            .map(crazy_tools::c64::bitmap::texture_file_bytes);
        match t {
            Some(b) => {
                s.bytes = b;
                s.bytes.as_ptr() as usize
            }
            None => 0,
        }
    })
}

/// The buffer is `EXT NAME` (a dropped picture's extension by its format,
/// and the name it was dropped with): the text becomes the plain name it is
/// saved under beside the list, on the `k`th try (1 first; a name taken
/// moves on to the next).
#[unsafe(no_mangle)]
pub extern "C" fn crazy_picture_name(k: u32) -> i32 {
    with(|s| {
        let r = s.buffer_text().map(|t| {
            let (ext, name) = t.split_once(' ').unwrap_or((t, ""));
            Some(crazy_tools::site::edit::picture_name(name, ext, k))
        });
        answer(s, r)
    })
}

/// The text becomes how the blaster shows a face-on wall of height `h`
/// rows (1..160): the texture row of each screen row, `;`, the texture
/// column of each screen column (`crazy_tools::far`).
#[unsafe(no_mangle)]
pub extern "C" fn crazy_far(h: u32) -> i32 {
    use crazy_tools::far::{far_cols, far_rows, far_width};
    with(|s| {
        let h = h.clamp(1, crazy_tools::c64::VIEW_H as u32);
        let words = |v: Vec<usize>| v.iter().map(|n| n.to_string()).collect::<Vec<_>>().join(" ");
        s.text = format!("{};{}", words(far_rows(h)), words(far_cols(far_width(h))));
        0
    })
}

/// The buffer is a `.bitmap` file: the bytes become its 80x160 RGBA pixels
/// in the world's pens (see [`crazy_bytes_len`]); 0 when it is not one (the
/// text says why).
#[unsafe(no_mangle)]
pub extern "C" fn crazy_bitmap_rgba() -> usize {
    with(|s| {
        let t = crazy_tools::c64::bitmap::Texture::from_file_bytes(
            std::path::Path::new("the texture"),
            &s.buffer,
        );
        match (t, s.player.as_ref()) {
            (Ok(t), Some(p)) => {
                let pens = p.pens();
                s.bytes = t
                    .pens()
                    .iter()
                    .flat_map(|&i| {
                        let [r, g, b] = pens[i as usize & 3];
                        [r, g, b, 255]
                    })
                    .collect();
                s.bytes.as_ptr() as usize
            }
            (Err(e), _) => {
                s.text = e.to_string();
                0
            }
            (_, None) => {
                s.text = "the world is not loaded".into();
                0
            }
        }
    })
}
