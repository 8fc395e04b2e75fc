//! The wavefront's geometry, for eight and sixteen lanes: how many steps a
//! texture takes at a lag, which pixel a lane holds at a step, and its
//! inverse (the texture from the pens each step chose).

use super::*;

/// Steps for every lane's every row, at a lag.
#[inline]
pub(super) fn steps(lag: usize) -> usize {
    steps_of(LANES, lag)
}

/// Steps for every lane's every row, `lanes` rows side by side at a lag.
#[inline]
pub(super) fn steps_of(lanes: usize, lag: usize) -> usize {
    (TEXTURE_H / lanes - 1) * PERIOD + lag * (lanes - 1) + TEXTURE_W
}

/// The pixel (its index in the texture) that lane `j` of `lanes` holds at
/// step `s`, at a lag: row `j + lanes·q`, column `x`, if `s − lag·j =
/// q·PERIOD + x`; none in a gap, before its first row or after its last.
#[inline]
pub(super) fn pixel_at(lanes: usize, lag: usize, s: usize, j: usize) -> Option<usize> {
    let z = s.checked_sub(lag * j)?;
    let (q, x) = (z / PERIOD, z % PERIOD);
    (x < TEXTURE_W && q < TEXTURE_H / lanes).then_some((q * lanes + j) * TEXTURE_W + x)
}

/// The texture from the pens each step chose, `pen(step, lane)`: the
/// inverse of [`pixel_at`], row `j + lanes·q`, column `x` being lane `j`'s
/// at step `q·PERIOD + lag·j + x`. (Always inlined: a closure
/// from [`avx2`]'s code compiled for AVX2 is not inlined into a function
/// compiled without, and a call a pixel cost 12 µs a texture.)
#[inline(always)]
pub(super) fn unskew(lanes: usize, lag: usize, pen: impl Fn(usize, usize) -> u8) -> Texture {
    let mut out = vec![0u8; TEXTURE_W * TEXTURE_H];
    for (y, row) in out.chunks_exact_mut(TEXTURE_W).enumerate() {
        let (q, j) = (y / lanes, y % lanes);
        let first = q * PERIOD + lag * j;
        for (x, o) in row.iter_mut().enumerate() {
            *o = pen(first + x, j);
        }
    }
    Texture::from_pens(out)
}
