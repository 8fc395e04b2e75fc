//! A walk's frames as an animation: GIF (the `gif` crate's LZW) or APNG
//! (the `png` crate). The frames are palette indexes, so nothing is
//! quantised: the four pens and the minimap's few colours are the palette.
//!
//! The GIF is made small the way `gifsicle -O2` does it, by hand since it
//! is about these frames: each frame after the first is only the rectangle
//! that changed, drawn over the one before (disposal "keep"), and inside it
//! the pixels that did not change are transparent when that compresses
//! better (both are tried). A frame that changes nothing is one
//! transparent pixel, so the frame count stays one per pose.

use crate::canvas::{Canvas, TRANSPARENT};
use rayon::prelude::*;
use std::borrow::Cow;

/// A rectangle of a canvas: left, top, width, height.
type Rect = (usize, usize, usize, usize);

/// The smallest rectangle holding every pixel where `a` and `b` differ, or
/// `None` when they are the same.
fn changed(a: &Canvas, b: &Canvas) -> Option<Rect> {
    let w = a.width;
    let rows: Vec<usize> = (0..a.height)
        .filter(|&y| a.pixels[y * w..(y + 1) * w] != b.pixels[y * w..(y + 1) * w])
        .collect();
    let (&top, &bottom) = (rows.first()?, rows.last()?);
    let (mut left, mut right) = (w, 0);
    for &y in &rows {
        let (ra, rb) = (&a.pixels[y * w..(y + 1) * w], &b.pixels[y * w..(y + 1) * w]);
        if let Some(l) = (0..w).find(|&x| ra[x] != rb[x]) {
            left = left.min(l);
        }
        if let Some(r) = (0..w).rev().find(|&x| ra[x] != rb[x]) {
            right = right.max(r);
        }
    }
    Some((left, top, right + 1 - left, bottom + 1 - top))
}

fn gif_frame(prev: Option<&Canvas>, cur: &Canvas, delay: u16) -> gif::Frame<'static> {
    let full = |buffer: Vec<u8>, (left, top, width, height), transparent| gif::Frame {
        delay,
        dispose: gif::DisposalMethod::Keep,
        transparent,
        left: left as u16,
        top: top as u16,
        width: width as u16,
        height: height as u16,
        buffer: Cow::Owned(buffer),
        ..gif::Frame::default()
    };
    let Some(prev) = prev else {
        let mut f = full(cur.pixels.clone(), (0, 0, cur.width, cur.height), None);
        f.make_lzw_pre_encoded();
        return f;
    };
    let Some(rect) = changed(prev, cur) else {
        let mut f = full(vec![TRANSPARENT], (0, 0, 1, 1), Some(TRANSPARENT));
        f.make_lzw_pre_encoded();
        return f;
    };
    let (left, top, width, height) = rect;
    let mut opaque = Vec::with_capacity(width * height);
    let mut holes = Vec::with_capacity(width * height);
    for y in top..top + height {
        let r = y * cur.width + left..y * cur.width + left + width;
        for (&c, &p) in cur.pixels[r.clone()].iter().zip(&prev.pixels[r]) {
            opaque.push(c);
            holes.push(if c == p { TRANSPARENT } else { c });
        }
    }
    let mut a = full(opaque, rect, None);
    let mut b = full(holes, rect, Some(TRANSPARENT));
    a.make_lzw_pre_encoded();
    b.make_lzw_pre_encoded();
    if b.buffer.len() < a.buffer.len() { b } else { a }
}

/// Frames `0..count` (frame 0 is `first`) in chunks of 64, each made and
/// then encoded by `encode(frame before, frame)` in parallel, then written
/// in order by `write`: the frames in memory stay few whatever the count,
/// each is made once, and the bytes do not depend on the thread count.
fn each_frame<T: Send>(
    count: usize,
    first: Canvas,
    frame: &(impl Fn(usize) -> Canvas + Sync),
    encode: impl Fn(Option<&Canvas>, &Canvas) -> T + Sync,
    mut write: impl FnMut(&T) -> Result<(), String>,
) -> Result<(), String> {
    const CHUNK: usize = 64;
    let mut prev: Option<Canvas> = None;
    let mut first = Some(first);
    for start in (0..count).step_by(CHUNK) {
        let end = (start + CHUNK).min(count);
        let head = if start == 0 { first.take() } else { None };
        let mut canvases: Vec<Canvas> = Vec::with_capacity(end - start);
        canvases.extend(head);
        let from = start + canvases.len();
        canvases.par_extend((from..end).into_par_iter().map(frame));
        let encoded: Vec<T> = (0..canvases.len())
            .into_par_iter()
            .map(|i| {
                let before = if i == 0 {
                    prev.as_ref()
                } else {
                    Some(&canvases[i - 1])
                };
                encode(before, &canvases[i])
            })
            .collect();
        for e in &encoded {
            write(e)?;
        }
        prev = canvases.pop();
    }
    Ok(())
}

