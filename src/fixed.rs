//! 8.8 fixed point and the engine's tables (CRAZY write-up §4.1, §4.3, §4.4).
//!
//! "All values are stored as 8.8 fixed point numbers: 8 bits for the integer
//! portion and 8 bits for the fractional" (§4.1): `x = xh + xl/256`. Here a
//! raw value is an integer count of 1/256; [`Fx`] wraps an `i32` so the
//! engine can hold the 17-bit quantities (§4.3's `deltaXY`) without a second
//! type, and every operation says what the 65816 code would do.
//!
//! The tables are what the engine looks things up in, built once with floats
//! (table *generation* may use floats; the engine itself never does):
//!
//! * [`cos`]/[`sin`] — `64*cos(theta)` for theta 0..63 (§5.3.3:
//!   `costablo,x ;64*cos(theta)`), so |dir| = 64.0.
//! * [`recip`] — 1/d by the seed's method (§4.3): shift d right until it fits
//!   8 bits, look 2^24/d' up in a 256-entry table, shift the result back. The
//!   result is 1/d with 16 fractional bits, saturating at `$ffff` (d <= 1.0).
//!   The 16-bit table the seed suggests ("at the cost of a bank of SuperRAM")
//!   is [`recip16`], exact to the last bit.
//! * [`project`] — `x*g/z` the C=Hacking #16 way (§4.1, §4.4): shift x and z
//!   right until z fits 8 bits, look `g/z'` up with 16 fractional bits,
//!   multiply by x'.
//! * [`mul8`] — the quarter-square multiply, `a*b = f(a+b) - f(a-b)` with
//!   `f(x) = floor(x²/4)` (C=Hacking #16). It is exact (a test checks every
//!   8x8 pair, and [`mul16`] built from it), so the engine multiplies with
//!   the host's `*` and gets the same bits the 65816's table multiply would:
//!   modelling the tables in the ray loop would only cost time.

use std::sync::OnceLock;

/// One in 8.8: 256 raw.
pub const ONE: i32 = 256;

/// An 8.8 fixed-point value (raw count of 1/256), held in an `i32` so 16-bit
/// and 17-bit quantities share a type. Ordering and equality are the raw
/// values'.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash, Default)]
pub struct Fx(pub i32);

impl Fx {
    /// The nearest 8.8 value to `v` (ties away from zero).
    pub fn from_f64(v: f64) -> Fx {
        Fx((v * 256.0).round() as i32)
    }
    /// Raw 1/256 units.
    pub const fn raw(self) -> i32 {
        self.0
    }
    /// The integer part (high byte), rounding toward minus infinity.
    pub const fn int(self) -> i32 {
        self.0 >> 8
    }
    /// The fractional part (low byte), 0..255.
    pub const fn frac(self) -> i32 {
        self.0 & 0xff
    }
    /// The value as a float (for reports and the exact engine only).
    pub fn to_f64(self) -> f64 {
        self.0 as f64 / 256.0
    }
}

impl std::fmt::Display for Fx {
    /// Exact decimal: every 8.8 value has a finite decimal expansion
    /// (at most 8 digits after the point).
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let neg = self.0 < 0;
        let a = self.0.unsigned_abs() as u64;
        let int = a >> 8;
        let frac = (a & 0xff) * 390_625; // 1/256 = 0.00390625
        let digits = if frac == 0 {
            String::new()
        } else {
            format!(".{}", format!("{frac:08}").trim_end_matches('0'))
        };
        write!(f, "{}{int}{digits}", if neg && a != 0 { "-" } else { "" })
    }
}

/// Look directions per turn: theta 0..63, "about three degree resolution" (§5.3.2).
pub const ANGLES: usize = 64;

fn trig() -> &'static ([i32; ANGLES], [i32; ANGLES]) {
    static T: OnceLock<([i32; ANGLES], [i32; ANGLES])> = OnceLock::new();
    T.get_or_init(|| {
        let mut c = [0; ANGLES];
        let mut s = [0; ANGLES];
        for t in 0..ANGLES {
            let a = t as f64 * std::f64::consts::TAU / ANGLES as f64;
            // 64.0 in 8.8 is 16384 raw; exact zeros on the axes.
            c[t] = (16384.0 * a.cos()).round() as i32;
            s[t] = (16384.0 * a.sin()).round() as i32;
        }
        (c, s)
    })
}

