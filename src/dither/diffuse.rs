//! The textbook error-diffusion loop in fixed point (a pixel at a time, any
//! kernel, serpentine, strength, distance), and the dispatch to the band
//! loop that gives its bytes eight rows at a time.

use super::*;

/// The textbook working image is fixed point: 1/64 of an 8-bit level.
/// Integer arithmetic keeps the loop's serial chain (each pixel waits for its
/// left neighbour's error) short: 1-cycle adds instead of 4-cycle float ones.
pub(super) const FRAC_BITS: u32 = 6;
pub(super) const ONE: i32 = 1 << FRAC_BITS;
/// Kernel weights are fractions with 14 bits: `w/div * strength * 2^14`.
pub(super) const WEIGHT_BITS: u32 = 14;
pub(super) const HALF_WEIGHT: i32 = 1 << (WEIGHT_BITS - 1);

/// Nearest pen by squared sRGB distance in the fixed-point units (exact in
/// i32: at most 3 * (255*64)^2 < 2^30), ties to the lower pen, and the error
/// `v - pen`. The error is picked with the pen in the same tournament as
/// [`distance::closest`] (same comparisons, so the same pen), not loaded
/// afterwards: that takes a load off the loop's serial chain.
#[inline]
pub(super) fn nearest_srgb(v: [i32; 4], pal_t: &[[i32; 4]; 3]) -> (usize, [i32; 4]) {
    let e: [[i32; 4]; 4] =
        std::array::from_fn(|k| [v[0] - pal_t[0][k], v[1] - pal_t[1][k], v[2] - pal_t[2][k], 0]);
    let d: [i32; 4] = std::array::from_fn(|k| e[k][0] * e[k][0] + e[k][1] * e[k][1] + e[k][2] * e[k][2]);
    let (a, da, ea) = if d[1] < d[0] {
        (1, d[1], e[1])
    } else {
        (0, d[0], e[0])
    };
    let (b, db, eb) = if d[3] < d[2] {
        (3, d[3], e[3])
    } else {
        (2, d[2], e[2])
    };
    if db < da { (b, eb) } else { (a, ea) }
}

/// One share of an error: `err * w / 2^14`, rounded half up.
#[inline]
pub(super) fn share(err: i32, w: i32) -> i32 {
    (err * w + HALF_WEIGHT) >> WEIGHT_BITS
}

/// Rows of working image `diffuse` keeps: the kernels reach two rows down.
pub(super) const RING: usize = 3;

/// The error-diffusion loop: every kernel, serpentine, strength, any pen
/// chooser. The working image lives in a ring of three padded rows (row y
/// in slot y % 3; a slot is refilled from the source when its row is done),
/// so it stays in L1 and nothing is allocated per pixel row. The share for
/// the next pixel in scan order travels in a register (`carry`), the others
/// go to the ring; shares landing in the padding or below the image are
/// dropped.
pub(super) fn diffuse<const N: usize>(
    src: &image::RgbImage,
    serpentine: bool,
    next_w: i32,
    taps: [(usize, isize, i32); N],
    choose: impl Fn([i32; 4]) -> (usize, [i32; 4]),
) -> Texture {
    let max = 255 * ONE;
    // Four lanes (the fourth stays 0) so the channel arithmetic vectorises.
    let mut ring = [[0i32; 4]; RING * STRIDE];
    let raw = src.as_raw();
    let load = |ring: &mut [[i32; 4]], y: usize| {
        let slot = &mut ring[(y % RING) * STRIDE..][..STRIDE];
        for (q, p) in slot[PAD..PAD + TEXTURE_W]
            .iter_mut()
            .zip(raw[y * TEXTURE_W * 3..].chunks_exact(3))
        {
            *q = [p[0] as i32 * ONE, p[1] as i32 * ONE, p[2] as i32 * ONE, 0];
        }
    };
    for y in 0..RING.min(TEXTURE_H) {
        load(&mut ring, y);
    }
    let mut pens = vec![0u8; TEXTURE_W * TEXTURE_H];
    for y in 0..TEXTURE_H {
        let reverse = serpentine && y % 2 == 1;
        let base = (y % RING) * STRIDE + PAD;
        // Each tap's ring index for x = 0, this row and this direction.
        let offsets: [(usize, i32); N] = taps.map(|(dy, dx, w)| {
            let dx = if reverse { -dx } else { dx };
            ((((y + dy) % RING) * STRIDE + PAD).wrapping_add_signed(dx), w)
        });
        let mut carry = [0i32; 4];
        for i in 0..TEXTURE_W {
            let x = if reverse { TEXTURE_W - 1 - i } else { i };
            let b = ring[base + x];
            let mut v = [0; 4];
            for k in 0..3 {
                v[k] = (b[k] + carry[k]).clamp(0, max);
            }
            let (pen, err) = choose(v);
            pens[y * TEXTURE_W + x] = pen as u8;
            carry = [
                share(err[0], next_w),
                share(err[1], next_w),
                share(err[2], next_w),
                0,
            ];
            for &(o, w) in &offsets {
                let q = &mut ring[o.wrapping_add(x)];
                for k in 0..3 {
                    q[k] += share(err[k], w);
                }
            }
        }
        if y + RING < TEXTURE_H {
            load(&mut ring, y + RING);
        }
    }
    Texture::from_pens(pens)
}

