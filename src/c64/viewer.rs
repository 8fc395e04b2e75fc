//! A frame you can run: a PRG that loads at `$0801` with the BASIC line
//! `10 SYS2061`, shows a multicolor bitmap with its colours, waits for a
//! key, puts the text screen back and returns to BASIC.
//!
//! Memory while it runs (VIC bank 0, `$0000-$3fff`, chosen so that one
//! contiguous PRG from `$0801` holds everything and nothing is copied but
//! colour RAM, which lives at `$d800` only):
//!
//! | address | what |
//! | --- | --- |
//! | `$0801-$080c` | the BASIC line `10 SYS2061` |
//! | `$080d-$086c` | the code below |
//! | `$0c00-$0fe7` | screen RAM: per cell, the colours of bit pairs 01 (high nibble) and 10 (low) |
//! | `$1000-$13e7` | the colour of bit pair 11 per cell, copied to colour RAM `$d800` |
//! | `$2000-$3f3f` | the bitmap, where `$d018` bit 3 points the VIC |
//!
//! Register values, each from the VIC-II's and the CIAs' documentation
//! (the C64 Programmer's Reference Guide, ch. 3 and appendix O):
//! `$dd00` bits 0–1 = `%11` selects bank 0; `$d018` = `$38`: screen at
//! 3 x `$400` = `$0c00`, bitmap at `$2000`; `$d011` = `$3b`: bitmap mode
//! (bit 5), display on (bit 4), 25 rows (bit 3), vertical scroll 3; `$d016`
//! = `$18`: multicolor (bit 4), 40 columns (bit 3); `$d021` the colour of
//! bit pair 00, `$d020` the border (the same). On the way out the KERNAL's
//! own values: `$d011` = `$1b`, `$d016` = `$c8`, `$d018` = `$15` (screen at
//! `$0400`, characters from ROM), border light blue, background blue, and
//! `jsr $e544` clears the screen.

use super::bitmap::ScreenBitmap;
use super::palette::Colour;
use super::prg::Prg;

/// Where the program loads: BASIC's start.
pub const LOAD: u16 = 0x0801;
/// Where the code starts: right after the BASIC line (`SYS 2061`).
pub const START: u16 = 0x080d;
/// Screen RAM as the VIC reads it here.
pub const SCREEN: u16 = 0x0c00;
/// The colour-RAM data, before it is copied to [`COLOUR_RAM`].
pub const COLOURS: u16 = 0x1000;
/// The bitmap as the VIC reads it here.
pub const BITMAP: u16 = 0x2000;
/// Colour RAM.
pub const COLOUR_RAM: u16 = 0xd800;
/// The KERNAL's GETIN: the code's first call into ROM.
pub const GETIN: u16 = 0xffe4;

/// The BASIC line `10 SYS2061`: the link to the next line, the line number,
/// the SYS token and its digits, the end of the line and of the program.
const BASIC: [u8; 12] = [
    0x0b, 0x08, 0x0a, 0x00, 0x9e, b'2', b'0', b'6', b'1', 0x00, 0x00, 0x00,
];

