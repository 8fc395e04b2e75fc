//! What of the objective does not depend on the picture: for each texture
//! pixel the far views that show it, and the Gram entries a toggle and the
//! two swaps need. They depend only on the terms' views, blurs, weights and
//! masks, which the search's settings fix, so they are built once per
//! setting a process uses (the report and a batch search dozens of
//! pictures with the same few).

use super::Search;
use super::stencil::Stencil;
use super::term::{Crosses, Term};
use crate::c64::{TEXTURE_H, TEXTURE_W};
use std::sync::{Arc, Mutex};

/// The most settings kept (each about 1.5 MB); past it the oldest goes.
const KEPT: usize = 16;

pub(super) struct Geometry {
    /// The terms whose view is the texture itself.
    pub(super) identity: Vec<usize>,
    /// For each texture pixel, the other terms that show it.
    pub(super) seeing: Vec<Vec<usize>>,
    /// `(VᵀBᵀBV)_pp` summed over the terms, weighted, per channel.
    pub(super) quad: Vec<[f64; 3]>,
    /// `(VᵀBᵀBV)_pr` likewise, for r the right and the lower neighbour.
    pub(super) cross: [Vec<[f64; 3]>; 2],
    /// The identity terms that are the same away from the edges, as one
    /// stencil, and the others.
    pub(super) stencil: Option<Stencil>,
    pub(super) unstenciled: Vec<usize>,
}

impl Geometry {
    /// The geometry of `terms`, the objective built for setting `s`.
    pub(super) fn get(s: &Search, terms: &[Term]) -> Arc<Geometry> {
        static CACHE: Mutex<Vec<([u64; 8], Arc<Geometry>)>> = Mutex::new(Vec::new());
        let [l, rg, by] = s.channel_blur.unwrap_or([-1.0; 3]);
        let display = f64::from(s.display as u8);
        // Every field the terms' bands depend on (a setting missing here
        // would be handed another's geometry).
        let csf = s.csf.unwrap_or(-1.0);
        let key = [s.blur, s.shimmer_weight, l, rg, by, display, csf, s.row_steps].map(f64::to_bits);
        // A poisoned lock only means another search panicked mid-build;
        // the list itself is always whole.
        let mut cache = CACHE.lock().unwrap_or_else(|e| e.into_inner());
        if let Some((_, g)) = cache.iter().find(|(k, _)| *k == key) {
            return g.clone();
        }
        let g = Arc::new(Geometry::build(terms));
        if cache.len() == KEPT {
            cache.remove(0);
        }
        cache.push((key, g.clone()));
        g
    }

    fn build(terms: &[Term]) -> Geometry {
        let identity: Vec<usize> = (0..terms.len()).filter(|&i| terms[i].identity).collect();
        let partial: Vec<usize> = (0..terms.len()).filter(|&i| !terms[i].identity).collect();
        let seeing: Vec<Vec<usize>> = (0..TEXTURE_W * TEXTURE_H)
            .map(|p| partial.iter().copied().filter(|&i| terms[i].shows(p)).collect())
            .collect();
        // Per channel: a term measures only the channels of its mask.
        let crosses: Vec<Crosses> = terms.iter().map(Term::crosses).collect();
        let per_channel = |of: &mut dyn Iterator<Item = &usize>, f: &dyn Fn(&Crosses) -> f64| {
            let mut acc = [0.0; 3];
            for (term, c) in of.map(|&i| (&terms[i], &crosses[i])) {
                let v = term.weight * f(c);
                for (a, m) in acc.iter_mut().zip(term.mask) {
                    *a += v * m;
                }
            }
            acc
        };
        let quad = (0..TEXTURE_W * TEXTURE_H)
            .map(|p| per_channel(&mut identity.iter().chain(&seeing[p]), &|c| c.at(p, p)))
            .collect();
        let pair = |dx: usize, dy: usize| -> Vec<[f64; 3]> {
            (0..TEXTURE_W * TEXTURE_H)
                .map(|p| {
                    let (x, y) = (p % TEXTURE_W, p / TEXTURE_W);
                    if x + dx >= TEXTURE_W || y + dy >= TEXTURE_H {
                        return [0.0; 3];
                    }
                    let r = p + dy * TEXTURE_W + dx;
                    let mut both = identity
                        .iter()
                        .chain(seeing[p].iter().filter(|&&i| terms[i].shows(r)));
                    per_channel(&mut both, &|c| c.at(p, r))
                })
                .collect()
        };
        let cross = [pair(1, 0), pair(0, 1)];
        let stencil = Stencil::build(terms, &identity);
        let covered = stencil.as_ref().map_or(&[][..], |s| &s.terms[..]);
        let unstenciled = identity
            .iter()
            .copied()
            .filter(|i| !covered.contains(i))
            .collect();
        Geometry {
            identity,
            seeing,
            quad,
            cross,
            stencil,
            unstenciled,
        }
    }
}
