//! The search itself: raster passes of toggles and swaps, each taken when it
//! lowers the objective, until a pass changes nothing.

use super::dirty::Dirty;
use super::objective::objective;
use super::space::apply3;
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
    pens: &[Rgb; 4],
    s: &Search,
    space: &[[f64; 3]; 3],
    skip: bool,
) -> (Texture, Stats) {
    let to_work = |c: [f64; 3]| apply3(space, c);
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
    let pw: [[f64; 3]; 4] = pens.map(|p| to_work(p.map(f64::from)));
    let work = |img: &image::RgbImage| -> Vec<[f64; 3]> {
        img.pixels().map(|p| to_work(p.0.map(f64::from))).collect()
    };
    let mut terms = objective(src, s, &work, &t, &pw);
    // The terms that see each pixel: every one whose view is the texture,
    // and the far views that show it (a few of the dozens). A term that
    // does not show p has no part in a change at p.
    let whole: Vec<usize> = (0..terms.len()).filter(|&i| terms[i].identity).collect();
    let partial: Vec<usize> = (0..terms.len()).filter(|&i| !terms[i].identity).collect();
    let seeing: Vec<Vec<usize>> = (0..TEXTURE_W * TEXTURE_H)
        .map(|p| {
            let mut v = whole.clone();
            v.extend(partial.iter().copied().filter(|&i| terms[i].shows(p)));
            v
        })
        .collect();
    // Per channel: a term measures only the channels of its mask.
    let per_channel = |of: &mut dyn Iterator<Item = &Term>, f: &dyn Fn(&Term) -> f64| -> [f64; 3] {
        let mut acc = [0.0; 3];
        for term in of {
            let v = term.weight * f(term);
            for (a, m) in acc.iter_mut().zip(term.mask) {
                *a += v * m;
            }
        }
        acc
    };
    let quad: Vec<[f64; 3]> = (0..TEXTURE_W * TEXTURE_H)
        .map(|p| per_channel(&mut seeing[p].iter().map(|&i| &terms[i]), &|term| term.quad[p]))
        .collect();
    let lin = |terms: &[Term], p: usize| -> [f64; 3] {
        let mut acc = [0.0; 3];
        for &i in &seeing[p] {
            let term = &terms[i];
            let l = term.lin(p);
            for k in 0..3 {
                acc[k] += term.weight * l[k];
            }
        }
        acc
    };
    // The cross terms of the two swaps a pixel can make, once.
    let pair = |dx: usize, dy: usize| -> Vec<[f64; 3]> {
        (0..TEXTURE_W * TEXTURE_H)
            .map(|p| {
                let (x, y) = (p % TEXTURE_W, p / TEXTURE_W);
                if x + dx >= TEXTURE_W || y + dy >= TEXTURE_H {
                    return [0.0; 3];
                }
                let r = p + dy * TEXTURE_W + dx;
                let both = seeing[p]
                    .iter()
                    .filter(|&&i| terms[i].identity || terms[i].shows(r));
                per_channel(&mut both.map(|&i| &terms[i]), &|term| term.cross(p, r))
            })
            .collect()
    };
    let cross = [pair(1, 0), pair(0, 1)];
    let diff = |j: u8, i: u8| -> [f64; 3] {
        let (a, b) = (pw[j as usize], pw[i as usize]);
        [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
    };
    let dot = |a: [f64; 3], b: [f64; 3]| a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
    // |d|² weighted by each channel's Gram entry.
    let dd_of = |d: [f64; 3], q: [f64; 3]| d[0] * d[0] * q[0] + d[1] * d[1] * q[1] + d[2] * d[2] * q[2];
    let objective = |terms: &[Term]| terms.iter().map(Term::value).sum::<f64>();

    let mut stats = Stats {
        objective: vec![objective(&terms)],
        moves: Vec::new(),
    };
    enum Move {
        Toggle(u8),
        Swap(usize),
    }
    // Skipping what cannot have changed (the static term alone): a move
    // changes c within the band around it ([`Dirty`]).
    let local = terms.iter().all(|term| term.identity);
    let reach = terms.iter().fold((0, 0), |(rx, ry), term| {
        (rx.max(term.ax.r + 1), ry.max(term.ay.r + 1))
    });
    let mut dirty = Dirty::new(local, reach);
    for _ in 0..s.max_passes {
        let mut moves = 0;
        for p in 0..TEXTURE_W * TEXTURE_H {
            let (x, y) = (p % TEXTURE_W, p / TEXTURE_W);
            if skip && !dirty.needs_look(x, y) {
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
                .zip(&cross)
                .filter_map(|(r, c)| Some((r?, c[p])))
            {
                let j = t[r];
                if j == i {
                    continue;
                }
                let d = diff(j, i);
                let lr = lin(&terms, r);
                let q: [f64; 3] = std::array::from_fn(|k| quad[p][k] + quad[r][k] - 2.0 * cross[k]);
                let dd = dd_of(d, q);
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
                    for &i in &seeing[p] {
                        terms[i].apply(p, d);
                    }
                    dirty.mark(p);
                    moves += 1;
                }
                Some((_, Move::Swap(r))) => {
                    let j = t[r];
                    let d = diff(j, i);
                    t.swap(p, r);
                    for &i in &seeing[p] {
                        terms[i].apply(p, d);
                    }
                    for &i in &seeing[r] {
                        terms[i].apply(r, d.map(|v| -v));
                    }
                    dirty.mark(p);
                    dirty.mark(r);
                    moves += 1;
                }
            }
        }
        dirty.end_pass();
        stats.moves.push(moves);
        stats.objective.push(objective(&terms));
        if moves == 0 {
            break;
        }
    }
    (Texture::from_pens(t), stats)
}
