//! The sixteen-lane loop's cell layout: eighteen lanes' red-green pairs and
//! blue in a 128-byte cell, where a tap's shares land, the step schedule
//! and its masks, the `pmulhrsw` share, and the gathered source pixels.

use super::LANES;
use std::arch::x86_64::*;

/// One step's cell: eighteen lanes' red-green pairs, even lanes from
/// [`EVEN`] and odd lanes from [`ODD`], then eighteen lanes' blue from
/// [`BLUE`] (lanes 16 and 17 are the next block's lanes 0 and 1), padded
/// to 128 bytes.
pub(super) type Cell = [i16; 64];
pub(super) const EVEN: usize = 0;
pub(super) const ODD: usize = 18;
pub(super) const BLUE: usize = 36;

/// Where the even-lane, odd-lane and blue registers of lanes shifted `dy`
/// down land in a cell (the even lanes' pairs on lanes `dy`, `dy + 2`, …).
pub(super) fn landing(dy: usize) -> [usize; 3] {
    if dy.is_multiple_of(2) {
        [EVEN + dy, ODD + dy, BLUE + dy]
    } else {
        [ODD + dy - 1, EVEN + dy + 1, BLUE + dy]
    }
}

/// Sixteen values of a cell from `at`.
#[target_feature(enable = "avx2,fma")]
#[inline]
pub(super) fn get(c: &Cell, at: usize) -> __m256i {
    let v: [i16; 16] = c[at..at + 16].try_into().expect("sixteen values");
    wide::bytemuck::cast(v)
}

/// Sets sixteen values of a cell from `at` to `v`.
#[target_feature(enable = "avx2,fma")]
#[inline]
pub(super) fn set(c: &mut Cell, at: usize, v: __m256i) {
    let d: &mut [i16; 16] = (&mut c[at..at + 16]).try_into().expect("sixteen values");
    *d = wide::bytemuck::cast(v);
}

/// Adds `v` to sixteen values of a cell from `at`.
#[target_feature(enable = "avx2,fma")]
#[inline]
pub(super) fn add(c: &mut Cell, at: usize, v: __m256i) {
    let d: &mut [i16; 16] = (&mut c[at..at + 16]).try_into().expect("sixteen values");
    *d = wide::bytemuck::cast(_mm256_add_epi16(wide::bytemuck::cast(*d), v));
}

/// A 14-bit weight `w` as `pmulhrsw` uses it: `(e·2w + 2^14) >> 15` is
/// `(e·w + 2^13) >> 14`, the ring loop's share, for every error `e` (`2w`
/// fits: every weight is at most 2^13), in one instruction where SSE2 takes
/// five ([`super::Share`]).
#[derive(Clone, Copy)]
pub(super) struct Share {
    pub(super) twice: i16,
}

impl Share {
    /// Panics where `2w` does not fit `i16` (`Bands::new` refuses such a
    /// kernel before this loop is chosen; checked here all the same).
    pub(super) fn new(w: i32) -> Share {
        Share {
            twice: i16::try_from(2 * w).expect("2w of a 14-bit share weight fits i16"),
        }
    }

    /// The shares of errors `e`.
    #[target_feature(enable = "avx2,fma")]
    #[inline]
    pub(super) fn of(self, e: __m256i) -> __m256i {
        _mm256_mulhrs_epi16(e, _mm256_set1_epi16(self.twice))
    }
}

/// What each step's lanes hold, for a lag: a bit per lane that holds a
/// pixel, and each lane's pixel's first byte in the source (0 for none),
/// even lanes then odd lanes.
pub(super) struct Schedule {
    pub(super) bits: Vec<u32>,
    pub(super) at: Vec<[i32; LANES]>,
}

pub(super) fn steps(lag: usize) -> usize {
    super::super::steps_of(LANES, lag)
}

pub(super) fn schedule(lag: usize) -> &'static Schedule {
    static MADE: [std::sync::OnceLock<Schedule>; 4] = [const { std::sync::OnceLock::new() }; 4];
    MADE[lag].get_or_init(|| {
        let pixel = |s: usize, j: usize| super::super::pixel_at(LANES, lag, s, j);
        let order = |i: usize| if i < 8 { 2 * i } else { 2 * (i - 8) + 1 };
        Schedule {
            bits: (0..steps(lag))
                .map(|s| (0..LANES).map(|j| u32::from(pixel(s, j).is_some()) << j).sum())
                .collect(),
            at: (0..steps(lag))
                .map(|s| std::array::from_fn(|i| pixel(s, order(i)).map_or(0, |p| 3 * p as i32)))
                .collect(),
        }
    })
}

/// Each slot's lane bit in the three registers' layout: even lanes'
/// pairs, odd lanes' pairs, blue.
pub(super) const LANE_BITS: [[i16; 16]; 3] = {
    let mut b = [[0i16; 16]; 3];
    let mut k = 0;
    while k < 16 {
        b[0][k] = (1u16 << (2 * (k / 2))) as i16;
        b[1][k] = (1u16 << (2 * (k / 2) + 1)) as i16;
        b[2][k] = (1u16 << k) as i16;
        k += 1;
    }
    b
};

/// The masks of the lanes set in `bits`, in the three registers' layout.
#[target_feature(enable = "avx2,fma")]
#[inline]
pub(super) fn masks(bits: u32) -> [__m256i; 3] {
    let b = _mm256_set1_epi16(bits as u16 as i16);
    let mut out = [_mm256_setzero_si256(); 3];
    for (o, lane) in out.iter_mut().zip(&LANE_BITS) {
        let c: __m256i = wide::bytemuck::cast(*lane);
        *o = _mm256_cmpeq_epi16(_mm256_and_si256(b, c), c);
    }
    out
}

/// Sixteen lanes' source pixels, from their byte offsets (even lanes then
/// odd lanes), in 1/64 units: even lanes' red-green pairs, odd lanes',
/// blue.
///
/// # Safety
/// Every offset `o` of `at` is non-negative with `o + 4 <= raw.len()`: each
/// lane reads four bytes from `raw + o`, unchecked.
#[target_feature(enable = "avx2,fma")]
#[inline]
pub(super) unsafe fn pixels(raw: &[u8], at: &[i32; LANES]) -> [__m256i; 3] {
    let read = |i: &[i32]| {
        let i: __m256i = wide::bytemuck::cast::<[i32; 8], __m256i>(i.try_into().expect("eight offsets"));
        // SAFETY: every 4-byte read is inside `raw` (the caller's promise).
        unsafe { _mm256_i32gather_epi32::<1>(raw.as_ptr() as *const i32, i) }
    };
    let (even, odd) = (read(&at[..8]), read(&at[8..]));
    let byte = _mm256_set1_epi32(0xff);
    // [r, g] as the 16-bit halves of a 32-bit lane, times 64.
    let rg = |w: __m256i| {
        let r = _mm256_and_si256(w, byte);
        let g = _mm256_slli_epi32::<8>(_mm256_and_si256(w, _mm256_set1_epi32(0xff00)));
        _mm256_slli_epi32::<6>(_mm256_or_si256(r, g))
    };
    let b = |w: __m256i| _mm256_and_si256(_mm256_srli_epi32::<16>(w), byte);
    let blue = _mm256_slli_epi32::<6>(_mm256_or_si256(b(even), _mm256_slli_epi32::<16>(b(odd))));
    [rg(even), rg(odd), blue]
}
