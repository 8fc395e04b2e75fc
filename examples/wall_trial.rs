//! The wall setting against the judges, on the 40 demo pictures (or the
//! PNGs of `DIR=folder`; `PALETTE=pepto` for Pepto 2001's pens): for each
//! argument the mean FLIP at 28 and 56 pixels per degree, the blurred
//! CIEDE2000, the far-wall error and the shimmer (beyond the source's
//! own), as the report measures them.
//! Arguments: `fs`, `atk`, `nearest`, or a shimmer weight for `-a dbs`
//! (`W:L,RG,BY`: with the eye's σ per channel, texels).
//!
//! `cargo run --release --example wall_trial -- fs 0.5 1 2`
use crazy_tools::dither::Method;
use crazy_tools::dither::dbs::{Search, search};
use crazy_tools::far::{ShimmerSpec, far_wall_error, shimmer};
use crazy_tools::metrics::{blurred_ciede2000, flip};
use crazy_tools::view::View;
use rayon::prelude::*;

mod trial;

fn main() {
    let dir = std::env::var("DIR").unwrap_or("assets".into());
    let names = trial::pictures(std::path::Path::new(&dir));
    // `PALETTE=pepto`: the default pens in Pepto 2001's RGB.
    let pens = trial::pens("PALETTE");
    for a in std::env::args().skip(1) {
        let t0 = std::time::Instant::now();
        let rows: Vec<[f64; 5]> = names
            .par_iter()
            .map(|p| {
                let img = trial::read(p);
                let method = match a.as_str() {
                    "fs" => Some(Method::FloydSteinberg),
                    "atk" => Some(Method::Atkinson),
                    "nearest" => Some(Method::Nearest),
                    _ => None,
                };
                let tex = match method {
                    Some(m) => trial::one_pass(&img, m, pens),
                    None => {
                        // `W:L,RG,BY`: weight W with the eye's σ per channel.
                        let (w, eye) = a.split_once(':').unwrap_or((&a, ""));
                        let w: f64 = w.parse().expect("fs, atk, nearest or a weight");
                        let v: Vec<f64> = eye.split(',').filter_map(|x| x.parse().ok()).collect();
                        let s = Search {
                            shimmer_weight: w,
                            channel_blur: match v[..] {
                                [l, rg, by] => Some([l, rg, by]),
                                _ => Search::default().channel_blur,
                            },
                            ..Search::default()
                        };
                        search(&img, &pens, &s).0
                    }
                };
                let (src, g) = (
                    crazy_tools::metrics::grid_of_image(&img),
                    crazy_tools::metrics::grid_of_texture(&tex, &pens),
                );
                let colour = |x: usize, y: usize| pens[tex.pen(x, y) as usize].map(f64::from);
                let sc = |x: usize, y: usize| img.get_pixel(x as u32, y as u32).0.map(f64::from);
                [
                    flip(&src, &g, (80, 160), View::TV).unwrap(),
                    flip(&src, &g, (80, 160), View::FAR).unwrap(),
                    blurred_ciede2000(&src, &g, (80, 160)),
                    far_wall_error(&img, colour),
                    shimmer(colour, ShimmerSpec::default()) - shimmer(sc, ShimmerSpec::default()),
                ]
            })
            .collect();
        let m = |k: usize| rows.iter().map(|r| r[k]).sum::<f64>() / rows.len() as f64;
        println!(
            "{a:10} flip28 {:.4} flip56 {:.4} de00 {:.3} far {:.3} shim {:.3} ({:.1}s)",
            m(0),
            m(1),
            m(2),
            m(3),
            m(4),
            t0.elapsed().as_secs_f64()
        );
    }
}
