//! `--distance oklab` and `linear` sixteen rows at a time with AVX2 and
//! FMA, where the processor has them (checked at run time): the same pens
//! as [`super::OklabPens`] and [`super::LinearPens`] (the f64 rule's), the
//! same integers as the ring loop, in half the time for `oklab`.
//!
//! Why a second loop: with SSE2 the OKLab choice is about 375 instructions
//! of a step's 880, most of them f32 multiplies four lanes wide, and its
//! serial chain (a pixel waits for its left neighbour's error: linear
//! light, LMS, a cube root's two Newton steps, the pens' `h`, the pick) is
//! long. Here the same skewed ring as [`super`] holds sixteen lanes (and
//! two spare) in 256-bit registers, so there are half the steps; each f32
//! operation takes eight lanes, FMA merges the multiply-adds, and:
//! * linear light is read exactly (the f32 of the f64 table, by
//!   `vpgatherdd`), so the error bound is relative and small and f64 is
//!   rarely needed (it is 16-bit, and wide near black, on SSE2);
//! * the next step's source pixels are gathered a step ahead, off the
//!   chain;
//! * the cube root's start takes one 16-bit high multiply where SSE2 goes
//!   through f32 and back, and its last Newton step is folded into `x`;
//! * a share is one `pmulhrsw` (SSSE3, which SSE2 lacks).
//!
//! Measured on the smiley (`examples/dither_speed`): 129 µs on the SSE2
//! path; 80 µs for the first sixteen-lane loop; 74 with the pixels a step
//! ahead; 67 with the last three.
//!
//! Why each lane's pen is the f64 rule's:
//! * linear light is within `u` = 2^-24 of the f64 table, relatively;
//! * LMS, by FMA from the first matrix in f32: every term is positive, so
//!   the sum is within `ρ = 6u` of the exact one relatively;
//! * the cube root [`cube_root8`] is within `ρ/3` for its input's error
//!   and [`CUBE_ROOT8`] for its own, relatively (`κ`);
//! * so a difference of two pens' `h` is within `Σ wᵢ·κ·xᵢ` (`wᵢ` as in
//!   [`super::PenWeights`]) and the rounding of the `h` themselves of the
//!   f64 distances' difference; a lane whose runner-up is farther than that
//!   from the best is sure, and any other is decided by `nearest_oklab`, as
//!   the ring loop decides. Tests hold the cube root to its bound and every
//!   pen pair's difference to its lane's bound.
//!
//! Linear light is the same with `x` the linear light itself (the
//! distances differ linearly in it too), within `u`: no matrix, no cube
//! root, and a bound of f32 rounding alone.
//!
//! `unsafe` (allowed in this module only, for the speed above): calling
//! the functions compiled for AVX2 and FMA, sound where those exist, which
//! [`Sixteen::new`] checks (so a `Sixteen` is the proof); and the gathers'
//! reads, unchecked. A function whose gathers are in bounds only for the
//! arguments it is given (`Sixteen::scores`, `choose`, `nearest`, and
//! `pixels`) is an `unsafe fn` whose `# Safety` says what its caller
//! promises, and each call says why the promise holds (the loop clamps the
//! working values; the picture is 80x160, padded by four bytes). The one
//! cold function compiled without AVX2 (`decide_unsure`) takes and gives
//! arrays, so no vector crosses the feature boundary. `make asan` runs
//! these tests under AddressSanitizer (nightly Rust).
#![allow(unsafe_code)]

use super::{Bands, MAX, PERIOD, PenWeights, RING};
use crate::c64::bitmap::Texture;
use crate::c64::palette::Rgb;
use crate::c64::{TEXTURE_H, TEXTURE_W};
use std::arch::x86_64::*;

mod cells;

use cells::*;

/// Rows side by side: one per 16-bit lane of a 256-bit register.
const LANES: usize = 16;
const _: () = assert!(TEXTURE_H.is_multiple_of(LANES), "every lane has as many rows");

