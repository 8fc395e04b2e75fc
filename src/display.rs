//! The display between the C64 and the eye (`--display pal|rgb`): `rgb`
//! shows the VIC-II's colours as they are; `pal` passes them through a PAL
//! decoder, which blurs colour and leaves brightness nearly alone.
//!
//! The PAL model (`as-seen.md` in the project's notes), on gamma-encoded
//! Y'UV (BT.601's YCbCr, whose Cb and Cr are U and V scaled):
//! - **Chroma across**: U and V are low-passed to [`CHROMA_MHZ`] (the
//!   -3 dB point of a Gaussian) against the VIC-II's PAL dot clock
//!   [`DOT_CLOCK_MHZ`]: σ 0.80 dots. A multicolor texel is two dots; each
//!   texel's chroma is the mean of its two dots' (weights 0.137, 0.725,
//!   0.137 over the texel and its neighbours, [`Display::chroma_across`]).
//! - **Chroma down**: the decoder's delay line averages each line's chroma
//!   with the line before's (it cancels phase errors; C64 artists use it
//!   as "PAL colour mixing"). A texture row is one line here, as in the
//!   still picture the judges see.
//! - **Luma** is left as it is: its 5 MHz bandwidth is σ 0.21 dots, a tenth
//!   of a texel.
//!
//! What it leaves out: the PAL encoder and the modulator (a C64's chroma
//! leaves nearly unfiltered; the decoder's filter is the narrow one), dot
//! crawl and hanover bars (phase errors the delay line cancels), the CRT's
//! spot.

use crate::colour::{YCBCR, apply};
use crate::metrics::{Grid, blur_pass, gaussian};
use std::fmt;
use std::str::FromStr;

/// The PAL VIC-II's (6569) dot clock: the 17.734475 MHz crystal × 4/9
/// (Commodore's C64 schematics; VICE's `C64_PAL_CYCLES_PER_SEC` × 8).
pub const DOT_CLOCK_MHZ: f64 = 7.881_984;

/// PAL B/G's chroma bandwidth, U and V each (ITU-R BT.470-6, table 2:
/// 1.3 MHz at under 3 dB attenuation).
pub const CHROMA_MHZ: f64 = 1.3;

/// A Gaussian with σ `SIGMA_AT_3DB / f` (seconds, f in Hz) passes half the
/// power at f: `exp(-2π²σ²f²) = 1/√2`, so `σ f = √(ln 2 / 4π²)`.
const SIGMA_AT_3DB: f64 = 0.132_505;

/// The screen the textures are seen on.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Display {
    /// The VIC-II's colours as they are (an RGB monitor or an emulator
    /// window without a PAL filter).
    #[default]
    Rgb,
    /// Through a PAL decoder.
    Pal,
}

impl Display {
    /// σ of the chroma low-pass in dots (hires pixels): 0.80 for PAL.
    pub fn chroma_sigma_dots(self) -> f64 {
        match self {
            Display::Rgb => 0.0,
            Display::Pal => SIGMA_AT_3DB / CHROMA_MHZ * DOT_CLOCK_MHZ,
        }
    }

    /// The weights a texel's chroma takes from the texels around it, along
    /// a line (centred, odd length, summing to 1): the low-pass of the dots
    /// averaged over the texel's two. `[1]` when nothing is blurred.
    pub fn chroma_across(self) -> Vec<f64> {
        let sigma = self.chroma_sigma_dots();
        if sigma == 0.0 {
            return vec![1.0];
        }
        let g = gaussian(sigma);
        let gr = (g.len() / 2) as i64;
        let at = |o: i64| if o.abs() <= gr { g[(o + gr) as usize] } else { 0.0 };
        // Texel k's dots 2k, 2k+1 as the dots 0, 1 of texel 0 read them.
        let r = (gr + 1) / 2;
        (-r..=r)
            .map(|k| {
                let mut w = 0.0;
                for a in 0..2 {
                    for b in 0..2 {
                        w += 0.5 * at(a - 2 * k - b);
                    }
                }
                w
            })
            .collect()
    }

    /// The weights a row's chroma takes from the rows above and below
    /// (centred, length 3): the delay line's mean of a line and the one
    /// before for PAL, `[0, 1, 0]` otherwise.
    pub fn chroma_down(self) -> [f64; 3] {
        match self {
            Display::Rgb => [0.0, 1.0, 0.0],
            Display::Pal => [0.5, 0.5, 0.0],
        }
    }

    /// A `w`x`h` picture of texels (sRGB 0..255, row-major) as this display
    /// shows it; edges mirrored. Values may leave 0..255 a little (chroma
    /// averaged out of gamut); the judges clamp.
    pub fn show(self, g: &Grid, (w, h): (usize, usize)) -> Grid {
        if self == Display::Rgb {
            return g.clone();
        }
        assert_eq!(g.len(), w * h);
        let ycc: Grid = g.iter().map(|&c| apply(&YCBCR, c)).collect();
        let across = blur_pass(&ycc, (w, h), &self.chroma_across(), (1, 0));
        let mut out = blur_pass(&across, (w, h), &self.chroma_down(), (0, 1));
        // The passes filter every channel; luma is the source's own.
        for (o, c) in out.iter_mut().zip(&ycc) {
            o[0] = c[0];
        }
        let rgb = inverse(&YCBCR);
        out.into_iter().map(|c| apply(&rgb, c)).collect()
    }
}

