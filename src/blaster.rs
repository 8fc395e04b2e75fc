//! The emulated line blaster: what `AddTexture`, `InitGfx` and `DrawVLine`
//! write (CRAZY write-up §4.5–4.6), as data — not 65816 code.
//!
//! * [`Unpacked`]: `AddTexture` stores four copies of each texture, one
//!   per bit-pair position (masks `11000000`, `00110000`, `00001100`,
//!   `00000011`), 160 bytes per texture column (§4.5.1), so a texture pixel
//!   can be ORed into any of the four pixels of a screen byte as it is.
//! * [`HeightTables`]: `InitGfx`'s column mappings, one per height (§3.4,
//!   §4.5.2): screen row -> texture row. For h <= 160 the line is centred —
//!   rows `80 - h/2 .. 80 - h/2 + h - 1`, so it grows by one row alternately
//!   at the top and the bottom (§4.5.4) — and texture row `round(i*159/(h-1))`
//!   for its i-th row (h = 1: row 80, the centre). Beyond 160 the line fills
//!   the screen and screen row r shows `round(80 - 80*step + r*step)`,
//!   `step = 159/(h-1)` (§3.4's `start = 80 - 80*step`).
//! * [`table_height`]: the seed's table quirks (§4.5.3, §4.6): a low byte
//!   above 238 is set to 238 (no tables in the upper banks), and a low byte
//!   of 0 uses the next height's table (`height=512 ... we use texptr for
//!   513`). The number of rows drawn is `min(h, 160)` of the true height.
//! * [`draw_column`]: ORs a column into the 8000-byte multicolor bitmap in
//!   the `$6000` buffer's layout, rows 0..159 only (160..199 stay free for a
//!   game's displays); the texture column is clamped to 79.
//!
//! A note on §4.5.4: its listing ends `plot row 79, plot row 81, plot row
//! 80`, which would put a 2-row line on rows 80-81, while its text says
//! "a line of height 2 will be a pixel in rows 79 and 80" and its table for
//! h = 3 uses rows 79-81. The text's rule is the one that makes a 160-row
//! line fill rows 0..159 exactly, so crazy-tools follows the text.

use crate::c64::bitmap::{ScreenBitmap, Texture, byte_index, pen_shift};
use crate::c64::{MAX_HEIGHT, TEXTURE_H, TEXTURE_W, VIEW_H};
use std::collections::BTreeMap;
use std::sync::OnceLock;

/// Bytes per column in [`Unpacked`]: the seed's 160, padded to 256 here so
/// that a `u8` texture row can index a column without a bounds check (the
/// padding is never read: table rows are at most 159).
const COLUMN_STRIDE: usize = 256;

/// A texture as `AddTexture` leaves it in SuperRAM: four pre-shifted copies.
#[derive(Clone)]
pub struct Unpacked {
    /// `copies[k][col][row]` = pen << (6 - 2k).
    copies: Box<[[[u8; COLUMN_STRIDE]; TEXTURE_W]; 4]>,
}

impl std::fmt::Debug for Unpacked {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str("Unpacked")
    }
}

impl Unpacked {
    /// `AddTexture`: unpack a texture into its four column-major copies.
    pub fn new(t: &Texture) -> Unpacked {
        let mut copies = Box::new([[[0u8; COLUMN_STRIDE]; TEXTURE_W]; 4]);
        for col in 0..TEXTURE_W {
            for row in 0..TEXTURE_H {
                let pen = t.pen(col, row);
                for (k, copy) in copies.iter_mut().enumerate() {
                    copy[col][row] = pen << (6 - 2 * k);
                }
            }
        }
        Unpacked { copies }
    }

    /// The byte of copy `k` (the screen pixel's position in its byte, x & 3)
    /// for texture column `col`, row `row`.
    #[inline]
    pub fn byte(&self, k: usize, col: usize, row: usize) -> u8 {
        self.copies[k][col][row]
    }
}

/// `byte_index(0, r)` for each view row: `(r & 248)*40 + (r & 7)`.
const ROW_OFFSET: [u16; VIEW_H] = {
    let mut t = [0u16; VIEW_H];
    let mut r = 0;
    while r < VIEW_H {
        t[r] = byte_index(0, r) as u16;
        r += 1;
    }
    t
};

/// Highest table height: 1023 (four pages of tables, $fc..$ff, §4.5.3).
pub const TABLES: usize = MAX_HEIGHT as usize + 1;

/// `InitGfx`'s per-height column mappings.
pub struct HeightTables {
    rows: Vec<[u8; VIEW_H]>,
}

impl HeightTables {
    /// The tables, built once.
    pub fn get() -> &'static HeightTables {
        static T: OnceLock<HeightTables> = OnceLock::new();
        T.get_or_init(|| HeightTables {
            rows: (0..TABLES).map(|h| build_table(h as u32)).collect(),
        })
    }

    /// Texture row shown at screen row `r` by the table of height `h`.
    #[inline]
    pub fn row(&self, h: u32, r: usize) -> u8 {
        self.rows[h as usize][r]
    }
}

