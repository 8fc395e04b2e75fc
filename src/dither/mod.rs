//! `crazy-tools dither`: 80x160 pictures to four-pen multicolor textures.
//!
//! Replaces the seed's `dither_test.m` (CRAZY write-up, appendix A.2). Two
//! [`Mode`]s, each with its own loop:
//!
//! * **[`Mode::Textbook`]** (`diffuse`, and `bands` for speed) — every textbook algorithm. The working image is fixed point
//!   (1/64 of an 8-bit level, in `i32`: integer adds keep the serial chain of
//!   error diffusion short); before a pixel is quantized its value is clamped
//!   to 0..255, and the error diffused is that clamped value minus the chosen
//!   pen's colour, so error cannot build up without bound in flat areas.
//!   Weights are 14-bit fractions, shares rounded half up. Shares that would
//!   land outside the image are dropped (the seed does the same). `diffuse`
//!   is the plain loop, a pixel at a time; `bands` computes the same
//!   integers eight rows at a time in SIMD lanes (raster order, every
//!   distance: `linear` in fixed point, `oklab` in fixed point and f32,
//!   with stated error bounds, and f64 wherever a choice is within them;
//!   `oklab` and `linear` sixteen rows at a time where AVX2 and FMA are
//!   found, `bands::avx2`), and nearest and ordered dithering eight pixels
//!   at a time: the same bytes, 1.9 to 13 times faster.
//! * **[`Mode::Seed`]** (`diffuse_seed`, `--compat seed`) — `dither_test.m` bit for bit: the working image is
//!   8-bit, every diffused share is `round(old + c*err)` saturated to 0..255
//!   (Octave's `uint8 + double`), the kernels exactly as printed (see
//!   [`kernel`]), plain left-to-right raster order, ties to the lowest pen.
//!
//! Ordered dithering (`bayer2/4/8`) adds a threshold from a Bayer matrix to
//! each pixel before choosing the nearest pen, with an amplitude of one step
//! of a four-level ramp (255/3) times `--strength`; it diffuses nothing.

mod bands;
pub mod dbs;
pub mod distance;
pub mod kernel;
pub mod options;
pub mod source;

use crate::c64::bitmap::Texture;
use crate::c64::palette::Rgb;
use crate::c64::{TEXTURE_H, TEXTURE_W};
use crate::error::{Error, Result};
pub use distance::Distance;
use kernel::Kernel;

crate::named::named_enum! {
    /// A dithering algorithm.
    #[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
    pub enum Method {
        #[default]
        FloydSteinberg => "floyd-steinberg", "Floyd–Steinberg error diffusion (the default)";
        SierraLite => "sierra-lite", "Sierra lite: three taps, cheap and soft";
        Stucki => "stucki", "Stucki: twelve taps over three rows";
        Atkinson => "atkinson", "Atkinson: diffuses 3/4 of the error, crisp";
        JarvisJudiceNinke => "jarvis-judice-ninke", "Jarvis, Judice and Ninke: twelve taps, smooth";
        Burkes => "burkes", "Burkes: two rows of Stucki";
        Sierra => "sierra", "Sierra (three rows)";
        TwoRowSierra => "two-row-sierra", "Two-row Sierra";
        Bayer2 => "bayer2", "Ordered dither, 2x2 Bayer matrix";
        Bayer4 => "bayer4", "Ordered dither, 4x4 Bayer matrix";
        Bayer8 => "bayer8", "Ordered dither, 8x8 Bayer matrix";
        Nearest => "nearest", "The nearest pen, no dithering (shimmers least when scaled)";
    }
}

impl Method {
    /// The error-diffusion kernel, or `None` for ordered dithering.
    pub fn kernel(self) -> Option<&'static Kernel> {
        use kernel::*;
        Some(match self {
            Method::FloydSteinberg => &FLOYD_STEINBERG,
            Method::SierraLite => &SIERRA_LITE,
            Method::Stucki => &STUCKI,
            Method::Atkinson => &ATKINSON,
            Method::JarvisJudiceNinke => &JARVIS_JUDICE_NINKE,
            Method::Burkes => &BURKES,
            Method::Sierra => &SIERRA,
            Method::TwoRowSierra => &TWO_ROW_SIERRA,
            Method::Nearest => &NONE,
            Method::Bayer2 | Method::Bayer4 | Method::Bayer8 => return None,
        })
    }

    fn bayer_order(self) -> Option<usize> {
        match self {
            Method::Bayer2 => Some(1),
            Method::Bayer4 => Some(2),
            Method::Bayer8 => Some(3),
            _ => None,
        }
    }
}

