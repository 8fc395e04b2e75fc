//! The far views and the jump over every height a wall takes
//! ([`WALL_HEIGHTS`]), each as a few separable terms on the texture's own
//! grid.
//!
//! A far view and a jump are both selections of texture pixels seen through
//! a separable blur, so for one height h each is a Kronecker product
//! `X_h ⊗ Y_h` (columns ⊗ rows). Summing a group of heights, `Σ X_h ⊗ Y_h`
//! is taken as `(Σ X_h) ⊗ (Σ Y_h) / n` (exact when the heights' column
//! matrices agree): one term per group on the texture's grid, where a term
//! per height would cost a hundred times as much. Far views of walls below
//! [`EXACT_BELOW`] rows are the exception, a term each: few texture pixels
//! show in them, so they are cheap exactly and dear grouped.
//! The aliasing pattern of each height is its own — terms for four or ten
//! chosen heights lowered the error at those and left it at the others
//! (far walls 0.955x Floyd–Steinberg's at heights not chosen, against
//! 0.89x at the chosen ones) — so every height counts. The test
//! `the_grouped_terms_are_close_to_the_sum_over_heights` bounds the
//! approximation against the exact per-height sums.
//!
//! * **Far views**: `Σ_h |B_h (R_h s − F_h t)|² / n_h` with `F_h = Sc_h ⊗
//!   Sr_h` the wall at height h (its `far_width(h)` columns and h rows,
//!   [`far_cols`], [`far_rows`]), `B_h` the blur on that grid, `R_h s` the
//!   source area-averaged to it, taken as `F_h P s` with `P` a box the
//!   size of the group's walls ([`Shapes::far_targets`]).
//! * **Jump**: the wall at h and at h+1 brought back to the 80x160 grid
//!   ([`wall_on_texture_grid`]), `D_h = Sc_h⊗Sr_h − Sc_{h+1}⊗Sr_{h+1}`,
//!   seen through the still blur, against a flat wall `m` (the source's
//!   mean, `D_h m = 0`): `(m − t)ᵀ D_hᵀ G D_h (m − t)`, the texture's own
//!   flicker (`m` rather than 0 keeps it so where the cut bands are not
//!   exactly blind to a flat wall). Written as `D_h = ΔC ⊗ Sr_h + Sc_{h+1}
//!   ⊗ ΔR` (columns that move, rows that move; exact), each family is one
//!   Kronecker product per height; their cross product is left out.

use super::term::Band;
#[cfg(test)]
use super::term::gram_apply;
use crate::c64::{TEXTURE_H, TEXTURE_W};
use crate::far::{WALL_HEIGHTS, far_cols, far_rows, far_width, wall_on_texture_grid};
use std::sync::{Arc, Mutex};

/// The groups of heights whose jumps share one term (each `lo..hi`). Four
/// groups (16..32, 32..64, 64..100, 100..160) instead of two, on the 40
/// demo pictures at W = 1 with the wall terms of 2026-12-17 (far views
/// 3, jump 2.5 against the source's jump, structure 2;
/// `examples/wall_trial`): shimmer 1% higher (0.516
/// against 0.510), the other figures within 0.1%, and more time (`cargo
/// bench -- dbs-80x160`: greybrick, wood, letterK 182, 105, 87 ms against
/// 143, 74, 51).
pub(super) const GROUPS: [(u32, u32); 2] = [(16, 64), (64, 160)];

/// Far views below this height are a term each, exactly: a small wall
/// shows few texture pixels (a move touches it rarely), but its blur spans
/// many (a group's band, uncut, would be 121 x 255 pixels at 16 rows).
/// At 80 (the far groups 80..120 and 120..160 instead of 64..112 and
/// 112..160), on the 40 demo pictures at W = 1 with far views 4.5, jump
/// 2.6 and structure 3 (`examples/wall_trial`): FLIP 28 / still / far
/// walls / shimmer against Floyd–Steinberg 1.000 / 0.940 / 0.898 / 0.639,
/// against 0.998 / 0.938 / 0.900 / 0.670 at 64; and 27% more instructions
/// (callgrind, greybrick, wood and letterK at far views 4.75, jump 2.7,
/// structure 3.5).
pub(super) const EXACT_BELOW: u32 = 64;

