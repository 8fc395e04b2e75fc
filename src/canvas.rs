//! Pictures as palette indexes: a walk's frames and the map from above are
//! drawn this way, so nothing is quantised when they are encoded (the four
//! pens and the minimap's few colours are the palette).

/// The palette index the GIF uses for "unchanged": right after the four
/// pens, so a frame of the view alone codes in 3 bits.
pub const TRANSPARENT: u8 = 4;

/// The palette of a view: the four pens, then [`TRANSPARENT`] (which no
/// pixel uses: a colour no picture has, magenta).
pub fn pens_palette(pens: &[[u8; 3]; 4]) -> Vec<[u8; 3]> {
    let mut p = pens.to_vec();
    p.push([255, 0, 255]);
    p
}

/// A frame as palette indexes, row by row.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Canvas {
    /// Width in pixels.
    pub width: usize,
    /// Height in pixels.
    pub height: usize,
    /// `width * height` palette indexes.
    pub pixels: Vec<u8>,
}

impl Canvas {
    /// A canvas of `fill`.
    pub fn new(width: usize, height: usize, fill: u8) -> Canvas {
        Canvas {
            width,
            height,
            pixels: vec![fill; width * height],
        }
    }

    /// The colours of the indexes.
    pub fn to_rgb(&self, palette: &[[u8; 3]]) -> image::RgbImage {
        image::RgbImage::from_fn(self.width as u32, self.height as u32, |x, y| {
            image::Rgb(palette[self.pixels[y as usize * self.width + x as usize] as usize])
        })
    }

    /// Sets one pixel, if it is on the canvas.
    pub fn put(&mut self, x: i64, y: i64, c: u8) {
        if (0..self.width as i64).contains(&x) && (0..self.height as i64).contains(&y) {
            self.pixels[y as usize * self.width + x as usize] = c;
        }
    }

    /// Fills a rectangle (clipped).
    pub fn fill(&mut self, x: usize, y: usize, w: usize, h: usize, c: u8) {
        for yy in y..(y + h).min(self.height) {
            let row = yy * self.width;
            let end = (x + w).min(self.width);
            if x < end {
                self.pixels[row + x..row + end].fill(c);
            }
        }
    }
}
