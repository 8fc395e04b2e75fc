//! The C64 multicolor bitmap layout, textures and screens.
//!
//! The bitmap is 40x25 character cells of 8 bytes; inside a cell the bytes go
//! down, cells go across (CRAZY write-up §4.5.1):
//!
//! ```text
//!   byte 0   byte 8    byte 16 ...
//!   byte 1   byte 9    byte 17
//!   ...
//!   byte 7   byte 15   byte 23
//! ```
//!
//! A byte holds four multicolor pixels, two bits each, the leftmost in bits
//! 7-6. The bit pair selects the colour:
//!
//! ```text
//!   00  background      $d021
//!   01  screen RAM      high nibble
//!   10  screen RAM      low nibble
//!   11  colour RAM      $d800
//! ```
//!
//! which is the order `InitBitmaps` takes its four colours in (§5.1.3), and the
//! order of the palette in `dither_test.m` (texture value = colour index - 1).

use super::{SCREEN_H, SCREEN_W, TEXTURE_BITMAP_BYTES, TEXTURE_H, TEXTURE_W};

/// Byte offset of multicolor pixel (`x`, `y`) in a bitmap, as `dither_test.m`
/// computes it (appendix A.2): `(y & 248)*40 + (y & 7) + (2x & 504)`, which
/// is `320*(y/8) + 8*(x/4) + y%8`. Valid for `x < 160`, `y < 200`.
#[inline]
pub const fn byte_index(x: usize, y: usize) -> usize {
    (y & 248) * 40 + (y & 7) + ((2 * x) & 504)
}

/// Left shift of pixel `x`'s bit pair inside its byte: `2*(3 - (x & 3))`
/// (the script's `4^(3-bitand(x,3))`).
#[inline]
pub const fn pen_shift(x: usize) -> u32 {
    (2 * (3 - (x & 3))) as u32
}

/// The inverse of [`byte_index`]: the row and the leftmost pixel of the four
/// that byte `i` holds.
pub const fn pixel_of_byte(i: usize) -> (usize, usize) {
    let y = (i / 320) * 8 + (i % 8);
    let x = ((i % 320) / 8) * 4;
    (x, y)
}

/// An 80x160 texture of pens (bit-pair values 0..3), row-major, row 0 on top.
#[derive(Clone, PartialEq, Eq)]
pub struct Texture {
    pens: Vec<u8>,
}

impl std::fmt::Debug for Texture {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "Texture(80x160)")
    }
}

impl Default for Texture {
    fn default() -> Self {
        Texture {
            pens: vec![0; TEXTURE_W * TEXTURE_H],
        }
    }
}

impl Texture {
    /// A texture from 12800 pens (row-major); every pen is masked to 2 bits.
    pub fn from_pens(pens: Vec<u8>) -> Texture {
        assert_eq!(pens.len(), TEXTURE_W * TEXTURE_H, "a texture has 80x160 pens");
        Texture {
            pens: pens.into_iter().map(|p| p & 3).collect(),
        }
    }

    /// Pen at column `x` (0..80), row `y` (0..160).
    #[inline]
    pub fn pen(&self, x: usize, y: usize) -> u8 {
        self.pens[y * TEXTURE_W + x]
    }

    /// All pens, row-major.
    pub fn pens(&self) -> &[u8] {
        &self.pens
    }

    /// The 6400 bitmap bytes of a `.bitmap` file: 20 character rows of 320
    /// bytes, the texture in the left 20 cells of each, the right 20 zero.
    pub fn to_bitmap_bytes(&self) -> Vec<u8> {
        let mut out = vec![0u8; TEXTURE_BITMAP_BYTES];
        for y in 0..TEXTURE_H {
            for x in 0..TEXTURE_W {
                out[byte_index(x, y)] |= self.pen(x, y) << pen_shift(x);
            }
        }
        out
    }

    /// The inverse of [`Texture::to_bitmap_bytes`]. The right half of each
    /// row is not part of the texture and is ignored (as `AddTexture` does).
    pub fn from_bitmap_bytes(bytes: &[u8]) -> Texture {
        assert_eq!(bytes.len(), TEXTURE_BITMAP_BYTES);
        let mut pens = vec![0u8; TEXTURE_W * TEXTURE_H];
        for y in 0..TEXTURE_H {
            for x in 0..TEXTURE_W {
                pens[y * TEXTURE_W + x] = (bytes[byte_index(x, y)] >> pen_shift(x)) & 3;
            }
        }
        Texture { pens }
    }

