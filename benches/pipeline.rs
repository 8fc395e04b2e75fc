//! `cargo bench`: the speed targets of the issues, in process.
//!
//! * dither: one 80x160 texture per algorithm (target: under 200 µs each),
//!   and the whole decode + resize + dither of a 512x512 PNG.

use crazy_tools::dither::{self, Method, Settings, source};
use criterion::{Criterion, criterion_group, criterion_main};
use std::hint::black_box;
use std::path::Path;

fn root() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

fn bench_dither(c: &mut Criterion) {
    let src = source::load(
        &root().join("assets/smiley.png"),
        source::Fit::Stretch,
        source::Alpha::Ignore,
    )
    .unwrap();
    let mut g = c.benchmark_group("dither-80x160");
    for m in Method::ALL {
        let s = Settings {
            method: m,
            ..Settings::default()
        };
        g.bench_function(m.name(), |b| b.iter(|| dither::dither(black_box(&src), &s)));
    }
    let seed = Settings {
        seed: true,
        ..Settings::default()
    };
    g.bench_function("floyd-steinberg-compat-seed", |b| {
        b.iter(|| dither::dither(black_box(&src), &seed))
    });
    for d in [dither::Distance::Linear, dither::Distance::Oklab] {
        let s = Settings {
            distance: d,
            ..Settings::default()
        };
        g.bench_function(format!("floyd-steinberg-{d:?}").to_lowercase(), |b| {
            b.iter(|| dither::dither(black_box(&src), &s))
        });
    }
    g.finish();

    let big = root().join("assets/marble512.png");
    c.bench_function(
        "dither-file-512x512 (read, decode, resize, dither, encode)",
        |b| {
            b.iter(|| {
                let img = source::load(&big, source::Fit::Stretch, source::Alpha::Over([0; 3])).unwrap();
                let t = dither::dither(&img, &Settings::default());
                black_box(crazy_tools::c64::bitmap::texture_file_bytes(&t))
            })
        },
    );
}

fn bench_mapmake(c: &mut Criterion) {
    let text = std::fs::read_to_string(root().join("maps/arena1.txt")).unwrap();
    let sym_text = std::fs::read_to_string(root().join("maps/arena1.sym")).unwrap();
    let p = Path::new("arena1");
    c.bench_function(
        "mapmake-arena1 (parse table, compile 64x64, both files' bytes)",
        |b| {
            b.iter(|| {
                let table = crazy_tools::map::SymbolTable::parse(p, black_box(&sym_text)).unwrap();
                let m = crazy_tools::map::compile(p, black_box(&text), &table, Default::default()).unwrap();
                black_box((m.map.to_prg().to_bytes(), m.key.to_prg().to_bytes()))
            })
        },
    );
}

criterion_group! {
    name = benches;
    config = Criterion::default().sample_size(30).warm_up_time(std::time::Duration::from_millis(500)).measurement_time(std::time::Duration::from_secs(2));
    targets = bench_dither, bench_mapmake
}
criterion_main!(benches);
