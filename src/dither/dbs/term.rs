//! The objective's quadratic terms, `w · |B (target − V t)|²`: the banded
//! Gram matrices of the blur, the views (selections of texture pixels) and
//! the O(1) change of a term when one pixel changes (see `dbs`' module docs,
//! "The arithmetic").

use crate::c64::{TEXTURE_H, TEXTURE_W};
use crate::metrics::{gaussian, mirror};
use std::collections::HashMap;
use std::sync::Mutex;

/// The most bands [`Band::kept`] holds: the demo's wall setting uses 228
/// (both working spaces, the far views' grids, the heights' groups), the
/// still eye 6.
const BANDS_KEPT: usize = 1024;

/// A symmetric banded `n` x `n` matrix along one axis (`r` either side of
/// the diagonal): `BᵀB` of a mirrored-edge blur ([`Band::gram`]), or any
/// other ([`Band::from_dense`]).
#[derive(Clone)]
pub(super) struct Band {
    pub(super) r: usize,
    pub(super) m: Vec<f64>,
}

impl Band {
    /// The mirrored-edge blur of σ `sigma` over `n` samples as a dense
    /// matrix (row q: the weights output q reads), row-major.
    pub(super) fn blur_matrix(n: usize, sigma: f64) -> Vec<f64> {
        let k = gaussian(sigma);
        let kr = (k.len() / 2) as i64;
        let mut b = vec![0.0; n * n];
        for q in 0..n {
            for (o, &w) in k.iter().enumerate() {
                b[q * n + mirror(q as i64 + o as i64 - kr, n as i64) as usize] += w;
            }
        }
        b
    }

    /// The symmetric part of `B1ᵀB2` for two mirrored-edge blurs of `n`
    /// samples (σ `s1` and `s2`).
    pub(super) fn cross_gram(n: usize, s1: f64, s2: f64) -> Band {
        let key = vec![1, n as u64, s1.to_bits(), s2.to_bits()];
        Band::kept(key, || Band::build_cross_gram(n, s1, s2))
    }

    fn build_cross_gram(n: usize, s1: f64, s2: f64) -> Band {
        let (b1, b2) = (Band::blur_matrix(n, s1), Band::blur_matrix(n, s2));
        let mut m = vec![0.0; n * n];
        for q in 0..n {
            for i in 0..n {
                let a = b1[q * n + i];
                if a == 0.0 {
                    continue;
                }
                for j in 0..n {
                    m[i * n + j] += 0.5 * a * b2[q * n + j];
                    m[j * n + i] += 0.5 * a * b2[q * n + j];
                }
            }
        }
        Band::from_dense(n, &m, 0.0)
    }

    pub(super) fn gram(n: usize, sigma: f64) -> Band {
        Band::gram_after(n, &gaussian(sigma), &[1.0])
    }

    /// `BᵀB` for `B = K·D`: the mirrored-edge filter with kernel `d`, then
    /// the one with kernel `k` (each centred, odd length) over `n` samples.
    pub(super) fn gram_after(n: usize, k: &[f64], d: &[f64]) -> Band {
        let mut key = vec![0, n as u64, k.len() as u64];
        key.extend(k.iter().chain(d).map(|v| v.to_bits()));
        Band::kept(key, || Band::build_gram_after(n, k, d))
    }

    /// The band `build` makes, built once for each `key` (the kind, the
    /// size and the kernels' bits): a search builds the same few dozen for
    /// every picture. Past [`BANDS_KEPT`] the list starts again.
    fn kept(key: Vec<u64>, build: impl FnOnce() -> Band) -> Band {
        static KEPT: Mutex<Option<HashMap<Vec<u64>, Band>>> = Mutex::new(None);
        // A poisoned lock only means another search panicked; each entry
        // is inserted whole.
        let lock = || KEPT.lock().unwrap_or_else(|e| e.into_inner());
        if let Some(b) = lock().as_ref().and_then(|kept| kept.get(&key)) {
            return b.clone();
        }
        let band = build();
        let mut kept = lock();
        let kept = kept.get_or_insert_with(HashMap::new);
        if kept.len() >= BANDS_KEPT {
            kept.clear();
        }
        kept.insert(key, band.clone());
        band
    }