/// Where a group's band is cut: entries below 5% of its largest. Against
/// a cut at 1%, on the 40 demo pictures at W = 1 with the wall terms of
/// 2026-12-17 (as for [`GROUPS`]; `examples/wall_trial`):
/// FLIP 28 0.3280 against 0.3281, blurred CIEDE2000 7.775 against 7.767,
/// far walls 8.364 against 8.355, shimmer 0.510 against 0.511; greybrick,
/// wood and letterK take 143, 74 and 51 ms against 191, 89 and 55 (`cargo
/// bench -- dbs-80x160`, one run after the other). At 10% the still picture
/// and far walls lose 0.5% (7.816, 8.400) for no more speed.
const BAND_CUT: f64 = 0.05;

/// The groups of far views at and above [`EXACT_BELOW`].
pub(super) const FAR_GROUPS: [(u32, u32); 2] = [(64, 112), (112, 160)];

/// One separable quadratic: `ax ⊗ ay` on the texture grid, with the weight
/// it carries in the mean over [`WALL_HEIGHTS`].
pub(super) struct Kron {
    pub(super) ax: Band,
    pub(super) ay: Band,
    pub(super) share: f64,
}

/// What depends only on the blur: the jump's terms, and each far-view
/// group's quadratic and its heights.
pub(super) struct Shapes {
    pub(super) jump: Vec<Kron>,
    pub(super) far: Vec<(Kron, Vec<u32>)>,
}

/// The shapes built so far, by the blur's bits ([`Shapes::get`]).
static KEPT: Mutex<Vec<(u64, Arc<Shapes>)>> = Mutex::new(Vec::new());

/// [`KEPT`], locked. A poisoned lock only means another search panicked
/// mid-build; the list itself is always whole.
fn shapes_kept() -> std::sync::MutexGuard<'static, Vec<(u64, Arc<Shapes>)>> {
    KEPT.lock().unwrap_or_else(|e| e.into_inner())
}

/// Grid point → (texture index, sign) entries.
type Sparse = Vec<Vec<(usize, f64)>>;

/// `Σ_{i,j} G[i][j] A[i][p] B[j][q]` into `out` (n x n), `G` a band on
/// the grid.
fn add_quad(g: &Band, a: &Sparse, b: &Sparse, scale: f64, out: &mut [f64], n: usize) {
    let n_grid = a.len();
    for (i, ai) in a.iter().enumerate() {
        if ai.is_empty() {
            continue;
        }
        let (lo, row) = g.row(i, n_grid);
        for (o, &gij) in row.iter().enumerate() {
            for &(p, sp) in ai {
                for &(q, sq) in &b[lo + o] {
                    out[p * n + q] += scale * gij * sp * sq;
                }
            }
        }
    }
}

fn select(map: &[usize]) -> Sparse {
    map.iter().map(|&t| vec![(t, 1.0)]).collect()
}

fn difference(m0: &[usize], m1: &[usize]) -> Sparse {
    m0.iter()
        .zip(m1)
        .map(|(&a, &b)| {
            if a == b {
                Vec::new()
            } else {
                vec![(a, 1.0), (b, -1.0)]
            }
        })
        .collect()
}

fn heights_of((lo, hi): (u32, u32)) -> Vec<u32> {
    WALL_HEIGHTS.clone().filter(|&k| k >= lo && k < hi).collect()
}