/// The nearest pen for sixteen lanes by AVX2 and FMA, in OKLab or in linear
/// light: either way the distances differ linearly in some `x` (OKLab's
/// cube roots of LMS; linear light itself).
pub(in crate::dither) struct Sixteen {
    /// Whether `x` is OKLab's cube roots (or linear light).
    oklab: bool,
    /// Linear light of every working value, in f32 and in f64.
    linear: &'static [f32],
    exact: &'static [f64],
    /// The pens in the distance's space, in f64.
    pens_exact: [[f64; 3]; 4],
    /// OKLab's first matrix in f32.
    lms: [[f32; 3]; 3],
    /// Pens 1, 2, 3's `h` less pen 0's: constant and `x` weights.
    base: [f32; 3],
    slope: [[f32; 3]; 3],
    /// The error bound: each component's weight (`wᵢ·κ`) and the rest.
    weight: [f32; 3],
    fixed: f32,
    /// Each pen's colour (1/64 units) as 32-bit lanes: red-green pairs;
    /// blue in the low or the high half.
    colour_rg: [i32; 4],
    colour_b: [[i32; 4]; 2],
}

impl Sixteen {
    /// The OKLab chooser, where this processor has AVX2 and FMA.
    pub(in crate::dither) fn oklab(pens: &[Rgb; 4]) -> Option<Sixteen> {
        let space = pens.map(|p| crate::colour::srgb_to_oklab(p.map(f64::from)));
        // LMS's relative error, and the cube root's (the input's third and
        // its own), with 1% to spare; the largest cube root, of LMS's
        // largest row sum.
        let kappa = (6.0 * U / 3.0 + CUBE_ROOT8) * 1.01;
        let lms = crate::colour::LMS;
        let x_max = lms
            .iter()
            .map(|r| r.iter().sum::<f64>())
            .fold(0f64, f64::max)
            .cbrt();
        Sixteen::new(true, pens, space, &crate::colour::LAB, kappa, x_max)
    }

    /// The linear-light chooser, where this processor has AVX2 and FMA.
    pub(in crate::dither) fn linear(pens: &[Rgb; 4]) -> Option<Sixteen> {
        let exact = super::super::linear_table();
        let space = pens.map(|p| p.map(|c| exact[c as usize * super::super::ONE as usize]));
        let identity = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]];
        // Linear light's own rounding to f32, with 1% to spare; at most 1.
        Sixteen::new(false, pens, space, &identity, U * 1.01, 1.0)
    }

    fn new(
        oklab: bool,
        pens: &[Rgb; 4],
        space: [[f64; 3]; 4],
        m: &[[f64; 3]; 3],
        kappa: f64,
        x_max: f64,
    ) -> Option<Sixteen> {
        let exact = super::super::linear_table();
        if !(is_x86_feature_detected!("avx2") && is_x86_feature_detected!("fma")) {
            return None;
        }
        static LINEAR: std::sync::OnceLock<Vec<f32>> = std::sync::OnceLock::new();
        let linear = LINEAR.get_or_init(|| exact.iter().map(|&v| v as f32).collect());
        // Every index a gather takes is a clamped working value.
        assert!(
            linear.len() > MAX as usize,
            "a table entry for every working value"
        );
        let pen = PenWeights::of(&space, m, 1.0);
        let p = |k: usize, c: usize| pens[k][c] as i32 * super::super::ONE;
        Some(Sixteen {
            oklab,
            linear,
            exact,
            pens_exact: space,
            lms: crate::colour::LMS.map(|r| r.map(|c| c as f32)),
            base: pen.base.map(|b| b as f32),
            slope: pen.slope.map(|s| s.map(|c| c as f32)),
            // Rounded up for the f32 rounding of the weights and the sums.
            weight: pen.weight.map(|w| (w * kappa * (1.0 + 8.0 * U)) as f32),
            fixed: (pen.rounding(x_max * (1.0 + 1e-4)) * (1.0 + 8.0 * U)) as f32,
            colour_rg: std::array::from_fn(|k| p(k, 0) | p(k, 1) << 16),
            colour_b: [
                std::array::from_fn(|k| p(k, 2)),
                std::array::from_fn(|k| p(k, 2) << 16),
            ],
        })
    }
}