/// The screen rows a line of height `h` covers: (top, count), clipped.
#[inline]
pub fn line_rows(h: u32) -> (usize, usize) {
    let n = (h as usize).min(VIEW_H);
    (VIEW_H / 2 - n / 2, n)
}

/// The seed's table for height `h`: §3.4's `round(start + r*step)` with
/// `step = 159/(h-1)`, rounded half up in exact integer arithmetic. (Floating
/// point gets some exact halves wrong: for h = 175, row 51 is 26.5 steps from
/// the centre, which f64 computes as 26.49999.)
fn build_table(h: u32) -> [u8; VIEW_H] {
    let mut t = [0u8; VIEW_H];
    if h == 0 {
        return t;
    }
    let (top, n) = line_rows(h);
    if h == 1 {
        t[top] = 80; // "height=1 is treated as a special case"
        return t;
    }
    let d = 2 * (h as i64 - 1);
    if h as usize <= VIEW_H {
        // i*step for the line's i-th row, from texture row 0.
        for i in 0..n {
            t[top + i] = ((2 * i as i64 * 159 + d / 2).div_euclid(d)).min(159) as u8;
        }
    } else {
        // start + r*step = 80 + (r - 80)*step: centred on texture row 80.
        for (r, v) in t.iter_mut().enumerate() {
            let k = r as i64 - 80;
            *v = (80 + (2 * k * 159 + d / 2).div_euclid(d)).clamp(0, 159) as u8;
        }
    }
    t
}

/// The table `DrawVLine` ends up using for a line of height `h` (1..=1023):
/// a low byte above 238 becomes 238, a low byte of 0 becomes 1 (§4.5.3,
/// §4.6's `inc`).
#[inline]
pub const fn table_height(h: u32) -> u32 {
    let (hi, lo) = (h & !0xff, h & 0xff);
    if h < 256 && lo == 0 {
        return 0;
    }
    hi | if lo == 0 {
        1
    } else if lo > 238 {
        238
    } else {
        lo
    }
}

/// `DrawVLine`: ORs screen column `x` of a wall of height `h` showing column
/// `tex_x` of `tex` into `bitmap`. Height 0 draws nothing.
#[inline]
pub fn draw_column(bitmap: &mut ScreenBitmap, x: usize, tex: &Unpacked, tex_x: u8, h: u32) {
    let h = h.min(MAX_HEIGHT);
    if h == 0 {
        return;
    }
    let table = &HeightTables::get().rows[table_height(h) as usize];
    let col = (tex_x as usize).min(TEXTURE_W - 1);
    let copy = &tex.copies[x & 3][col];
    let (top, n) = line_rows(h);
    let column = &mut bitmap.bytes[byte_index(x, 0)..];
    // Rows come in character cells of 8, whose bytes are consecutive
    // (byte_index(x, r) = 8*(x/4) + 320*(r/8) + r%8): whole cells are done 8
    // bytes at a time with no per-row index arithmetic or bounds checks; the
    // partial cells at the line's ends row by row.
    let (first, last) = (top, top + n);
    let mut r = first;
    while r < last {
        if r % 8 == 0 && r + 8 <= last {
            let cell: &mut [u8; 8] = (&mut column[40 * r..40 * r + 8]).try_into().expect("8 bytes");
            let rows: &[u8; 8] = table[r..r + 8].try_into().expect("8 rows");
            for (b, &t) in cell.iter_mut().zip(rows) {
                *b |= copy[t as usize];
            }
            r += 8;
        } else {
            column[ROW_OFFSET[r] as usize] |= copy[table[r] as usize];
            r += 1;
        }
    }
}

/// The independent renderer the blaster is tested against: each pixel from
/// the hit and the texture directly — no pre-shifted copies, no tables, no
/// quirks; texture rows by exact integer rounding of §3.4's formula.
pub fn draw_column_direct(bitmap: &mut ScreenBitmap, x: usize, tex: &Texture, tex_x: u8, h: u32) {
    let h = h.min(MAX_HEIGHT) as i64;
    if h == 0 {
        return;
    }
    let col = (tex_x as usize).min(TEXTURE_W - 1);
    let (top, n) = line_rows(h as u32);
    for r in top..top + n {
        // The texture position of this pixel as a fraction num/den of a
        // texture row, then rounded half up by comparing remainders.
        let den = h - 1;
        let num = if h == 1 {
            80
        } else if h <= VIEW_H as i64 {
            (r - top) as i64 * 159
        } else {
            80 * den + (r as i64 - 80) * 159
        };
        let den = den.max(1);
        let (q, rem) = (num.div_euclid(den), num.rem_euclid(den));
        let row = if h == 1 {
            80
        } else if 2 * rem >= den {
            q + 1
        } else {
            q
        };
        let pen = tex.pen(col, row.clamp(0, 159) as usize);
        bitmap.bytes[byte_index(x, r)] |= pen << pen_shift(x);
    }
}