/// The GIF's frame delay in hundredths of a second for `fps` (GIF has no
/// finer unit: 25 fps is exactly 4).
pub fn gif_delay(fps: u32) -> u16 {
    ((100.0 / fps.max(1) as f64).round() as u16).max(1)
}

/// An endless-loop GIF of `count` frames made by `frame(k)` (all the same
/// size), with `palette` (index [`TRANSPARENT`] is kept free for
/// "unchanged"). Frames are made and compressed in parallel; `done` is
/// called once a frame. The bytes are the same whatever the thread count.
pub fn gif(
    count: usize,
    frame: impl Fn(usize) -> Canvas + Sync,
    palette: &[[u8; 3]],
    fps: u32,
    done: &(dyn Fn() + Sync),
) -> Result<Vec<u8>, String> {
    if count == 0 {
        return Err("an animation needs at least one frame".into());
    }
    let first = frame(0);
    let (w, h) = (first.width, first.height);
    if w > u16::MAX as usize || h > u16::MAX as usize {
        return Err(format!("a {w}x{h} frame is too large for a GIF (65535 at most)"));
    }
    let mut flat: Vec<u8> = palette.iter().flatten().copied().collect();
    let entries = palette.len().max(TRANSPARENT as usize + 1).next_power_of_two();
    if entries > 256 {
        return Err(format!(
            "{} colours are too many for a GIF (256 at most)",
            palette.len()
        ));
    }
    flat.resize(3 * entries, 0);
    let mut out = Vec::new();
    let err = |e: gif::EncodingError| e.to_string();
    {
        let mut enc = gif::Encoder::new(&mut out, w as u16, h as u16, &flat).map_err(err)?;
        enc.set_repeat(gif::Repeat::Infinite).map_err(err)?;
        let delay = gif_delay(fps);
        each_frame(
            count,
            first,
            &frame,
            |before, cur| {
                let f = gif_frame(before, cur, delay);
                done();
                f
            },
            |f| enc.write_lzw_pre_encoded_frame(f).map_err(err),
        )?;
    }
    Ok(out)
}

