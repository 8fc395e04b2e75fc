//! The `--compat seed` loop: `dither_test.m` bit for bit (appendix A.2),
//! over its `uint8` image.

use super::*;

/// `dither_test.m`'s `uint8` image: each share is rounded (half away from
/// zero, as Octave converts) and saturated at once.
pub(super) struct SeedStore(pub(super) Vec<[u8; 3]>);

impl SeedStore {
    #[inline]
    fn get(&self, i: usize) -> [f64; 3] {
        self.0[i].map(f64::from)
    }
    #[inline]
    fn add(&mut self, i: usize, c: f64, err: &[f64; 3]) {
        let p = &mut self.0[i];
        for k in 0..3 {
            p[k] = round_half_away(p[k] as f64 + c * err[k]).clamp(0, 255) as u8;
        }
    }
    /// What `get(i)` would return after `add(i, c, err)`, without storing:
    /// the share for the next pixel in scan order is kept in registers,
    /// which takes a store and a load off the loop's serial chain.
    #[inline]
    fn get_with(&self, i: usize, c: f64, err: &[f64; 3]) -> [f64; 3] {
        let p = self.0[i];
        std::array::from_fn(|k| round_half_away(p[k] as f64 + c * err[k]).clamp(0, 255) as f64)
    }
}

/// Octave's `round`, half away from zero, without a libm call (on baseline
/// x86-64 `f64::round` is one, and it tripled the time of `--compat seed`).
/// `x - trunc(x)` is exact for every |x| < 2^52, so the halfway test is too.
#[inline]
pub(super) fn round_half_away(x: f64) -> i32 {
    let t = x as i32; // truncates toward zero; |x| < 2^31 here
    let frac = x - t as f64;
    // Branch-free: which way a share rounds is noise, so branches mispredict.
    t + i32::from(frac >= 0.5) - i32::from(frac <= -0.5)
}

/// The `--compat seed` loop: `dither_test.m`'s, over its `uint8` image —
/// raster order, squared sRGB distance, the script's kernels and f64 factors.
pub(super) fn diffuse_seed(mut store: SeedStore, method: SeedMethod, pens: &[Rgb; 4]) -> Texture {
    let pal: [[f64; 3]; 4] = pens.map(|p| p.map(f64::from));
    let kernel = method.kernel();
    // (row offset, column offset, factor): the script's `k/16` in f64.
    let mut taps: Vec<(usize, isize, f64)> = kernel
        .taps()
        .iter()
        .map(|t| (t.dy, t.dx, t.weight as f64 / kernel.divisor as f64))
        .collect();
    // The share for the next pixel travels in `carry` (see `SeedStore::get_with`).
    let next_c = match taps.iter().position(|&(dy, dx, _)| dy == 0 && dx == 1) {
        Some(i) => taps.remove(i).2,
        None => 0.0,
    };
    let mut pens = vec![0u8; TEXTURE_W * TEXTURE_H];
    for y in 0..TEXTURE_H {
        let mut carry: Option<[f64; 3]> = None;
        for x in 0..TEXTURE_W {
            let idx = y * STRIDE + x + PAD;
            let v = match carry.take() {
                Some(err) => store.get_with(idx, next_c, &err),
                None => store.get(idx),
            };
            let pen = distance::nearest(v, &pal);
            pens[y * TEXTURE_W + x] = pen as u8;
            let err = [v[0] - pal[pen][0], v[1] - pal[pen][1], v[2] - pal[pen][2]];
            if next_c != 0.0 {
                carry = Some(err);
            }
            for &(dy, dx, c) in &taps {
                store.add((idx + dy * STRIDE).wrapping_add_signed(dx), c, &err);
            }
        }
    }
    Texture::from_pens(pens)
}
