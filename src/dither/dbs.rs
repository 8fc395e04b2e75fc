//! `-a dbs`: direct binary search (Analoui and Allebach 1992; Lieberman and
//! Allebach 1997), the halftoning quality reference, for four pens.
//!
//! Not in the seed: its `dither_test.m` (appendix A.2) has one-pass kernels
//! only, and it complains that dithered textures shimmer when the blaster
//! scales them. With 12,800 pixels and four pens a texture can be searched
//! for instead: start from a one-pass dither, then change pixels (and swap
//! neighbours) while the error the eye sees goes down.
//!
//! # The objective
//! A sum of quadratic terms, each `w · |B (target − V t)|²`: `t` the texture
//! in the working space, `V` a linear view of it (a selection of texture
//! pixels), `B` the eye's blur on the view's grid ([`metrics::gaussian`], σ
//! texels across and 2σ rows down — the same length on screen, since a
//! multicolor pixel is twice as wide as a row is tall — with mirrored edges
//! exactly as the report's scoring blurs).
//!
//! * **static**: the texture itself against the source (weight 1);
//! * **far views** (`--shimmer-weight W` > 0): the texture as the blaster
//!   shows a face-on wall at each of [`FAR_HEIGHTS`] — its height table's
//!   rows, the engine's columns — against the source area-averaged to that
//!   size, so far walls look like the picture;
//! * **the steps**: neighbouring rows (and columns) of the texture
//!   differenced, against the source's own differences, blurred only by
//!   `STEP_BLUR` of σ. Stepping from a wall of height h to h+1 moves some
//!   screen rows on to the next texture row; over all heights every row
//!   boundary is crossed about equally, so this one term stands for the
//!   jump at every height — what the report's shimmer measures. (Penalising
//!   the jump between walls h and h+1 directly, for ten or sixty chosen
//!   heights, lowered the shimmer at those heights and raised it at the
//!   others: the aliasing pattern of each height is its own.)
//!
//! Each term's squared error is a mean per grid pixel; the far views share
//! weight `W` (averaged over the heights) and the steps weight `W · JUMP`
//! (three quarters to rows, a quarter to columns). The working space is YCbCr (ITU-R BT.601, full range, equal
//! weights): a fixed linear map of sRGB in which blurred squared error
//! tracks the report's blurred CIEDE2000 better than sRGB does. Without the
//! shimmer terms a second search runs in CIELAB linearised at the picture's
//! mean colour (the sRGB → CIELAB Jacobian there), and the result with the
//! lower blurred CIEDE2000 is kept: each space wins on about half of the
//! demo's pictures, and the pair lowers the mean by a further 2.4 points of
//! the 13% gain over Floyd–Steinberg (README, "Optimising dither").
//!
//! # The arithmetic
//! Each term keeps `e = target − V t` and its correlation `c = Aᵀ… = BᵀB e`
//! (`BᵀB` is separable and banded: one matrix per axis). Changing pixel p by
//! `d` (the difference of two pens) changes the term by
//! `w (−2 d·(Vᵀc)_p + |d|² (VᵀBᵀBV)_pp)`: O(1) per alternative pen.
//! Swapping p and a neighbour r adds the cross term `(VᵀBᵀBV)_pr`.
//! Accepting a move updates `e` at the view pixels p appears in and `c`
//! within the band around them.
//!
//! # The search
//! Raster passes; at each pixel the best of the three other pens and of
//! swaps with the right and lower neighbour is taken if it lowers the
//! objective (ties: the first found, pens in order, toggles before swaps).
//! The objective falls with every accepted move, so the search ends; it
//! stops when a pass changes nothing or after `max_passes`. Serial and in a
//! fixed order: the same bytes on every machine and thread count.

use super::{Method, Mode, Settings, Textbook};
use crate::c64::bitmap::Texture;
use crate::c64::palette::Rgb;
use crate::c64::{TEXTURE_H, TEXTURE_W};
use crate::far::{FAR_HEIGHTS, far_cols, far_rows, far_width};
use crate::metrics::{self, Grid, gaussian, mirror};
use palette::color_difference::Ciede2000;

