//! `cargo bench`: the speed targets of the issues, in process.
//!
//! * dither: one 80x160 texture per algorithm (targets: floyd-steinberg
//!   60 µs, nearest 25 µs, `--distance linear` and `oklab` 1.5x srgb; every
//!   other one under 200 µs), and the whole decode + resize + dither of a
//!   512x512 PNG. On a shared VM the means carry its noise: compare old
//!   and new in the same run.
//! * dbs: the search on three demo textures (targets, issue 20: 20 ms a
//!   texture plain, 60 ms with the demo's `--shimmer-weight 1`, each a
//!   median over the demo's textures, which `report` measures), and the
//!   demo's 40 textures at W = 1 as a batch on every core (target: 1 s).
//! * the largest picture accepted (16384x16384) read and fitted to a
//!   texture (target: 1.5 s).
//! * walk: 1,000 frames of the demo walk rendered and encoded as a GIF
//!   (target: 10 s).
//! * site: the page's frame at scale 3, natively (the browser's target:
//!   50 frames a second, docs/site.md).

use crazy_tools::dither::source::read_picture;
use crazy_tools::dither::{self, Method, Mode, OnePass, SeedMethod, Settings, source};
use crazy_tools::io;
use crazy_tools::textures::TextureList;
use criterion::{Criterion, criterion_group, criterion_main};
use std::hint::black_box;
use std::path::Path;

/// The binary's allocator (src/main.rs), so that the search's times here
/// are the ones `crazy-tools dither` takes.
#[cfg(feature = "cli")]
#[global_allocator]
static ALLOCATOR: mimalloc::MiMalloc = mimalloc::MiMalloc;

// The tests' harness: the demo scene and the project root, written once.
#[path = "../tests/util/mod.rs"]
mod util;
use util::{demo_scene, root};

fn bench_dither(c: &mut Criterion) {
    let src = read_picture(
        &root().join("assets/smiley.png"),
        source::Fit::Stretch,
        source::Alpha::Ignore,
    )
    .unwrap();
    let mut g = c.benchmark_group("dither-80x160");
    for m in Method::ALL {
        let s = Settings::method(m);
        g.bench_function(m.name(), |b| b.iter(|| dither::dither(black_box(&src), &s)));
    }
    let seed = Settings {
        mode: Mode::Seed(SeedMethod::FloydSteinberg),
        ..Settings::default()
    };
    g.bench_function("floyd-steinberg-compat-seed", |b| {
        b.iter(|| dither::dither(black_box(&src), &seed))
    });
    for d in [dither::Distance::Linear, dither::Distance::Oklab] {
        let s = Settings {
            mode: Mode::OnePass(OnePass {
                distance: d,
                ..OnePass::default()
            }),
            ..Settings::default()
        };
        g.bench_function(format!("floyd-steinberg-{d}"), |b| {
            b.iter(|| dither::dither(black_box(&src), &s))
        });
    }
    g.finish();

    let big = root().join("assets/marble512.png");
    let big_rgb = image::open(&big).unwrap().to_rgb8();
    let mut g = c.benchmark_group("resize-512x512-to-80x160");
    g.bench_function("area-average (ours)", |b| {
        b.iter(|| crazy_tools::resample::area_average(black_box(&big_rgb), 80, 160))
    });
    g.bench_function("imageops-thumbnail", |b| {
        b.iter(|| image::imageops::thumbnail(black_box(&big_rgb), 80, 160))
    });
    g.finish();
    c.bench_function("decode-png-512x512 (every row)", |b| {
        b.iter(|| {
            let mut rows = io::PictureRows::open(&big).unwrap();
            while let Some(row) = rows.next_row().unwrap() {
                black_box(row);
            }
        })
    });
    c.bench_function(
        "dither-file-512x512 (read, decode, resize, dither, encode)",
        |b| {
            b.iter(|| {
                let img = read_picture(&big, source::Fit::Stretch, source::Alpha::Over([0; 3])).unwrap();
                let t = dither::dither(&img, &Settings::default());
                black_box(crazy_tools::c64::bitmap::texture_file_bytes(&t))
            })
        },
    );
}