/// f32's rounding, relatively.
const U: f64 = 1.0 / (1u32 << 24) as f64;

/// How far [`cube_root8`] may be from the exact cube root, relatively: its
/// start is within about 3.6% of `a^(−1/3)`, two Newton steps take that to
/// 1.37·10^-5 (`ε → 2ε² + ε³`), and `x` has twice that and some roundings:
/// a test measures 2.77·10^-5 at most, over three octaves of mantissas
/// (the start's period) and every working value's grey.
const CUBE_ROOT8: f64 = 3.0e-5;

/// `∛a` for eight `a ≥ 0` (0 for 0) with no division: `a·r²`, with `r ≈
/// a^(−1/3)` from the exponent bits (`K − bits/3`, the third by one 16-bit
/// high multiply of each half, where [`super::inverse_cbrt4`] converts to
/// f32 and back) and two Newton steps `r ← r·(4/3 − (a/3·r)·r²)`, the
/// last folded into the product: `a·r²·q²`.
#[target_feature(enable = "avx2,fma")]
#[inline]
fn cube_root8(a: __m256) -> __m256 {
    // The constant that minimises the worst error after two steps (a scan
    // over three octaves of mantissas, the start's period).
    const K: i32 = 0x54a1_cf20;
    // Each 16-bit half times 21846/2^16: bits/3 within 1.34·2^16 (the high
    // half's error, always up; K allows for it).
    let third = _mm256_mulhi_epu16(_mm256_castps_si256(a), _mm256_set1_epi16(21846));
    let r = _mm256_castsi256_ps(_mm256_sub_epi32(_mm256_set1_epi32(K), third));
    let a3 = _mm256_mul_ps(a, _mm256_set1_ps(1.0 / 3.0));
    let step = |r: __m256| {
        _mm256_fnmadd_ps(
            _mm256_mul_ps(a3, r),
            _mm256_mul_ps(r, r),
            _mm256_set1_ps(4.0 / 3.0),
        )
    };
    let r = _mm256_mul_ps(r, step(r));
    // x = a·(r·q)², taken as (a·r²)·q² so that a·r² waits for r alone.
    let q = step(r);
    _mm256_mul_ps(_mm256_mul_ps(a, _mm256_mul_ps(r, r)), _mm256_mul_ps(q, q))
}

/// Eight lanes' tournament: the masks of pen 1 over pen 0, pen 3 over pen
/// 2, the second pair over the first, and of the lanes that are sure.
struct Winners {
    m01: __m256i,
    m23: __m256i,
    last: __m256i,
    sure: __m256i,
}

impl Winners {
    /// The winners' entries of a per-pen table of 32-bit values.
    #[target_feature(enable = "avx2,fma")]
    #[inline]
    fn pick(&self, c: &[i32; 4]) -> __m256i {
        let f = _mm256_set1_epi32;
        let low = _mm256_blendv_epi8(f(c[0]), f(c[1]), self.m01);
        let high = _mm256_blendv_epi8(f(c[2]), f(c[3]), self.m23);
        _mm256_blendv_epi8(low, high, self.last)
    }

    /// The winners' indices.
    #[target_feature(enable = "avx2,fma")]
    #[inline]
    fn pens(&self) -> __m256i {
        let one = _mm256_set1_epi32(1);
        let low = _mm256_and_si256(self.m01, one);
        let high = _mm256_add_epi32(_mm256_and_si256(self.m23, one), _mm256_set1_epi32(2));
        _mm256_blendv_epi8(low, high, self.last)
    }
}

