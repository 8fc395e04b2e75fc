//! `crazy-tools sheet`: one PNG of every texture of a texture list, the
//! source (as the dither reads it: stretched to 80x160) beside each
//! dithered result, with multicolor pixels two screen pixels wide as the
//! C64 shows them. Each block is labelled with the texture's number and
//! name; under each result, its algorithm, and its FLIP at the sheet's
//! view and blurred ΔE00 against the source (the report's judge,
//! [`crate::metrics::flip`], and the search's own measure,
//! [`crate::metrics::blurred_ciede2000`]).
//! With `--display pal` every tile is drawn, and judged, as a PAL decoder
//! shows it ([`crate::display`]). The font is the one the report embeds.

use crate::c64::bitmap::Texture;
use crate::c64::palette::Rgb;
use crate::c64::{TEXTURE_H, TEXTURE_W};
use crate::display::Display;
use crate::error::Result;
use crate::metrics::{Grid, blurred_ciede2000, flip, grid_of_image, grid_of_texture};
use crate::view::View;

/// A tile's width: 80 multicolor pixels, two screen pixels each.
pub const TILE_W: u32 = 2 * TEXTURE_W as u32;
/// A tile's height: 160 rows.
pub const TILE_H: u32 = TEXTURE_H as u32;
/// Space between tiles and blocks.
pub const PAD: u32 = 10;
/// The band above a block for its label.
pub const LABEL: u32 = 20;
/// The band under a tile for its caption: two lines.
pub const CAPTION: u32 = 34;

/// One texture of the sheet.
#[derive(Debug, Clone)]
pub struct Entry {
    /// Its number in the list.
    pub number: u8,
    /// Its name (the file's stem).
    pub name: String,
    /// The picture as the dither reads it (80x160), if it is a picture.
    pub source: Option<image::RgbImage>,
    /// Each result and the name of what made it.
    pub results: Vec<(String, Texture)>,
}

/// The FLIP at `view` (`None` without the judge) and the blurred ΔE00 of
/// `t` against `source`, both seen on `display`.
pub fn error(
    source: &image::RgbImage,
    t: &Texture,
    pens: &[Rgb; 4],
    view: View,
    display: Display,
) -> (Option<f64>, f64) {
    let (a, b) = (shown_source(source, display), shown_texture(t, pens, display));
    let size = (TEXTURE_W, TEXTURE_H);
    (flip(&a, &b, size, view), blurred_ciede2000(&a, &b, size))
}

/// An 80x160 source as `display` shows it.
pub(crate) fn shown_source(source: &image::RgbImage, display: Display) -> Grid {
    display.show(&grid_of_image(source), (TEXTURE_W, TEXTURE_H))
}

/// A texture's colours as `display` shows them.
pub(crate) fn shown_texture(t: &Texture, pens: &[Rgb; 4], display: Display) -> Grid {
    display.show(&grid_of_texture(t, pens), (TEXTURE_W, TEXTURE_H))
}

/// Draws an 80x160 grid with its top left at `(x0, y0)`, each texel two
/// pixels wide.
fn draw(canvas: &mut image::RgbImage, g: &Grid, at: (u32, u32)) {
    draw_scaled(canvas, g, at, 1);
}

/// [`draw`] with every screen pixel `s` by `s` pixels.
pub(crate) fn draw_scaled(canvas: &mut image::RgbImage, g: &Grid, (x0, y0): (u32, u32), s: u32) {
    for (i, c) in g.iter().enumerate() {
        let (x, y) = ((i % TEXTURE_W) as u32, (i / TEXTURE_W) as u32);
        let p = image::Rgb(c.map(|v| v.round().clamp(0.0, 255.0) as u8));
        for dy in 0..s {
            for dx in 0..2 * s {
                canvas.put_pixel(x0 + 2 * s * x + dx, y0 + s * y + dy, p);
            }
        }
    }
}

/// Where the tiles go: `columns` blocks a row, each of `tiles` tiles (the
/// source and the results).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Layout {
    /// Blocks per row.
    pub columns: usize,
    /// Tiles per block.
    pub tiles: usize,
    /// Blocks.
    pub blocks: usize,
}

