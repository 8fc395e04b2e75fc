//! Building the objective: which terms, on which grids, with which weights
//! and targets.

use super::term::{Part, Term};
use super::{CHROMA_WEIGHT, JUMP, STEP_BLUR, Search, VERTICAL};
use crate::c64::{TEXTURE_H, TEXTURE_W};
use crate::far::{FAR_HEIGHTS, far_cols, far_rows, far_width};

/// The objective's terms for source `src` (see `dbs`' module docs): the
/// static term, and with a shimmer weight the far views and the steps;
/// `work` takes a picture to the working space, `t` is the start texture
/// and `pw` the pens in the working space.
pub(super) fn objective(
    src: &image::RgbImage,
    s: &Search,
    work: &dyn Fn(&image::RgbImage) -> Vec<[f64; 3]>,
    t: &[u8],
    pw: &[[f64; 3]; 4],
) -> Vec<Term> {
    let source = work(src);
    let identity = |n: usize| (0..n).collect::<Vec<_>>();
    let n_static = (TEXTURE_W * TEXTURE_H) as f64;
    const ALL: [f64; 3] = [1.0; 3];
    // The still picture: one term for an eye that blurs every channel
    // alike, one per channel for the opponent eye. The far views' and
    // steps' weights were set against the one-blur still term: with them,
    // the still term keeps that blur (the opponent eye's narrow luminance
    // band would outweigh them).
    let eye = s.channel_blur.filter(|_| s.shimmer_weight == 0.0);
    let mut terms: Vec<Term> = match eye {
        None => vec![Term::new(
            (TEXTURE_W, TEXTURE_H),
            s.blur,
            1.0 / n_static,
            vec![Part::new(1.0, identity(TEXTURE_W), identity(TEXTURE_H))],
            source.clone(),
            t,
            pw,
            ALL,
        )],
        Some(sigmas) => (0..3)
            .map(|k| {
                let mut mask = [0.0; 3];
                mask[k] = 1.0;
                let weight = if k == 0 { 1.0 } else { CHROMA_WEIGHT };
                Term::new(
                    (TEXTURE_W, TEXTURE_H),
                    sigmas[k],
                    weight / n_static,
                    vec![Part::new(1.0, identity(TEXTURE_W), identity(TEXTURE_H))],
                    source.clone(),
                    t,
                    pw,
                    mask,
                )
            })
            .collect(),
    };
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
                t,
                pw,
                ALL,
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
                t,
                pw,
                ALL,
            ));
        }
    }
    terms
}
