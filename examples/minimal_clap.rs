//! The yardstick for `crazy-tools --version` (issue 36): the smallest clap
//! command line, built with the same profile (`cargo build --release
//! --example minimal_clap`), with the system's allocator and nothing
//! linked but Rust's standard library and clap. `benches/process.rs` times
//! `minimal_clap --version` beside `crazy-tools --version`.

use clap::Parser;

/// A command line with one option, as small as clap makes one.
#[derive(Parser)]
#[command(version, about)]
struct Args {
    /// A name to greet
    #[arg(long, default_value = "world")]
    name: String,
}

fn main() {
    let a = Args::parse();
    println!("hello, {}", a.name);
}