    fn build_gram_after(n: usize, k: &[f64], d: &[f64]) -> Band {
        let (kr, dr) = (k.len() / 2, d.len() / 2);
        let r = (2 * (kr + dr)).min(n - 1);
        let width = 2 * r + 1;
        let mut m = vec![0.0; n * width];
        // Which samples output q of a filter reads, merged into `row`.
        let add = |row: &mut Vec<(usize, f64)>, kernel: &[f64], q: usize, scale: f64| {
            let kr = kernel.len() / 2;
            for (o, &w) in kernel.iter().enumerate() {
                let p = mirror(q as i64 + o as i64 - kr as i64, n as i64) as usize;
                match row.iter_mut().find(|(i, _)| *i == p) {
                    Some(e) => e.1 += scale * w,
                    None => row.push((p, scale * w)),
                }
            }
        };
        let (mut mid, mut row) = (Vec::new(), Vec::new());
        for q in 0..n {
            // Row q of B: row q of K, each sample it reads through D.
            mid.clear();
            add(&mut mid, k, q, 1.0);
            row.clear();
            for &(p, w) in &mid {
                add(&mut row, d, p, w);
            }
            for &(i, wi) in &row {
                for &(j, wj) in &row {
                    m[i * width + j + r - i] += wi * wj;
                }
            }
        }
        Band { r, m }
    }

    /// `BᵀB / 2` for B a blur of σ `sigma_px` on the screen's pixels of a
    /// line of `n` texels each two pixels across (`2n` pixels, mirrored at
    /// the screen's edges): the eye sampled on the screen's grid, not the
    /// texel's. Halved so that it is a mean per texel, as [`Band::gram`] is.
    pub(super) fn gram_screen(n: usize, sigma_px: f64) -> Band {
        let key = vec![3, n as u64, sigma_px.to_bits()];
        Band::kept(key, || {
            let k = gaussian(sigma_px);
            let kr = (k.len() / 2) as i64;
            let px = 2 * n;
            // Row q of B: the texels pixel q's blur reads.
            let mut dense = vec![0.0; n * n];
            let mut row = vec![0.0; n];
            for q in 0..px {
                row.iter_mut().for_each(|v| *v = 0.0);
                for (o, &w) in k.iter().enumerate() {
                    let p = mirror(q as i64 + o as i64 - kr, px as i64) as usize;
                    row[p / 2] += w;
                }
                for i in (0..n).filter(|&i| row[i] != 0.0) {
                    for j in (0..n).filter(|&j| row[j] != 0.0) {
                        dense[i * n + j] += 0.5 * row[i] * row[j];
                    }
                }
            }
            Band::from_dense(n, &dense, 0.0)
        })
    }

    /// A symmetric `n` x `n` matrix (row-major), stored by its band: the
    /// radius is the farthest entry from the diagonal above `cut` times the
    /// largest (beyond it the band is taken as zero).
    pub(super) fn from_dense(n: usize, dense: &[f64], cut: f64) -> Band {
        let top = dense.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        let r = (0..n * n)
            .filter(|&k| dense[k].abs() > cut * top)
            .map(|k| (k / n).abs_diff(k % n))
            .max()
            .unwrap_or(0);
        let width = 2 * r + 1;
        let mut m = vec![0.0; n * width];
        for i in 0..n {
            for j in i.saturating_sub(r)..(i + r + 1).min(n) {
                m[i * width + j + r - i] = dense[i * n + j];
            }
        }
        Band { r, m }
    }

    #[inline]
    pub(super) fn at(&self, i: usize, j: usize) -> f64 {
        if i.abs_diff(j) > self.r {
            0.0
        } else {
            self.m[i * (2 * self.r + 1) + j + self.r - i]
        }
    }

    /// The nonzero columns of row i: (first column, values).
    #[inline]
    pub(super) fn row(&self, i: usize, n: usize) -> (usize, &[f64]) {
        let width = 2 * self.r + 1;
        let lo = i.saturating_sub(self.r);
        let hi = (i + self.r).min(n - 1);
        let base = i * width + lo + self.r - i;
        (lo, &self.m[base..base + hi - lo + 1])
    }
}