/// A pen chooser that also gives the error diffused, the working value
/// minus the pen's colour.
pub(super) fn with_error(
    pens: &[Rgb; 4],
    choose: impl Fn([i32; 4]) -> usize,
) -> impl Fn([i32; 4]) -> (usize, [i32; 4]) {
    let pal: [[i32; 4]; 4] = pens.map(|p| [p[0] as i32 * ONE, p[1] as i32 * ONE, p[2] as i32 * ONE, 0]);
    move |v| {
        let pen = choose(v);
        let p = pal[pen];
        (pen, [v[0] - p[0], v[1] - p[1], v[2] - p[2], 0])
    }
}

/// Linear light of every working value 0..=255*64 (`srgb_to_linear` of
/// `v / 64`), built once.
pub(super) fn linear_table() -> &'static [f64] {
    static T: std::sync::OnceLock<Vec<f64>> = std::sync::OnceLock::new();
    T.get_or_init(|| {
        (0..=255 * ONE)
            .map(|v| crate::colour::srgb_to_linear(v as f64 / ONE as f64))
            .collect()
    })
}

/// Which of [`bands`]' pen choosers gives the pens `choose` gives.
#[derive(Debug, Clone, Copy)]
pub(super) enum Banded {
    /// [`nearest_srgb`].
    Srgb,
    /// The nearest in linear light through [`linear_table`].
    Linear,
    /// The nearest in OKLab through [`linear_table`].
    Oklab,
    /// [`Banded::Oklab`] and [`Banded::Linear`] eight rows at a time on
    /// any processor, for tests on those where sixteen would run.
    #[cfg(test)]
    OklabEight,
    #[cfg(test)]
    LinearEight,
}

/// The textbook algorithms: ordered and nearest pixel by pixel, error
/// diffusion through [`diffuse`] with the kernel's taps as a fixed-size
/// array (so the tap loop unrolls). With `bands` (a chooser that gives the
/// pens `choose` gives, in raster order) diffusion goes through [`bands`]
/// wherever the kernel fits it: the same bytes, faster.
pub(super) fn one_pass(
    src: &image::RgbImage,
    t: &OnePass,
    pens: &[Rgb; 4],
    bands: Option<Banded>,
    choose: impl Fn([i32; 4]) -> (usize, [i32; 4]),
) -> Texture {
    let kernel = match t.method.kernel() {
        Some(k) if !k.taps().is_empty() => k,
        _ => return pointwise(src, t, |v| choose(v).0),
    };
    let (next_w, taps) = fixed_taps(kernel, t.strength);
    // WebAssembly (the page's engine) has no SIMD lanes to band rows into:
    // the plain loop there, whose bytes the bands equal (`bands`' tests),
    // and none of the bands' code in the module.
    #[cfg(target_arch = "wasm32")]
    let bands: Option<Banded> = bands.and(None);
    macro_rules! with_taps {
        ($($n:literal)+) => {
            match taps.len() {
                $($n => {
                    let taps: [_; $n] = taps.try_into().expect("n taps");
                    match bands.and_then(|c| Some((bands::Bands::new(next_w, &taps)?, c))) {
                        Some((b, Banded::Srgb)) => b.dither(src, &bands::Pens::new(pens)),
                        Some((b, Banded::Linear)) => b.dither_linear(src, pens),
                        #[cfg(test)]
                        Some((b, Banded::LinearEight)) => {
                            b.dither(src, &bands::LinearPens::new(pens))
                        }
                        Some((b, Banded::Oklab)) => b.dither_oklab(src, pens),
                        #[cfg(test)]
                        Some((b, Banded::OklabEight)) => {
                            b.dither(src, &bands::OklabPens::new(pens))
                        }
                        None => diffuse::<$n>(src, t.serpentine, next_w, taps, choose),
                    }
                })+
                n => unreachable!("a kernel of {n} taps"),
            }
        };
    }
    with_taps!(0 1 2 3 4 5 6 7 8 9 10 11)
}

/// A kernel's weights as 14-bit fractions times the strength: the next
/// pixel's (it travels in a register) and the other taps as
/// `(rows down, columns right, weight)`.
pub(super) fn fixed_taps(kernel: &Kernel, strength: Strength) -> (i32, Vec<(usize, isize, i32)>) {
    let weight = |w: u8| {
        ((w as f64 / kernel.divisor as f64 * strength.get()) * (1 << WEIGHT_BITS) as f64).round() as i32
    };
    let mut next_w = 0;
    let mut taps = Vec::new();
    for tap in kernel.taps() {
        if tap.dy == 0 && tap.dx == 1 {
            next_w = weight(tap.weight);
        } else {
            taps.push((tap.dy, tap.dx, weight(tap.weight)));
        }
    }
    (next_w, taps)
}
