//! Colour conversions: sRGB to linear light, to OKLab (Ottosson 2020) and
//! to Y'CbCr (BT.601), in f64, with a cube root close enough to skip the
//! library call. Pen choice ([`crate::dither::Distance`]), the metrics,
//! the search's working space and the PAL decoder build on them.

/// sRGB 0..255 to linear 0..1 (IEC 61966-2-1).
pub fn srgb_to_linear(v: f64) -> f64 {
    let c = (v / 255.0).clamp(0.0, 1.0);
    if c <= 0.04045 {
        c / 12.92
    } else {
        ((c + 0.055) / 1.055).powf(2.4)
    }
}

/// OKLab's first matrix (Ottosson 2020): linear sRGB to LMS cone
/// responses. Every entry is positive, so LMS grows with each channel.
pub const LMS: [[f64; 3]; 3] = [
    [0.412_221_470_8, 0.536_332_536_3, 0.051_445_992_9],
    [0.211_903_498_2, 0.680_699_545_1, 0.107_396_956_6],
    [0.088_302_461_9, 0.281_718_837_6, 0.629_978_700_5],
];

/// OKLab's second matrix: the cube roots of LMS to L, a, b.
pub const LAB: [[f64; 3]; 3] = [
    [0.210_454_255_3, 0.793_617_785_0, -0.004_072_046_8],
    [1.977_998_495_1, -2.428_592_205_0, 0.450_593_709_9],
    [0.025_904_037_1, 0.782_771_766_2, -0.808_675_766_0],
];

/// sRGB (gamma-encoded, 0..255) to Y'CbCr, ITU-R BT.601 full range: the
/// search's working space, and the PAL decoder's Y'UV (U and V are Cb and
/// Cr scaled).
pub const YCBCR: [[f64; 3]; 3] = [
    [0.299, 0.587, 0.114],
    [-0.168_736, -0.331_264, 0.5],
    [0.5, -0.418_688, -0.081_312],
];

/// A matrix times a vector.
#[inline]
pub fn apply(m: &[[f64; 3]; 3], c: [f64; 3]) -> [f64; 3] {
    m.map(|r| row(&r, c))
}

/// One row of a matrix times a vector, left to right.
#[inline(always)]
pub fn row(m: &[f64; 3], [a, b, c]: [f64; 3]) -> f64 {
    m[0] * a + m[1] * b + m[2] * c
}

/// Linear-light RGB (0..1) to OKLab (Ottosson 2020).
pub fn linear_to_oklab(linear: [f64; 3]) -> [f64; 3] {
    let lms = LMS.map(|m| row(&m, linear).cbrt());
    LAB.map(|m| row(&m, lms))
}

/// sRGB 0..255 to OKLab.
pub fn srgb_to_oklab(c: [f64; 3]) -> [f64; 3] {
    linear_to_oklab(c.map(srgb_to_linear))
}

/// A cube root within [`CBRT_CLOSE`] of `f64::cbrt`, relatively, for
/// `x ≥ 0`, with no library call: a start from the exponent bits (within
/// 4%) and two Halley steps, each cubing the relative error.
#[inline]
pub fn cbrt_close(x: f64) -> f64 {
    if x == 0.0 {
        return 0.0;
    }
    // A third of the bits, plus the bias's two thirds: 2^(e/3) roughly.
    let mut y = f64::from_bits(x.to_bits() / 3 + 0x2a9f_7893_782d_a1ce);
    for _ in 0..2 {
        let y3 = y * y * y;
        y *= (y3 + 2.0 * x) / (2.0 * y3 + x);
    }
    y
}

/// How far [`cbrt_close`] may be from the correctly rounded cube root,
/// relatively: measured at 6.3·10^-15 on a million values over the whole
/// range (a test holds it under 10^-14); this is over a thousand times
/// that.
pub const CBRT_CLOSE: f64 = 1e-11;

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn oklab_of_white_and_black() {
        let w = srgb_to_oklab([255.0; 3]);
        assert!(
            (w[0] - 1.0).abs() < 1e-4 && w[1].abs() < 1e-4 && w[2].abs() < 1e-4,
            "{w:?}"
        );
        assert_eq!(srgb_to_oklab([0.0; 3]), [0.0; 3]);
    }

    #[test]
    fn the_close_cube_root_is_within_its_bound() {
        let mut rng = crate::rng::Rng::new(0x9e37_79b9_7f4a_7c15);
        let mut worst = 0f64;
        for i in 0..1_000_000 {
            let r = rng.next_u48();
            // Every exponent from 2^-60 to 2^4, and uniform in 0..1.
            let x = if i % 2 == 0 {
                r as f64 / (1u64 << 48) as f64
            } else {
                f64::from_bits((r << 4) | ((1023 - 60 + (r % 64)) << 52))
            };
            let exact = x.cbrt();
            if exact > 0.0 {
                worst = worst.max(((cbrt_close(x) - exact) / exact).abs());
            }
        }
        assert!(worst < 1e-14, "worst relative error {worst:e}");
        assert_eq!(cbrt_close(0.0), 0.0);
        assert!(worst * 1000.0 <= CBRT_CLOSE);
    }
}