impl Layout {
    /// A block's width.
    fn block_w(&self) -> u32 {
        self.tiles as u32 * (TILE_W + PAD) - PAD
    }

    /// A row's height.
    fn row_h(&self) -> u32 {
        LABEL + TILE_H + CAPTION + PAD
    }

    /// The sheet's size.
    pub fn size(&self) -> (u32, u32) {
        let rows = self.blocks.div_ceil(self.columns.max(1)) as u32;
        let cols = self.columns.min(self.blocks).max(1) as u32;
        (PAD + cols * (self.block_w() + 2 * PAD), PAD + rows * self.row_h())
    }

    /// The top-left corner of block `b`'s tile `t`.
    pub fn tile(&self, b: usize, t: usize) -> (u32, u32) {
        let (col, row) = ((b % self.columns.max(1)) as u32, (b / self.columns.max(1)) as u32);
        let x = PAD + col * (self.block_w() + 2 * PAD) + t as u32 * (TILE_W + PAD);
        (x, PAD + row * self.row_h() + LABEL)
    }
}

/// The sheet as a PNG: `entries` in `columns` blocks a row, judged at
/// `view`, every tile as `display` shows it.
pub fn sheet(
    entries: &[Entry],
    pens: &[Rgb; 4],
    columns: usize,
    view: View,
    display: Display,
) -> Result<Vec<u8>> {
    let tiles = 1 + entries.iter().map(|e| e.results.len()).max().unwrap_or(0);
    let layout = Layout {
        columns: columns.max(1),
        tiles,
        blocks: entries.len(),
    };
    let (w, h) = layout.size();
    let mut canvas = image::RgbImage::from_pixel(w, h, image::Rgb([255, 255, 255]));
    let mut labels: Vec<(String, u32, u32, u32)> = Vec::new();
    for (b, e) in entries.iter().enumerate() {
        let (x0, y0) = layout.tile(b, 0);
        labels.push((format!("{} {}", e.number, e.name), x0, y0 - LABEL + 2, 15));
        match &e.source {
            Some(src) => {
                draw(&mut canvas, &shown_source(src, display), (x0, y0));
                labels.push(("source".into(), x0, y0 + TILE_H + 2, 13));
            }
            None => labels.push(("(a .bitmap: no source)".into(), x0, y0 + TILE_H / 2, 13)),
        }
        for (t, (name, tex)) in e.results.iter().enumerate() {
            let (x1, y1) = layout.tile(b, t + 1);
            draw(&mut canvas, &shown_texture(tex, pens, display), (x1, y1));
            labels.push((name.clone(), x1, y1 + TILE_H + 2, 13));
            if let Some(src) = &e.source {
                let (f, de) = error(src, tex, pens, view, display);
                let judged = match f {
                    Some(f) => format!("FLIP {f:.3}  ΔE00 {de:.2}"),
                    None => format!("ΔE00 {de:.2}"),
                };
                labels.push((judged, x1, y1 + TILE_H + 18, 13));
            }
        }
    }
    for (text, x, y, size) in &labels {
        super::text::draw(&mut canvas, text, *size as f32, (*x as i32, *y as i32), [0; 3]);
    }
    let buf = canvas.into_raw();
    Ok(crate::io::encode_png(
        &image::RgbImage::from_raw(w, h, buf).expect("canvas size"),
    ))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn tiles_sit_in_rows_of_blocks() {
        let l = Layout {
            columns: 3,
            tiles: 2,
            blocks: 7,
        };
        // Blocks 330 wide (two tiles and a gap) with 20 between them.
        assert_eq!(l.tile(0, 0), (10, 30));
        assert_eq!(l.tile(0, 1), (180, 30));
        assert_eq!(l.tile(1, 0), (360, 30));
        assert_eq!(l.tile(3, 0), (10, 30 + 224));
        assert_eq!(l.size(), (10 + 3 * 350, 10 + 3 * 224));
    }
}