/// `(ay ⊗ ax) e` on a `gw` x `gh` grid, one axis at a time.
pub(super) fn gram_apply(ax: &Band, ay: &Band, dims: (usize, usize), e: &[[f64; 3]]) -> Vec<[f64; 3]> {
    gram_apply_n(ax, ay, dims, e)
}

/// [`gram_apply`] on one channel `k` of `e` (the others taken as zero and
/// left zero): a third of the work, the same sums.
fn gram_apply_channel(ax: &Band, ay: &Band, dims: (usize, usize), e: &[[f64; 3]], k: usize) -> Vec<[f64; 3]> {
    let one: Vec<[f64; 1]> = e.iter().map(|v| [v[k]]).collect();
    gram_apply_n(ax, ay, dims, &one)
        .into_iter()
        .map(|[v]| {
            let mut out = [0.0; 3];
            out[k] = v;
            out
        })
        .collect()
}

fn gram_apply_n<const C: usize>(
    ax: &Band,
    ay: &Band,
    (gw, gh): (usize, usize),
    e: &[[f64; C]],
) -> Vec<[f64; C]> {
    let mut across = vec![[0.0; C]; gw * gh];
    let rows: Vec<(usize, &[f64])> = (0..gw).map(|gx| ax.row(gx, gw)).collect();
    for gy in 0..gh {
        for (gx, &(lo, w)) in rows.iter().enumerate() {
            let mut acc = [0.0; C];
            for (i, &a) in w.iter().enumerate() {
                let v = e[gy * gw + lo + i];
                for k in 0..C {
                    acc[k] += a * v[k];
                }
            }
            across[gy * gw + gx] = acc;
        }
    }
    // Down the columns a grid row at a time: each output row gathers whole
    // rows of `across` (contiguous, so it vectorises), in the order of the
    // band's entries, so every sum is the one a column's dot product makes.
    let mut c = vec![[0.0; C]; gw * gh];
    let (across, row_len) = (across.as_flattened(), gw * C);
    for (gy, out) in c.as_flattened_mut().chunks_exact_mut(row_len).enumerate() {
        let (lo, w) = ay.row(gy, gh);
        for (i, &a) in w.iter().enumerate() {
            let from = &across[(lo + i) * row_len..(lo + i + 1) * row_len];
            for (o, &v) in out.iter_mut().zip(from) {
                *o += a * v;
            }
        }
    }
    c
}

/// `Σ_{g∈set} band(·, g)` over `n` samples, as (first index, values): the
/// band's own row when the set is one point (a view of the texture
/// itself), else summed into `buf`.
#[inline]
fn band_sum<'a>(band: &'a Band, set: &[u16], n: usize, buf: &'a mut Vec<f64>) -> (usize, &'a [f64]) {
    if let [g] = set {
        return band.row(*g as usize, n);
    }
    let lo = (set[0] as usize).saturating_sub(band.r);
    let hi = (set[set.len() - 1] as usize + band.r).min(n - 1);
    buf.clear();
    buf.resize(hi - lo + 1, 0.0);
    for &g in set {
        let (first, w) = band.row(g as usize, n);
        for (i, &a) in w.iter().enumerate() {
            buf[first + i - lo] += a;
        }
    }
    (lo, buf)
}

/// One selection of texture pixels onto a term's grid, with a sign.
pub(super) struct Part {
    pub(super) sign: f64,
    /// Grid column → texture column, grid row → texture row.
    pub(super) col_map: Vec<usize>,
    pub(super) row_map: Vec<usize>,
    /// Texture column → the grid columns showing it; rows likewise.
    pub(super) cols: Vec<Vec<u16>>,
    pub(super) rows: Vec<Vec<u16>>,
}

impl Part {
    pub(super) fn new(sign: f64, col_map: Vec<usize>, row_map: Vec<usize>) -> Part {
        let invert = |map: &[usize], n: usize| {
            let mut v = vec![Vec::new(); n];
            for (g, &t) in map.iter().enumerate() {
                v[t].push(g as u16);
            }
            v
        };
        Part {
            sign,
            cols: invert(&col_map, TEXTURE_W),
            rows: invert(&row_map, TEXTURE_H),
            col_map,
            row_map,
        }
    }
}