/// What `-a` names: a one-pass [`Method`], or the search ([`dbs`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Algorithm {
    /// A one-pass algorithm.
    OnePass(Method),
    /// Direct binary search.
    Dbs,
}

impl Default for Algorithm {
    fn default() -> Self {
        Algorithm::OnePass(Method::default())
    }
}

impl Algorithm {
    /// Every algorithm: the one-pass ones, then `dbs`.
    pub const ALL: [Algorithm; Method::ALL.len() + 1] = {
        let mut all = [Algorithm::Dbs; Method::ALL.len() + 1];
        let mut i = 0;
        while i < Method::ALL.len() {
            all[i] = Algorithm::OnePass(Method::ALL[i]);
            i += 1;
        }
        all
    };
}

impl crate::named::Named for Algorithm {
    fn all() -> &'static [Self] {
        &Self::ALL
    }
    fn name(self) -> &'static str {
        match self {
            Algorithm::OnePass(m) => m.name(),
            Algorithm::Dbs => "dbs",
        }
    }
    fn about(self) -> &'static str {
        match self {
            Algorithm::OnePass(m) => crate::named::Named::about(m),
            Algorithm::Dbs => "Direct binary search: the lowest error the eye sees (about 20 ms a texture)",
        }
    }
}

impl std::str::FromStr for Algorithm {
    type Err = crate::named::UnknownName;
    fn from_str(s: &str) -> std::result::Result<Self, Self::Err> {
        crate::named::parse(s)
    }
}

impl std::fmt::Display for Algorithm {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(crate::named::Named::name(*self))
    }
}

crate::named::named_enum! {
    /// The four algorithms of `dither_test.m` (its `dtype` 1..4), replayed
    /// bit for bit.
    #[derive(Debug, Clone, Copy, PartialEq, Eq)]
    pub enum SeedMethod {
        FloydSteinberg => "floyd-steinberg", "dtype 1: its Floyd–Steinberg table, as printed";
        SierraLite => "sierra-lite", "dtype 2: its Sierra lite table, as printed";
        Stucki => "stucki", "dtype 3: Stucki";
        Nearest => "nearest", "dtype 4: the nearest colour";
    }
}

impl SeedMethod {
    /// The seed's version of `m`, if the seed has one.
    pub fn of(m: Method) -> Option<SeedMethod> {
        SeedMethod::ALL.into_iter().find(|s| s.method() == m)
    }

    /// The textbook algorithm this one is the seed's version of.
    pub fn method(self) -> Method {
        match self {
            SeedMethod::FloydSteinberg => Method::FloydSteinberg,
            SeedMethod::SierraLite => Method::SierraLite,
            SeedMethod::Stucki => Method::Stucki,
            SeedMethod::Nearest => Method::Nearest,
        }
    }

    /// The kernel exactly as `dither_test.m` prints it.
    pub fn kernel(self) -> &'static Kernel {
        use kernel::*;
        match self {
            SeedMethod::FloydSteinberg => &SEED_FLOYD_STEINBERG,
            SeedMethod::SierraLite => &SEED_SIERRA_LITE,
            SeedMethod::Stucki => &STUCKI,
            SeedMethod::Nearest => &NONE,
        }
    }
}

/// The fraction of the error diffused (the threshold amplitude for Bayer),
/// in 0..=1.
#[derive(Debug, Clone, Copy, PartialEq, PartialOrd)]
pub struct Strength(f64);

impl Strength {
    /// All of the error: the textbook algorithms as published.
    pub const FULL: Strength = Strength(1.0);

    /// `f` if it is in 0..=1.
    pub fn new(f: f64) -> Option<Strength> {
        (0.0..=1.0).contains(&f).then_some(Strength(f))
    }

