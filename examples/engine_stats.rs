//! Prints the fixed engines' error against the exact one on the demo map:
//! `cargo run --release --example engine_stats [poses]`.

use crazy_tools::map::{self, SymbolTable};
use crazy_tools::measure::compare;
use crazy_tools::poses::random_poses;
use crazy_tools::raycast::{Camera, Engine};
use std::path::Path;

fn main() {
    let n: usize = std::env::args()
        .nth(1)
        .and_then(|s| s.parse().ok())
        .unwrap_or(100_000);
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let text = std::fs::read_to_string(root.join("maps/arena1.txt")).unwrap();
    let sym = std::fs::read_to_string(root.join("maps/arena1.sym")).unwrap();
    let table = SymbolTable::parse(Path::new("sym"), &sym).unwrap();
    let m = map::compile(Path::new("map"), &text, &table, Default::default())
        .unwrap()
        .map;
    let poses = random_poses(&m, n, 1);
    let cam = Camera::default();
    for engine in [Engine::Fixed, Engine::Fixed16, Engine::Fixed16Dda, Engine::Robust] {
        let t = std::time::Instant::now();
        let e = compare(&m, &poses, &cam, engine, Engine::Exact);
        println!(
            "{engine:?}: {} columns, mismatch {:.4}% (hit/miss {}, square {}), height rel mean {:.5} p99 {:.5} max {:.5} at {:?}, tex mean {:.3} p99 {} max {} over1 {:.4}%, max steps {} ({:?})",
            e.columns,
            100.0 * e.mismatch_share(),
            e.hit_mismatch,
            e.different_square,
            e.height_mean(),
            e.height_quantile(0.99),
            e.height_quantile(1.0),
            e.worst_height,
            e.tex_mean(),
            e.tex_quantile(0.99),
            e.tex_quantile(1.0),
            100.0 * e.tex_over_one(),
            e.max_steps,
            t.elapsed()
        );
    }
}