/// An endless-loop APNG of `count` frames made by `frame(k)`, 8-bit palette
/// indexes; as in the GIF, each frame after the first is the rectangle that
/// changed, drawn over the one before (a frame that changes nothing is one
/// pixel of what is there).
pub fn apng(
    count: usize,
    frame: impl Fn(usize) -> Canvas + Sync,
    palette: &[[u8; 3]],
    fps: u32,
    done: &(dyn Fn() + Sync),
) -> Result<Vec<u8>, String> {
    if count == 0 {
        return Err("an animation needs at least one frame".into());
    }
    let first = frame(0);
    let (w, h) = (first.width as u32, first.height as u32);
    let mut out = Vec::new();
    let err = |e: png::EncodingError| e.to_string();
    {
        let mut enc = png::Encoder::new(&mut out, w, h);
        enc.set_color(png::ColorType::Indexed);
        enc.set_depth(png::BitDepth::Eight);
        enc.set_palette(palette.iter().flatten().copied().collect::<Vec<u8>>());
        enc.set_compression(png::Compression::Balanced);
        enc.set_animated(count as u32, 0).map_err(err)?;
        enc.set_frame_delay(1, fps.clamp(1, u16::MAX as u32) as u16)
            .map_err(err)?;
        let mut writer = enc.write_header().map_err(err)?;
        each_frame(
            count,
            first,
            &frame,
            |before, cur| {
                let (left, top, rw, rh) = match before {
                    None => (0, 0, cur.width, cur.height),
                    Some(b) => changed(b, cur).unwrap_or((0, 0, 1, 1)),
                };
                let mut px = Vec::with_capacity(rw * rh);
                for y in top..top + rh {
                    px.extend_from_slice(&cur.pixels[y * cur.width + left..][..rw]);
                }
                done();
                ((left, top, rw, rh), px)
            },
            |((left, top, rw, rh), px): &(Rect, Vec<u8>)| {
                writer.reset_frame_position().map_err(err)?;
                writer.set_frame_dimension(*rw as u32, *rh as u32).map_err(err)?;
                writer
                    .set_frame_position(*left as u32, *top as u32)
                    .map_err(err)?;
                writer.write_image_data(px).map_err(err)
            },
        )?;
        writer.finish().map_err(err)?;
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn frames() -> Vec<Canvas> {
        let mut v = Vec::new();
        for k in 0..5usize {
            let mut c = Canvas::new(40, 30, 0);
            if k != 3 {
                c.fill(k * 5, 10, 6, 4, 1 + (k % 3) as u8);
            } else {
                c = v.last().cloned().unwrap(); // unchanged
            }
            v.push(c);
        }
        v
    }

    const PALETTE: [[u8; 3]; 5] = [
        [0, 0, 0],
        [192, 49, 29],
        [0, 0, 150],
        [187, 187, 187],
        [255, 0, 255],
    ];

    #[test]
    fn the_gif_decodes_to_every_frame() {
        let v = frames();
        let bytes = gif(v.len(), |k| v[k].clone(), &PALETTE, 25, &|| ()).unwrap();
        let mut opts = gif::DecodeOptions::new();
        opts.set_color_output(gif::ColorOutput::RGBA);
        let mut dec = opts.read_info(&bytes[..]).unwrap();
        let (w, h) = (dec.width() as usize, dec.height() as usize);
        let mut screen = vec![0u8; w * h * 4];
        let mut n = 0;
        while let Some(f) = dec.read_next_frame().unwrap() {
            assert_eq!(f.delay, 4);
            for y in 0..f.height as usize {
                for x in 0..f.width as usize {
                    let s = &f.buffer[(y * f.width as usize + x) * 4..][..4];
                    if s[3] != 0 {
                        let d = ((f.top as usize + y) * w + f.left as usize + x) * 4;
                        screen[d..d + 4].copy_from_slice(s);
                    }
                }
            }
            let want = v[n].to_rgb(&PALETTE);
            for (i, p) in want.pixels().enumerate() {
                assert_eq!(&screen[i * 4..i * 4 + 3], &p.0, "frame {n} pixel {i}");
            }
            n += 1;
        }
        assert_eq!(n, v.len());
    }

    #[test]
    fn the_apng_decodes_to_every_frame() {
        let v = frames();
        let bytes = apng(v.len(), |k| v[k].clone(), &PALETTE, 25, &|| ()).unwrap();
        let dec = png::Decoder::new(std::io::Cursor::new(bytes));
        let mut r = dec.read_info().unwrap();
        assert_eq!(r.info().animation_control().unwrap().num_frames, 5);
        let (w, h) = (r.info().width as usize, r.info().height as usize);
        let mut screen = vec![0u8; w * h];
        let mut buf = vec![0; r.output_buffer_size().unwrap()];
        for c in &v {
            r.next_frame(&mut buf).unwrap();
            let fc = r.info().frame_control().copied().unwrap();
            let (fx, fy, fw) = (fc.x_offset as usize, fc.y_offset as usize, fc.width as usize);
            for y in 0..fc.height as usize {
                screen[(fy + y) * w + fx..][..fw].copy_from_slice(&buf[y * fw..][..fw]);
            }
            assert_eq!(screen, c.pixels);
        }
    }

    #[test]
    fn delays_and_rectangles() {
        assert_eq!(
            (gif_delay(25), gif_delay(50), gif_delay(30), gif_delay(1000)),
            (4, 2, 3, 1)
        );
        let a = Canvas::new(10, 10, 0);
        let mut b = a.clone();
        assert_eq!(changed(&a, &b), None);
        b.put(3, 4, 1);
        b.put(7, 2, 1);
        assert_eq!(changed(&a, &b), Some((3, 2, 5, 3)));
    }
}
