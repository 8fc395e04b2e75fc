//! Pooling the seen error as the judges pool it: plain `dbs` refined by
//! toggles and swaps under `Σ ‖E_i‖^p` (E the error through the opponent
//! eye in YCbCr, each texel's vector length to the power p: p = 1 is the
//! judges' mean of per-pixel differences, p < 1 FLIP's compression)
//! instead of the search's `Σ ‖E_i‖²`, on the 40 demo pictures: FLIP at
//! 28 and 56 ppd and blurred CIEDE2000 before and after. An argument is
//! `P` or `P:L,RG,BY` (the eye's σ per channel, texels). Slow and plain:
//! each move is scored by recomputing the error over its window.
//!
//! `cargo run --release --example lp_trial -- 2 1 0.7`
use crazy_tools::c64::bitmap::Texture;
use crazy_tools::colour::{YCBCR, apply};
use crazy_tools::dither::Settings;
use crazy_tools::dither::dbs::{Search, search};
use crazy_tools::metrics::{blurred_ciede2000, flip};
use crazy_tools::view::View;
use rayon::prelude::*;

mod trial;

const W: usize = 80;
const H: usize = 160;

/// The eye: a Gaussian per channel, σ texels across and 2σ rows down,
/// weighted, cut at 3σ.
struct Kern {
    rx: i64,
    ry: i64,
    // [channel][dy][dx]
    k: Vec<Vec<f64>>,
}

fn kern(sig: [f64; 3], wts: [f64; 3]) -> Kern {
    let smax = sig.iter().cloned().fold(0.0, f64::max);
    let rx = (3.0 * smax).ceil() as i64;
    let ry = (6.0 * smax).ceil() as i64;
    let mut k = Vec::new();
    for c in 0..3 {
        let g = |d: i64, s: f64| (-(d * d) as f64 / (2.0 * s * s)).exp();
        let (mut v, mut sum) = (Vec::new(), 0.0);
        for dy in -ry..=ry {
            for dx in -rx..=rx {
                let x = g(dx, sig[c]) * g(dy, 2.0 * sig[c]);
                v.push(x);
                sum += x;
            }
        }
        k.push(v.iter().map(|x| x / sum * wts[c]).collect());
    }
    Kern { rx, ry, k }
}

/// Toggles and swaps while `Σ ‖E_i‖^p` falls, at most `passes` passes.
fn refine(src: &[[f64; 3]], pens: &[[f64; 3]; 4], t: &mut [u8], kn: &Kern, p: f64, passes: u32) {
    let mut e = vec![[0.0f64; 3]; W * H];
    for y in 0..H as i64 {
        for x in 0..W as i64 {
            let d = sub(
                pens[t[(y as usize) * W + x as usize] as usize],
                src[(y as usize) * W + x as usize],
            );
            add_at(&mut e, kn, x, y, d);
        }
    }
    let f = |v: [f64; 3]| (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).powf(p / 2.0);
    for _ in 0..passes {
        let mut moves = 0;
        for y in 0..H as i64 {
            for x in 0..W as i64 {
                let j = y as usize * W + x as usize;
                let cur = t[j] as usize;
                // toggles
                let mut best = (0.0, None::<(usize, Option<(usize, usize)>)>);
                for q in 0..4 {
                    if q == cur {
                        continue;
                    }
                    let d = sub(pens[q], pens[cur]);
                    let delta = local_delta(&e, kn, &[(x, y, d)], &f);
                    if delta < best.0 - 1e-9 {
                        best = (delta, Some((q, None)));
                    }
                }
                for (dx, dy) in [(1i64, 0i64), (-1, 1), (0, 1), (1, 1)] {
                    let (nx, ny) = (x + dx, y + dy);
                    if nx < 0 || nx >= W as i64 || ny >= H as i64 {
                        continue;
                    }
                    let n = ny as usize * W + nx as usize;
                    let other = t[n] as usize;
                    if other == cur {
                        continue;
                    }
                    let d = sub(pens[other], pens[cur]);
                    let delta = local_delta(&e, kn, &[(x, y, d), (nx, ny, neg(d))], &f);
                    if delta < best.0 - 1e-9 {
                        best = (delta, Some((other, Some((n, cur)))));
                    }
                }
                if let (_, Some((q, sw))) = best {
                    let d = sub(pens[q], pens[cur]);
                    add_at(&mut e, kn, x, y, d);
                    t[j] = q as u8;
                    if let Some((n, back)) = sw {
                        let (nx, ny) = ((n % W) as i64, (n / W) as i64);
                        add_at(&mut e, kn, nx, ny, neg(d));
                        t[n] = back as u8;
                    }
                    moves += 1;
                }
            }
        }
        if moves == 0 {
            break;
        }
    }
}

fn sub(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}
fn neg(a: [f64; 3]) -> [f64; 3] {
    [-a[0], -a[1], -a[2]]
}

