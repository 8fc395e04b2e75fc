//! Contrast sensitivity with a measured tail: the eye `dbs --eye csf`
//! minimises its error through (the team's issue 34; `calm-textures.md`).
//!
//! The lobes eye ([`crate::view::OPPONENT_SPREADS`]) is Gaussian: its
//! sensitivity falls as exp(−f²), so at the texel grid's vertical Nyquist
//! (14 cycles/degree at 28 ppd) it passes almost nothing and a search can
//! hide its error in alternating rows for free. Measured sensitivity falls
//! about as exp(−f):
//!
//! - **luminance**: Näsänen's exponential, H(f) = exp(−f / (c ln L + d)),
//!   c = 0.525, d = 3.91, at a mean luminance L = 11 cd/m² (R. Näsänen,
//!   "Visibility of halftone dot textures", IEEE SMC 14(6), 1984, as
//!   Analoui and Allebach used it for DBS in 1992): 1/α = 5.17 cycles/degree;
//! - **red–green and blue–yellow**: exp(−0.419 f) (Kolpatzik and Bouman,
//!   "Optimized error diffusion for image display", J. Electronic Imaging
//!   1(3), 1992): colour blurs about twice as fast.
//!
//! Defined in degrees, so isotropic on the screen; the search samples it on
//! the screen's pixel grid (a texel two pixels across, one down), so the
//! texel's shape lives in the sampling, not in the filter.
//!
//! The search's arithmetic needs separable filters. The squared response
//! exp(−2αf) is a positive mixture of Gaussians in f (exp(−a√s) with
//! s = f² is completely monotone): exp(−a√s) = ∫ a/(2√π) t^(−3/2)
//! e^(−a²/4t) e^(−ts) dt. [`components`] samples that integral on a
//! geometric grid of σ (the blur exp(−ts) is in space a Gaussian of
//! σ = √t / 2π degrees) and puts the mass of the blurs wider than the
//! widest kept one on it, so the response at 0 is exactly 1; the error
//! bound is `the_mixture_is_the_exponential_within_its_bound`.

use std::f64::consts::PI;

/// Näsänen's luminance decay length 1/α in cycles/degree at 11 cd/m²:
/// c ln L + d with c = 0.525, d = 3.91.
pub const LUMINANCE_CUTOFF: f64 = 0.525 * 2.397_895_272_798_371 + 3.91;

/// Kolpatzik and Bouman's chrominance decay α, degrees (per cycle/degree).
pub const CHROMA_ALPHA: f64 = 0.419;

/// The σ of the mixture's blurs, in screen pixels: a geometric grid, the
/// narrowest about a quarter pixel (nearly no blur), the widest four
/// (two texels across): wider ones cost the search's updates more than the
/// low frequencies they shape are worth (their mass moves onto the widest).
pub const SIGMAS_PX: [f64; 5] = [0.25, 0.5, 1.0, 2.0, 4.0];

/// α (degrees) of each channel: luminance, red–green, blue–yellow.
pub fn alphas() -> [f64; 3] {
    [1.0 / LUMINANCE_CUTOFF, CHROMA_ALPHA, CHROMA_ALPHA]
}

/// The squared sensitivity exp(−2αf) as `(weight, σ in screen pixels)`
/// blurs at `ppd` pixels per degree: Σ w exp(−4π²σ²f²) ≈ exp(−2αf), f in
/// cycles/degree, the weights summing to 1.
pub fn components(alpha: f64, ppd: f64) -> Vec<(f64, f64)> {
    let a = 2.0 * alpha;
    // The mixing density over t (exp(−t f²)); σ_deg = √t / 2π.
    let density = |t: f64| a / (2.0 * PI.sqrt()) * t.powf(-1.5) * (-a * a / (4.0 * t)).exp();
    let t_of = |sigma_px: f64| (2.0 * PI * sigma_px / ppd).powi(2);
    // Each blur takes the mass between the geometric midpoints to its
    // neighbours; the narrowest (smallest t) also that of every narrower
    // blur, the widest that of every wider one.
    let n = SIGMAS_PX.len();
    let mid = |i: usize| t_of((SIGMAS_PX[i] * SIGMAS_PX[i + 1]).sqrt());
    let mut out: Vec<(f64, f64)> = (0..n)
        .map(|i| {
            let lo = if i == 0 { 0.0 } else { mid(i - 1) };
            let hi = if i + 1 == n { f64::INFINITY } else { mid(i) };
            (integrate(&density, lo, hi), SIGMAS_PX[i])
        })
        .collect();
    let total: f64 = out.iter().map(|c| c.0).sum();
    for c in &mut out {
        c.0 /= total;
    }
    out
}

