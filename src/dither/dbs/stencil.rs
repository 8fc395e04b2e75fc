//! The identity terms whose blurs are the same everywhere away from the
//! edges (the eye's, the one blur, the structure's: not the grouped far
//! views and jumps, whose rows follow the height tables) summed into one
//! stencil: a move at a pixel that far from every edge changes the shared
//! field by `d_k · S_k(dy, dx)`, one pass over the stencil where each term
//! would make its own (at W = 1 seven terms, 3,643 channel-points a
//! move, become one of 975).
//!
//! The sums are the same as the terms' own but added in another order, so
//! the field differs in its last bits; the kept objective stays the
//! texture's own within the search test's 1e-9.

use super::term::{Band, Term};
use crate::c64::{TEXTURE_H, TEXTURE_W};

pub(super) struct Stencil {
    /// The identity terms it stands for.
    pub(super) terms: Vec<usize>,
    /// Its reach across and down.
    rx: usize,
    ry: usize,
    /// `S_k(dy, dx)` at `((dy + ry)·(2rx + 1) + dx + rx)·3 + k`: a row's
    /// channels interleaved as the field stores them.
    s: Vec<f64>,
}

/// Whether every row of `band` (over `n` samples) from its radius to
/// `n - r - 1` is the radius's row moved along, bit for bit: a blur with
/// nothing of the mirrored edges in it there.
fn toeplitz(band: &Band, n: usize) -> bool {
    let r = band.r;
    if n <= 2 * r {
        return false;
    }
    let (_, first) = band.row(r, n);
    (r + 1..n - r).all(|i| band.row(i, n).1 == first)
}

impl Stencil {
    /// The stencil of the identity terms `identity` of `terms` whose bands
    /// are Toeplitz, or `None` when fewer than two are or it would be more
    /// work.
    pub(super) fn build(terms: &[Term], identity: &[usize]) -> Option<Stencil> {
        let covered: Vec<usize> = identity
            .iter()
            .copied()
            .filter(|&i| toeplitz(&terms[i].ax, TEXTURE_W) && toeplitz(&terms[i].ay, TEXTURE_H))
            .collect();
        if covered.len() < 2 {
            return None;
        }
        let rx = covered.iter().map(|&i| terms[i].ax.r).max()?;
        let ry = covered.iter().map(|&i| terms[i].ay.r).max()?;
        let width = 2 * rx + 1;
        // Only where it is less work than the terms one by one (the still
        // eye alone is three one-channel terms: cheaper apart).
        let apart: usize = covered
            .iter()
            .map(|&i| {
                let t = &terms[i];
                let channels = t.mask.iter().filter(|&&m| m != 0.0).count();
                channels * (2 * t.ax.r + 1) * (2 * t.ay.r + 1)
            })
            .sum();
        if 3 * width * (2 * ry + 1) >= apart {
            return None;
        }
        let mut s = vec![0.0; (2 * ry + 1) * width * 3];
        for &i in &covered {
            let term = &terms[i];
            let (tx, ty) = (term.ax.r, term.ay.r);
            let (_, ax) = term.ax.row(tx, TEXTURE_W);
            let (_, ay) = term.ay.row(ty, TEXTURE_H);
            for (j, &a) in ay.iter().enumerate() {
                let dy = j + ry - ty;
                for (l, &b) in ax.iter().enumerate() {
                    let dx = l + rx - tx;
                    for k in 0..3 {
                        s[(dy * width + dx) * 3 + k] += term.weight * term.mask[k] * a * b;
                    }
                }
            }
        }
        Some(Stencil {
            terms: covered,
            rx,
            ry,
            s,
        })
    }

    /// Whether a move at texture pixel `p` is far enough from every edge.
    #[inline]
    pub(super) fn reaches(&self, p: usize) -> bool {
        let (x, y) = (p % TEXTURE_W, p / TEXTURE_W);
        x >= self.rx && x + self.rx < TEXTURE_W && y >= self.ry && y + self.ry < TEXTURE_H
    }

    /// Subtracts the change of pixel `p` by `d` from `whole` (`p` must be
    /// one the stencil [`reaches`](Stencil::reaches)).
    #[inline]
    pub(super) fn spread(&self, whole: &mut [[f64; 3]], p: usize, d: [f64; 3]) {
        let (x, y) = (p % TEXTURE_W, p / TEXTURE_W);
        let n = 3 * (2 * self.rx + 1);
        // `d` repeated along a row, as the field's channels interleave.
        let mut dd = [0.0; 3 * TEXTURE_W];
        for (i, v) in dd[..n].iter_mut().enumerate() {
            *v = d[i % 3];
        }
        let c = whole.as_flattened_mut();
        for (j, row) in self.s.chunks_exact(n).enumerate() {
            let start = 3 * ((y + j - self.ry) * TEXTURE_W + x - self.rx);
            for ((cv, &sv), &dv) in c[start..start + n].iter_mut().zip(row).zip(&dd[..n]) {
                *cv -= dv * sv;
            }
        }
    }
}