/// A term's `(VᵀBᵀBV)_pr` for r = p, its right and its lower neighbour
/// ([`Term::crosses`]).
pub(super) struct Crosses {
    pairs: Vec<CrossPair>,
}

/// Two parts' factors: `sx[d][x]` across from column x to x + d, `sy[d][y]`
/// down from row y to y + d.
struct CrossPair {
    sign: f64,
    sx: [Vec<f64>; 2],
    sy: [Vec<f64>; 2],
}

impl Crosses {
    /// [`Crosses::at_xy`] of every pixel of row `py` from the left, one
    /// per item of `out`, each summed as `at_xy` sums it.
    #[inline]
    pub(super) fn row_at(&self, py: usize, dx: usize, dy: usize, out: &mut [f64]) {
        out.fill(0.0);
        for pair in &self.pairs {
            let sy = pair.sy[dy][py];
            for (o, &sx) in out.iter_mut().zip(&pair.sx[dx]) {
                if sx != 0.0 {
                    *o += pair.sign * sx * sy;
                }
            }
        }
    }

    /// [`Term::cross`] of the pixel in column `px`, row `py` and the one
    /// `dx` across and `dy` down from it (each 0 or 1, not both 1).
    #[inline]
    pub(super) fn at_xy(&self, px: usize, py: usize, dx: usize, dy: usize) -> f64 {
        debug_assert!(dx + dy <= 1);
        let mut sum = 0.0;
        for pair in &self.pairs {
            let sx = pair.sx[dx][px];
            if sx == 0.0 {
                continue;
            }
            sum += pair.sign * sx * pair.sy[dy][py];
        }
        sum
    }
}

/// One quadratic term of the objective.
pub(super) struct Term {
    pub(super) gw: usize,
    pub(super) gh: usize,
    pub(super) ax: Band,
    pub(super) ay: Band,
    pub(super) weight: f64,
    pub(super) parts: Vec<Part>,
    /// target − V t, on the grid, as the term is built (the search drops
    /// it once it has the objective at the start).
    pub(super) e: Vec<[f64; 3]>,
    /// BᵀB e.
    pub(super) c: Vec<[f64; 3]>,
    /// The view is the texture itself: the search adds its `c` into one
    /// shared field at the start and drops its `e` and `c`.
    pub(super) identity: bool,
    /// The working-space channels this term measures (1) and ignores (0):
    /// an eye that blurs each channel by its own amount is one term per
    /// channel.
    pub(super) mask: [f64; 3],
    /// The one channel of the mask, when it has one.
    channel: Option<usize>,
    /// Buffers `apply` reuses.
    pub(super) scratch: [Vec<f64>; 3],
}

impl Term {
    #[allow(clippy::too_many_arguments)]
    pub(super) fn new(
        (gw, gh): (usize, usize),
        sigma: f64,
        weight: f64,
        parts: Vec<Part>,
        target: Vec<[f64; 3]>,
        t: &[u8],
        pens: &[[f64; 3]; 4],
        mask: [f64; 3],
    ) -> Term {
        let bands = (Band::gram(gw, sigma), Band::gram(gh, 2.0 * sigma));
        Term::with_bands((gw, gh), bands, weight, parts, target, t, pens, mask)
    }

