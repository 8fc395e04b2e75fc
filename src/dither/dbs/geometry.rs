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

/// The geometries built so far, by setting ([`Geometry::get`]).
static CACHE: Mutex<Vec<([u64; 8], Arc<Geometry>)>> = Mutex::new(Vec::new());

/// Sums read back from a file and not yet used, by setting.
static READ_BACK: Mutex<Vec<([u64; 8], Sums)>> = Mutex::new(Vec::new());

fn read_back() -> std::sync::MutexGuard<'static, Vec<([u64; 8], Sums)>> {
    READ_BACK.lock().unwrap_or_else(|e| e.into_inner())
}

/// [`CACHE`], locked. A poisoned lock only means another search panicked
/// mid-build; the list itself is always whole.
fn kept() -> std::sync::MutexGuard<'static, Vec<([u64; 8], Arc<Geometry>)>> {
    CACHE.lock().unwrap_or_else(|e| e.into_inner())
}

impl Geometry {
    /// The geometry of `terms`, the objective built for setting `s`.
    pub(super) fn get(s: &Search, terms: &[Term]) -> Arc<Geometry> {
        let key = Geometry::key(s);
        let mut cache = kept();
        if let Some((_, g)) = cache.iter().find(|(k, _)| *k == key) {
            return g.clone();
        }
        // Sums read back from a file (`tables`) are checked against the
        // terms they are for; ones that do not fit them are built again.
        let read = {
            let mut read = read_back();
            let at = read.iter().position(|(k, _)| *k == key);
            at.map(|at| read.remove(at).1)
        };
        let g = Arc::new(
            read.and_then(|sums| Geometry::from_sums(terms, sums))
                .unwrap_or_else(|| Geometry::from_sums_of(terms, Sums::build(terms))),
        );
        if cache.len() == KEPT {
            cache.remove(0);
        }
        cache.push((key, g.clone()));
        g
    }

    /// What a setting's geometry is kept by: every field of the search the
    /// terms' bands depend on (a setting missing here would be handed
    /// another's geometry).
    pub(super) fn key(s: &Search) -> [u64; 8] {
        let [l, rg, by] = s.channel_blur.unwrap_or([-1.0; 3]);
        let display = f64::from(s.display as u8);
        let csf = s.csf.unwrap_or(-1.0);
        [s.blur, s.shimmer_weight, l, rg, by, display, csf, s.row_steps].map(f64::to_bits)
    }

    /// Every setting's sums kept, by key, in the order built (`tables`
    /// writes them).
    pub(super) fn all_kept() -> Vec<([u64; 8], Sums)> {
        kept()
            .iter()
            .map(|(k, g)| {
                let sums = Sums {
                    seeing: g.seeing.clone(),
                    quad: g.quad.clone(),
                    cross: g.cross.clone(),
                };
                (*k, sums)
            })
            .collect()
    }

    /// Forgets every geometry built (a test of those read back).
    #[cfg(test)]
    pub(super) fn forget_built() {
        kept().clear();
    }

    /// Whether the geometry of the setting whose key is `key` is kept,
    /// built or read back.
    pub(super) fn holds(key: &[u64; 8]) -> bool {
        kept().iter().any(|(k, _)| k == key) || read_back().iter().any(|(k, _)| k == key)
    }

    /// Keeps `sums`, read back, for the setting whose key is `key`:
    /// [`Geometry::get`] checks them against that setting's terms.
    pub(super) fn keep_read(key: [u64; 8], sums: Sums) {
        let mut read = read_back();
        read.retain(|(k, _)| *k != key);
        if read.len() == KEPT {
            read.remove(0);
        }
        read.push((key, sums));
    }

