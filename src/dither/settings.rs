//! What decides a texture's pens, one name for each thing that differs:
//!
//! * [`Method`] — which one-pass algorithm: a kernel, ordered or nearest;
//! * [`Algorithm`] — what `-a` names: a one-pass [`Method`], or `dbs`;
//! * [`OnePass`] — a one-pass method with its options (distance,
//!   serpentine, strength);
//! * [`SeedMethod`] — the four methods `dither_test.m` has, replayed bit for
//!   bit (`--compat seed`), each the seed's version of a [`Method`];
//! * [`Mode`] — which loop runs: [`Mode::OnePass`], [`Mode::Seed`] or
//!   [`Mode::Dbs`], each with what it takes;
//! * [`Settings`] — a mode and the four pens.

use super::*;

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

    pub(super) fn bayer_order(self) -> Option<usize> {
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
    /// The eye `-a dbs` minimises its error through (`--eye`).
    #[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
    pub enum Eye {
        #[default]
        Lobes => "lobes", "S-CIELAB's narrowest Gaussian lobe per channel, sampled on the texel grid";
        Csf => "csf", "contrast sensitivity with a measured tail (Näsänen; Kolpatzik and Bouman), sampled on the screen's pixels";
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
pub struct OnePass {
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
    OnePass(OnePass),
    /// `dither_test.m` bit for bit (`--compat seed`).
    Seed(SeedMethod),
    /// The optimising search, `-a dbs` ([`dbs`]), with its options.
    Dbs(dbs::Search),
}

impl Default for Mode {
    fn default() -> Self {
        Mode::OnePass(OnePass::default())
    }
}

impl Mode {
    /// The textbook algorithm `m` with its default options.
    pub fn method(m: Method) -> Mode {
        Mode::OnePass(OnePass {
            method: m,
            ..OnePass::default()
        })
    }

    /// The algorithm this mode runs (the seed's replay of a method is
    /// that method).
    pub fn algorithm(&self) -> Algorithm {
        match self {
            Mode::OnePass(t) => Algorithm::OnePass(t.method),
            Mode::Seed(m) => Algorithm::OnePass(m.method()),
            Mode::Dbs(_) => Algorithm::Dbs,
        }
    }

    /// The algorithm's name, as `-a` spells it.
    pub fn name(&self) -> &'static str {
        crate::named::Named::name(self.algorithm())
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