    /// The fraction.
    pub fn get(self) -> f64 {
        self.0
    }
}

impl Default for Strength {
    fn default() -> Self {
        Strength::FULL
    }
}

/// The options of the textbook algorithms.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Textbook {
    /// The algorithm.
    pub method: Method,
    /// How the nearest pen is chosen.
    pub distance: Distance,
    /// Scan odd rows right to left (kernels mirrored).
    pub serpentine: bool,
    /// Fraction of the error diffused.
    pub strength: Strength,
}

/// How a texture is dithered: the textbook algorithms with their options,
/// or `dither_test.m` replayed bit for bit (which has no options).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Mode {
    /// The textbook algorithms.
    Textbook(Textbook),
    /// `dither_test.m` bit for bit (`--compat seed`).
    Seed(SeedMethod),
    /// The optimising search, `-a dbs` ([`dbs`]).
    Search(dbs::Search),
}

impl Default for Mode {
    fn default() -> Self {
        Mode::Textbook(Textbook::default())
    }
}

impl Mode {
    /// The textbook algorithm `m` with its default options.
    pub fn method(m: Method) -> Mode {
        Mode::Textbook(Textbook {
            method: m,
            ..Textbook::default()
        })
    }

    /// The algorithm's name.
    pub fn name(&self) -> &'static str {
        match self {
            Mode::Textbook(t) => t.method.name(),
            Mode::Seed(m) => m.name(),
            Mode::Search(_) => "dbs",
        }
    }
}

/// Everything that decides the pens of a texture.
#[derive(Debug, Clone, PartialEq)]
pub struct Settings {
    /// The algorithm and its options.
    pub mode: Mode,
    /// RGB of pens 0..3 (bit pairs 00, 01, 10, 11).
    pub pens: [Rgb; 4],
}

impl Default for Settings {
    fn default() -> Self {
        Settings {
            mode: Mode::default(),
            pens: crate::c64::palette::CRAZY_COLOURS
                .map(|c| crate::c64::palette::C64Palette::Colodore.rgb(c)),
        }
    }
}

impl Settings {
    /// The textbook algorithm `m`, default options, Crazy's colours.
    pub fn method(m: Method) -> Settings {
        Settings {
            mode: Mode::method(m),
            ..Settings::default()
        }
    }
}

/// Refuses four pens of which two are the same colour: the texture could
/// not tell them apart.
pub fn check_pens(pens: &[Rgb; 4]) -> Result<()> {
    for i in 0..4 {
        for j in i + 1..4 {
            if pens[i] == pens[j] {
                return Err(Error::SamePens {
                    first: i + 1,
                    second: j + 1,
                    rgb: pens[i],
                });
            }
        }
    }
    Ok(())
}

/// `dither_test.m`'s `uint8` image: each share is rounded (half away from
/// zero, as Octave converts) and saturated at once.
struct SeedStore(Vec<[u8; 3]>);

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
fn round_half_away(x: f64) -> i32 {
    let t = x as i32; // truncates toward zero; |x| < 2^31 here
    let frac = x - t as f64;
    // Branch-free: which way a share rounds is noise, so branches mispredict.
    t + i32::from(frac >= 0.5) - i32::from(frac <= -0.5)
}

/// Padding around the working image so that every tap lands in the buffer:
/// two columns each side, two rows below. Shares landing there are dropped.
const PAD: usize = 2;
const STRIDE: usize = TEXTURE_W + 2 * PAD;

