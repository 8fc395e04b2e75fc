//! The viewing model: how far the player sits, as pixels per degree of
//! visual angle (ppd, hires pixels: a multicolor texel is two of them
//! across, one tall). The judges (FLIP) and the eye model take their
//! scale from it.
//!
//! The named distances (`as-seen.md` in the project's notes):
//! - `tv`, 28 ppd: a PAL TV at about 2 m, 320 pixels across about 0.4 m
//!   (2·atan(0.2/2) ≈ 11.4° for 320 pixels); a texel spans about 4 minutes
//!   of arc. The default.
//! - `far`, 56 ppd: the same TV at about 4 m.
//! - `near`, 13 ppd: an emulator window at 3x on a 24" 1080p monitor at
//!   0.6 m.

use std::fmt;
use std::str::FromStr;

/// A viewing distance in pixels per degree.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct View {
    /// Hires pixels per degree of visual angle.
    pub ppd: f64,
}

impl View {
    /// A PAL TV at about 2 m: the default.
    pub const TV: View = View { ppd: 28.0 };
    /// The same TV at about 4 m.
    pub const FAR: View = View { ppd: 56.0 };
    /// An emulator window at 3x on a monitor at arm's length.
    pub const NEAR: View = View { ppd: 13.0 };
    /// The range a number may take: below 4 ppd a texel is a quarter of a
    /// degree, above 200 finer than the eye resolves.
    pub const RANGE: std::ops::RangeInclusive<f64> = 4.0..=200.0;

    /// The length of `deg` degrees in hires pixels.
    pub fn pixels(self, deg: f64) -> f64 {
        deg * self.ppd
    }

    /// The opponent eye at this distance: σ of the blur of luminance, the
    /// red–green and the blue–yellow channel, in multicolor pixels (texels;
    /// a texel is two hires pixels across, so rows take twice as many).
    /// See [`OPPONENT_SPREADS`].
    pub fn opponent_sigmas(self) -> [f64; 3] {
        OPPONENT_SPREADS.map(|s| self.pixels(s / std::f64::consts::SQRT_2) / 2.0)
    }
}

/// The narrowest lobe of S-CIELAB's filter for each opponent channel
/// (X. Zhang and B. A. Wandell, "A spatial extension of CIELAB for digital
/// color-image reproduction", J. SID 5(1), 1997, table 1): luminance 0.05°,
/// red–green 0.0685°, blue–yellow 0.092°, each the spread s of a Gaussian
/// exp(-r²/s²), so σ = s/√2. Each channel's filter there is a sum of two
/// or three Gaussians; the wide lobes (0.225° and 7° for luminance, 0.826°
/// and 0.645° for the colours) average over more than a texture's height
/// at TV distance and are left out: the search's bands stay short, and on
/// the demo pictures the narrow lobes alone beat Floyd–Steinberg on FLIP
/// at 28 and 56 ppd (docs/dither.md).
pub const OPPONENT_SPREADS: [f64; 3] = [0.05, 0.0685, 0.092];

impl Default for View {
    fn default() -> Self {
        View::TV
    }
}

impl FromStr for View {
    type Err = String;
    fn from_str(s: &str) -> Result<View, String> {
        match s {
            "tv" => Ok(View::TV),
            "far" => Ok(View::FAR),
            "near" => Ok(View::NEAR),
            _ => match s.parse::<f64>() {
                Ok(ppd) if View::RANGE.contains(&ppd) => Ok(View { ppd }),
                Ok(ppd) => Err(format!(
                    "{ppd} pixels per degree is outside {}..={}",
                    View::RANGE.start(),
                    View::RANGE.end()
                )),
                Err(_) => Err(format!(
                    "'{s}' is not a view: tv (28 pixels per degree), far (56), near (13) or a number"
                )),
            },
        }
    }
}

impl fmt::Display for View {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{} ppd", self.ppd)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_and_numbers_parse_and_nonsense_is_refused() {
        assert_eq!("tv".parse::<View>().unwrap().ppd, 28.0);
        assert_eq!("far".parse::<View>().unwrap().ppd, 56.0);
        assert_eq!("near".parse::<View>().unwrap().ppd, 13.0);
        assert_eq!("40".parse::<View>().unwrap().ppd, 40.0);
        assert!("2".parse::<View>().unwrap_err().contains("outside"));
        assert!("tele".parse::<View>().unwrap_err().contains("tv"));
        assert_eq!(View::default(), View::TV);
        assert_eq!(View::TV.pixels(0.5), 14.0);
        // At TV distance a texel is 1/14°: luminance σ about half a texel.
        let [l, rg, by] = View::TV.opponent_sigmas();
        assert!((l - 0.495).abs() < 0.001 && rg > l && by > rg, "{l} {rg} {by}");
        assert_eq!(View::FAR.opponent_sigmas()[0], 2.0 * l);
    }
}