/// `64*cos(theta)` in 8.8 (the seed's `COS` table, §5.3.3), theta taken
/// modulo 64.
pub fn cos(theta: u8) -> Fx {
    Fx(trig().0[theta as usize % ANGLES])
}

/// `64*sin(theta)` in 8.8 (the seed's `SIN` table), theta modulo 64.
pub fn sin(theta: u8) -> Fx {
    Fx(trig().1[theta as usize % ANGLES])
}

/// Quarter squares `floor(x²/4)` for x in 0..=510 (C=Hacking #16's two
/// 512-byte tables, here one table of u32).
fn quarter_squares() -> &'static [u32; 511] {
    static Q: OnceLock<[u32; 511]> = OnceLock::new();
    Q.get_or_init(|| std::array::from_fn(|x| (x * x / 4) as u32))
}

/// 8x8 -> 16-bit multiply by quarter squares: `f(a+b) - f(a-b)`.
#[inline]
pub fn mul8(a: u8, b: u8) -> u16 {
    let q = quarter_squares();
    let (a, b) = (a as usize, b as usize);
    let (hi, lo) = if a >= b { (a, b) } else { (b, a) };
    (q[hi + lo] - q[hi - lo]) as u16
}

/// 16x16 -> 32-bit multiply built from four [`mul8`]s, as the seed's "series
/// of fast multiply routines" would.
#[inline]
pub fn mul16(a: u16, b: u16) -> u32 {
    let (a0, a1) = (a as u8, (a >> 8) as u8);
    let (b0, b1) = (b as u8, (b >> 8) as u8);
    mul8(a0, b0) as u32 + ((mul8(a1, b0) as u32 + mul8(a0, b1) as u32) << 8) + ((mul8(a1, b1) as u32) << 16)
}

/// Table of `2^24 / i` for i in 0..256 (entry 0 unused): the 8-bit-index
/// reciprocal table. Values need 17 bits for i >= 128; the 65816 keeps the
/// 17th bit in carry as it does for `deltaXY`.
fn recip_table() -> &'static [u32; 256] {
    static R: OnceLock<[u32; 256]> = OnceLock::new();
    R.get_or_init(|| std::array::from_fn(|i| if i == 0 { u32::MAX } else { (1u32 << 24) / i as u32 }))
}

/// Largest reciprocal: 1/d saturates here for d <= 1.0 (raw <= 256).
pub const RECIP_MAX: u32 = 0xffff;

/// 1/d with 16 fractional bits (d in 8.8 raw, > 0), the seed's way (§4.3):
/// shift d right s times until it fits 8 bits, look `2^24/d'` up, shift the
/// result right s times; saturate at `$ffff`. Dropping d's low bits makes the
/// result too large by less than 1/128 relative (d' keeps 8 significant
/// bits); `d = 0` saturates.
#[inline]
pub fn recip(d: u32) -> u32 {
    if d <= 256 {
        return RECIP_MAX; // 2^24/d >= 2^16: does not fit 16 bits
    }
    let s = 32 - d.leading_zeros() - 8; // d >> s is in 128..=255
    (recip_table()[(d >> s) as usize] >> s).min(RECIP_MAX)
}

/// 1/d with 16 fractional bits from a full 16-bit table (the seed's proposed
/// improvement, §4.3): `floor(2^24/d)`, saturating at `$ffff`.
#[inline]
pub fn recip16(d: u32) -> u32 {
    if d <= 256 {
        RECIP_MAX
    } else {
        ((1u32 << 24) / d).min(RECIP_MAX)
    }
}

/// `g/z` with 16 fractional bits for z in 0..256 (entry 0 is entry 1's value:
/// the table has no 1/0), for the current `g` (a small integer, 1..=15).
fn g_table(g: u32) -> &'static [u32; 256] {
    static T: OnceLock<Vec<[u32; 256]>> = OnceLock::new();
    let all = T.get_or_init(|| {
        (0..16u32)
            .map(|g| std::array::from_fn(|z| (g << 16) / (z.max(1) as u32)))
            .collect()
    });
    &all[g.min(15) as usize]
}