    /// A term whose `BᵀB` is `ax ⊗ ay`, any two symmetric banded matrices.
    #[allow(clippy::too_many_arguments)]
    pub(super) fn with_bands(
        (gw, gh): (usize, usize),
        (ax, ay): (Band, Band),
        weight: f64,
        parts: Vec<Part>,
        target: Vec<[f64; 3]>,
        t: &[u8],
        pens: &[[f64; 3]; 4],
        mask: [f64; 3],
    ) -> Term {
        let mut e: Vec<[f64; 3]> = target
            .into_iter()
            .map(|v| [v[0] * mask[0], v[1] * mask[1], v[2] * mask[2]])
            .collect();
        for part in &parts {
            for (gy, &ty) in part.row_map.iter().enumerate() {
                for (gx, &tx) in part.col_map.iter().enumerate() {
                    let p = pens[t[ty * TEXTURE_W + tx] as usize];
                    let v = &mut e[gy * gw + gx];
                    for k in 0..3 {
                        v[k] -= part.sign * p[k] * mask[k];
                    }
                }
            }
        }
        let channel = match mask.iter().filter(|&&m| m != 0.0).count() {
            1 => mask.iter().position(|&m| m != 0.0),
            _ => None,
        };
        let c = match channel {
            Some(k) => gram_apply_channel(&ax, &ay, (gw, gh), &e, k),
            None => gram_apply(&ax, &ay, (gw, gh), &e),
        };
        let mut term = Term {
            gw,
            gh,
            ax,
            ay,
            weight,
            parts,
            e,
            c,
            identity: false,
            mask,
            channel,
            scratch: Default::default(),
        };
        term.identity = term.parts.len() == 1
            && term.parts[0].sign == 1.0
            && (gw, gh) == (TEXTURE_W, TEXTURE_H)
            && term.parts[0].col_map.iter().enumerate().all(|(i, &v)| i == v)
            && term.parts[0].row_map.iter().enumerate().all(|(i, &v)| i == v);
        term
    }

    /// Whether texture pixel p is in the view at all (a far view shows a
    /// few of them): if not, the term neither sees nor feels a change at p.
    #[inline]
    pub(super) fn shows(&self, p: usize) -> bool {
        let (x, y) = (p % TEXTURE_W, p / TEXTURE_W);
        self.identity
            || self
                .parts
                .iter()
                .any(|part| !part.rows[y].is_empty() && !part.cols[x].is_empty())
    }

    /// (VᵀBᵀBV)_pr, one pixel pair at a time: what [`Term::crosses`]
    /// gives for all of them (the tests hold the two to the same bits).
    #[cfg(test)]
    pub(super) fn cross(&self, p: usize, r: usize) -> f64 {
        let (px, py, rx, ry) = (p % TEXTURE_W, p / TEXTURE_W, r % TEXTURE_W, r / TEXTURE_W);
        let mut sum = 0.0;
        for a in &self.parts {
            for b in &self.parts {
                let sx: f64 = a.cols[px]
                    .iter()
                    .flat_map(|&i| b.cols[rx].iter().map(move |&j| (i, j)))
                    .map(|(i, j)| self.ax.at(i as usize, j as usize))
                    .sum();
                if sx == 0.0 {
                    continue;
                }
                let sy: f64 = a.rows[py]
                    .iter()
                    .flat_map(|&i| b.rows[ry].iter().map(move |&j| (i, j)))
                    .map(|(i, j)| self.ay.at(i as usize, j as usize))
                    .sum();
                sum += a.sign * b.sign * sx * sy;
            }
        }
        sum
    }

    /// [`Term::cross`] for every pixel and its right and lower neighbour
    /// at once: the across and down factors of each pair of parts, which
    /// depend on a pixel's column or row alone, summed once per column
    /// and row rather than once per pixel (the same sums in the same
    /// order, so the same bits).
    pub(super) fn crosses(&self) -> Crosses {
        let mut pairs = Vec::with_capacity(self.parts.len() * self.parts.len());
        for a in &self.parts {
            for b in &self.parts {
                let sx = |px: usize, rx: usize| -> f64 {
                    a.cols[px]
                        .iter()
                        .flat_map(|&i| b.cols[rx].iter().map(move |&j| (i, j)))
                        .map(|(i, j)| self.ax.at(i as usize, j as usize))
                        .sum()
                };
                let sy = |py: usize, ry: usize| -> f64 {
                    a.rows[py]
                        .iter()
                        .flat_map(|&i| b.rows[ry].iter().map(move |&j| (i, j)))
                        .map(|(i, j)| self.ay.at(i as usize, j as usize))
                        .sum()
                };
                let next = |n: usize, f: &dyn Fn(usize, usize) -> f64| -> Vec<f64> {
                    (0..n)
                        .map(|i| if i + 1 < n { f(i, i + 1) } else { 0.0 })
                        .collect()
                };
                pairs.push(CrossPair {
                    sign: a.sign * b.sign,
                    sx: [(0..TEXTURE_W).map(|x| sx(x, x)).collect(), next(TEXTURE_W, &sx)],
                    sy: [(0..TEXTURE_H).map(|y| sy(y, y)).collect(), next(TEXTURE_H, &sy)],
                });
            }
        }
        Crosses { pairs }
    }

