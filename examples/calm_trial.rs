//! The search's eye against what blind viewers penalised (issue 34), on a
//! texture list's pictures (the tuning half by default): for each setting
//! FLIP 28 and 56, blurred CIEDE2000, FLIP of walls, flat spread, streaks,
//! structure (`crazy_tools::report::artefacts`), a grey ramp's chroma and
//! the 95th percentile time per texture.
//!
//! Settings: `fs`, `atkinson`, `nearest`, `stucki` (one pass); `lobes`
//! (plain dbs, today's eye); `csf` (`--eye csf` at 28 ppd) or `csfPPD`;
//! `W=1` after either for the wall setting (`csf,W=1`); `calm=D` holds
//! flat areas within D CIEDE2000 of a pen to it (`lobes,calm=6`);
//! `rows=R` the row-step term at weight R.
//! `CALM_TRIAL_LIST=assets/photos/test.textures`, `CALM_TRIAL_PALETTE=pepto`.
//!
//! `cargo run --release --example calm_trial -- fs atkinson nearest lobes csf`
use crazy_tools::dither::Method;
use crazy_tools::dither::dbs::{Search, search};
use crazy_tools::metrics::{blurred_ciede2000, flip, grid_of_image, grid_of_texture};
use crazy_tools::report::artefacts;
use crazy_tools::view::View;
use rayon::prelude::*;

mod trial;

fn setting(a: &str) -> Result<Search, Method> {
    let mut s = Search::default();
    for part in a.split(',') {
        match part {
            "fs" => return Err(Method::FloydSteinberg),
            "atkinson" => return Err(Method::Atkinson),
            "nearest" => return Err(Method::Nearest),
            "stucki" => return Err(Method::Stucki),
            "lobes" => s.csf = None,
            "csf" => s.csf = Some(28.0),
            p if p.starts_with("csf") => s.csf = Some(p[3..].parse().unwrap()),
            p if p.starts_with("calm=") => s.calm = p[5..].parse().unwrap(),
            p if p.starts_with("rows=") => s.row_steps = p[5..].parse().unwrap(),
            p if p.starts_with("W=") => s.shimmer_weight = p[2..].parse().unwrap(),
            p => panic!("unknown setting {p}"),
        }
    }
    Ok(s)
}

fn main() {
    let list = std::env::var("CALM_TRIAL_LIST").unwrap_or_else(|_| "assets/photos/tuning.textures".into());
    let dir = std::path::Path::new(&list).parent().unwrap().to_path_buf();
    let names: Vec<_> = std::fs::read_to_string(&list)
        .unwrap()
        .lines()
        .filter(|l| !l.trim_start().starts_with('#') && !l.trim().is_empty())
        .map(|l| dir.join(l.split_whitespace().nth(1).unwrap()))
        .collect();
    let pens = trial::pens("CALM_TRIAL_PALETTE");
    let ramp = artefacts::grey_ramp();
    println!(
        "{:12} {:>7} {:>7} {:>7} {:>7} {:>6} {:>6} {:>6} {:>5} {:>6}",
        "setting", "FLIP28", "FLIP56", "ΔE00", "walls", "flat", "streak", "struct", "greys", "p95ms"
    );
    for a in std::env::args().skip(1) {
        let cfg = setting(&a);
        let run = |img: &image::RgbImage| {
            let t0 = std::time::Instant::now();
            let t = match cfg {
                Err(m) => trial::one_pass(img, m, pens),
                Ok(s) => search(img, &pens, &s).0,
            };
            (t, t0.elapsed().as_secs_f64() * 1e3)
        };
        let rows: Vec<_> = names
            .par_iter()
            .map(|p| {
                let img = trial::read(p);
                let (tex, ms) = run(&img);
                let (src, g) = (grid_of_image(&img), grid_of_texture(&tex, &pens));
                let colour = |x: usize, y: usize| pens[tex.pen(x, y) as usize].map(f64::from);
                let (fs, fnn) = artefacts::flat_spread(&src, &g);
                let st = artefacts::error_steps(&src, &g);
                (
                    [
                        flip(&src, &g, (80, 160), View::TV).unwrap(),
                        flip(&src, &g, (80, 160), View::FAR).unwrap(),
                        blurred_ciede2000(&src, &g, (80, 160)),
                        artefacts::wall_flip(&img, colour).unwrap(),
                        artefacts::structure(&src, &g, View::TV),
                    ],
                    (fs, fnn, st),
                    ms,
                )
            })
            .collect();
        let n = rows.len() as f64;
        let mean = |k: usize| rows.iter().map(|r| r.0[k]).sum::<f64>() / n;
        let flat =
            rows.iter().map(|r| r.1.0).sum::<f64>() / rows.iter().map(|r| r.1.1).sum::<usize>().max(1) as f64;
        let streak = rows.iter().map(|r| r.1.2[0]).sum::<f64>() / rows.iter().map(|r| r.1.2[1]).sum::<f64>();
        let mut ms: Vec<f64> = rows.iter().map(|r| r.2).collect();
        ms.sort_by(f64::total_cmp);
        let p95 = ms[((ms.len() as f64 * 0.95).ceil() as usize).min(ms.len()) - 1];
        let grey = run(&ramp).0;
        let greys = artefacts::chroma(&grid_of_texture(&grey, &pens));
        println!(
            "{:12} {:7.4} {:7.4} {:7.3} {:7.4} {:6.2} {:6.3} {:6.4} {:5.2} {:6.1}",
            a,
            mean(0),
            mean(1),
            mean(2),
            mean(3),
            flat,
            streak,
            mean(4),
            greys,
            p95
        );
    }
}
