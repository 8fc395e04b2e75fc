//! Koala Painter files: the multicolor picture format C64 viewers open.
//!
//! Layout (10003 bytes): load address `$6000`, 8000 bytes of bitmap, 1000
//! bytes of screen RAM (high nibble = colour of bit pair 01, low nibble = 10),
//! 1000 bytes of colour RAM (colour of 11), one background byte (00).

use super::bitmap::ScreenBitmap;
use super::palette::Colour;
use super::prg::Prg;

/// Koala's load address.
pub const KOALA_LOAD: u16 = 0x6000;

/// A Koala file of `bitmap` with the same four colours in every cell
/// (pens 00, 01, 10, 11), as `InitBitmaps` sets them.
pub fn koala(bitmap: &ScreenBitmap, colours: [Colour; 4]) -> Prg {
    let mut data = Vec::with_capacity(10001);
    data.extend_from_slice(&bitmap.bytes);
    let screen = (colours[1].number() << 4) | colours[2].number();
    data.extend(std::iter::repeat_n(screen, 1000));
    data.extend(std::iter::repeat_n(colours[3].number(), 1000));
    data.push(colours[0].number());
    Prg::new(KOALA_LOAD, data)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::c64::palette::CRAZY_COLOURS;

    #[test]
    fn layout() {
        let b = koala(&ScreenBitmap::default(), CRAZY_COLOURS).to_bytes();
        assert_eq!(b.len(), 10003);
        assert_eq!(&b[..2], &[0x00, 0x60]);
        assert_eq!(b[2 + 8000], 0x26); // red << 4 | blue
        assert_eq!(b[2 + 9000], 15); // light grey
        assert_eq!(b[10002], 0); // black
    }
}