/// The code, assembled by hand; each line is one instruction, its address
/// and its source beside it. `BG` and `BORDER` are patched in ([`program`]).
#[rustfmt::skip]
const CODE: [u8; 96] = [
    0xad, 0x00, 0xdd,  // 080d  lda $dd00     CIA 2 port A: bits 0-1 pick the VIC bank
    0x09, 0x03,        // 0810  ora #$03      %11: bank 0, $0000-$3fff
    0x8d, 0x00, 0xdd,  // 0812  sta $dd00
    0xa9, 0x38,        // 0815  lda #$38      screen $0c00, bitmap $2000
    0x8d, 0x18, 0xd0,  // 0817  sta $d018
    0xa9, 0x3b,        // 081a  lda #$3b      bitmap mode, display on, 25 rows, yscroll 3
    0x8d, 0x11, 0xd0,  // 081c  sta $d011
    0xa9, 0x18,        // 081f  lda #$18      multicolor, 40 columns
    0x8d, 0x16, 0xd0,  // 0821  sta $d016
    0xa9, 0x00,        // 0824  lda #BG       the colour of bit pair 00
    0x8d, 0x21, 0xd0,  // 0826  sta $d021
    0xa9, 0x00,        // 0829  lda #BORDER
    0x8d, 0x20, 0xd0,  // 082b  sta $d020
    0xa2, 0x00,        // 082e  ldx #$00
    0xbd, 0x00, 0x10,  // 0830  lda $1000,x   colour RAM: the colour of bit pair 11
    0x9d, 0x00, 0xd8,  // 0833  sta $d800,x
    0xbd, 0x00, 0x11,  // 0836  lda $1100,x
    0x9d, 0x00, 0xd9,  // 0839  sta $d900,x
    0xbd, 0x00, 0x12,  // 083c  lda $1200,x
    0x9d, 0x00, 0xda,  // 083f  sta $da00,x
    0xbd, 0x00, 0x13,  // 0842  lda $1300,x   (the 24 bytes past $13e7 are 0)
    0x9d, 0x00, 0xdb,  // 0845  sta $db00,x
    0xe8,              // 0848  inx
    0xd0, 0xe5,        // 0849  bne $0830
    0x20, 0xe4, 0xff,  // 084b  jsr $ffe4     GETIN: a key in A, 0 while none
    0xf0, 0xfb,        // 084e  beq $084b
    0xa9, 0x1b,        // 0850  lda #$1b      text mode, the KERNAL's
    0x8d, 0x11, 0xd0,  // 0852  sta $d011
    0xa9, 0xc8,        // 0855  lda #$c8      40 columns, no multicolor
    0x8d, 0x16, 0xd0,  // 0857  sta $d016
    0xa9, 0x15,        // 085a  lda #$15      screen $0400, characters from ROM
    0x8d, 0x18, 0xd0,  // 085c  sta $d018
    0xa9, 0x0e,        // 085f  lda #$0e      light blue border
    0x8d, 0x20, 0xd0,  // 0861  sta $d020
    0xa9, 0x06,        // 0864  lda #$06      blue background
    0x8d, 0x21, 0xd0,  // 0866  sta $d021
    0x20, 0x44, 0xe5,  // 0869  jsr $e544     clear the screen
    0x60,              // 086c  rts           back to BASIC
];

/// Offsets in [`CODE`] of the two immediate operands patched in.
const BG_AT: usize = 0x0825 - START as usize;
const BORDER_AT: usize = 0x082a - START as usize;

/// The viewer of `bitmap` in `colours` (pens 00, 01, 10, 11 in every cell,
/// as `InitBitmaps` sets them), the border in pen 00's colour.
pub fn program(bitmap: &ScreenBitmap, colours: [Colour; 4]) -> Prg {
    let at = |a: u16| (a - LOAD) as usize;
    let mut data = vec![0u8; at(BITMAP) + bitmap.bytes.len()];
    data[..BASIC.len()].copy_from_slice(&BASIC);
    let mut code = CODE;
    code[BG_AT] = colours[0].number();
    code[BORDER_AT] = colours[0].number();
    data[at(START)..at(START) + code.len()].copy_from_slice(&code);
    let screen = (colours[1].number() << 4) | colours[2].number();
    data[at(SCREEN)..at(SCREEN) + 1000].fill(screen);
    data[at(COLOURS)..at(COLOURS) + 1000].fill(colours[3].number());
    data[at(BITMAP)..].copy_from_slice(&bitmap.bytes);
    Prg::new(LOAD, data)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_listing_adds_up() {
        // The code ends where the listing says, well before screen RAM.
        assert_eq!(START as usize + CODE.len(), 0x086d);
        const { assert!(0x086d < SCREEN) };
        // The branches land on the instructions the listing names.
        let at = |a: usize| a - START as usize;
        assert_eq!(0x084b_i32 + (CODE[at(0x084a)] as i8) as i32, 0x0830);
        assert_eq!(0x0850_i32 + (CODE[at(0x084f)] as i8) as i32, 0x084b);
        assert_eq!(CODE[BG_AT - 1], 0xa9);
        assert_eq!(CODE[BORDER_AT - 1], 0xa9);
        // SYS 2061 is START.
        assert_eq!(std::str::from_utf8(&BASIC[5..9]).unwrap(), START.to_string());
    }
}