/// The largest picture accepted, 16384x16384 grey (issue 21: 1.05 GB and
/// 6.4 s before it was read by rows; target 1.5 s).
fn bench_largest_picture(c: &mut Criterion) {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("big.png");
    util::big_grey_png(&path, 16384);
    let mut g = c.benchmark_group("picture-16384x16384");
    g.sample_size(10);
    g.bench_function("read, decode, fit to 80x160", |b| {
        b.iter(|| {
            read_picture(
                black_box(&path),
                source::Fit::Stretch,
                source::Alpha::Over([0; 3]),
            )
            .unwrap()
        })
    });
    g.finish();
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

fn bench_preview(c: &mut Criterion) {
    use crazy_tools::blaster::Bank;
    use crazy_tools::preview;
    use crazy_tools::raycast::{Camera, Engine, Pose};
    let scene = demo_scene();
    let mut textures = Bank::default();
    let tex = dither::dither(
        &read_picture(
            &root().join("assets/redbrick.png"),
            source::Fit::Stretch,
            source::Alpha::Ignore,
        )
        .unwrap(),
        &Settings::default(),
    );
    for n in 1..=236 {
        textures.add(n, tex.clone());
    }
    let cam = Camera::default();
    let poses = [
        ("start", Pose::SEED_START),
        (
            "hall",
            Pose {
                x: crazy_tools::fixed::Fx(3 * 256 + 128),
                y: crazy_tools::fixed::Fx(16 * 256 + 128),
                theta: 0,
            },
        ),
        (
            "near-wall",
            Pose {
                x: crazy_tools::fixed::Fx(256 + 20),
                y: crazy_tools::fixed::Fx(5 * 256 + 128),
                theta: 32,
            },
        ),
    ];
    let mut g = c.benchmark_group("frame (160 rays + blaster into the bitmap)");
    for (name, pose) in poses {
        for engine in Engine::ALL {
            let mut bitmap = crazy_tools::c64::bitmap::ScreenBitmap::default();
            g.bench_function(format!("{name}/{engine}"), |b| {
                b.iter(|| {
                    let rays = preview::cast(&scene, black_box(pose), &cam, engine);
                    preview::render_into(&mut bitmap, &rays, &textures);
                    black_box(bitmap.bytes[4000])
                })
            });
        }
        let rays = preview::cast(&scene, pose, &cam, Engine::Fixed);
        g.bench_function(format!("{name}/rays-only"), |b| {
            b.iter(|| preview::cast(&scene, black_box(pose), &cam, Engine::Fixed))
        });
        let mut bitmap = crazy_tools::c64::bitmap::ScreenBitmap::default();
        g.bench_function(format!("{name}/blaster-only"), |b| {
            b.iter(|| preview::render_into(&mut bitmap, black_box(&rays), &textures))
        });
    }
    g.finish();
}

fn bench_dbs(c: &mut Criterion) {
    use crazy_tools::dither::dbs::Search;
    use rayon::prelude::*;
    let read = |name: &str| {
        read_picture(
            &root().join("assets").join(name),
            source::Fit::Stretch,
            source::Alpha::Over([0; 3]),
        )
        .unwrap()
    };
    let mut g = c.benchmark_group("dbs-80x160");
    g.sample_size(10);
    for w in [0.0, 1.0] {
        let s = Settings {
            mode: Mode::Dbs(Search {
                shimmer_weight: w,
                ..Search::default()
            }),
            ..Settings::default()
        };
        for name in ["greybrick", "wood", "letterK"] {
            let src = read(&format!("{name}.png"));
            g.bench_function(format!("{name}/W={w}"), |b| {
                b.iter(|| dither::dither(black_box(&src), &s))
            });
        }
    }
    g.finish();
    let list = TextureList::read(&root().join("maps/arena1.textures")).unwrap();
    let sources: Vec<_> = list
        .files
        .values()
        .filter(|p| p.extension().is_some_and(|e| e == "png"))
        .map(|p| read_picture(p, source::Fit::Stretch, source::Alpha::Over([0; 3])).unwrap())
        .collect();
    let mut g = c.benchmark_group("dbs-batch");
    g.sample_size(10);
    // Plain, and the demo list's setting (its `default` line: W = 1).
    for (what, w) in [("", 0.0), (", W=1", 1.0)] {
        let s = Settings {
            mode: Mode::Dbs(Search {
                shimmer_weight: w,
                ..Search::default()
            }),
            ..Settings::default()
        };
        g.bench_function(
            format!("{} demo textures{what}, every core", sources.len()),
            |b| {
                b.iter(|| {
                    sources
                        .par_iter()
                        .map(|src| dither::dither(src, &s))
                        .collect::<Vec<_>>()
                })
            },
        );
    }
    g.finish();
}

/// `walk`: the demo walk's first 1,000 frames (maps/arena1.walk), cast,
/// blasted and encoded as a GIF, without and with the minimap (target:
/// 1,000 frames in 10 s).
fn bench_walk(c: &mut Criterion) {
    use crazy_tools::blaster::Bank;
    use crazy_tools::minimap::{Minimap, averages, wall_textures};
    use crazy_tools::raycast::{Camera, Engine, Pose};
    use crazy_tools::walk::{self, Look, Walk, encode};
    let r = root();
    let scene = demo_scene();
    let list = TextureList::read(&r.join("maps/arena1.textures")).unwrap();
    let pens = Settings::default().pens;
    let mut textures = Bank::default();
    for (&n, path) in &list.files {
        let t = dither::dither(
            &read_picture(path, source::Fit::Stretch, source::Alpha::Over(pens[0])).unwrap(),
            &Settings::method(Method::Nearest),
        );
        textures.add(n, t);
    }
    let script = std::fs::read_to_string(r.join("maps/arena1.walk")).unwrap();
    let inputs = walk::parse_keys(Path::new("arena1.walk"), &script).unwrap();
    let start = Pose {
        x: crazy_tools::fixed::Fx(2 * 256 + 128),
        y: crazy_tools::fixed::Fx(3 * 256 + 128),
        theta: 16,
    };
    let poses = walk::poses_of_inputs(&scene.map, start, &inputs[..1000]);
    let anims: Vec<_> = list.animations.iter().map(|(a, _)| a.clone()).collect();
    let w = Walk {
        map: &scene.map,
        key: &scene.key,
        poses: &poses,
        animations: &anims,
        cam: Camera::default(),
        engine: Engine::Fixed,
    };
    let walls = wall_textures(&scene.map, &scene.key);
    let picture = Minimap::new(
        &scene.map,
        &scene.key,
        &averages(&textures, &walls, &pens),
        &pens,
        3,
    );
    let mut g = c.benchmark_group("walk-1000-frames");
    g.sample_size(10);
    for (name, minimap) in [("gif", None), ("gif-minimap", Some(&picture))] {
        let look = Look {
            pens,
            scale: 1,
            minimap,
        };
        let palette = look.palette();
        g.bench_function(name, |b| {
            b.iter(|| {
                encode::gif(
                    poses.len(),
                    |k| look.frame(&w, &textures, k),
                    &palette,
                    25,
                    &|| (),
                )
                .unwrap()
            })
        });
    }
    g.finish();
}

/// The page's frame (`site::player`, what `crazy.wasm` runs for each
/// frame): one pass of the main loop and the RGBA pixels at scale 3, with
/// and without the map from above. Natively; the browser's figure is
/// docs/site.md's (target there: 50 frames a second at scale 3).
fn bench_site(c: &mut Criterion) {
    use crazy_tools::c64::bitmap::texture_file_bytes;
    use crazy_tools::raycast::Pose;
    use crazy_tools::site::{fragment, player::Player, world::World};
    use std::collections::BTreeMap;
    let r = root();
    let scene = demo_scene();
    let list = TextureList::read(&r.join("maps/arena1.textures")).unwrap();
    let pens = Settings::default().pens;
    let mut files = BTreeMap::new();
    let mut textures = BTreeMap::new();
    files.insert("m.map".to_string(), scene.map.to_prg().to_bytes());
    files.insert("m.key".to_string(), scene.key.to_prg().to_bytes());
    for (&n, path) in &list.files {
        let t = dither::dither(
            &read_picture(path, source::Fit::Stretch, source::Alpha::Over(pens[0])).unwrap(),
            &Settings::method(Method::Nearest),
        );
        let name = format!("t{n}.bitmap");
        files.insert(name.clone(), texture_file_bytes(&t));
        textures.insert(n, name);
    }
    let world = World {
        map: ("m.map".into(), scene.map.size),
        key: "m.key".into(),
        textures,
        animations: list.animations.iter().map(|(a, _)| a.clone()).collect(),
        start: Pose {
            x: crazy_tools::fixed::Fx(2 * 256 + 128),
            y: crazy_tools::fixed::Fx(3 * 256 + 128),
            theta: 16,
        },
        pens,
    };
    let mut g = c.benchmark_group("site-frame-scale-3");
    for (name, f) in [("frame", "scale=3"), ("frame-and-map", "scale=3&map")] {
        let mut p = Player::open(&world, &files).unwrap();
        p.show(&fragment::parse(f).unwrap()).unwrap();
        let mut out = Vec::new();
        g.bench_function(name, |b| {
            b.iter(|| {
                p.tick(crazy_tools::walk::Input { move_by: 0, turn: 1 });
                p.render_rgba(&mut out);
                black_box(out.len())
            })
        });
    }
    g.finish();
}

criterion_group! {
    name = benches;
    config = Criterion::default().sample_size(30).warm_up_time(std::time::Duration::from_millis(500)).measurement_time(std::time::Duration::from_secs(2));
    targets = bench_dither, bench_largest_picture, bench_dbs, bench_mapmake, bench_preview, bench_walk, bench_site
}
criterion_main!(benches);