/// Dithers an 80x160 sRGB image into a texture.
///
/// # Panics
/// If `src` is not 80x160 (the caller resizes first, see [`source`]).
pub fn dither(src: &image::RgbImage, s: &Settings) -> Texture {
    assert_eq!(src.dimensions(), (TEXTURE_W as u32, TEXTURE_H as u32));
    let len = STRIDE * (TEXTURE_H + PAD);
    let at = |x: usize, y: usize| y * STRIDE + x + PAD;
    let pixels = || {
        src.enumerate_pixels()
            .map(|(x, y, p)| (at(x as usize, y as usize), p.0))
    };
    let t = match s.mode {
        Mode::Seed(m) => {
            let mut buf = vec![[0u8; 3]; len];
            for (i, p) in pixels() {
                buf[i] = p;
            }
            return diffuse_seed(SeedStore(buf), m, &s.pens);
        }
        Mode::Search(search) => return dbs::search(src, &s.pens, &search).0,
        Mode::Textbook(t) => t,
    };
    match t.distance {
        Distance::Srgb => {
            // The palette transposed: one array per channel, one lane per pen,
            // so the four distances are computed side by side.
            let pal_t: [[i32; 4]; 3] =
                std::array::from_fn(|c| std::array::from_fn(|k| s.pens[k][c] as i32 * ONE));
            if t.method.kernel().is_none_or(|k| k.taps().is_empty()) {
                return pointwise_srgb(src, &t, &s.pens);
            }
            // Raster order goes eight rows at a time ([`bands`]).
            let bands = (!t.serpentine).then_some(Banded::Srgb);
            textbook(src, &t, &s.pens, bands, move |v| nearest_srgb(v, &pal_t))
        }
        d @ (Distance::Linear | Distance::Oklab) if t.method.bayer_order().is_none() => {
            // Diffusion keeps the working value in 0..=255*64: one table of
            // linear light for every value, the same numbers `to_space`
            // computes (a quarter of the time of three powf a pixel); OKLab
            // then adds its matrices and cube roots.
            let table = linear_table();
            let in_space = s.pens.map(|p| d.to_space(p.map(f64::from)));
            textbook(
                src,
                &t,
                &s.pens,
                (!t.serpentine).then_some(if d == Distance::Linear {
                    Banded::Linear
                } else {
                    Banded::Oklab
                }),
                with_error(&s.pens, move |v| {
                    let linear = [v[0], v[1], v[2]].map(|c| table[c as usize]);
                    if d == Distance::Oklab {
                        // The same pen as `nearest(linear_to_oklab(..))`,
                        // with the cube roots certified close instead of
                        // correctly rounded (a third of the time).
                        distance::nearest_oklab(linear, &in_space)
                    } else {
                        distance::nearest(linear, &in_space)
                    }
                }),
            )
        }
        d => {
            let in_space = s.pens.map(|p| d.to_space(p.map(f64::from)));
            textbook(
                src,
                &t,
                &s.pens,
                None,
                with_error(&s.pens, move |v| {
                    distance::nearest(
                        d.to_space([v[0], v[1], v[2]].map(|c| c as f64 / ONE as f64)),
                        &in_space,
                    )
                }),
            )
        }
    }
}

/// A pen chooser that also gives the error diffused, the working value
/// minus the pen's colour.
fn with_error(pens: &[Rgb; 4], choose: impl Fn([i32; 4]) -> usize) -> impl Fn([i32; 4]) -> (usize, [i32; 4]) {
    let pal: [[i32; 4]; 4] = pens.map(|p| [p[0] as i32 * ONE, p[1] as i32 * ONE, p[2] as i32 * ONE, 0]);
    move |v| {
        let pen = choose(v);
        let p = pal[pen];
        (pen, [v[0] - p[0], v[1] - p[1], v[2] - p[2], 0])
    }
}

/// Linear light of every working value 0..=255*64 (`srgb_to_linear` of
/// `v / 64`), built once.
fn linear_table() -> &'static [f64] {
    static T: std::sync::OnceLock<Vec<f64>> = std::sync::OnceLock::new();
    T.get_or_init(|| {
        (0..=255 * ONE)
            .map(|v| crate::colour::srgb_to_linear(v as f64 / ONE as f64))
            .collect()
    })
}