impl Sixteen {
    /// Eight lanes' `h` for each pen (pen 0's is 0) and how far the
    /// difference of two of them may be from the f64 distances' difference,
    /// for working values (32-bit red, green, blue).
    ///
    /// # Safety
    /// Every 32-bit lane of `at` is a working value, 0..=MAX: the gathers
    /// read the table of linear light at those indexes unchecked.
    #[target_feature(enable = "avx2,fma")]
    #[inline]
    unsafe fn scores<const OKLAB: bool>(&self, at: [__m256i; 3]) -> ([__m256; 4], __m256) {
        let mut lin = [_mm256_setzero_ps(); 3];
        for (l, i) in lin.iter_mut().zip(at) {
            // SAFETY: every index is 0..=MAX (the caller's promise), and
            // `new` checked that the table has an entry for each.
            *l = unsafe { _mm256_i32gather_ps::<4>(self.linear.as_ptr(), i) };
        }
        let f = _mm256_set1_ps;
        let mut x = lin;
        if OKLAB {
            for (x, m) in x.iter_mut().zip(&self.lms) {
                let a = _mm256_fmadd_ps(
                    f(m[0]),
                    lin[0],
                    _mm256_fmadd_ps(f(m[1]), lin[1], _mm256_mul_ps(f(m[2]), lin[2])),
                );
                *x = cube_root8(a);
            }
        }
        let w = &self.weight;
        let bound = _mm256_fmadd_ps(
            f(w[0]),
            x[0],
            _mm256_fmadd_ps(f(w[1]), x[1], _mm256_fmadd_ps(f(w[2]), x[2], f(self.fixed))),
        );
        let mut h = [_mm256_setzero_ps(); 4];
        for ((h, b), s) in h[1..].iter_mut().zip(&self.base).zip(&self.slope) {
            *h = _mm256_fnmadd_ps(
                f(s[0]),
                x[0],
                _mm256_fnmadd_ps(f(s[1]), x[1], _mm256_fnmadd_ps(f(s[2]), x[2], f(*b))),
            );
        }
        (h, bound)
    }

    /// The tournament for eight lanes' working values, ties to the lower
    /// pen.
    ///
    /// # Safety
    /// As [`Sixteen::scores`]: every lane of `at` is 0..=MAX.
    #[target_feature(enable = "avx2,fma")]
    #[inline]
    unsafe fn choose<const OKLAB: bool>(&self, at: [__m256i; 3]) -> Winners {
        // SAFETY: the caller's promise is the one `scores` needs.
        let (h, bound) = unsafe { self.scores::<OKLAB>(at) };
        // A pair's winner's `h` is its smaller one (no NaN: every `h` is
        // finite).
        let (lo01, hi01) = (_mm256_min_ps(h[0], h[1]), _mm256_max_ps(h[0], h[1]));
        let (lo23, hi23) = (_mm256_min_ps(h[2], h[3]), _mm256_max_ps(h[2], h[3]));
        let best = _mm256_min_ps(lo01, lo23);
        let second = _mm256_min_ps(_mm256_max_ps(lo01, lo23), _mm256_min_ps(hi01, hi23));
        let mask = _mm256_castps_si256;
        Winners {
            m01: mask(_mm256_cmp_ps::<_CMP_LT_OQ>(h[1], h[0])),
            m23: mask(_mm256_cmp_ps::<_CMP_LT_OQ>(h[3], h[2])),
            last: mask(_mm256_cmp_ps::<_CMP_LT_OQ>(lo23, lo01)),
            sure: mask(_mm256_cmp_ps::<_CMP_GT_OQ>(_mm256_sub_ps(second, best), bound)),
        }
    }