/// ∫ f over [lo, hi] (hi may be infinite) in log t, Simpson's rule on
/// 2,000 panels: the density is smooth in log t.
fn integrate(f: &dyn Fn(f64) -> f64, lo: f64, hi: f64) -> f64 {
    let (l0, l1) = (lo.max(1e-12).ln(), hi.min(1e6).ln());
    if l1 <= l0 {
        return 0.0;
    }
    let n = 2000;
    let h = (l1 - l0) / n as f64;
    let g = |u: f64| {
        let t = u.exp();
        f(t) * t
    };
    let mut s = g(l0) + g(l1);
    for k in 1..n {
        s += g(l0 + k as f64 * h) * if k % 2 == 1 { 4.0 } else { 2.0 };
    }
    s * h / 3.0
}

/// The mixture's squared response at `f` cycles/degree.
pub fn response(components: &[(f64, f64)], ppd: f64, f: f64) -> f64 {
    components
        .iter()
        .map(|&(w, s)| w * (-(2.0 * PI * s / ppd * f).powi(2)).exp())
        .sum()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_mixture_is_the_exponential_within_its_bound() {
        // Against exp(−2αf) up to the screen's Nyquist (ppd / 2), at the
        // three named views: the squared sensitivity within 0.035 from 4
        // cycles/degree on (the tail, what this eye is for); below, where
        // the widest blur holds the mass of the wider ones, never less
        // than the exponential by more than 0.005 and at most 0.40 more (at 56 ppd; 0.26 at 28: the texture's
        // largest scales weigh a little more); exactly 1 at 0.
        for ppd in [13.0, 28.0, 56.0] {
            for alpha in alphas() {
                let c = components(alpha, ppd);
                assert!((c.iter().map(|c| c.0).sum::<f64>() - 1.0).abs() < 1e-12);
                assert!(c.iter().all(|c| c.0 >= 0.0));
                assert!((response(&c, ppd, 0.0) - 1.0).abs() < 1e-12);
                let err = |f: f64| response(&c, ppd, f) - (-2.0 * alpha * f).exp();
                let steps = |a: usize, b: usize| (a..=b).map(|k| k as f64 / 10.0);
                let tail = steps(40, ppd as usize * 5)
                    .map(|f| err(f).abs())
                    .fold(0.0, f64::max);
                assert!(tail < 0.035, "ppd {ppd} α {alpha}: tail {tail}");
                let low: Vec<f64> = steps(0, 40).map(err).collect();
                let (lo, hi) = low
                    .iter()
                    .fold((0.0f64, 0.0f64), |(a, b), &e| (a.min(e), b.max(e)));
                assert!(lo > -0.005 && hi < 0.40, "ppd {ppd} α {alpha}: {lo} {hi}");
            }
        }
    }

    #[test]
    fn at_tv_distance_the_tail_passes_what_the_lobes_do_not() {
        // At 14 cycles/degree (alternating rows at 28 ppd) the lobes eye's
        // luminance passes under 1% of its power, this one several times
        // more; at 0 both pass all.
        let c = components(alphas()[0], 28.0);
        let lobe_sigma_deg = crate::view::OPPONENT_SPREADS[0] / 2f64.sqrt();
        let lobe = (-(2.0 * PI * lobe_sigma_deg * 14.0).powi(2)).exp();
        let tail = response(&c, 28.0, 14.0);
        assert!(lobe < 0.01 && tail > 4.0 * lobe, "{lobe} {tail}");
    }
}