/// Adds the eye's response to a change `d` at (x, y) to the error field
/// (zero outside the texture).
fn add_at(e: &mut [[f64; 3]], kn: &Kern, x: i64, y: i64, d: [f64; 3]) {
    let kw = 2 * kn.rx + 1;
    for dy in -kn.ry..=kn.ry {
        let yy = y + dy;
        if yy < 0 || yy >= H as i64 {
            continue;
        }
        for dx in -kn.rx..=kn.rx {
            let xx = x + dx;
            if xx < 0 || xx >= W as i64 {
                continue;
            }
            let ki = ((dy + kn.ry) * kw + dx + kn.rx) as usize;
            let o = &mut e[yy as usize * W + xx as usize];
            for c in 0..3 {
                o[c] += d[c] * kn.k[c][ki];
            }
        }
    }
}

/// The change of `Σ ‖E_i‖^p` if the changes `ch` were made.
fn local_delta(e: &[[f64; 3]], kn: &Kern, ch: &[(i64, i64, [f64; 3])], f: &impl Fn([f64; 3]) -> f64) -> f64 {
    let kw = 2 * kn.rx + 1;
    let (x0, y0) = (ch[0].0, ch[0].1);
    let (mut lo_x, mut hi_x, mut hi_y) = (x0, x0, y0);
    for &(x, y, _) in ch {
        lo_x = lo_x.min(x);
        hi_x = hi_x.max(x);
        hi_y = hi_y.max(y);
    }
    let mut total = 0.0;
    for yy in (y0 - kn.ry).max(0)..=(hi_y + kn.ry).min(H as i64 - 1) {
        for xx in (lo_x - kn.rx).max(0)..=(hi_x + kn.rx).min(W as i64 - 1) {
            let old = e[yy as usize * W + xx as usize];
            let mut new = old;
            for &(x, y, d) in ch {
                let (dx, dy) = (xx - x, yy - y);
                if dx.abs() > kn.rx || dy.abs() > kn.ry {
                    continue;
                }
                let ki = ((dy + kn.ry) * kw + dx + kn.rx) as usize;
                for c in 0..3 {
                    new[c] += d[c] * kn.k[c][ki];
                }
            }
            total += f(new) - f(old);
        }
    }
    total
}

fn main() {
    let dir = std::env::var("EYE_TRIAL_DIR").unwrap_or_else(|_| "assets".into());
    let names = trial::pictures(std::path::Path::new(&dir));
    let pens_rgb = Settings::default().pens;
    let pens: [[f64; 3]; 4] = pens_rgb.map(|c| apply(&YCBCR, c.map(f64::from)));
    let sig = View::TV.opponent_sigmas(); // L, RG, BY
    let cw = crazy_tools::dither::dbs::CHROMA_WEIGHT.sqrt();
    let args: Vec<String> = std::env::args().skip(1).collect();
    for a in &args {
        // P or P:L,RG,BY
        let (p, s) = match a.split_once(':') {
            Some((p, s)) => {
                let v: Vec<f64> = s.split(',').map(|x| x.parse().unwrap()).collect();
                (p.parse::<f64>().unwrap(), [v[0], v[1], v[2]])
            }
            None => (a.parse::<f64>().unwrap(), sig),
        };
        // YCbCr order: Y, Cb (blue–yellow), Cr (red–green).
        let kn = kern([s[0], s[2], s[1]], [1.0, cw, cw]);
        let t0 = std::time::Instant::now();
        let rows: Vec<[f64; 6]> = names
            .par_iter()
            .map(|path| {
                let img = trial::read(path);
                let (tex, _) = search(&img, &pens_rgb, &Search::default());
                let g = crazy_tools::metrics::grid_of_image(&img);
                let src: Vec<[f64; 3]> = g.iter().map(|&c| apply(&YCBCR, c)).collect();
                let mut t = tex.pens().to_vec();
                refine(&src, &pens, &mut t, &kn, p, 16);
                let tex2 = Texture::from_pens(t);
                let judge = |tx: &Texture| {
                    let c = crazy_tools::metrics::grid_of_texture(tx, &pens_rgb);
                    [
                        flip(&g, &c, (80, 160), View::TV).unwrap(),
                        flip(&g, &c, (80, 160), View::FAR).unwrap(),
                        blurred_ciede2000(&g, &c, (80, 160)),
                    ]
                };
                let (a, b) = (judge(&tex), judge(&tex2));
                [a[0], a[1], a[2], b[0], b[1], b[2]]
            })
            .collect();
        let m = |k: usize| rows.iter().map(|r| r[k]).sum::<f64>() / rows.len() as f64;
        println!(
            "p {a:16} dbs {:.4} {:.4} {:.3} -> {:.4} {:.4} {:.3} ({:.1}s)",
            m(0),
            m(1),
            m(2),
            m(3),
            m(4),
            m(5),
            t0.elapsed().as_secs_f64()
        );
    }
}