impl Shapes {
    fn build(sigma: f64) -> Shapes {
        let (w, h) = (TEXTURE_W, TEXTURE_H);
        let gx = Band::gram(w, sigma);
        let gy = Band::gram(h, 2.0 * sigma);
        let total = WALL_HEIGHTS.clone().count() as f64;
        let mut jump = Vec::new();
        let mut far = Vec::new();
        for group in GROUPS {
            let heights = heights_of(group);
            if heights.is_empty() {
                continue;
            }
            let n = heights.len() as f64;
            let (mut xv, mut yv) = (vec![0.0; w * w], vec![0.0; h * h]);
            let (mut xh, mut yh) = (vec![0.0; w * w], vec![0.0; h * h]);
            let mut moved = 0;
            for &k in &heights {
                // Rows that move: Sc_{h+1}ᵀ Gx Sc_{h+1} ⊗ ΔRᵀ Gy ΔR.
                let (c0, r0) = wall_on_texture_grid(k);
                let (c1, r1) = wall_on_texture_grid(k + 1);
                let s1 = select(&c1);
                add_quad(&gx, &s1, &s1, 1.0 / n, &mut xv, w);
                let dr = difference(&r0, &r1);
                add_quad(&gy, &dr, &dr, 1.0 / n, &mut yv, h);
                // Columns that move (when the width changes).
                if c0 != c1 {
                    moved += 1;
                    let dc = difference(&c0, &c1);
                    add_quad(&gx, &dc, &dc, 1.0, &mut xh, w);
                    let s0 = select(&r0);
                    add_quad(&gy, &s0, &s0, 1.0, &mut yh, h);
                }
            }
            jump.push(Kron {
                ax: Band::from_dense(w, &xv, BAND_CUT),
                ay: Band::from_dense(h, &yv, BAND_CUT),
                share: n / total,
            });
            if moved > 0 {
                let m = moved as f64;
                xh.iter_mut().for_each(|v| *v /= m);
                yh.iter_mut().for_each(|v| *v /= m);
                jump.push(Kron {
                    ax: Band::from_dense(w, &xh, BAND_CUT),
                    ay: Band::from_dense(h, &yh, BAND_CUT),
                    share: m / total,
                });
            }
        }
        for group in FAR_GROUPS {
            let heights = heights_of(group);
            let n = heights.len() as f64;
            let (mut xf, mut yf) = (vec![0.0; w * w], vec![0.0; h * h]);
            for &k in &heights {
                // The far view at k, each axis divided by its grid's size.
                let fw = far_width(k);
                let (bx, by) = (&Band::gram(fw, sigma), &Band::gram(k as usize, 2.0 * sigma));
                let (sc, sr) = (select(&far_cols(fw)), select(&far_rows(k)));
                add_quad(bx, &sc, &sc, 1.0 / (n * fw as f64), &mut xf, w);
                add_quad(by, &sr, &sr, 1.0 / k as f64, &mut yf, h);
            }
            yf.iter_mut().for_each(|v| *v /= n);
            far.push((
                Kron {
                    ax: Band::from_dense(w, &xf, BAND_CUT),
                    ay: Band::from_dense(h, &yf, BAND_CUT),
                    share: n / total,
                },
                heights,
            ));
        }
        Shapes { jump, far }
    }

    /// The shapes for blur σ `sigma`, built once per σ a process uses.
    pub(super) fn get(sigma: f64) -> Arc<Shapes> {
        let key = sigma.to_bits();
        let mut cache = shapes_kept();
        if let Some((_, s)) = cache.iter().find(|(k, _)| *k == key) {
            return s.clone();
        }
        let shapes = Arc::new(Shapes::build(sigma));
        cache.push((key, shapes.clone()));
        shapes
    }

    /// Keeps `shapes` as the ones for the blur whose bits are `key`, in
    /// place of any kept (`tables` restores them).
    pub(super) fn keep(key: u64, shapes: Shapes) {
        let mut cache = shapes_kept();
        cache.retain(|(k, _)| *k != key);
        cache.push((key, Arc::new(shapes)));
    }

    /// Forgets every blur's shapes (a test of those read back).
    #[cfg(test)]
    pub(super) fn forget_built() {
        shapes_kept().clear();
    }

    /// Every blur's shapes kept, by the blur's bits, in the order built.
    pub(super) fn all_kept() -> Vec<(u64, Arc<Shapes>)> {
        shapes_kept().clone()
    }

