//! The search itself: raster passes of toggles and swaps, each taken when it
//! lowers the objective, until a pass changes nothing.

use super::dirty::Dirty;
use super::geometry::Geometry;
use super::objective::{FarSources, objective};
use super::space::apply;
use super::term::Term;
use super::{Search, Stats};
use crate::c64::bitmap::Texture;
use crate::c64::palette::Rgb;
use crate::c64::{TEXTURE_H, TEXTURE_W};
use crate::dither::{Mode, OnePass, Settings};

/// [`search_in`], skipping the 8x8 blocks nothing near has changed when
/// `skip` (the test that skipping changes nothing turns it off).
pub(super) fn search_core(
    src: &image::RgbImage,
    far: &FarSources,
    pens: &[Rgb; 4],
    s: &Search,
    space: &[[f64; 3]; 3],
    skip: bool,
) -> (Texture, Stats) {
    let to_work = |c: [f64; 3]| apply(space, c);
    let start = crate::dither::dither(
        src,
        &Settings {
            mode: Mode::OnePass(OnePass {
                method: s.start,
                ..OnePass::default()
            }),
            pens: *pens,
        },
    );
    let mut t = start.pens().to_vec();
    // Calm: the pixels held to a pen start on it and never move. Calm or
    // with a shimmer weight, only grey pens are allowed where the picture
    // is grey, and a pixel the start gave another pen starts on the
    // allowed pen nearest its source: the wall terms otherwise buy less
    // flicker with red and blue in greys (a grey ramp's blurred chroma
    // 1.99 with Pepto's pens at W = 1, 0 with the rule; what it costs is
    // in docs/dither.md). The plain search keeps greys neutral without
    // it (0.59 and 0.82).
    let allowed = super::calm::allowed(src, pens, s.calm > 0.0 || s.shimmer_weight > 0.0);
    let pins: Vec<Option<u8>> = super::calm::pins(src, pens, s.calm)
        .into_iter()
        .zip(&allowed)
        .map(|(pin, ok)| pin.filter(|&pen| ok[pen as usize]))
        .collect();
    for (p, v) in t.iter_mut().enumerate() {
        if let Some(pen) = pins[p] {
            *v = pen;
        } else if !allowed[p][*v as usize] {
            let c = src
                .get_pixel((p % TEXTURE_W) as u32, (p / TEXTURE_W) as u32)
                .0
                .map(f64::from);
            let d = |k: &u8| crate::metrics::ciede2000(c, pens[*k as usize].map(f64::from));
            *v = (0..4u8)
                .filter(|&k| allowed[p][k as usize])
                .min_by(|a, b| d(a).total_cmp(&d(b)))
                .expect("two grey pens at least");
        }
    }
    let pw: [[f64; 3]; 4] = pens.map(|p| to_work(p.map(f64::from)));
    let work = |img: &image::RgbImage| -> Vec<[f64; 3]> {
        img.pixels().map(|p| to_work(p.0.map(f64::from))).collect()
    };
    let mut terms = objective(src, far, s, &work, &t, &pw);
    // The terms whose view is the texture share one field, `whole`: the
    // sum of their weighted correlations, so that a pixel's linear part
    // is one read, and a change spreads into one array. The others (far
    // views, each showing a few texture pixels) keep their own, and each
    // pixel lists those that show it (a few of the dozens, [`Geometry`]):
    // a term that does not show p has no part in a change at p.
    let mut whole = vec![[0.0; 3]; TEXTURE_W * TEXTURE_H];
    for term in terms.iter().filter(|term| term.identity) {
        for (w, c) in whole.iter_mut().zip(&term.c) {
            for k in 0..3 {
                w[k] += term.weight * c[k];
            }
        }
    }
    // The objective at the start, from the terms' own fields; after it,
    // the sum of the accepted moves' changes (the whole field does not
    // keep each term's `e` and `c`; a test checks the sum against the
    // objective computed afresh). So every term's `e` is dropped here, and
    // the identity terms' `c`: from now on they would be stale, or kept up
    // for nothing.
    let mut objective = terms.iter().map(Term::value).sum::<f64>();
    for term in terms.iter_mut() {
        term.e = Vec::new();
        if term.identity {
            term.c = Vec::new();
        }
    }
    let g = Geometry::get(s, &terms);
    let (identity, seeing, quad, cross) = (&g.identity, &g.seeing, &g.quad, &g.cross);
    let (stencil, unstenciled) = (&g.stencil, &g.unstenciled);
    let lin = |terms: &[Term], whole: &[[f64; 3]], p: usize| -> [f64; 3] {
        let mut acc = whole[p];
        for &i in &seeing[p] {
            let term = &terms[i];
            let l = term.lin(p);
            for k in 0..3 {
                acc[k] += term.weight * l[k];
            }
        }
        acc
    };
    let diff = |j: u8, i: u8| -> [f64; 3] {
        let (a, b) = (pw[j as usize], pw[i as usize]);
        [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
    };
    let dot = |a: [f64; 3], b: [f64; 3]| a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
    // |d|² weighted by each channel's Gram entry.
    let dd_of = |d: [f64; 3], q: [f64; 3]| d[0] * d[0] * q[0] + d[1] * d[1] * q[1] + d[2] * d[2] * q[2];
    let mut stats = Stats {
        objective: vec![objective],
        moves: Vec::new(),
    };
    enum Move {
        Toggle(u8),
        Swap(usize),
    }
    // Skipping what cannot have changed: a move changes the whole field
    // within the identity terms' bands around it ([`Dirty`]; the far
    // views' longer reach is left out).
    let reach = identity
        .iter()
        .map(|&i| &terms[i])
        .fold((0, 0), |(rx, ry), term| {
            (rx.max(term.ax.r + 1), ry.max(term.ay.r + 1))
        });
    let mut dirty = Dirty::new(reach);
    for _ in 0..s.max_passes {
        let mut moves = 0;
        // The right neighbour's linear part, as the last swap looked at it:
        // the next pixel's own while nothing has moved since.
        let mut ahead: Option<(usize, [f64; 3])> = None;
        for p in 0..TEXTURE_W * TEXTURE_H {
            let (x, y) = (p % TEXTURE_W, p / TEXTURE_W);
            if (skip && !dirty.needs_look(x, y)) || pins[p].is_some() {
                continue;
            }
            let i = t[p];
            let l = match ahead.take() {
                Some((q, l)) if q == p => l,
                _ => lin(&terms, &whole, p),
            };
            let mut best: Option<(f64, Move)> = None;
            for j in 0..4u8 {
                if j == i || !allowed[p][j as usize] {
                    continue;
                }
                let d = diff(j, i);
                let dd = dd_of(d, quad[p]);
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
                .zip(cross)
                .filter_map(|(r, c)| Some((r?, c[p])))
            {
                let j = t[r];
                if j == i || pins[r].is_some() || !allowed[p][j as usize] || !allowed[r][i as usize] {
                    continue;
                }
                let d = diff(j, i);
                let lr = lin(&terms, &whole, r);
                if r == p + 1 {
                    ahead = Some((r, lr));
                }
                let q: [f64; 3] = std::array::from_fn(|k| quad[p][k] + quad[r][k] - 2.0 * cross[k]);
                let dd = dd_of(d, q);
                let de = -2.0 * dot(d, [l[0] - lr[0], l[1] - lr[1], l[2] - lr[2]]) + dd;
                if de < -1e-9 * dd && best.as_ref().is_none_or(|b| de < b.0) {
                    best = Some((de, Move::Swap(r)));
                }
            }
            // A change at p spreads into the whole field through each
            // identity term (those the same away from the edges at once,
            // where p is that far in: [`Stencil`]), and into the far views
            // that show p.
            let mut change = |terms: &mut [Term], p: usize, d: [f64; 3]| {
                let each = match stencil {
                    Some(st) if st.reaches(p) => {
                        st.spread(&mut whole, p, d);
                        unstenciled
                    }
                    _ => identity,
                };
                for &i in each {
                    let term = &mut terms[i];
                    let (dm, w) = (term.masked(d), term.weight);
                    term.spread(&mut whole, p, dm, w);
                }
                for &i in &seeing[p] {
                    terms[i].apply(p, d);
                }
            };
            if best.is_some() {
                ahead = None;
            }
            match best {
                None => {}
                Some((de, Move::Toggle(j))) => {
                    t[p] = j;
                    change(&mut terms, p, diff(j, i));
                    dirty.mark(p);
                    objective += de;
                    moves += 1;
                }
                Some((de, Move::Swap(r))) => {
                    let j = t[r];
                    let d = diff(j, i);
                    t.swap(p, r);
                    change(&mut terms, p, d);
                    change(&mut terms, r, d.map(|v| -v));
                    dirty.mark(p);
                    dirty.mark(r);
                    objective += de;
                    moves += 1;
                }
            }
        }
        dirty.end_pass();
        stats.moves.push(moves);
        stats.objective.push(objective);
        if moves == 0 {
            break;
        }
    }
    (Texture::from_pens(t), stats)
}