    /// Parses a `.bitmap` texture file's bytes (read from `path`, named in
    /// errors): load address `$8000`, then 6400 bytes.
    pub fn from_file_bytes(path: &std::path::Path, bytes: &[u8]) -> crate::Result<Texture> {
        let prg = super::prg::Prg::parse_exact(path, bytes, super::TEXTURE_LOAD, TEXTURE_BITMAP_BYTES)?;
        Ok(Texture::from_bitmap_bytes(&prg.data))
    }

    /// What the texture looks like: 160x160 RGB, each multicolor pixel two
    /// pixels wide, in the given colours for pens 0..3.
    pub fn to_rgb(&self, colours: &[[u8; 3]; 4]) -> image::RgbImage {
        image::RgbImage::from_fn((TEXTURE_W * 2) as u32, TEXTURE_H as u32, |x, y| {
            image::Rgb(colours[self.pen(x as usize / 2, y as usize) as usize])
        })
    }
}

/// A full 320x200 multicolor bitmap (8000 bytes), as at `$6000` or `$a000`.
#[derive(Clone, PartialEq, Eq)]
pub struct ScreenBitmap {
    /// The 8000 bytes in C64 order.
    pub bytes: Vec<u8>,
}

impl std::fmt::Debug for ScreenBitmap {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "ScreenBitmap(8000 bytes)")
    }
}

impl Default for ScreenBitmap {
    fn default() -> Self {
        ScreenBitmap {
            bytes: vec![0; super::BITMAP_BYTES],
        }
    }
}

impl ScreenBitmap {
    /// Pen of multicolor pixel (`x` 0..160, `y` 0..200).
    #[inline]
    pub fn pen(&self, x: usize, y: usize) -> u8 {
        (self.bytes[byte_index(x, y)] >> pen_shift(x)) & 3
    }

    /// The screen as a C64 shows it: 320x200, 2x-wide pixels, scaled by
    /// `scale` in both directions.
    pub fn to_rgb(&self, colours: &[[u8; 3]; 4], scale: u32) -> image::RgbImage {
        let s = scale.max(1);
        image::RgbImage::from_fn(SCREEN_W as u32 * 2 * s, SCREEN_H as u32 * s, |x, y| {
            let px = (x / s) as usize / 2;
            let py = (y / s) as usize;
            image::Rgb(colours[self.pen(px, py) as usize])
        })
    }
}

/// The bytes of a `.bitmap` texture file.
pub fn texture_file_bytes(t: &Texture) -> Vec<u8> {
    super::prg::Prg::new(super::TEXTURE_LOAD, t.to_bitmap_bytes()).to_bytes()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn byte_index_matches_the_cell_layout() {
        assert_eq!(byte_index(0, 0), 0);
        assert_eq!(byte_index(3, 0), 0);
        assert_eq!(byte_index(4, 0), 8);
        assert_eq!(byte_index(0, 7), 7);
        assert_eq!(byte_index(0, 8), 320);
        assert_eq!(byte_index(79, 159), 19 * 320 + 19 * 8 + 7);
        assert_eq!(byte_index(159, 199), 7999);
        assert_eq!(pen_shift(0), 6);
        assert_eq!(pen_shift(3), 0);
    }

    #[test]
    fn byte_index_and_its_inverse_round_trip() {
        for y in 0..SCREEN_H {
            for x in 0..SCREEN_W {
                let (bx, by) = pixel_of_byte(byte_index(x, y));
                assert_eq!((bx, by), (x & !3, y));
            }
        }
        for i in 0..super::super::BITMAP_BYTES {
            let (x, y) = pixel_of_byte(i);
            assert_eq!(byte_index(x, y), i);
        }
    }

    #[test]
    fn texture_bytes_round_trip_and_right_half_is_zero() {
        let pens: Vec<u8> = (0..TEXTURE_W * TEXTURE_H)
            .map(|i| ((i * 7 + i / 80) % 4) as u8)
            .collect();
        let t = Texture::from_pens(pens);
        let bytes = t.to_bitmap_bytes();
        for row in 0..20 {
            assert!(bytes[row * 320 + 160..row * 320 + 320].iter().all(|&b| b == 0));
        }
        assert_eq!(Texture::from_bitmap_bytes(&bytes), t);
    }
}