    /// Each far-view group's target on the texture grid: the source in
    /// the working space, box-filtered to the group's mean wall size (a
    /// `80/w` x `160/h` box, fractional at its ends). The far view of that
    /// is close to the source area-averaged to the wall, `F_h P s ≈ R_h s`,
    /// so each group is a true squared error, `(P s − t)ᵀ (ax ⊗ ay) (P s −
    /// t)`, that no texture can push below zero.
    pub(super) fn far_targets(&self, source: &[[f64; 3]]) -> Vec<Vec<[f64; 3]>> {
        self.far
            .iter()
            .map(|(_, heights)| {
                let n = heights.len() as f64;
                let h = heights.iter().map(|&k| k as f64).sum::<f64>() / n;
                let w = heights.iter().map(|&k| far_width(k) as f64).sum::<f64>() / n;
                let across = box_filter(source, (TEXTURE_W, TEXTURE_H), TEXTURE_W as f64 / w, (1, 0));
                box_filter(&across, (TEXTURE_W, TEXTURE_H), TEXTURE_H as f64 / h, (0, 1))
            })
            .collect()
    }
}

/// A centred box `width` samples wide (its two end taps fractional),
/// along the axis `(dx, dy)`, edges mirrored.
fn box_filter(g: &[[f64; 3]], (w, h): (usize, usize), width: f64, (dx, dy): (usize, usize)) -> Vec<[f64; 3]> {
    let r = ((width - 1.0) / 2.0).ceil().max(0.0) as i64;
    let taps: Vec<f64> = (-r..=r)
        .map(|d| (width / 2.0 - d.abs() as f64 + 0.5).clamp(0.0, 1.0))
        .collect();
    let total: f64 = taps.iter().sum();
    let mut out = vec![[0.0; 3]; w * h];
    for y in 0..h {
        for x in 0..w {
            let mut acc = [0.0; 3];
            for (i, &tap) in taps.iter().enumerate() {
                let d = i as i64 - r;
                let xx = crate::metrics::mirror(x as i64 + d * dx as i64, w as i64) as usize;
                let yy = crate::metrics::mirror(y as i64 + d * dy as i64, h as i64) as usize;
                let v = g[yy * w + xx];
                for k in 0..3 {
                    acc[k] += tap * v[k];
                }
            }
            out[y * w + x] = acc.map(|a| a / total);
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::dither::source::{Alpha, Fit, read_picture};
    use crate::dither::{self, Method, Mode, OnePass, Settings};

    fn quad_form(ax: &Band, ay: &Band, (w, h): (usize, usize), e: &[[f64; 3]]) -> f64 {
        let g = gram_apply(ax, ay, (w, h), e);
        e.iter()
            .zip(&g)
            .map(|(a, b)| a[0] * b[0] + a[1] * b[1] + a[2] * b[2])
            .sum()
    }

    /// The far views' and the jump's mean over every height, computed per
    /// height, and as the grouped terms give it.
    fn exact_and_grouped(src: &image::RgbImage, t: &[[f64; 3]]) -> ([f64; 2], [f64; 2]) {
        let shapes = Shapes::get(1.0);
        let work =
            |img: &image::RgbImage| -> Vec<[f64; 3]> { img.pixels().map(|p| p.0.map(f64::from)).collect() };
        let s = work(src);
        let total = WALL_HEIGHTS.clone().count() as f64;
        let (gx, gy) = (Band::gram(TEXTURE_W, 1.0), Band::gram(TEXTURE_H, 2.0));
        let (mut far, mut jump) = (0.0, 0.0);
        let mut grouped = [0.0; 2];
        for h in WALL_HEIGHTS {
            let w = far_width(h);
            let r = work(&crate::resample::area_average(src, w as u32, h));
            let (cols, rows) = (far_cols(w), far_rows(h));
            let e: Vec<[f64; 3]> = rows
                .iter()
                .flat_map(|&y| cols.iter().map(move |&x| (x, y)))
                .zip(&r)
                .map(|((x, y), rv)| {
                    let v = t[y * TEXTURE_W + x];
                    [rv[0] - v[0], rv[1] - v[1], rv[2] - v[2]]
                })
                .collect();
            let (bx, by) = (Band::gram(w, 1.0), Band::gram(h as usize, 2.0));
            let view = quad_form(&bx, &by, (w, h as usize), &e) / (w * h as usize) as f64 / total;
            far += view;
            // Below EXACT_BELOW the search's terms are these.
            if h < EXACT_BELOW {
                grouped[0] += view;
            }
            let (c0, r0) = wall_on_texture_grid(h);
            let (c1, r1) = wall_on_texture_grid(h + 1);
            let d: Vec<[f64; 3]> = (0..TEXTURE_H)
                .flat_map(|y| (0..TEXTURE_W).map(move |x| (x, y)))
                .map(|(x, y)| {
                    let at = |cx: usize, ry: usize| {
                        let i = ry * TEXTURE_W + cx;
                        [s[i][0] - t[i][0], s[i][1] - t[i][1], s[i][2] - t[i][2]]
                    };
                    let (a, b) = (at(c0[x], r0[y]), at(c1[x], r1[y]));
                    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
                })
                .collect();
            jump += quad_form(&gx, &gy, (TEXTURE_W, TEXTURE_H), &d) / (TEXTURE_W * TEXTURE_H) as f64 / total;
        }
        for ((kron, _), target) in shapes.far.iter().zip(shapes.far_targets(&s)) {
            let e: Vec<[f64; 3]> = target
                .iter()
                .zip(t)
                .map(|(a, b)| [a[0] - b[0], a[1] - b[1], a[2] - b[2]])
                .collect();
            grouped[0] += kron.share * quad_form(&kron.ax, &kron.ay, (TEXTURE_W, TEXTURE_H), &e);
        }
        let e: Vec<[f64; 3]> = s
            .iter()
            .zip(t)
            .map(|(a, b)| [a[0] - b[0], a[1] - b[1], a[2] - b[2]])
            .collect();
        for kron in &shapes.jump {
            grouped[1] += kron.share * quad_form(&kron.ax, &kron.ay, (TEXTURE_W, TEXTURE_H), &e)
                / (TEXTURE_W * TEXTURE_H) as f64;
        }
        ([far, jump], grouped)
    }

    /// The approximation's error bound: on one-pass dithers, and on the
    /// search's own result (which could exploit it), the grouped far views
    /// are within 15% of the per-height sum and the grouped jump within
    /// 30% (on greybrick: far views 4–13% low, jump 0–26% high), and they
    /// order the textures as the exact sums do.
    /// Exact and grouped sums of a texture: far views, jump.
    type Sums = ([f64; 2], [f64; 2]);

    #[test]
    fn the_grouped_terms_are_close_to_the_sum_over_heights() {
        let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("assets/greybrick.png");
        let src = read_picture(&path, Fit::Stretch, Alpha::Over([0; 3])).unwrap();
        let pens = Settings::default().pens;
        let one_pass = |method| {
            dither::dither(
                &src,
                &Settings {
                    mode: Mode::OnePass(OnePass {
                        method,
                        ..OnePass::default()
                    }),
                    pens,
                },
            )
        };
        let searched = crate::dither::dbs::search(
            &src,
            &pens,
            &crate::dither::dbs::Search {
                shimmer_weight: 1.0,
                ..Default::default()
            },
        )
        .0;
        let textures = [
            ("nearest", one_pass(Method::Nearest)),
            ("floyd-steinberg", one_pass(Method::FloydSteinberg)),
            ("bayer4", one_pass(Method::Bayer4)),
            ("dbs W=1", searched),
        ];
        let mut sums = Vec::new();
        for (name, tex) in &textures {
            let t: Vec<[f64; 3]> = tex
                .pens()
                .iter()
                .map(|&p| pens[p as usize].map(f64::from))
                .collect();
            let (exact, grouped) = exact_and_grouped(&src, &t);
            for (k, bound) in [(0, 0.15), (1, 0.30)] {
                let rel = (grouped[k] - exact[k]).abs() / exact[k];
                assert!(
                    rel <= bound,
                    "{name}: {} exact {:.1}, grouped {:.1}",
                    ["far", "jump"][k],
                    exact[k],
                    grouped[k]
                );
            }
            sums.push((exact, grouped));
        }
        for k in 0..2 {
            let order = |f: &dyn Fn(&Sums) -> f64| {
                let mut idx: Vec<usize> = (0..sums.len()).collect();
                idx.sort_by(|&a, &b| f(&sums[a]).total_cmp(&f(&sums[b])));
                idx
            };
            assert_eq!(order(&|s| s.0[k]), order(&|s| s.1[k]), "{}", ["far", "jump"][k]);
        }
    }
}
