//! The search's eye against the judges, on the 40 demo pictures: for each
//! setting the mean FLIP at 28 and 56 pixels per degree and the blurred
//! CIEDE2000, beside Floyd–Steinberg's. Settings: `fs`; `viewNAME` (the
//! opponent eye at `--view NAME`, `viewtv`, `view56`); `S` (one blur σ S);
//! `L,RG,BY` (each channel's σ, multicolor pixels).
//!
//! `pal` (the default eye through a PAL decoder); `SETTING@METHOD` (that
//! setting starting from METHOD, `viewtv@bayer4`). `EYE_TRIAL_DISPLAY=pal`
//! judges both pictures through the decoder; `EYE_TRIAL_DIR=assets/photos`
//! the photos; `EYE_TRIAL_PALETTE=pepto` Pepto 2001's pens; `EYE_TRIAL_EACH=1`
//! every picture's figures.
//!
//! `cargo run --release --example eye_trial -- fs viewtv 1 0.25`
use crazy_tools::display::Display;
use crazy_tools::dither::Method;
use crazy_tools::dither::dbs::{Search, search};
use crazy_tools::metrics::{blurred_ciede2000, flip};
use crazy_tools::view::View;
use rayon::prelude::*;

mod trial;

fn main() {
    // `EYE_TRIAL_DIR=assets/photos` for the photos.
    let dir = std::env::var("EYE_TRIAL_DIR").unwrap_or_else(|_| "assets".into());
    let names = trial::pictures(std::path::Path::new(&dir));
    // The judges' display: `EYE_TRIAL_DISPLAY=pal` judges both pictures
    // through a PAL decoder.
    let judge: Display = std::env::var("EYE_TRIAL_DISPLAY")
        .map(|d| d.parse().unwrap())
        .unwrap_or_default();
    // `EYE_TRIAL_PALETTE=pepto`: the default pens in Pepto 2001's RGB.
    let pens = trial::pens("EYE_TRIAL_PALETTE");
    let configs: Vec<(String, Result<Search, Method>)> = std::env::args()
        .skip(1)
        .map(|a| (a.clone(), setting(&a)))
        .collect();
    for (name, cfg) in &configs {
        let t0 = std::time::Instant::now();
        let rows: Vec<[f64; 3]> = names
            .par_iter()
            .map(|p| {
                let img = trial::read(p);
                let tex = match cfg {
                    Err(m) => trial::one_pass(&img, *m, pens),
                    Ok(s) => search(&img, &pens, s).0,
                };
                let (src, g) = (
                    crazy_tools::metrics::grid_of_image(&img),
                    crazy_tools::metrics::grid_of_texture(&tex, &pens),
                );
                let (src, g) = (judge.show(&src, (80, 160)), judge.show(&g, (80, 160)));
                [
                    flip(&src, &g, (80, 160), View::TV).unwrap(),
                    flip(&src, &g, (80, 160), View::FAR).unwrap(),
                    blurred_ciede2000(&src, &g, (80, 160)),
                ]
            })
            .collect();
        // `EYE_TRIAL_EACH=1`: every picture's figures too.
        if std::env::var_os("EYE_TRIAL_EACH").is_some() {
            for (p, r) in names.iter().zip(&rows) {
                let n = p.file_stem().unwrap().to_string_lossy();
                println!("  {n:22} {:.4} {:.4} {:.3}", r[0], r[1], r[2]);
            }
        }
        let m = |k: usize| rows.iter().map(|r| r[k]).sum::<f64>() / rows.len() as f64;
        println!(
            "{name:24} flip28 {:.4} flip56 {:.4} de00 {:.3}  ({:.1}s)",
            m(0),
            m(1),
            m(2),
            t0.elapsed().as_secs_f64()
        );
    }
}

/// A setting's search, or the one-pass method it names (`fs`:
/// Floyd–Steinberg; `nearest`, `bayer4`, ...). `SETTING@METHOD`: that
/// setting's search starting from METHOD.
fn setting(a: &str) -> Result<Search, Method> {
    if let Some((a, m)) = a.split_once('@') {
        let start: Method = crazy_tools::named::parse(m).unwrap();
        return Ok(Search {
            start,
            ..setting(a).expect("a search to start")
        });
    }
    if a == "fs" {
        return Err(Method::FloydSteinberg);
    }
    if let Ok(m) = crazy_tools::named::parse::<Method>(a) {
        return Err(m);
    }
    if a == "pal" {
        return Ok(Search {
            display: Display::Pal,
            ..Search::default()
        });
    }
    if let Ok(v) = a.strip_prefix("view").unwrap_or("x").parse::<View>() {
        return Ok(Search {
            channel_blur: Some(v.opponent_sigmas()),
            ..Search::default()
        });
    }
    let v: Vec<f64> = a.split(',').map(|x| x.parse().unwrap()).collect();
    Ok(if v.len() == 1 {
        Search {
            blur: v[0],
            channel_blur: None,
            ..Search::default()
        }
    } else {
        Search {
            channel_blur: Some([v[0], v[1], v[2]]),
            ..Search::default()
        }
    })
}