    /// Each lane's pen (even lanes, odd lanes, as 32-bit lanes) and its
    /// colour in the registers' layout, for working values `v` (even lanes'
    /// red-green pairs, odd lanes', blue).
    ///
    /// # Safety
    /// Every 16-bit lane of `v` is a working value, 0..=MAX (the loop
    /// clamps them): its halves are then the indexes `choose` needs.
    #[target_feature(enable = "avx2,fma")]
    #[inline]
    unsafe fn nearest<const OKLAB: bool>(&self, v: &[__m256i; 3]) -> ([__m256i; 2], [__m256i; 3]) {
        let low = _mm256_set1_epi32(0xffff);
        // SAFETY: each 32-bit lane below is one 16-bit lane of `v` (masked
        // or shifted down), so 0..=MAX by the caller's promise.
        let even = unsafe {
            self.choose::<OKLAB>([
                _mm256_and_si256(v[0], low),
                _mm256_srli_epi32::<16>(v[0]),
                _mm256_and_si256(v[2], low),
            ])
        };
        // SAFETY: as for `even`.
        let odd = unsafe {
            self.choose::<OKLAB>([
                _mm256_and_si256(v[1], low),
                _mm256_srli_epi32::<16>(v[1]),
                _mm256_srli_epi32::<16>(v[2]),
            ])
        };
        let pens = [even.pens(), odd.pens()];
        let sure = _mm256_movemask_ps(_mm256_castsi256_ps(_mm256_and_si256(even.sure, odd.sure)));
        if sure == 0xff {
            let blue = _mm256_or_si256(even.pick(&self.colour_b[0]), odd.pick(&self.colour_b[1]));
            return (
                pens,
                [even.pick(&self.colour_rg), odd.pick(&self.colour_rg), blue],
            );
        }
        let cast = wide::bytemuck::cast::<__m256i, [i32; 8]>;
        let (pens, colour) = self.decide_unsure(
            pens.map(cast),
            [cast(even.sure), cast(odd.sure)],
            v.map(wide::bytemuck::cast::<__m256i, [i16; 16]>),
        );
        let back = wide::bytemuck::cast::<[i32; 8], __m256i>;
        (pens.map(back), colour.map(back))
    }

    /// Decides again by the f64 rule the lanes not `sure`, and gives every
    /// lane's pen and colour. Compiled without AVX2 (it is cold), so it
    /// takes and gives arrays: no vector crosses the feature boundary.
    #[cold]
    #[inline(never)]
    fn decide_unsure(
        &self,
        mut pens: [[i32; 8]; 2],
        sure: [[i32; 8]; 2],
        v: [[i16; 16]; 3],
    ) -> ([[i32; 8]; 2], [[i32; 8]; 3]) {
        let mut colour = [[0i32; 8]; 3];
        for half in 0..2 {
            let mut p = pens[half];
            let s = sure[half];
            for i in 0..8 {
                if s[i] == 0 {
                    // Lane 2i + half: its pair in its register, its blue.
                    let rgb = [v[half][2 * i], v[half][2 * i + 1], v[2][2 * i + half]];
                    // As the ring loop decides.
                    let linear = rgb.map(|c| self.exact[c as usize]);
                    p[i] = if self.oklab {
                        super::super::distance::nearest_oklab(linear, &self.pens_exact)
                    } else {
                        super::super::distance::nearest(linear, &self.pens_exact)
                    } as i32;
                }
                let k = p[i] as usize;
                colour[half][i] = self.colour_rg[k];
                colour[2][i] |= self.colour_b[half][k];
            }
            pens[half] = p;
        }
        (pens, colour)
    }
}

/// Dithers `src` (80x160) with `bands`' kernel and `chooser`.
pub(in crate::dither) fn dither<const N: usize>(
    bands: &Bands<N>,
    src: &image::RgbImage,
    chooser: &Sixteen,
) -> Option<Texture> {
    // Lane 0 waits for lane 15's shares a block before, and the ring holds
    // every cell a step writes.
    let lag = bands.lag;
    let ahead = bands.rows.iter().map(|r| r.0).max().unwrap_or(0);
    if PERIOD <= lag * LANES || (PERIOD - LANES * lag) + ahead >= RING {
        return None;
    }
    // SAFETY: a `Sixteen` exists only where `new` found AVX2 and FMA.
    Some(unsafe {
        if chooser.oklab {
            run::<N, true>(bands, src, chooser)
        } else {
            run::<N, false>(bands, src, chooser)
        }
    })
}

