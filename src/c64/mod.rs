//! Facts about the C64 and about Crazy's memory layout, each with its source.
//!
//! Addresses are the ones the CRAZY write-up (Judd, 2024) gives: §5.1's memory
//! map, §5.1.2 `AddTexture`, §5.2 the map and key, §4.5 the screen buffers.

pub mod bitmap;
pub mod disk_image;
pub mod koala;
pub mod palette;
pub mod prg;
pub mod viewer;

/// A texture is loaded here before `AddTexture` unpacks it (§5.1.2), and
/// `dither_test.m` writes this "fake load address" (appendix A.2).
pub const TEXTURE_LOAD: u16 = 0x8000;
/// The 64x64 map lives at `$c000-$cfff` (§5.2, §4.3).
pub const MAP_LOAD: u16 = 0xc000;
/// Squares a side of the seed's map array: "stored as a 64x64 array at
/// $c000-$cfff" (§4.3), each row 64 bytes after the last.
pub const SEED_MAP_SIDE: usize = 64;
/// Bytes of `$c000-$cfff`, the map's area in Crazy's memory map (§5.1).
pub const MAP_AREA_BYTES: usize = 4096;
/// Low bytes of the map rows' addresses, indexed by row (§5.2: "the tables
/// at $5e00 and $5e80"; §4.3's `lda mapylo,x`). The library's
/// `tables5100-5fff` fills them for the 64x64 array (§5.3.1).
pub const MAP_ROWS_LO: u16 = 0x5e00;
/// High bytes of the map rows' addresses (§5.2, §4.3's `mapyhi`).
pub const MAP_ROWS_HI: u16 = 0x5e80;
/// Entries in each row table: `$5e00-$5e7f`, 128 rows, the "up to 128x128"
/// of §5.2.
pub const MAP_ROW_ENTRIES: usize = 128;
/// The I/O area, `$d000-$dfff`: with I/O banked in (as the KERNAL needs it
/// to load from disk) a write there goes to the VIC, SID, colour RAM and
/// CIAs, not to RAM (C64 memory map; §5.2: larger maps need "ROM at
/// $d000-$ffff" switched out).
pub const IO_START: u16 = 0xd000;
/// The KERNAL ROM, `$e000-$ffff`: a write there reaches the RAM beneath,
/// a read needs the ROM switched out (C64 memory map).
pub const KERNAL_START: u16 = 0xe000;
/// The key: `xmaptex` at `$5000`, `ymaptex` at `$5080` (§5.2).
pub const KEY_LOAD: u16 = 0x5000;
/// `ymaptex`, the y-side half of the key (§5.2).
pub const YMAPTEX: u16 = 0x5080;
/// Screen buffer 1, the multicolor bitmap at `$6000-$7fff` (§4.5, §5.1).
pub const BUFFER_1: u16 = 0x6000;
/// Multicolor pixels across the screen (§1: 160x160 view, 160x200 screen).
pub const SCREEN_W: usize = 160;
/// Rows of the bitmap.
pub const SCREEN_H: usize = 200;
/// Rows Crazy draws into; rows 160-199 are left for a game's displays (§1, §4).
pub const VIEW_H: usize = 160;
/// Bytes of a full multicolor bitmap (40 cells x 25 rows x 8).
pub const BITMAP_BYTES: usize = 8000;
/// Texture width in multicolor pixels (§1: "Textures are full screen height at 80x160").
pub const TEXTURE_W: usize = 80;
/// Texture height in pixels.
pub const TEXTURE_H: usize = 160;
/// Lowest texture number `AddTexture` takes (§5.1.2: "texture number in .A (1-236)").
pub const MIN_TEXTURE: u8 = 1;
/// Highest texture number `AddTexture` takes (§5.1.2).
pub const MAX_TEXTURE: u8 = 236;
/// The engine's height cap: "heights up to 1023 are permitted" (§4.6); the
/// blaster's tables run to it.
pub const MAX_HEIGHT: u32 = 1023;

/// Bytes of bitmap in a `.bitmap` texture file: 20 character rows of 320 bytes
/// (`dither_test.m` writes `zeros(8*40*20)`).
pub const TEXTURE_BITMAP_BYTES: usize = 6400;