/// The textures Crazy has loaded, by number (`LoadGfx`, §5.3.1): each as its
/// pens and as `AddTexture` unpacked it. What a frame is drawn from.
#[derive(Debug, Default)]
pub struct Bank {
    banks: BTreeMap<u8, (Texture, Unpacked)>,
}

impl Bank {
    /// Adds texture `n`.
    pub fn add(&mut self, n: u8, t: Texture) {
        let bank = Unpacked::new(&t);
        self.banks.insert(n, (t, bank));
    }

    /// Texture `n` gone (the editor's undo of a drop); nothing if it was not here.
    pub fn remove(&mut self, n: u8) {
        self.banks.remove(&n);
    }

    /// Texture `n`, if it is here.
    pub fn get(&self, n: u8) -> Option<&Texture> {
        self.banks.get(&n).map(|(t, _)| t)
    }

    /// Texture `n` as `AddTexture` unpacked it, if it is here.
    pub fn unpacked(&self, n: u8) -> Option<&Unpacked> {
        self.banks.get(&n).map(|(_, u)| u)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn lines_are_centred_and_grow_alternately() {
        assert_eq!(line_rows(1), (80, 1));
        assert_eq!(line_rows(2), (79, 2));
        assert_eq!(line_rows(3), (79, 3));
        assert_eq!(line_rows(4), (78, 4));
        assert_eq!(line_rows(160), (0, 160));
        assert_eq!(line_rows(700), (0, 160));
        // Each height adds exactly one row to the one below it.
        for h in 1..160u32 {
            let (t0, n0) = line_rows(h);
            let (t1, n1) = line_rows(h + 1);
            assert_eq!(n1, n0 + 1);
            assert!(t1 == t0 || t1 + 1 == t0);
        }
    }

    #[test]
    fn the_seed_example_height_3_uses_rows_0_80_159() {
        let t = HeightTables::get();
        assert_eq!([t.row(3, 79), t.row(3, 80), t.row(3, 81)], [0, 80, 159]);
        // Height 160: one to one.
        assert!((0..160).all(|r| t.row(160, r) as usize == r));
        // Height 320: centred, half steps.
        assert_eq!(t.row(320, 80), 80);
        assert_eq!(t.row(320, 0), 40);
    }

    #[test]
    fn table_quirks() {
        assert_eq!(table_height(200), 200);
        assert_eq!(table_height(238), 238);
        assert_eq!(table_height(239), 238);
        assert_eq!(table_height(255), 238);
        assert_eq!(table_height(256), 257);
        assert_eq!(table_height(512), 513);
        assert_eq!(table_height(767), 750);
        assert_eq!(table_height(1023), 750 + 256);
    }

    /// Every height 1..=1023 drawn by the blaster and by the direct renderer:
    /// identical except where the seed's table quirks change the table, and
    /// those heights are listed here.
    #[test]
    fn blaster_and_direct_renderer_differ_exactly_at_the_quirk_heights() {
        let mut z = 7u64;
        let t = Texture::from_pens(
            (0..12800)
                .map(|_| {
                    z = z
                        .wrapping_mul(6364136223846793005)
                        .wrapping_add(1442695040888963407);
                    (z >> 62) as u8
                })
                .collect(),
        );
        let bank = Unpacked::new(&t);
        let mut differing = Vec::new();
        for h in 1..=MAX_HEIGHT {
            for x in [0usize, 37, 158] {
                let (mut a, mut b) = (ScreenBitmap::default(), ScreenBitmap::default());
                draw_column(&mut a, x, &bank, 41, h);
                draw_column_direct(&mut b, x, &t, 41, h);
                if a != b {
                    assert_ne!(table_height(h), h, "h = {h} differs without a quirk");
                    differing.push(h);
                    break;
                }
            }
        }
        // The quirk heights: low byte 239..255 (238's table) and low byte 0
        // (the next height's table), above 238.
        let quirks: Vec<u32> = (1..=MAX_HEIGHT).filter(|&h| table_height(h) != h).collect();
        assert_eq!(quirks.len(), 17 + 3 * 18);
        assert_eq!(&quirks[..3], &[239, 240, 241]);
        assert!(quirks.contains(&256) && quirks.contains(&512) && quirks.contains(&768));
        // Every quirk height differs except six whose substitute table shows
        // the same 160 rows (750 for 751, 1006 for 1007..1011: scales so
        // close that no visible row changes).
        let same = [751, 1007, 1008, 1009, 1010, 1011];
        let expected: Vec<u32> = quirks.iter().copied().filter(|h| !same.contains(h)).collect();
        assert_eq!(differing, expected);
    }

    #[test]
    fn pre_shifted_copies_hold_each_pen_in_each_position() {
        let t = Texture::from_pens((0..12800).map(|i| (i % 4) as u8).collect());
        let b = Unpacked::new(&t);
        for k in 0..4 {
            assert_eq!(b.byte(k, 3, 0), 3 << (6 - 2 * k));
            assert_eq!(b.byte(k, 1, 0), 1 << (6 - 2 * k));
        }
    }
}
