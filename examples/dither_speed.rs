//! The one-pass dithers' best time for one texture (the demo's smiley), as
//! the README's Speed section gives them:
//! `cargo run --release --example dither_speed [names…]`, names being
//! algorithms (`floyd-steinberg`, `nearest`, …) or distances for
//! Floyd–Steinberg (`srgb`, `linear`, `oklab`); none means all. `REPS`
//! sets the rounds (200 by default) of 20 textures; the best round counts,
//! since on a shared machine a mean carries the other tenants' load. Run
//! two builds in turn to compare them.

use crazy_tools::dither::{self, Distance, Method, Mode, OnePass, Settings, source};
use std::path::Path;
use std::time::Instant;

fn main() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let src = crazy_tools::dither::source::read_picture(
        &root.join("assets/smiley.png"),
        source::Fit::Stretch,
        source::Alpha::Ignore,
    )
    .expect("the demo's smiley");
    let names: Vec<String> = std::env::args().skip(1).collect();
    let wanted = |n: &str| names.is_empty() || names.iter().any(|w| w == n);
    let reps: usize = std::env::var("REPS")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(200);
    let mut runs: Vec<(String, Settings)> = Vec::new();
    for d in Distance::ALL {
        let mode = Mode::OnePass(OnePass {
            distance: d,
            ..OnePass::default()
        });
        runs.push((
            format!("fs-{d}"),
            Settings {
                mode,
                ..Settings::default()
            },
        ));
    }
    runs.retain(|(n, _)| wanted(&n[3..]));
    for m in Method::ALL {
        if wanted(m.name()) {
            runs.push((m.name().to_string(), Settings::method(m)));
        }
    }
    for (name, s) in runs {
        let mut best = f64::MAX;
        for _ in 0..reps {
            let t = Instant::now();
            for _ in 0..20 {
                std::hint::black_box(dither::dither(std::hint::black_box(&src), &s));
            }
            best = best.min(t.elapsed().as_secs_f64() / 20.0);
        }
        println!("{name:>20} {:8.1} µs (best of {reps} x 20)", best * 1e6);
    }
}
