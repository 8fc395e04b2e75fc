//! The SSE2 cell layout of the band loop: how eight rows' working values
//! sit in 16-bit lanes (red-green pairs for `pmaddwd`, blue alone), and the
//! masks and pixel reads that fill them.

use super::*;

/// One step's cell: ten lanes' red-green pairs, even lanes (0, 2, …, 8)
/// from [`EVEN`] and odd lanes from [`ODD`], then ten lanes' blue from
/// [`BLUE`].
/// (Two values of padding make it 64 bytes: a shift, not a multiply, to
/// find a cell.)
pub(super) type Cell = [i16; 32];
pub(super) const EVEN: usize = 0;
pub(super) const ODD: usize = 10;
pub(super) const BLUE: usize = 20;

/// Where lane `lane`'s red, green and blue live in a cell.
#[inline]
pub(super) fn slots(lane: usize) -> [usize; 3] {
    let rg = if lane.is_multiple_of(2) { EVEN } else { ODD } + 2 * (lane / 2);
    [rg, rg + 1, BLUE + lane]
}

/// The last index a register of eight may start at in a cell.
pub(super) const LAST_AT: usize = 22;

/// Eight values of a cell from `at`. Every `at` is at most [`LAST_AT`]:
/// the constant slots by construction, the taps' landings checked once in
/// `Bands::new` (a layout bug panics there). The clamp only lets the
/// compiler drop the bounds check (measured: Floyd–Steinberg 62 against
/// 70 µs with a checked slice); it never changes an index.
#[inline(always)]
pub(super) fn get(c: &Cell, at: usize) -> i16x8 {
    debug_assert!(at <= LAST_AT);
    i16x8::new(c[at.min(LAST_AT)..][..8].try_into().expect("eight values"))
}

/// Adds `v` to eight values of a cell from `at` (at most [`LAST_AT`], as
/// for [`get`]).
#[inline(always)]
pub(super) fn add(c: &mut Cell, at: usize, v: i16x8) {
    debug_assert!(at <= LAST_AT);
    let d: &mut [i16; 8] = (&mut c[at.min(LAST_AT)..][..8]).try_into().expect("eight values");
    *d = (i16x8::new(*d) + v).to_array();
}

/// Eight lanes' values in the three registers' layout: the even lanes'
/// and the odd lanes' each twice (where their red-green pairs are), and
/// all eight (blue).
#[inline]
pub(super) fn layout(v: [i16; LANES]) -> [i16x8; 3] {
    let twice = |j: usize| {
        i16x8::new([
            v[j],
            v[j],
            v[j + 2],
            v[j + 2],
            v[j + 4],
            v[j + 4],
            v[j + 6],
            v[j + 6],
        ])
    };
    [twice(0), twice(1), i16x8::new(v)]
}

/// `[a, b]` in all four pairs of a register.
#[inline]
pub(super) fn pairs(a: i32, b: i32) -> i16x8 {
    let (a, b) = (a as i16, b as i16);
    i16x8::new([a, b, a, b, a, b, a, b])
}

/// The values of lane `2i + half` in the three registers' layout (given as
/// arrays): red, green, blue.
#[inline]
pub(super) fn lane(v: &[[i16; LANES]; 3], half: usize, i: usize) -> [i16; 3] {
    [v[half][2 * i], v[half][2 * i + 1], v[2][2 * i + half]]
}

/// What each step's lanes hold, for a lag: a bit per lane that holds a
/// pixel, and where each lane's pixel starts in the source's bytes (0 for
/// a lane that holds none). Made once per lag.
pub(super) struct Schedule {
    pub(super) bits: Vec<u8>,
    pub(super) at: Vec<[u16; LANES]>,
}

pub(super) fn schedule(lag: usize) -> &'static Schedule {
    static MADE: [std::sync::OnceLock<Schedule>; 4] = [const { std::sync::OnceLock::new() }; 4];
    MADE[lag].get_or_init(|| {
        let pixel = |s: usize, j: usize| pixel_at(LANES, lag, s, j);
        let steps = steps(lag);
        Schedule {
            bits: (0..steps)
                .map(|s| (0..LANES).map(|j| u8::from(pixel(s, j).is_some()) << j).sum())
                .collect(),
            at: (0..steps)
                .map(|s| std::array::from_fn(|j| pixel(s, j).map_or(0, |i| 3 * i as u16)))
                .collect(),
        }
    })
}

/// The masks of every bit pattern of lanes: even lanes' pairs, odd lanes'
/// pairs, blue.
#[inline]
pub(super) fn masks() -> &'static [[i16x8; 3]] {
    static MADE: std::sync::OnceLock<Vec<[i16x8; 3]>> = std::sync::OnceLock::new();
    MADE.get_or_init(|| {
        (0..=u8::MAX)
            .map(|b| layout(std::array::from_fn(|j| -i16::from(b >> j & 1 == 1))))
            .collect()
    })
}

/// Eight lanes' source pixels, from their byte offsets, as the three
/// registers (even lanes' red-green pairs, odd lanes', blue) in 1/64 units.
#[inline(always)]
pub(super) fn pixels(raw: &[u8], at: &[u16; LANES]) -> [i16x8; 3] {
    // Four bytes a lane, one load each: the fourth (the next pixel's red,
    // or 0 past the end) is dropped below.
    let mut w = [0u32; LANES];
    for j in 0..LANES {
        let i = at[j] as usize;
        w[j] = match raw.get(i..i + 4) {
            Some(b) => u32::from_le_bytes([b[0], b[1], b[2], b[3]]),
            None => u32::from_le_bytes([raw[i], raw[i + 1], raw[i + 2], 0]),
        };
    }
    // Bytes to 16 bits: red and green of a lane side by side, blue and the
    // fourth byte.
    let words = |a: u32, b: u32| wide::bytemuck::cast::<[u32; 4], u8x16>([a, b, 0, 0]);
    let pairs = |a: usize, b: usize, c: usize, d: usize| {
        let lo: [u32; 4] = wide::bytemuck::cast(i16x8::from_u8x16_low(words(w[a], w[b])));
        let hi: [u32; 4] = wide::bytemuck::cast(i16x8::from_u8x16_low(words(w[c], w[d])));
        // [rg a, b0 a, rg b, b0 b] and the same for c, d.
        (
            u32x4::new([lo[0], lo[2], hi[0], hi[2]]),
            u32x4::new([lo[1], lo[3], hi[1], hi[3]]),
        )
    };
    let (even, blue_even) = pairs(0, 2, 4, 6);
    let (odd, blue_odd) = pairs(1, 3, 5, 7);
    // Blue and the dropped byte in each 32-bit lane: keep the low half of
    // the even lanes', shift the odd lanes' over it.
    let blue = (blue_even & u32x4::splat(0xffff)) | (blue_odd << 16);
    // (Written out: closures through array `map` were not inlined.)
    let scaled = |r: u32x4| wide::bytemuck::cast::<u32x4, i16x8>(r) << crate::dither::FRAC_BITS;
    [scaled(even), scaled(odd), scaled(blue)]
}