/// The search's options.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Search {
    /// σ of the eye's blur, in multicolor pixels (σ texels across, 2σ rows
    /// down).
    pub blur: f64,
    /// Upper bound on raster passes.
    pub max_passes: u32,
    /// Weight of the far views and the jump (0: the static picture alone).
    pub shimmer_weight: f64,
    /// The one-pass algorithm the search starts from.
    pub start: Method,
}

impl Search {
    /// Default σ: the report's eye ([`crate::metrics::EYE_SIGMA`]).
    pub const BLUR: f64 = 1.0;
    /// Default pass bound.
    pub const MAX_PASSES: u32 = 16;
}

impl Default for Search {
    fn default() -> Self {
        Search {
            blur: Search::BLUR,
            max_passes: Search::MAX_PASSES,
            shimmer_weight: 0.0,
            start: Method::Atkinson,
        }
    }
}

/// The steps' weight relative to the far views'.
pub const JUMP: f64 = 0.3;

/// The vertical steps' share of the steps' weight (rows drop as walls
/// shrink; columns only every other height).
pub const VERTICAL: f64 = 0.75;

/// The steps' blur, as a fraction of `--blur`: a far wall is seen nearly
/// unblurred (its rows are four times as far apart at 40 rows high).
pub const STEP_BLUR: f64 = 0.25;

/// sRGB to YCbCr (ITU-R BT.601, full range), the working space.
const YCBCR: [[f64; 3]; 3] = [
    [0.299, 0.587, 0.114],
    [-0.168_736, -0.331_264, 0.5],
    [0.5, -0.418_688, -0.081_312],
];

fn apply3(m: &[[f64; 3]; 3], c: [f64; 3]) -> [f64; 3] {
    m.map(|row| row[0] * c[0] + row[1] * c[1] + row[2] * c[2])
}

/// `BᵀB` of a mirrored-edge blur along one axis of `n` samples: symmetric
/// and banded (`r` either side of the diagonal).
struct Band {
    r: usize,
    m: Vec<f64>,
}

impl Band {
    fn gram(n: usize, sigma: f64) -> Band {
        let k = gaussian(sigma);
        let kr = k.len() / 2;
        let r = (2 * kr).min(n - 1);
        let width = 2 * r + 1;
        let mut m = vec![0.0; n * width];
        let mut row: Vec<(usize, f64)> = Vec::with_capacity(k.len());
        for q in 0..n {
            // Row q of B: which samples output q reads, merged.
            row.clear();
            for (o, &w) in k.iter().enumerate() {
                let p = mirror(q as i64 + o as i64 - kr as i64, n as i64) as usize;
                match row.iter_mut().find(|(i, _)| *i == p) {
                    Some(e) => e.1 += w,
                    None => row.push((p, w)),
                }
            }
            for &(i, wi) in &row {
                for &(j, wj) in &row {
                    m[i * width + j + r - i] += wi * wj;
                }
            }
        }
        Band { r, m }
    }

    #[inline]
    fn at(&self, i: usize, j: usize) -> f64 {
        if i.abs_diff(j) > self.r {
            0.0
        } else {
            self.m[i * (2 * self.r + 1) + j + self.r - i]
        }
    }

    /// The nonzero columns of row i: (first column, values).
    #[inline]
    fn row(&self, i: usize, n: usize) -> (usize, &[f64]) {
        let width = 2 * self.r + 1;
        let lo = i.saturating_sub(self.r);
        let hi = (i + self.r).min(n - 1);
        let base = i * width + lo + self.r - i;
        (lo, &self.m[base..base + hi - lo + 1])
    }
}

/// One selection of texture pixels onto a term's grid, with a sign.
struct Part {
    sign: f64,
    /// Grid column → texture column, grid row → texture row.
    col_map: Vec<usize>,
    row_map: Vec<usize>,
    /// Texture column → the grid columns showing it; rows likewise.
    cols: Vec<Vec<u16>>,
    rows: Vec<Vec<u16>>,
}