/// `x*g/z` by the C=Hacking #16 projection (§4.1, §4.4): x and z (same
/// units) are shifted right together until z fits 8 bits, then
/// `x' * table[z']` with 16 fractional bits dropped. The result is in x's
/// units times g over z's; measured error against the exact quotient is in
/// `tests` and the preview's stability tests.
#[inline]
pub fn project(x: u32, g: u32, z: u32) -> u32 {
    let s = (32 - z.leading_zeros()).saturating_sub(8);
    let (xs, zs) = (x >> s, z >> s);
    ((xs as u64 * g_table(g)[zs as usize] as u64) >> 16) as u32
}

/// [`project`] rounded to the nearest whole unit instead of truncated
/// (`robust`: one more add, half the height error at far walls).
#[inline]
pub fn project_rounded(x: u32, g: u32, z: u32) -> u32 {
    let s = (32 - z.leading_zeros()).saturating_sub(8);
    let (xs, zs) = (x >> s, z >> s);
    ((xs as u64 * g_table(g)[zs as usize] as u64 + (1 << 15)) >> 16) as u32
}

/// `frac * 80 / 256` for a fraction 0..=256: the texture column of a
/// fractional hit coordinate (§4.4: "another lookup table of 80/x").
#[inline]
pub fn tex_column(frac: u32, width: u32) -> u32 {
    (frac * width) >> 8
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fx_parts_and_exact_decimals() {
        let x = Fx(1011);
        assert_eq!((x.int(), x.frac()), (3, 243));
        assert_eq!(x.to_string(), "3.94921875");
        assert_eq!(Fx(512).to_string(), "2");
        assert_eq!(Fx(-384).to_string(), "-1.5");
        assert_eq!(Fx(1).to_string(), "0.00390625");
        assert_eq!(Fx(-1).int(), -1);
        assert_eq!(Fx::from_f64(2.0), Fx(512));
    }

    #[test]
    fn trig_tables_pin_entries() {
        assert_eq!((cos(0).raw(), sin(0).raw()), (16384, 0));
        assert_eq!((cos(16).raw(), sin(16).raw()), (0, 16384));
        assert_eq!((cos(32).raw(), sin(32).raw()), (-16384, 0));
        assert_eq!(cos(8).raw(), 11585); // 16384 / sqrt 2
        assert_eq!(sin(48).raw(), -16384);
    }

    #[test]
    fn quarter_square_multiply_is_exact() {
        for a in 0..=255u8 {
            for b in 0..=255u8 {
                assert_eq!(mul8(a, b), a as u16 * b as u16);
            }
        }
        for (a, b) in [(65535u16, 65535u16), (12345, 54321), (256, 255), (0, 9)] {
            assert_eq!(mul16(a, b), a as u32 * b as u32);
        }
    }

    /// The seed's 8-bit-index reciprocal: error bound 1/128 relative, against
    /// the exact 2^24/d, over every 16-bit d above 1.0.
    #[test]
    fn recip_error_is_within_one_part_in_128() {
        let mut worst = 0f64;
        for d in 257..=65535u32 {
            let exact = (1u64 << 24) as f64 / d as f64;
            let got = recip(d) as f64;
            worst = worst.max((exact - got).abs() / exact);
        }
        assert!(worst <= 1.0 / 128.0, "worst relative error {worst}");
        assert!(worst > 1.0 / 256.0, "the bound is tight, not vacuous: {worst}");
        assert_eq!(recip(256), RECIP_MAX);
        assert_eq!(recip(0), RECIP_MAX);
        assert_eq!(recip(16384), 1024); // 1/64 exactly
    }

    #[test]
    fn recip16_is_floor_of_the_exact_value() {
        for d in 257..=65535u32 {
            assert_eq!(recip16(d), (1u32 << 24) / d);
        }
    }

    /// The projection x*g/z: for x >= z (always so in Crazy: the ray's
    /// component is at least the distance N+lx) the relative error is under
    /// 1/128 plus the final truncation; the bound stated is 0.8% + 1 unit.
    #[test]
    fn projection_error_bound_for_x_at_least_z() {
        let mut worst = 0f64;
        let mut k = 1u32;
        for z in (1..=4096u32).step_by(7) {
            for _ in 0..8 {
                k = k.wrapping_mul(1_103_515_245).wrapping_add(12345);
                let x = z + (k >> 8) % 30000;
                let exact = x as f64 * 4.0 / z as f64;
                let got = project(x, 4, z) as f64;
                let err = (exact - got).abs() - 1.0;
                worst = worst.max(err / exact);
            }
        }
        assert!(worst <= 0.008, "worst relative error beyond truncation: {worst}");
    }
}