    /// The geometry of `terms` from their sums, when they are theirs:
    /// a table per texture pixel, and every pixel's seeing terms terms
    /// whose view is not the texture. (The numbers are the file's, which
    /// its checksum and the build it names vouch for.)
    fn from_sums(terms: &[Term], sums: Sums) -> Option<Geometry> {
        let n = TEXTURE_W * TEXTURE_H;
        let fits = sums.seeing.len() == n
            && sums
                .seeing
                .iter()
                .flatten()
                .all(|&i| i < terms.len() && !terms[i].identity)
            && sums.quad.len() == n
            && sums.cross.iter().all(|c| c.len() == n);
        fits.then(|| Geometry::from_sums_of(terms, sums))
    }

    /// The geometry of `terms` whose sums are `sums`: the lists of terms
    /// and the stencil, which cost little, made here.
    fn from_sums_of(terms: &[Term], sums: Sums) -> Geometry {
        let identity: Vec<usize> = (0..terms.len()).filter(|&i| terms[i].identity).collect();
        let stencil = Stencil::build(terms, &identity);
        let covered = stencil.as_ref().map_or(&[][..], |s| &s.terms[..]);
        let unstenciled = identity
            .iter()
            .copied()
            .filter(|i| !covered.contains(i))
            .collect();
        Geometry {
            identity,
            seeing: sums.seeing,
            quad: sums.quad,
            cross: sums.cross,
            stencil,
            unstenciled,
        }
    }
}

/// What of a geometry costs to build: which terms show each pixel, and the
/// Gram entries.
pub(super) struct Sums {
    /// [`Geometry::seeing`].
    pub(super) seeing: Vec<Vec<usize>>,
    /// [`Geometry::quad`].
    pub(super) quad: Vec<[f64; 3]>,
    /// [`Geometry::cross`].
    pub(super) cross: [Vec<[f64; 3]>; 2],
}

impl Sums {
    fn build(terms: &[Term]) -> Sums {
        let identity: Vec<usize> = (0..terms.len()).filter(|&i| terms[i].identity).collect();
        let partial: Vec<usize> = (0..terms.len()).filter(|&i| !terms[i].identity).collect();
        let seeing: Vec<Vec<usize>> = (0..TEXTURE_W * TEXTURE_H)
            .map(|p| partial.iter().copied().filter(|&i| terms[i].shows(p)).collect())
            .collect();
        // Per channel: a term measures only the channels of its mask. One
        // entry is the identity terms', then those of the other terms that
        // show both pixels, in that order (the sums' bits depend on it).
        // The identity terms are taken a row at a time: pixel by pixel,
        // through closures behind `dyn`, this was 22 M instructions, a
        // plain search's largest set-up (issue 36).
        let crosses: Vec<Crosses> = terms.iter().map(Term::crosses).collect();
        let add = |acc: &mut [f64; 3], term: &Term, at: f64| {
            let v = term.weight * at;
            for (a, m) in acc.iter_mut().zip(term.mask) {
                *a += v * m;
            }
        };
        let entries = |dx: usize, dy: usize| -> Vec<[f64; 3]> {
            let mut out = vec![[0.0; 3]; TEXTURE_W * TEXTURE_H];
            let w = TEXTURE_W - dx;
            let mut at = [0.0; TEXTURE_W];
            for y in 0..TEXTURE_H - dy {
                let row = &mut out[y * TEXTURE_W..y * TEXTURE_W + w];
                for &i in &identity {
                    crosses[i].row_at(y, dx, dy, &mut at[..w]);
                    for (acc, &a) in row.iter_mut().zip(&at) {
                        add(acc, &terms[i], a);
                    }
                }
                for (x, acc) in row.iter_mut().enumerate() {
                    let p = y * TEXTURE_W + x;
                    let r = p + dy * TEXTURE_W + dx;
                    for &i in &seeing[p] {
                        // Every term in seeing[p] shows p itself.
                        if r == p || terms[i].shows(r) {
                            add(acc, &terms[i], crosses[i].at_xy(x, y, dx, dy));
                        }
                    }
                }
            }
            out
        };
        let quad = entries(0, 0);
        let cross = [entries(1, 0), entries(0, 1)];
        Sums { seeing, quad, cross }
    }
}