    /// (Vᵀc)_p, for a term whose view is not the texture itself (those
    /// share the search's one field).
    #[inline]
    pub(super) fn lin(&self, p: usize) -> [f64; 3] {
        debug_assert!(
            !self.identity,
            "an identity term's field is the search's shared one"
        );
        let (x, y) = (p % TEXTURE_W, p / TEXTURE_W);
        let mut acc = [0.0; 3];
        for part in &self.parts {
            for &gy in &part.rows[y] {
                for &gx in &part.cols[x] {
                    let v = self.c[gy as usize * self.gw + gx as usize];
                    for k in 0..3 {
                        acc[k] += part.sign * v[k];
                    }
                }
            }
        }
        acc
    }

    /// Texture pixel p changes by d: `c` ([`Term::spread`]). Not `e`: the
    /// search needs it only for the objective at the start, and drops it
    /// then (after it, the objective is the sum of the moves' changes).
    #[inline]
    pub(super) fn apply(&mut self, p: usize, d: [f64; 3]) {
        let d = self.masked(d);
        let mut c = std::mem::take(&mut self.c);
        self.spread(&mut c, p, d, 1.0);
        self.c = c;
    }

    /// `d` with the channels outside the mask zeroed.
    #[inline]
    pub(super) fn masked(&self, d: [f64; 3]) -> [f64; 3] {
        let m = self.mask;
        [d[0] * m[0], d[1] * m[1], d[2] * m[2]]
    }

    /// Subtracts `scale · BᵀB V d_p` from `c`, a field on this term's grid:
    /// the change of its `c` when texture pixel p changes by `d` (masked
    /// already), times `scale`. A part shows p at a block of grid points
    /// (rows R x columns C); `BᵀB` is separable, so c changes by the outer
    /// product of `Σ_{Y∈R} ay(·, Y)` and `Σ_{X∈C} ax(·, X)`.
    #[inline]
    pub(super) fn spread(&mut self, c: &mut [[f64; 3]], p: usize, d: [f64; 3], scale: f64) {
        let (x, y) = (p % TEXTURE_W, p / TEXTURE_W);
        let (gw, gh) = (self.gw, self.gh);
        let [mut u, mut v, mut profile] = std::mem::take(&mut self.scratch);
        let c = c.as_flattened_mut();
        for part in &self.parts {
            let (rows, cols) = (&part.rows[y], &part.cols[x]);
            if rows.is_empty() || cols.is_empty() {
                continue;
            }
            let s = part.sign * scale;
            let (ylo, u) = band_sum(&self.ay, rows, gh, &mut u);
            let (xlo, v) = band_sum(&self.ax, cols, gw, &mut v);
            if let Some(k) = self.channel {
                // One channel: a third of the work, strided.
                let dk = s * d[k];
                for (j, &ay) in u.iter().enumerate() {
                    let start = 3 * ((ylo + j) * gw + xlo) + k;
                    for (i, &ax) in v.iter().enumerate() {
                        c[start + 3 * i] -= ay * (dk * ax);
                    }
                }
                continue;
            }
            // The row profile with the channels interleaved as c stores
            // them: each grid row is then one contiguous axpy, which
            // vectorises (a third faster than the per-channel loop).
            profile.clear();
            profile.extend(v.iter().flat_map(|&ax| d.map(|dk| s * dk * ax)));
            for (j, &ay) in u.iter().enumerate() {
                let start = 3 * ((ylo + j) * gw + xlo);
                for (cv, &pv) in c[start..start + profile.len()].iter_mut().zip(&profile) {
                    *cv -= ay * pv;
                }
            }
        }
        self.scratch = [u, v, profile];
    }

    /// eᵀBᵀBe, weighted.
    #[inline]
    pub(super) fn value(&self) -> f64 {
        self.weight
            * self
                .e
                .iter()
                .zip(&self.c)
                .map(|(e, c)| e[0] * c[0] + e[1] * c[1] + e[2] * c[2])
                .sum::<f64>()
    }
}
