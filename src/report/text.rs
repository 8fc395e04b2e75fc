//! Text drawn with the embedded DejaVu Sans by its own metrics: each glyph
//! at its left side bearing on one baseline, advances and kerning from the
//! font. (`plotters`' glyph drawing puts every glyph at the left of its
//! advance, ignoring the bearing, and rounds each advance down, which
//! spaced "bitm ap" unevenly and left a period beside the digit before it;
//! every word the report draws is drawn here instead: the sheet's and
//! `dither-compare.png`'s labels, and the plots' titles, axis names, tick
//! labels, point labels and legend.)

use ab_glyph::{Font, FontRef, PxScale, ScaleFont, point};
use image::RgbImage;
use std::sync::OnceLock;

/// DejaVu Sans 2.37, as Debian's `fonts-dejavu-core` ships it (Bitstream
/// Vera licence, `font/LICENSE-DejaVu.txt`): the report's one font
/// (`plotters` is given it too, to lay out its empty label areas).
pub const FONT: &[u8] = include_bytes!("font/DejaVuSans.ttf");

fn font() -> &'static FontRef<'static> {
    static F: OnceLock<FontRef<'static>> = OnceLock::new();
    // The font is compiled in and parsed by a test: it cannot fail here.
    F.get_or_init(|| FontRef::try_from_slice(FONT).expect("the embedded font parses"))
}

/// The caret positions of each glyph of `text` at `px` pixels: its id and
/// its x from the start of the line.
fn layout(text: &str, px: f32) -> Vec<(ab_glyph::GlyphId, f32)> {
    let f = font().as_scaled(PxScale::from(px));
    let mut caret = 0.0f32;
    let mut prev = None;
    let mut out = Vec::with_capacity(text.len());
    for c in text.chars() {
        let id = f.glyph_id(c);
        if let Some(p) = prev {
            caret += f.kern(p, id);
        }
        out.push((id, caret));
        caret += f.h_advance(id);
        prev = Some(id);
    }
    out
}

/// Width and height (ascent to descent) of `text` at `px` pixels.
pub fn size(text: &str, px: f32) -> (u32, u32) {
    let f = font().as_scaled(PxScale::from(px));
    let w = layout(text, px)
        .last()
        .map(|&(id, x)| x + f.h_advance(id))
        .unwrap_or(0.0);
    (w.ceil() as u32, (f.ascent() - f.descent()).ceil() as u32)
}

/// Draws `text` at `px` pixels into `img` with its box's top left at
/// `(x, y)`, in `colour`, blended over what is there by each pixel's
/// coverage. Pixels outside the picture are skipped.
pub fn draw(img: &mut RgbImage, text: &str, px: f32, (x, y): (i32, i32), colour: [u8; 3]) {
    let scale = PxScale::from(px);
    let f = font().as_scaled(scale);
    let baseline = y as f32 + f.ascent();
    for (id, caret) in layout(text, px) {
        let glyph = id.with_scale_and_position(scale, point(x as f32 + caret, baseline));
        let Some(outline) = font().outline_glyph(glyph) else {
            continue; // a space
        };
        let b = outline.px_bounds();
        outline.draw(|gx, gy, cover| {
            let (px, py) = (b.min.x as i32 + gx as i32, b.min.y as i32 + gy as i32);
            if px < 0 || py < 0 || px >= img.width() as i32 || py >= img.height() as i32 {
                return;
            }
            let p = img.get_pixel_mut(px as u32, py as u32);
            let a = cover.clamp(0.0, 1.0);
            for (v, &c) in p.0.iter_mut().zip(&colour) {
                *v = (*v as f32 * (1.0 - a) + c as f32 * a).round() as u8;
            }
        });
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The rows and columns `text` inks, drawn black on white.
    fn ink(text: &str) -> (RgbImage, Vec<u32>) {
        let (w, h) = size(text, 15.0);
        let mut img = RgbImage::from_pixel(w + 4, h + 4, image::Rgb([255; 3]));
        draw(&mut img, text, 15.0, (2, 2), [0; 3]);
        let cols = (0..img.width())
            .filter(|&x| (0..img.height()).any(|y| img.get_pixel(x, y).0[0] < 128))
            .collect();
        (img, cols)
    }

    #[test]
    fn a_period_sits_on_the_baseline_of_its_digits() {
        let (img, _) = ink("8.08");
        let bottom = |x0: u32, x1: u32| {
            (0..img.height())
                .rev()
                .find(|&y| (x0..x1).any(|x| img.get_pixel(x, y).0[0] < 128))
                .unwrap()
        };
        let f = font().as_scaled(PxScale::from(15.0));
        let eight = f.h_advance(f.glyph_id('8')).round() as u32;
        let dot = f.h_advance(f.glyph_id('.')).round() as u32;
        // The period's lowest inked row is the 8's, give or take a pixel.
        let d8 = bottom(2, 2 + eight);
        let dp = bottom(2 + eight, 2 + eight + dot);
        assert!(d8.abs_diff(dp) <= 1, "8 ends at row {d8}, the period at {dp}");
    }

    #[test]
    fn letters_keep_their_spacing() {
        // "bitmap": no gap inside the word as wide as a space.
        let (_, cols) = ink("bitmap");
        let f = font().as_scaled(PxScale::from(15.0));
        let space = f.h_advance(f.glyph_id(' '));
        let widest_gap = cols.windows(2).map(|w| w[1] - w[0] - 1).max().unwrap();
        assert!(
            (widest_gap as f32) < space * 0.6,
            "a gap of {widest_gap} px in \"bitmap\""
        );
        assert!(size("bitmap", 15.0).0 > 0);
    }
}