impl Part {
    fn new(sign: f64, col_map: Vec<usize>, row_map: Vec<usize>) -> Part {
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

/// One quadratic term of the objective.
struct Term {
    gw: usize,
    gh: usize,
    ax: Band,
    ay: Band,
    weight: f64,
    parts: Vec<Part>,
    /// target − V t, on the grid.
    e: Vec<[f64; 3]>,
    /// BᵀB e.
    c: Vec<[f64; 3]>,
    /// (VᵀBᵀBV)_pp for every texture pixel p.
    quad: Vec<f64>,
    /// The view is the texture itself (the static term): `lin` is `c`.
    identity: bool,
    /// Buffers `apply` reuses.
    scratch: [Vec<f64>; 3],
}

impl Term {
    fn new(
        (gw, gh): (usize, usize),
        sigma: f64,
        weight: f64,
        parts: Vec<Part>,
        target: Vec<[f64; 3]>,
        t: &[u8],
        pens: &[[f64; 3]; 4],
    ) -> Term {
        let ax = Band::gram(gw, sigma);
        let ay = Band::gram(gh, 2.0 * sigma);
        let mut e = target;
        for part in &parts {
            for (gy, &ty) in part.row_map.iter().enumerate() {
                for (gx, &tx) in part.col_map.iter().enumerate() {
                    let p = pens[t[ty * TEXTURE_W + tx] as usize];
                    let v = &mut e[gy * gw + gx];
                    for k in 0..3 {
                        v[k] -= part.sign * p[k];
                    }
                }
            }
        }
        // c = (Ay ⊗ Ax) e, one axis at a time.
        let mut across = vec![[0.0; 3]; gw * gh];
        for gy in 0..gh {
            for gx in 0..gw {
                let (lo, w) = ax.row(gx, gw);
                let mut acc = [0.0; 3];
                for (i, &a) in w.iter().enumerate() {
                    let v = e[gy * gw + lo + i];
                    for k in 0..3 {
                        acc[k] += a * v[k];
                    }
                }
                across[gy * gw + gx] = acc;
            }
        }
        let mut c = vec![[0.0; 3]; gw * gh];
        for gy in 0..gh {
            let (lo, w) = ay.row(gy, gh);
            for gx in 0..gw {
                let mut acc = [0.0; 3];
                for (i, &a) in w.iter().enumerate() {
                    let v = across[(lo + i) * gw + gx];
                    for k in 0..3 {
                        acc[k] += a * v[k];
                    }
                }
                c[gy * gw + gx] = acc;
            }
        }
        let mut term = Term {
            gw,
            gh,
            ax,
            ay,
            weight,
            parts,
            e,
            c,
            quad: Vec::new(),
            identity: false,
            scratch: Default::default(),
        };
        term.identity = term.parts.len() == 1
            && term.parts[0].sign == 1.0
            && (gw, gh) == (TEXTURE_W, TEXTURE_H)
            && term.parts[0].col_map.iter().enumerate().all(|(i, &v)| i == v)
            && term.parts[0].row_map.iter().enumerate().all(|(i, &v)| i == v);
        term.quad = (0..TEXTURE_W * TEXTURE_H).map(|p| term.cross(p, p)).collect();
        term
    }

    /// (VᵀBᵀBV)_pr.
    fn cross(&self, p: usize, r: usize) -> f64 {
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

    /// (Vᵀc)_p.
    #[inline]
    fn lin(&self, p: usize) -> [f64; 3] {
        if self.identity {
            return self.c[p];
        }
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

    /// Texture pixel p changes by d. A part shows p at a block of grid
    /// points (rows R x columns C); `BᵀB` is separable, so c changes by the
    /// outer product of `Σ_{Y∈R} ay(·, Y)` and `Σ_{X∈C} ax(·, X)`.
    fn apply(&mut self, p: usize, d: [f64; 3]) {
        let (x, y) = (p % TEXTURE_W, p / TEXTURE_W);
        let (gw, gh) = (self.gw, self.gh);
        let [mut u, mut v, mut profile] = std::mem::take(&mut self.scratch);
        for part in &self.parts {
            let (rows, cols) = (&part.rows[y], &part.cols[x]);
            if rows.is_empty() || cols.is_empty() {
                continue;
            }
            let s = part.sign;
            for &gy in rows {
                for &gx in cols {
                    let v = &mut self.e[gy as usize * gw + gx as usize];
                    for k in 0..3 {
                        v[k] -= s * d[k];
                    }
                }
            }
            let sum = |band: &Band, set: &[u16], n: usize, buf: &mut Vec<f64>| -> usize {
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
                lo
            };
            let ylo = sum(&self.ay, rows, gh, &mut u);
            let xlo = sum(&self.ax, cols, gw, &mut v);
            // The row profile with the channels interleaved as c stores
            // them: each grid row is then one contiguous axpy, which
            // vectorises (a third faster than the per-channel loop).
            profile.clear();
            profile.extend(v.iter().flat_map(|&ax| d.map(|dk| s * dk * ax)));
            let c = self.c.as_flattened_mut();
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
    fn value(&self) -> f64 {
        self.weight
            * self
                .e
                .iter()
                .zip(&self.c)
                .map(|(e, c)| e[0] * c[0] + e[1] * c[1] + e[2] * c[2])
                .sum::<f64>()
    }
}

/// What the search did.
#[derive(Debug, Clone, PartialEq)]
pub struct Stats {
    /// The objective at the start and after each pass.
    pub objective: Vec<f64>,
    /// Moves accepted in each pass.
    pub moves: Vec<usize>,
}

/// The search from a 80x160 sRGB source; see the module docs.
pub fn search(src: &image::RgbImage, pens: &[Rgb; 4], s: &Search) -> (Texture, Stats) {
    if s.shimmer_weight > 0.0 {
        return search_in(src, pens, s, &YCBCR);
    }
    // The static picture alone: also search in CIELAB linearised at the
    // picture's mean colour, and keep whichever the eye's measure prefers.
    // The two searches are independent: side by side on two cores (which
    // cannot change either result).
    let source: Grid = src.pixels().map(|p| p.0.map(f64::from)).collect();
    let mut mean = [0.0; 3];
    for p in &source {
        for k in 0..3 {
            mean[k] += p[k] / source.len() as f64;
        }
    }
    let (ycbcr, lab) = rayon::join(
        || search_in(src, pens, s, &YCBCR),
        || search_in(src, pens, s, &lab_jacobian(mean)),
    );
    // Scored as the report scores (blurred CIEDE2000), on every other pixel
    // of every other row of the blurred pictures: the blur makes that a
    // close estimate at a quarter of the cost.
    let sample = |g: &Grid| -> Vec<[f64; 3]> {
        let b = metrics::blur(g, metrics::EYE_SIGMA);
        (0..TEXTURE_H)
            .step_by(2)
            .flat_map(|y| (0..TEXTURE_W).step_by(2).map(move |x| y * TEXTURE_W + x))
            .map(|i| b[i])
            .collect()
    };
    let reference: Vec<_> = sample(&source).into_iter().map(metrics::lab).collect();
    let score = |t: &Texture| -> f64 {
        let g: Grid = t
            .pens()
            .iter()
            .map(|&p| pens[p as usize].map(f64::from))
            .collect();
        sample(&g)
            .into_iter()
            .zip(&reference)
            .map(|(c, r)| metrics::lab(c).difference(*r))
            .sum()
    };
    if score(&lab.0) < score(&ycbcr.0) {
        lab
    } else {
        ycbcr
    }
}

/// The Jacobian of sRGB (0..255) → CIELAB at `c`, by central differences of
/// one level: distances after it are CIELAB distances near `c`.
fn lab_jacobian(c: [f64; 3]) -> [[f64; 3]; 3] {
    let f = |c: [f64; 3]| {
        let l = metrics::lab(c);
        [l.l, l.a, l.b]
    };
    let mut j = [[0.0; 3]; 3];
    for k in 0..3 {
        let (mut a, mut b) = (c, c);
        a[k] += 1.0;
        b[k] -= 1.0;
        let (fa, fb) = (f(a), f(b));
        for r in 0..3 {
            j[r][k] = (fa[r] - fb[r]) / 2.0;
        }
    }
    j
}

/// [`search`] with squared error measured after the linear map `space`.
pub fn search_in(
    src: &image::RgbImage,
    pens: &[Rgb; 4],
    s: &Search,
    space: &[[f64; 3]; 3],
) -> (Texture, Stats) {
    search_core(src, pens, s, space, true)
}

/// [`search_in`], skipping the 8x8 blocks nothing near has changed when
/// `skip` (the test that skipping changes nothing turns it off).
fn search_core(
    src: &image::RgbImage,
    pens: &[Rgb; 4],
    s: &Search,
    space: &[[f64; 3]; 3],
    skip: bool,
) -> (Texture, Stats) {
    let to_work = |c: [f64; 3]| apply3(space, c);
    let start = super::dither(
        src,
        &Settings {
            mode: Mode::Textbook(Textbook {
                method: s.start,
                ..Textbook::default()
            }),
            pens: *pens,
        },
    );
    let mut t = start.pens().to_vec();
    let pw: [[f64; 3]; 4] = pens.map(|p| to_work(p.map(f64::from)));
    let work = |img: &image::RgbImage| -> Vec<[f64; 3]> {
        img.pixels().map(|p| to_work(p.0.map(f64::from))).collect()
    };
    let source = work(src);
    let identity = |n: usize| (0..n).collect::<Vec<_>>();
    let n_static = (TEXTURE_W * TEXTURE_H) as f64;
    let mut terms = vec![Term::new(
        (TEXTURE_W, TEXTURE_H),
        s.blur,
        1.0 / n_static,
        vec![Part::new(1.0, identity(TEXTURE_W), identity(TEXTURE_H))],
        source.clone(),
        &t,
        &pw,
    )];
    if s.shimmer_weight > 0.0 {
        for h in FAR_HEIGHTS {
            let w = far_width(h);
            let target = work(&crate::resample::area_average(src, w as u32, h));
            let n = (w * h as usize) as f64;
            terms.push(Term::new(
                (w, h as usize),
                s.blur,
                s.shimmer_weight / (FAR_HEIGHTS.len() as f64 * n),
                vec![Part::new(1.0, far_cols(w), far_rows(h))],
                target,
                &t,
                &pw,
            ));
        }
        // The steps: neighbouring rows (and columns) differenced. Stepping
        // from a wall of height h to h+1 moves some screen rows on to the
        // next texture row; over all heights, every row boundary is crossed
        // about equally, so the jump is, on average, the difference of
        // neighbouring rows as a far wall shows it: barely blurred.
        let steps = [
            (TEXTURE_W, TEXTURE_H - 1, (0, 1), VERTICAL),
            (TEXTURE_W - 1, TEXTURE_H, (1, 0), 1.0 - VERTICAL),
        ];
        for (gw, gh, (dx, dy), share) in steps {
            let parts = vec![
                Part::new(1.0, (dx..gw + dx).collect(), (dy..gh + dy).collect()),
                Part::new(-1.0, (0..gw).collect(), (0..gh).collect()),
            ];
            let mut target = vec![[0.0; 3]; gw * gh];
            for part in &parts {
                for (gy, &ty) in part.row_map.iter().enumerate() {
                    for (gx, &tx) in part.col_map.iter().enumerate() {
                        let v = source[ty * TEXTURE_W + tx];
                        for k in 0..3 {
                            target[gy * gw + gx][k] += part.sign * v[k];
                        }
                    }
                }
            }
            terms.push(Term::new(
                (gw, gh),
                s.blur * STEP_BLUR,
                s.shimmer_weight * JUMP * share / (gw * gh) as f64,
                parts,
                target,
                &t,
                &pw,
            ));
        }
    }
    let quad: Vec<f64> = (0..TEXTURE_W * TEXTURE_H)
        .map(|p| terms.iter().map(|term| term.weight * term.quad[p]).sum())
        .collect();
    let lin = |terms: &[Term], p: usize| -> [f64; 3] {
        let mut acc = [0.0; 3];
        for term in terms {
            let l = term.lin(p);
            for k in 0..3 {
                acc[k] += term.weight * l[k];
            }
        }
        acc
    };
    // The cross terms of the two swaps a pixel can make, once.
    let pair = |dx: usize, dy: usize| -> Vec<f64> {
        (0..TEXTURE_W * TEXTURE_H)
            .map(|p| {
                let (x, y) = (p % TEXTURE_W, p / TEXTURE_W);
                if x + dx >= TEXTURE_W || y + dy >= TEXTURE_H {
                    return 0.0;
                }
                let r = p + dy * TEXTURE_W + dx;
                terms.iter().map(|term| term.weight * term.cross(p, r)).sum()
            })
            .collect()
    };
    let cross = [pair(1, 0), pair(0, 1)];
    let diff = |j: u8, i: u8| -> [f64; 3] {
        let (a, b) = (pw[j as usize], pw[i as usize]);
        [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
    };
    let dot = |a: [f64; 3], b: [f64; 3]| a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
    let objective = |terms: &[Term]| terms.iter().map(Term::value).sum::<f64>();

    let mut stats = Stats {
        objective: vec![objective(&terms)],
        moves: Vec::new(),
    };
    enum Move {
        Toggle(u8),
        Swap(usize),
    }
    // Skipping what cannot have changed (the static term alone): a move at
    // (x, y) changes c within the band around it, so only pixels of the
    // 8x8 blocks that band (plus one, for swaps) reaches need a new look.
    // A pixel is skipped only if nothing near it moved since it was last
    // looked at and found no improving move, so skipping changes nothing.
    let local = terms.len() == 1;
    let (reach_x, reach_y) = (terms[0].ax.r + 1, terms[0].ay.r + 1);
    const BLOCK: usize = 8;
    const BW: usize = TEXTURE_W / BLOCK;
    const BH: usize = TEXTURE_H / BLOCK;
    let mut dirty = vec![true; BW * BH];
    let mut dirty_next = vec![!local; BW * BH];
    let mark = |dirty: &mut [bool], dirty_next: &mut [bool], p: usize| {
        let (x, y) = (p % TEXTURE_W, p / TEXTURE_W);
        let (bx0, bx1) = (
            x.saturating_sub(reach_x) / BLOCK,
            (x + reach_x).min(TEXTURE_W - 1) / BLOCK,
        );
        let (by0, by1) = (
            y.saturating_sub(reach_y) / BLOCK,
            (y + reach_y).min(TEXTURE_H - 1) / BLOCK,
        );
        for by in by0..=by1 {
            for bx in bx0..=bx1 {
                dirty[by * BW + bx] = true;
                dirty_next[by * BW + bx] = true;
            }
        }
    };
    for _ in 0..s.max_passes {
        let mut moves = 0;
        for p in 0..TEXTURE_W * TEXTURE_H {
            let (x, y) = (p % TEXTURE_W, p / TEXTURE_W);
            if skip && !dirty[(y / BLOCK) * BW + x / BLOCK] {
                continue;
            }
            let i = t[p];
            let l = lin(&terms, p);
            let mut best: Option<(f64, Move)> = None;
            for j in 0..4u8 {
                if j == i {
                    continue;
                }
                let d = diff(j, i);
                let dd = dot(d, d) * quad[p];
                let de = -2.0 * dot(d, l) + dd;
                // Relative to the change's own size: rounding in the fields
                // cannot make a non-improving move look like one.
                if de < -1e-9 * dd && best.as_ref().is_none_or(|b| de < b.0) {
                    best = Some((de, Move::Toggle(j)));
                }
            }
            let neighbours = [
                (x + 1 < TEXTURE_W).then(|| p + 1),
                (y + 1 < TEXTURE_H).then(|| p + TEXTURE_W),
            ];
            for (r, cross) in neighbours
                .into_iter()
                .zip(&cross)
                .filter_map(|(r, c)| Some((r?, c[p])))
            {
                let j = t[r];
                if j == i {
                    continue;
                }
                let d = diff(j, i);
                let lr = lin(&terms, r);
                let dd = dot(d, d) * (quad[p] + quad[r] - 2.0 * cross);
                let de = -2.0 * dot(d, [l[0] - lr[0], l[1] - lr[1], l[2] - lr[2]]) + dd;
                if de < -1e-9 * dd && best.as_ref().is_none_or(|b| de < b.0) {
                    best = Some((de, Move::Swap(r)));
                }
            }
            match best {
                None => {}
                Some((_, Move::Toggle(j))) => {
                    let d = diff(j, i);
                    t[p] = j;
                    terms.iter_mut().for_each(|term| term.apply(p, d));
                    mark(&mut dirty, &mut dirty_next, p);
                    moves += 1;
                }
                Some((_, Move::Swap(r))) => {
                    let j = t[r];
                    let d = diff(j, i);
                    t.swap(p, r);
                    for term in terms.iter_mut() {
                        term.apply(p, d);
                        term.apply(r, d.map(|v| -v));
                    }
                    mark(&mut dirty, &mut dirty_next, p);
                    mark(&mut dirty, &mut dirty_next, r);
                    moves += 1;
                }
            }
        }
        std::mem::swap(&mut dirty, &mut dirty_next);
        dirty_next.fill(!local);
        stats.moves.push(moves);
        stats.objective.push(objective(&terms));
        if moves == 0 {
            break;
        }
    }
    (Texture::from_pens(t), stats)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::dither::source::{Alpha, Fit};
    use image::RgbImage;

    fn demo(name: &str) -> RgbImage {
        let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("assets")
            .join(name);
        crate::dither::source::read_picture(&path, Fit::Stretch, Alpha::Over([0; 3])).unwrap()
    }

    fn pens() -> [Rgb; 4] {
        Settings::default().pens
    }

    #[test]
    fn the_objective_never_rises_and_the_search_stops_within_its_bound() {
        for (name, w) in [("wood.png", 0.0), ("marble512.png", 0.0), ("smiley.png", 1.0)] {
            let img = demo(name);
            for max_passes in [3, Search::MAX_PASSES] {
                let s = Search {
                    max_passes,
                    shimmer_weight: w,
                    ..Search::default()
                };
                let (_, stats) = search_in(&img, &pens(), &s, &YCBCR);
                assert!(stats.moves.len() <= max_passes as usize, "{name}");
                assert_eq!(stats.objective.len(), stats.moves.len() + 1);
                for (pass, o) in stats.objective.windows(2).enumerate() {
                    assert!(
                        o[1] <= o[0] * (1.0 + 1e-12),
                        "{name} pass {pass}: {} -> {}",
                        o[0],
                        o[1]
                    );
                }
                assert!(
                    stats.moves[0] > 0 && stats.objective.last() < stats.objective.first(),
                    "{name}"
                );
                // Stopping early means a pass changed nothing.
                if stats.moves.len() < max_passes as usize {
                    assert_eq!(stats.moves.last(), Some(&0), "{name}");
                }
            }
        }
    }

    #[test]
    fn skipping_unchanged_blocks_changes_nothing() {
        // The same pens and the same moves, pass by pass, with and without
        // the skip (the static search; with far views nothing is skipped).
        for name in ["wood.png", "greybrick.png", "smiley.png", "letterK.png"] {
            let img = demo(name);
            let s = Search::default();
            let (a, sa) = search_core(&img, &pens(), &s, &YCBCR, true);
            let (b, sb) = search_core(&img, &pens(), &s, &YCBCR, false);
            assert_eq!(a.pens(), b.pens(), "{name}");
            assert_eq!(sa.moves, sb.moves, "{name}");
        }
    }

    #[test]
    fn the_objective_kept_by_the_fields_is_the_blurred_error() {
        // The incremental fields agree with the objective computed afresh.
        let img = demo("greystone.png");
        let s = Search::default();
        let (t, stats) = search_in(&img, &pens(), &s, &YCBCR);
        let work = |c: [f64; 3]| apply3(&YCBCR, c);
        let src: Grid = img.pixels().map(|p| work(p.0.map(f64::from))).collect();
        let tex: Grid = t
            .pens()
            .iter()
            .map(|&p| work(pens()[p as usize].map(f64::from)))
            .collect();
        let e: Grid = src
            .iter()
            .zip(&tex)
            .map(|(a, b)| [a[0] - b[0], a[1] - b[1], a[2] - b[2]])
            .collect();
        let b = metrics::blur(&e, s.blur);
        let fresh = b
            .iter()
            .map(|v| v[0] * v[0] + v[1] * v[1] + v[2] * v[2])
            .sum::<f64>()
            / 12800.0;
        let kept = *stats.objective.last().unwrap();
        assert!((fresh - kept).abs() < 1e-9 * fresh, "{fresh} vs {kept}");
    }

    #[test]
    fn a_picture_made_of_the_pens_comes_back_unchanged() {
        let p = pens();
        let img = RgbImage::from_fn(80, 160, |x, y| {
            image::Rgb(p[((x / 3 + y / 5 + x * y / 40) % 4) as usize])
        });
        // (With the shimmer terms zero static error is no longer the
        // optimum: far views of it can do better.)
        let (t, stats) = search(&img, &p, &Search::default());
        let want: Vec<u8> = (0..12800u32)
            .map(|i| ((i % 80 / 3 + i / 80 / 5 + (i % 80) * (i / 80) / 40) % 4) as u8)
            .collect();
        assert!(t.pens() == want.as_slice(), "the texture changed");
        assert_eq!(stats.moves, [0], "zero error is optimal: nothing to change");
    }

    #[test]
    fn a_flat_colour_halfway_between_two_pens_is_an_even_fine_mix() {
        let p: [Rgb; 4] = [[0, 0, 0], [254, 254, 254], [255, 0, 0], [0, 0, 255]];
        let img = RgbImage::from_pixel(80, 160, image::Rgb([127, 127, 127]));
        let (t, _) = search(&img, &p, &Search::default());
        let count = |k: u8| t.pens().iter().filter(|&&q| q == k).count();
        let (black, white) = (count(0), count(1));
        assert_eq!(black + white, 12800, "only the two pens");
        assert!(
            (black as f64 / 6400.0 - 1.0).abs() <= 0.02,
            "{black} black, {white} white"
        );
        for row in t.pens().chunks(80) {
            let longest = row.chunk_by(|a, b| a == b).map(<[u8]>::len).max().unwrap();
            assert!(longest <= 3, "a run of {longest}: {row:?}");
        }
    }

    #[test]
    fn the_shimmer_weight_brings_far_walls_closer_to_the_picture() {
        let p = pens();
        fn colours(t: &Texture, p: [Rgb; 4]) -> impl Fn(usize, usize) -> [f64; 3] + '_ {
            move |x, y| p[t.pen(x, y) as usize].map(f64::from)
        }
        // Every picture of the demo, as the Makefile dithers it.
        let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("assets");
        let mut names: Vec<String> = std::fs::read_dir(dir)
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .filter(|n| n.ends_with(".png"))
            .collect();
        names.sort();
        assert!(names.len() >= 40);
        use rayon::prelude::*;
        let rows: Vec<[f64; 4]> = names
            .par_iter()
            .map(|name| {
                let img = demo(name);
                let (still, _) = search(&img, &p, &Search::default());
                let moving = search(
                    &img,
                    &p,
                    &Search {
                        shimmer_weight: 1.0,
                        ..Search::default()
                    },
                )
                .0;
                let spec = crate::far::ShimmerSpec::default();
                [
                    crate::far::far_wall_error(&img, colours(&still, p)),
                    crate::far::far_wall_error(&img, colours(&moving, p)),
                    crate::far::shimmer(colours(&still, p), spec),
                    crate::far::shimmer(colours(&moving, p), spec),
                ]
            })
            .collect();
        let sum = |k: usize| rows.iter().map(|r| r[k]).sum::<f64>();
        let (far_still, far_moving, still_sum, moving_sum) = (sum(0), sum(1), sum(2), sum(3));
        assert!(
            far_moving < far_still,
            "far-wall error {far_moving} with W = 1, {far_still} with 0"
        );
        assert!(
            moving_sum < 0.9 * still_sum,
            "shimmer {moving_sum} with W = 1, {still_sum} with 0"
        );
    }

    #[test]
    fn the_band_is_the_gram_matrix_of_the_mirrored_blur() {
        // Dense B from the same rule, BᵀB compared entry by entry.
        for (n, sigma) in [(80usize, 1.0), (20, 2.0), (160, 2.0)] {
            let k = gaussian(sigma);
            let kr = (k.len() / 2) as i64;
            let mut b = vec![vec![0.0; n]; n];
            for q in 0..n {
                for (o, &w) in k.iter().enumerate() {
                    b[q][mirror(q as i64 + o as i64 - kr, n as i64) as usize] += w;
                }
            }
            let band = Band::gram(n, sigma);
            for i in 0..n {
                for j in 0..n {
                    let want: f64 = (0..n).map(|q| b[q][i] * b[q][j]).sum();
                    assert!((band.at(i, j) - want).abs() < 1e-12, "n {n} ({i},{j})");
                }
            }
        }
    }
}