#[target_feature(enable = "avx2,fma")]
fn run<const N: usize, const OKLAB: bool>(
    bands: &Bands<N>,
    src: &image::RgbImage,
    chooser: &Sixteen,
) -> Texture {
    let lag = bands.lag;
    let steps = steps(lag);
    let fold = PERIOD - LANES * lag;
    let Schedule { bits, at } = schedule(lag);
    // The schedule's offsets are a texture's pixels: the gathers' reads are
    // in bounds only for a picture of exactly that size (padded by four
    // bytes for the last pixel's 4-byte read).
    assert_eq!(src.as_raw().len(), 3 * TEXTURE_W * TEXTURE_H, "an 80x160 picture");
    let mut raw = src.as_raw().clone();
    raw.extend([0; 4]);
    let taps: [(usize, [usize; 3], Share); N] =
        bands.rows.map(|(step, dy, w)| (step, landing(dy), Share::new(w)));
    let next = Share::new(bands.next_w);
    let (zero, max) = (_mm256_setzero_si256(), _mm256_set1_epi16(MAX));
    let mut ring = vec![[0i16; 64]; RING];
    let mut chosen = vec![[[0i32; 8]; 2]; steps];
    let mut carry = [zero; 3];
    // SAFETY (here and for the next step's below): each offset is a pixel's
    // first byte, at most the picture's length less 3 (the assert above),
    // and `raw` has four bytes more.
    let mut source = unsafe { pixels(&raw, &at[0]) };
    for s in 0..steps {
        let cell = &mut ring[s % RING];
        let x = [get(cell, EVEN), get(cell, ODD), get(cell, BLUE)];
        // Lanes 16 and 17 onto lanes 0 and 1, then the cell is clear for
        // the step RING on.
        let below = [
            cell[16],
            cell[17],
            cell[ODD + 16],
            cell[ODD + 17],
            cell[BLUE + 16],
            cell[BLUE + 17],
        ];
        // (Four stores: a plain `[0; 64]` compiled to a call of memset.)
        for at in [0, 16, 32, 48] {
            set(cell, at, zero);
        }
        let later = &mut ring[(s + fold) % RING];
        later[EVEN] += below[0];
        later[EVEN + 1] += below[1];
        later[ODD] += below[2];
        later[ODD + 1] += below[3];
        later[BLUE] += below[4];
        later[BLUE + 1] += below[5];
        let mut v = [zero; 3];
        for r in 0..3 {
            let sum = _mm256_add_epi16(_mm256_add_epi16(x[r], source[r]), carry[r]);
            v[r] = _mm256_min_epi16(_mm256_max_epi16(sum, zero), max);
        }
        // The next step's pixels now: their gathers' latency then hides
        // behind this step's chain.
        // SAFETY: as for the first step's.
        source = unsafe { pixels(&raw, &at[(s + 1).min(steps - 1)]) };
        let mask = masks(bits[s]);
        // SAFETY: every lane of `v` was just clamped to 0..=MAX.
        let (pens, sel) = unsafe { chooser.nearest::<OKLAB>(&v) };
        chosen[s] = [wide::bytemuck::cast(pens[0]), wide::bytemuck::cast(pens[1])];
        // The error; lanes without a pixel have an error of 0, whose every
        // share is 0.
        let mut u = [zero; 3];
        for r in 0..3 {
            u[r] = _mm256_and_si256(_mm256_sub_epi16(v[r], sel[r]), mask[r]);
        }
        for r in 0..3 {
            carry[r] = next.of(u[r]);
        }
        for &(step, land, w) in &taps {
            let cell = &mut ring[(s + step) % RING];
            for r in 0..3 {
                add(cell, land[r], w.of(u[r]));
            }
        }
    }
    super::unskew(LANES, lag, |s, j| chosen[s][j % 2][j / 2] as u8)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The AVX2 and FMA paths run only where the processor has them.
    /// This processor has AVX2 and FMA; where it does not, says so on the
    /// real standard error (not the harness's captured one), so a green run
    /// on such a machine shows what it did not test.
    fn here(test: &str) -> bool {
        let yes = is_x86_feature_detected!("avx2") && is_x86_feature_detected!("fma");
        if !yes {
            use std::io::Write;
            let _ = writeln!(
                std::io::stderr(),
                "test {test} ... skipped: no AVX2 and FMA on this processor"
            );
        }
        yes
    }

    #[test]
    fn the_cube_root_is_within_its_bound() {
        if !here("dither::bands::avx2::tests::the_cube_root_is_within_its_bound") {
            return;
        }
        #[target_feature(enable = "avx2,fma")]
        fn root(a: f32) -> f64 {
            let x: [f32; 8] = wide::bytemuck::cast(cube_root8(_mm256_set1_ps(a)));
            x[0] as f64
        }
        // The start's error repeats every three octaves: every 7th
        // mantissa of three of them, then powers of two down to the
        // smallest LMS (black's neighbour) and every working value's grey.
        let mut worst = 0f64;
        let mut check = |a: f32| {
            // SAFETY: `here` found AVX2 and FMA.
            let x = unsafe { root(a) };
            worst = worst.max((x / (a as f64).cbrt() - 1.0).abs());
        };
        for m in (0..3u32 << 23).step_by(7) {
            check(f32::from_bits((124 << 23) + m));
        }
        for e in 0..40 {
            check(2f32.powi(-e));
        }
        for &l in crate::dither::linear_table().iter().skip(1) {
            check(l as f32);
        }
        assert!(worst < CUBE_ROOT8, "worst {worst:e}");
        assert!(worst > CUBE_ROOT8 / 4.0, "the bound is close: worst {worst:e}");
        // SAFETY: as above.
        assert_eq!(unsafe { root(0.0) }, 0.0);
    }

    #[test]
    fn every_comparison_is_within_its_lanes_bound() {
        if !here("dither::bands::avx2::tests::every_comparison_is_within_its_lanes_bound") {
            return;
        }
        #[target_feature(enable = "avx2,fma")]
        fn scores(o: &Sixteen, c: &[[i16; 3]; 8]) -> ([[f32; 8]; 4], [f32; 8]) {
            assert!(
                c.iter().flatten().all(|v| (0..=MAX).contains(v)),
                "working values"
            );
            let at = [0, 1, 2].map(|k| wide::bytemuck::cast::<[i32; 8], __m256i>(c.map(|c| c[k] as i32)));
            // SAFETY: every value is 0..=MAX (asserted above).
            let (h, bound) = unsafe {
                if o.oklab {
                    o.scores::<true>(at)
                } else {
                    o.scores::<false>(at)
                }
            };
            (h.map(wide::bytemuck::cast), wide::bytemuck::cast(bound))
        }
        for pens in super::super::testing::BOUND_PENS {
            for o in [Sixteen::oklab(&pens), Sixteen::linear(&pens)] {
                let o = o.expect("AVX2 and FMA");
                let space = |l: [f64; 3]| {
                    if o.oklab {
                        crate::colour::linear_to_oklab(l)
                    } else {
                        l
                    }
                };
                // SAFETY: `here` found AVX2 and FMA.
                super::super::testing::assert_within_bounds(&o.pens_exact, space, |c| unsafe {
                    scores(&o, c)
                });
            }
        }
    }

    #[test]
    fn pmulhrsw_gives_the_ring_loops_share() {
        if !here("dither::bands::avx2::tests::pmulhrsw_gives_the_ring_loops_share") {
            return;
        }
        #[target_feature(enable = "avx2,fma")]
        fn share(e: i16, w: i32) -> i16 {
            let s: [i16; 16] = wide::bytemuck::cast(Share::new(w).of(_mm256_set1_epi16(e)));
            s[0]
        }
        let one = super::super::super::ONE;
        for w in [0, 1, 1024, 3072, 5120, 7168, 8192] {
            for e in (-255 * one..=255 * one)
                .step_by(3)
                .chain([-255 * one, 255 * one, -1, 0, 1])
            {
                let want = (e * w + super::super::super::HALF_WEIGHT) >> super::super::super::WEIGHT_BITS;
                // SAFETY: `here` found AVX2 and FMA.
                assert_eq!(unsafe { share(e as i16, w) } as i32, want, "e {e} w {w}");
            }
        }
    }
}