/// Which of [`bands`]' pen choosers gives the pens `choose` gives.
#[derive(Debug, Clone, Copy)]
enum Banded {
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
fn textbook(
    src: &image::RgbImage,
    t: &Textbook,
    pens: &[Rgb; 4],
    bands: Option<Banded>,
    choose: impl Fn([i32; 4]) -> (usize, [i32; 4]),
) -> Texture {
    let kernel = match t.method.kernel() {
        Some(k) if !k.taps().is_empty() => k,
        _ => return pointwise(src, t, |v| choose(v).0),
    };
    let (next_w, taps) = fixed_taps(kernel, t.strength);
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
fn fixed_taps(kernel: &Kernel, strength: Strength) -> (i32, Vec<(usize, isize, i32)>) {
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

/// [`pointwise`] with the seed's squared sRGB distance, eight pixels side
/// by side: the same pens and the same ties as [`nearest_srgb`].
fn pointwise_srgb(src: &image::RgbImage, t: &Textbook, pens: &[Rgb; 4]) -> Texture {
    // Eight pixels at a time ([`bands::nearest`]), with each row's
    // thresholds repeated to eight columns (the sides divide eight).
    let offsets: Vec<[i16; 8]> = match bayer_thresholds(t) {
        None => vec![[0; 8]],
        Some((n, thresholds)) => (0..n)
            .map(|y| std::array::from_fn(|x| thresholds[y * n + x % n] as i16))
            .collect(),
    };
    bands::nearest(src, pens, &offsets)
}

/// Ordered dithering's thresholds: the side n of the Bayer matrix and each
/// cell's offset in working units (one step of a four-level ramp times the
/// strength); `None` for the other methods.
fn bayer_thresholds(t: &Textbook) -> Option<(usize, Vec<i32>)> {
    let strength = t.strength.get();
    t.method.bayer_order().map(|o| {
        let (n, m) = bayer_matrix(o);
        let amplitude = 255.0 / 3.0 * strength * ONE as f64;
        let t: Vec<i32> = m
            .iter()
            .map(|&v| (amplitude * ((v as f64 + 0.5) / (n * n) as f64 - 0.5)).round() as i32)
            .collect();
        (n, t)
    })
}

/// Nearest and ordered dithering: no error travels, so every pixel is
/// chosen on its own (no serial chain). The working value and threshold are
/// those `diffuse` would use with no kernel.
fn pointwise(src: &image::RgbImage, t: &Textbook, choose: impl Fn([i32; 4]) -> usize) -> Texture {
    let bayer = bayer_thresholds(t);
    let out: Vec<u8> = src
        .pixels()
        .enumerate()
        .map(|(i, p)| {
            let (x, y) = (i % TEXTURE_W, i / TEXTURE_W);
            let mut v = [p[0] as i32 * ONE, p[1] as i32 * ONE, p[2] as i32 * ONE, 0];
            if let Some((n, t)) = &bayer {
                // n is a power of two: masks, not divisions.
                let dv = t[(y & (n - 1)) * n + (x & (n - 1))];
                v = [v[0] + dv, v[1] + dv, v[2] + dv, 0];
            }
            choose(v) as u8
        })
        .collect();
    Texture::from_pens(out)
}

/// The textbook working image is fixed point: 1/64 of an 8-bit level.
/// Integer arithmetic keeps the loop's serial chain (each pixel waits for its
/// left neighbour's error) short: 1-cycle adds instead of 4-cycle float ones.
const FRAC_BITS: u32 = 6;
const ONE: i32 = 1 << FRAC_BITS;
/// Kernel weights are fractions with 14 bits: `w/div * strength * 2^14`.
const WEIGHT_BITS: u32 = 14;
const HALF_WEIGHT: i32 = 1 << (WEIGHT_BITS - 1);

/// Nearest pen by squared sRGB distance in the fixed-point units (exact in
/// i32: at most 3 * (255*64)^2 < 2^30), ties to the lower pen, and the error
/// `v - pen`. The error is picked with the pen in the same tournament as
/// [`distance::closest`] (same comparisons, so the same pen), not loaded
/// afterwards: that takes a load off the loop's serial chain.
#[inline]
fn nearest_srgb(v: [i32; 4], pal_t: &[[i32; 4]; 3]) -> (usize, [i32; 4]) {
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
fn share(err: i32, w: i32) -> i32 {
    (err * w + HALF_WEIGHT) >> WEIGHT_BITS
}

/// Rows of working image `diffuse` keeps: the kernels reach two rows down.
const RING: usize = 3;

/// The error-diffusion loop: every kernel, serpentine, strength, any pen
/// chooser. The working image lives in a ring of three padded rows (row y
/// in slot y % 3; a slot is refilled from the source when its row is done),
/// so it stays in L1 and nothing is allocated per pixel row. The share for
/// the next pixel in scan order travels in a register (`carry`), the others
/// go to the ring; shares landing in the padding or below the image are
/// dropped.
fn diffuse<const N: usize>(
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

/// The `--compat seed` loop: `dither_test.m`'s, over its `uint8` image —
/// raster order, squared sRGB distance, the script's kernels and f64 factors.
fn diffuse_seed(mut store: SeedStore, method: SeedMethod, pens: &[Rgb; 4]) -> Texture {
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

/// The Bayer index matrix of side `2^order`, row-major, values 0..side².
pub fn bayer_matrix(order: usize) -> (usize, Vec<u32>) {
    let mut m = vec![0u32];
    let mut n = 1;
    for _ in 0..order {
        let mut next = vec![0u32; 4 * n * n];
        for y in 0..n {
            for x in 0..n {
                let v = 4 * m[y * n + x];
                next[y * 2 * n + x] = v;
                next[y * 2 * n + x + n] = v + 2;
                next[(y + n) * 2 * n + x] = v + 3;
                next[(y + n) * 2 * n + x + n] = v + 1;
            }
        }
        m = next;
        n *= 2;
    }
    (n, m)
}

#[cfg(test)]
mod tests {
    use super::*;
    use image::RgbImage;

    fn settings(method: Method) -> Settings {
        Settings::method(method)
    }

    #[test]
    fn round_half_away_matches_f64_round() {
        for i in -4000..4000 {
            let x = i as f64 / 8.0 + (i % 7) as f64 * 1e-3;
            assert_eq!(round_half_away(x), x.round() as i32, "{x}");
        }
        for x in [0.5, -0.5, 1.5, -2.5, 0.49999999999999994, 254.5, 21.0 / 42.0] {
            assert_eq!(round_half_away(x), x.round() as i32, "{x}");
        }
    }

    #[test]
    fn bayer_matrices_are_permutations() {
        assert_eq!(bayer_matrix(1), (2, vec![0, 2, 3, 1]));
        for order in 1..=3 {
            let (n, mut m) = bayer_matrix(order);
            m.sort();
            assert_eq!(m, (0..(n * n) as u32).collect::<Vec<_>>());
        }
    }

    #[test]
    fn an_image_made_of_the_pens_is_reproduced_by_every_method_without_error() {
        let s = Settings::default();
        let img = RgbImage::from_fn(80, 160, |x, y| image::Rgb(s.pens[((x / 3 + y / 5) % 4) as usize]));
        for m in [
            Method::Nearest,
            Method::FloydSteinberg,
            Method::Stucki,
            Method::Atkinson,
        ] {
            let t = dither(&img, &settings(m));
            for y in 0..160 {
                for x in 0..80 {
                    assert_eq!(t.pen(x, y) as u32, (x as u32 / 3 + y as u32 / 5) % 4, "{m:?}");
                }
            }
        }
    }

    #[test]
    fn flat_halfway_colour_dithers_half_and_half() {
        let mut s = settings(Method::FloydSteinberg);
        s.pens = [[0, 0, 0], [255, 255, 255], [255, 0, 0], [0, 0, 255]];
        let img = RgbImage::from_pixel(80, 160, image::Rgb([128, 128, 128]));
        let t = dither(&img, &s);
        let white = t.pens().iter().filter(|&&p| p == 1).count();
        let black = t.pens().iter().filter(|&&p| p == 0).count();
        assert_eq!(white + black, 12800);
        assert!((white as i64 - 6400).abs() < 200, "{white} white of 12800");
    }

    /// The tables and the pixel-by-pixel loop are only faster ways to the
    /// same bytes: every algorithm and distance, on demo pictures, against
    /// the plain `to_space` per pixel through the general loop.
    #[test]
    fn nearest_eight_at_a_time_breaks_ties_to_the_lower_pen() {
        // Pens a colour can be equally near to: every colour of a small
        // cube, each against the squared distances directly.
        let pens: [Rgb; 4] = [[0, 0, 0], [2, 2, 2], [0, 4, 0], [4, 0, 0]];
        let colours: Vec<[u8; 3]> = (0..TEXTURE_W * TEXTURE_H)
            .map(|i| {
                let i = i % (23 * 23 * 23);
                [(i % 23) as u8, (i / 23 % 23) as u8, (i / 529) as u8]
            })
            .collect();
        let img = image::RgbImage::from_fn(TEXTURE_W as u32, TEXTURE_H as u32, |x, y| {
            image::Rgb(colours[y as usize * TEXTURE_W + x as usize])
        });
        let t = dither(
            &img,
            &Settings {
                pens,
                ..Settings::method(Method::Nearest)
            },
        );
        for (i, c) in colours.iter().enumerate() {
            let d: [i32; 4] =
                std::array::from_fn(|k| (0..3).map(|ch| (c[ch] as i32 - pens[k][ch] as i32).pow(2)).sum());
            assert_eq!(t.pens()[i] as usize, distance::closest(d), "{c:?}");
        }
    }

    /// `t` by the plain loops, a pixel at a time: the full squared distance
    /// in integers for `srgb`, `to_space` of the working value for the
    /// others. The reference the fast paths are held to.
    fn plain(img: &RgbImage, t: &Textbook, pens: &[Rgb; 4]) -> Texture {
        let pal_t: [[i32; 4]; 3] = std::array::from_fn(|c| std::array::from_fn(|k| pens[k][c] as i32 * ONE));
        let in_space = pens.map(|p| t.distance.to_space(p.map(f64::from)));
        let d = t.distance;
        textbook(
            img,
            t,
            pens,
            None,
            with_error(pens, |v| match d {
                Distance::Srgb => distance::closest(std::array::from_fn(|k| {
                    (0..3).map(|c| (v[c] - pal_t[c][k]).pow(2)).sum::<i32>()
                })),
                d => distance::nearest(
                    d.to_space([v[0], v[1], v[2]].map(|c| c as f64 / ONE as f64)),
                    &in_space,
                ),
            }),
        )
    }

    /// Noise and hard edges between black and white, which drive the
    /// working values to both ends of the bands' 16-bit range, and three
    /// pen sets: the default, the extremes, and four greys 10 apart (near
    /// ties, which the bands decide again in f64).
    fn extremes() -> (RgbImage, RgbImage, [[Rgb; 4]; 3]) {
        let mut seed = 0x2545_f491_u32;
        let mut noise = move || {
            seed ^= seed << 13;
            seed ^= seed >> 17;
            seed ^= seed << 5;
            seed
        };
        let noisy = RgbImage::from_fn(80, 160, |_, _| {
            let n = noise();
            image::Rgb([n as u8, (n >> 8) as u8, (n >> 16) as u8])
        });
        let edges = RgbImage::from_fn(80, 160, |x, y| image::Rgb([255 * ((x / 3 + y / 2) % 2) as u8; 3]));
        let pens = [
            Settings::default().pens,
            [[0, 0, 0], [255, 255, 255], [255, 0, 0], [0, 0, 255]],
            [[10, 10, 10], [20, 20, 20], [30, 30, 30], [40, 40, 40]],
        ];
        (noisy, edges, pens)
    }

    #[test]
    fn eight_rows_at_a_time_give_the_plain_loops_bytes_on_any_processor() {
        // `dither` takes `oklab` and `linear` sixteen rows at a time where
        // AVX2 and FMA are found; the eight-row SSE2 paths are held to the
        // plain loop here.
        let (noisy, edges, pens) = extremes();
        let smiley = crate::dither::source::read_picture(
            &std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("assets/smiley.png"),
            source::Fit::Stretch,
            source::Alpha::Over([0; 3]),
        )
        .unwrap();
        let methods = [
            Method::FloydSteinberg,
            Method::SierraLite,
            Method::Stucki,
            Method::Atkinson,
        ];
        for (distance, banded) in [
            (Distance::Oklab, Banded::OklabEight),
            (Distance::Linear, Banded::LinearEight),
        ] {
            for method in methods {
                let t = Textbook {
                    method,
                    distance,
                    ..Textbook::default()
                };
                for img in [&noisy, &edges, &smiley] {
                    for pens in &pens {
                        let eight = textbook(img, &t, pens, Some(banded), |_| unreachable!("bands"));
                        assert!(plain(img, &t, pens) == eight, "{method} {distance} {pens:?}");
                    }
                }
            }
        }
    }

    #[test]
    fn eight_at_a_time_gives_the_plain_loops_bytes_on_extreme_pictures_and_pens() {
        let (noisy, edges, pens) = extremes();
        let white = RgbImage::from_pixel(80, 160, image::Rgb([255; 3]));
        // Linear light and OKLab too: close pens make near ties, which the
        // bands decide again in f64.
        let configs = Method::ALL.map(|m| (m, Distance::Srgb)).into_iter().chain([
            (Method::FloydSteinberg, Distance::Linear),
            (Method::Stucki, Distance::Linear),
            (Method::Atkinson, Distance::Linear),
            (Method::FloydSteinberg, Distance::Oklab),
            (Method::Stucki, Distance::Oklab),
        ]);
        for (method, distance) in configs {
            for img in [&noisy, &edges, &white] {
                for pens in &pens {
                    let t = Textbook {
                        method,
                        distance,
                        ..Textbook::default()
                    };
                    let fast = dither(
                        img,
                        &Settings {
                            mode: Mode::Textbook(t),
                            pens: *pens,
                        },
                    );
                    assert!(plain(img, &t, pens) == fast, "{method} {distance} {pens:?}");
                }
            }
        }
    }

    #[test]
    fn the_fast_paths_give_the_same_bytes_as_the_plain_ones() {
        let s = Settings::default();
        for name in ["wood.png", "smiley.png", "gradient.png"] {
            let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
                .join("assets")
                .join(name);
            let img =
                crate::dither::source::read_picture(&path, source::Fit::Stretch, source::Alpha::Over([0; 3]))
                    .unwrap();
            for method in Method::ALL {
                for distance in Distance::ALL {
                    for (serpentine, strength) in [(false, 1.0), (false, 0.75), (true, 1.0), (true, 0.3)] {
                        let t = Textbook {
                            method,
                            distance,
                            serpentine,
                            strength: Strength::new(strength).unwrap(),
                        };
                        let fast = dither(
                            &img,
                            &Settings {
                                mode: Mode::Textbook(t),
                                ..s.clone()
                            },
                        );
                        let plain = plain(&img, &t, &s.pens);
                        assert!(
                            fast == plain,
                            "{name} {method} {distance} serpentine {serpentine} strength {strength}"
                        );
                    }
                }
            }
        }
    }

    #[test]
    fn strength_zero_is_nearest() {
        let img = RgbImage::from_fn(80, 160, |x, y| image::Rgb([(x * 3) as u8, (y) as u8, 90]));
        let s = Settings {
            mode: Mode::Textbook(Textbook {
                method: Method::Stucki,
                strength: Strength::new(0.0).unwrap(),
                ..Textbook::default()
            }),
            ..Settings::default()
        };
        assert_eq!(dither(&img, &s), dither(&img, &settings(Method::Nearest)));
    }

    #[test]
    fn pens_must_differ_and_strength_is_0_to_1() {
        let mut pens = Settings::default().pens;
        assert!(check_pens(&pens).is_ok());
        pens[2] = pens[0];
        let e = check_pens(&pens).unwrap_err().to_string();
        assert!(e.contains("colours 1 and 3 are the same"), "{e}");
        assert!(Strength::new(1.5).is_none() && Strength::new(-0.1).is_none());
        assert_eq!(Strength::new(0.25).map(Strength::get), Some(0.25));
    }

    #[test]
    fn the_seed_has_four_of_the_methods() {
        // dither_test.m's dtype 1..4.
        let seeded: Vec<Method> = Method::ALL
            .into_iter()
            .filter(|&m| SeedMethod::of(m).is_some())
            .collect();
        use Method::*;
        assert_eq!(seeded, [FloydSteinberg, SierraLite, Stucki, Nearest]);
        for m in seeded {
            let sm = SeedMethod::of(m).unwrap();
            assert_eq!((sm.method(), sm.name()), (m, m.name()));
        }
    }
}