/// The inverse of a 3x3 matrix by cofactors (BT.601's rounded inverse,
/// R = Y + 1.402 Cr and so on, is off by 1e-6: enough to move luma).
fn inverse(m: &[[f64; 3]; 3]) -> [[f64; 3]; 3] {
    let c = |i: usize, j: usize| {
        let (r0, r1) = ((i + 1) % 3, (i + 2) % 3);
        let (c0, c1) = ((j + 1) % 3, (j + 2) % 3);
        m[r0][c0] * m[r1][c1] - m[r0][c1] * m[r1][c0]
    };
    let det = m[0][0] * c(0, 0) + m[0][1] * c(0, 1) + m[0][2] * c(0, 2);
    let mut out = [[0.0; 3]; 3];
    for (i, row) in out.iter_mut().enumerate() {
        for (j, v) in row.iter_mut().enumerate() {
            *v = c(j, i) / det;
        }
    }
    out
}

impl FromStr for Display {
    type Err = String;
    fn from_str(s: &str) -> Result<Display, String> {
        match s {
            "rgb" => Ok(Display::Rgb),
            "pal" => Ok(Display::Pal),
            _ => Err(format!("'{s}' is not a display: rgb or pal")),
        }
    }
}

impl fmt::Display for Display {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            Display::Rgb => "rgb",
            Display::Pal => "pal",
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_pal_filters_are_the_stated_numbers() {
        assert!((Display::Pal.chroma_sigma_dots() - 0.8034).abs() < 1e-3);
        let k = Display::Pal.chroma_across();
        assert_eq!(k.len(), 5);
        assert!((k.iter().sum::<f64>() - 1.0).abs() < 1e-12);
        assert!(
            (k[2] - 0.725).abs() < 1e-3 && (k[1] - 0.137).abs() < 1e-3,
            "{k:?}"
        );
        assert!(k[0] < 1e-3 && k[0] == k[4] && k[1] == k[3]);
        assert_eq!(Display::Rgb.chroma_across(), vec![1.0]);
        // The -3 dB point: a Gaussian of σ SIGMA_AT_3DB/f passes 1/√2 at f.
        let (sigma, f) = (SIGMA_AT_3DB / 1.0, 1.0);
        let gain = (-2.0 * std::f64::consts::PI.powi(2) * sigma * sigma * f * f).exp();
        assert!((gain - std::f64::consts::FRAC_1_SQRT_2).abs() < 1e-5, "{gain}");
    }

    #[test]
    fn pal_keeps_luma_and_greys_and_averages_chroma() {
        let (w, h) = (8, 6);
        // Red and blue columns of alternating texels, grey rows between.
        let g: Grid = (0..w * h)
            .map(|i| match (i % w % 2, i / w % 3) {
                (_, 2) => [120.0; 3],
                (0, _) => [200.0, 40.0, 40.0],
                _ => [40.0, 40.0, 200.0],
            })
            .collect();
        let out = Display::Pal.show(&g, (w, h));
        let luma = |c: [f64; 3]| apply(&YCBCR, c)[0];
        for (a, b) in g.iter().zip(&out) {
            assert!((luma(*a) - luma(*b)).abs() < 1e-9, "{a:?} {b:?}");
        }
        let (m, i) = (YCBCR, inverse(&YCBCR));
        for (r, row) in m.iter().enumerate() {
            for c in 0..3 {
                let v: f64 = row.iter().zip(&i).map(|(a, col)| a * col[c]).sum();
                assert!((v - f64::from(u8::from(r == c))).abs() < 1e-12);
            }
        }
        // A grey picture stays grey.
        let grey: Grid = vec![[90.0; 3]; w * h];
        for c in Display::Pal.show(&grey, (w, h)) {
            assert!(c.iter().all(|v| (v - 90.0).abs() < 1e-9), "{c:?}");
        }
        // Chroma of neighbouring texels mixed: red and blue move toward
        // each other.
        assert!(out[0][0] < 200.0 && out[0][2] > 40.0);
        assert_eq!(Display::Rgb.show(&g, (w, h)), g);
    }

    #[test]
    fn names_parse_and_nonsense_is_refused() {
        assert_eq!("pal".parse::<Display>(), Ok(Display::Pal));
        assert_eq!("rgb".parse::<Display>(), Ok(Display::Rgb));
        assert!("ntsc".parse::<Display>().unwrap_err().contains("rgb or pal"));
        assert_eq!(Display::Pal.to_string(), "pal");
    }
}
