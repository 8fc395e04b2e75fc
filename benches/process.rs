//! `cargo bench --bench process`: the binary as whole processes, the way
//! make runs it (one `crazy-tools` process per texture), start-up included
//! (issue 36). `benches/pipeline.rs` times the work inside one process.
//!
//! It runs `target/release/crazy-tools` (build it first: `cargo build
//! --release`) and, as the yardstick of `--version`, the minimal clap
//! program built with the same profile (`cargo build --release --example
//! minimal_clap`); when either is missing it says so and skips what needs
//! it (`CRAZY_TOOLS=path` times that binary instead). ImageMagick's `convert` (or `magick`), when installed, is the other
//! yardstick, for Floyd–Steinberg of a 512x512 PNG.
//!
//! The machine is shared, so every figure is a ratio measured in one run:
//! the cases of a group run in turn, round after round, and a ratio is the
//! median of the rounds' ratios, with their spread (lowest–highest) beside
//! it. `ROUNDS=n` sets the rounds (default: 40 for start-up, 20 for
//! Floyd–Steinberg, 7 for the search, 3 for the batches of 40). An
//! argument names the groups to run (`version`, `fs`, `dbs`, `batch`);
//! none runs all. The targets:
//!
//! * `--version` ≤ 1.5x the minimal clap program;
//! * one picture in one process (`-j 1`) ≤ 1.25x the per-picture time of
//!   ten in one process, plain `-a dbs` and the wall setting
//!   (`--shimmer-weight 1`), on wood;
//! * the wall setting's batch of 40 ≤ 2.5x the plain batch;
//! * Floyd–Steinberg of a 512x512 PNG ≥ 30x faster than ImageMagick's.

use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::Instant;

/// One command to time.
struct Case {
    name: &'static str,
    cmd: Vec<String>,
    /// Pictures it dithers: its time is divided by this.
    per: u32,
    /// Its `CRAZY_TOOLS_CACHE` (the search's table files, docs/speed.md):
    /// the bench's own folder, which the warm-up round fills, unless a
    /// case says `off`.
    cache: String,
}

/// The bench's folder of table files (set in `main`).
static CACHE: std::sync::OnceLock<String> = std::sync::OnceLock::new();

impl Case {
    fn new(name: &'static str, cmd: &[&str], per: u32) -> Case {
        Case {
            name,
            cmd: cmd.iter().map(|s| s.to_string()).collect(),
            per,
            cache: CACHE.get().cloned().unwrap_or_else(|| "off".into()),
        }
    }
    /// Runs it once; seconds per picture.
    fn run(&self) -> f64 {
        let t = Instant::now();
        let out = Command::new(&self.cmd[0])
            .args(&self.cmd[1..])
            .env("CRAZY_TOOLS_CACHE", &self.cache)
            .stdout(Stdio::null())
            .stderr(Stdio::piped())
            .output()
            .unwrap_or_else(|e| panic!("{}: {e}", self.cmd[0]));
        let s = t.elapsed().as_secs_f64();
        assert!(
            out.status.success(),
            "{} failed: {}",
            self.cmd.join(" "),
            String::from_utf8_lossy(&out.stderr)
        );
        s / f64::from(self.per)
    }
}

fn median(v: &mut [f64]) -> f64 {
    v.sort_by(f64::total_cmp);
    let n = v.len();
    if n % 2 == 1 {
        v[n / 2]
    } else {
        (v[n / 2 - 1] + v[n / 2]) / 2.0
    }
}

/// Runs the cases in turn `rounds` times (after one warm-up round) and
/// prints each one's median and the ratios asked for: (name, over, target
/// text).
fn group(title: &str, cases: &[Case], rounds: usize, ratios: &[(&str, &str, &str)]) {
    let rounds = std::env::var("ROUNDS")
        .ok()
        .and_then(|r| r.parse().ok())
        .unwrap_or(rounds)
        .max(1);
    println!("== {title} ({rounds} rounds in turn, after one warm-up)");
    for c in cases {
        c.run();
    }
    let mut times: Vec<Vec<f64>> = vec![Vec::new(); cases.len()];
    for _ in 0..rounds {
        for (i, c) in cases.iter().enumerate() {
            times[i].push(c.run());
        }
    }
    for (c, t) in cases.iter().zip(&times) {
        let mut t = t.clone();
        let lo = t.iter().copied().fold(f64::INFINITY, f64::min);
        let per = if c.per > 1 {
            format!(" a picture (of {})", c.per)
        } else {
            String::new()
        };
        // The command, its file arguments after the first two left out.
        let mut shown: Vec<&str> = Vec::new();
        let mut files = 0;
        for a in &c.cmd {
            let file = a.ends_with(".png");
            files += usize::from(file);
            if !file || files <= 2 {
                shown.push(a);
            } else if files == 3 {
                shown.push("…");
            }
        }
        println!(
            "{:>12}: median {:8.2} ms, best {:8.2} ms{per}   {}",
            c.name,
            median(&mut t) * 1e3,
            lo * 1e3,
            shown.join(" ")
        );
    }
    let of = |name: &str| cases.iter().position(|c| c.name == name);
    for (a, b, target) in ratios {
        let (Some(i), Some(j)) = (of(a), of(b)) else {
            continue;
        };
        let mut r: Vec<f64> = times[i].iter().zip(&times[j]).map(|(x, y)| x / y).collect();
        let lo = r.iter().copied().fold(f64::INFINITY, f64::min);
        let hi = r.iter().copied().fold(0.0, f64::max);
        println!(
            "  {a} / {b} = {:.2}x (rounds {lo:.2}–{hi:.2}x; target {target})",
            median(&mut r)
        );
    }
}

fn s(p: &Path) -> &str {
    p.to_str().expect("a UTF-8 path")
}

fn main() {
    let want: Vec<String> = std::env::args().skip(1).filter(|a| !a.starts_with('-')).collect();
    let on = |g: &str| want.is_empty() || want.iter().any(|w| g.contains(w.as_str()));
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    // This bench is target/release/deps/process-…: the release binaries
    // are two folders up (CARGO_TARGET_DIR included).
    let release: PathBuf = std::env::current_exe()
        .ok()
        .and_then(|e| Some(e.parent()?.parent()?.to_path_buf()))
        .unwrap_or_else(|| root.join("target/release"));
    // CRAZY_TOOLS=path times another build (an older one, say) instead.
    let bin = std::env::var_os("CRAZY_TOOLS").map_or_else(|| release.join("crazy-tools"), PathBuf::from);
    let clap = release.join("examples/minimal_clap");
    if !bin.is_file() {
        println!(
            "process bench skipped: {} is missing (run `cargo build --release` first)",
            bin.display()
        );
        return;
    }
    let b = s(&bin);
    let dir = tempfile::tempdir().expect("a scratch folder");
    let tmp = dir.path();
    let _ = CACHE.set(s(&tmp.join("tables")).to_string());
    let asset = |n: &str| root.join("assets").join(n);

    if on("version") {
        // A refused command line exits 2: it is timed through `sh`, which
        // then exits 0, beside `sh -c true`.
        let refused = format!("{b} dither --no-such-option 2>/dev/null; true");
        let mut cases = vec![
            Case::new("true", &["true"], 1),
            Case::new("version", &[b, "--version"], 1),
            Case::new("help", &[b, "--help"], 1),
            Case::new("refused", &["sh", "-c", &refused], 1),
        ];
        if clap.is_file() {
            cases.push(Case::new("clap", &[s(&clap), "--version"], 1));
        } else {
            println!(
                "(no yardstick: {} is missing; `cargo build --release --example minimal_clap`)",
                clap.display()
            );
        }
        cases.push(Case::new("sh-true", &["sh", "-c", "true"], 1));
        group(
            "start-up",
            &cases,
            40,
            &[
                ("version", "clap", "<= 1.5x"),
                ("help", "clap", "-"),
                ("refused", "sh-true", "-"),
            ],
        );
    }

    if on("fs") {
        let png = asset("marble512.png");
        let out = tmp.join("fs.bitmap");
        let mut cases = vec![Case::new(
            "fs-512",
            &[b, "dither", "-a", "floyd-steinberg", s(&png), "-o", s(&out)],
            1,
        )];
        // ImageMagick 7's `magick`, 6's `convert` (Debian's also under its
        // own name): the first that says it is ImageMagick, by its version
        // line (a stand-in `convert` that only names it does not count).
        let magick = ["magick", "convert", "convert-im6.q16", "/usr/bin/convert"]
            .into_iter()
            .find(|c| {
                Command::new(c)
                    .arg("-version")
                    .output()
                    .is_ok_and(|o| String::from_utf8_lossy(&o.stdout).starts_with("Version: ImageMagick"))
            });
        if let Some(m) = magick {
            let pal = tmp.join("palette.png");
            let pens = crazy_tools::c64::palette::SEED_GENERAL_COLORMAP;
            let img = image::RgbImage::from_fn(4, 1, |x, _| image::Rgb(pens[x as usize]));
            img.save(&pal).expect("the palette picture");
            let to = tmp.join("im.png");
            cases.push(Case::new(
                "imagemagick",
                &[
                    m,
                    s(&png),
                    "-resize",
                    "80x160!",
                    "-dither",
                    "FloydSteinberg",
                    "-remap",
                    s(&pal),
                    s(&to),
                ],
                1,
            ));
        } else {
            println!("(ImageMagick is not installed: no yardstick for Floyd–Steinberg)");
        }
        group(
            "floyd-steinberg, 512x512 PNG",
            &cases,
            20,
            &[("imagemagick", "fs-512", ">= 30x")],
        );
    }

    if on("dbs") {
        let wood = asset("wood.png");
        let ten: Vec<String> = (0..10)
            .map(|i| {
                let p = tmp.join(format!("wood{i}.png"));
                std::fs::copy(&wood, &p).expect("a copy of wood");
                s(&p).to_string()
            })
            .collect();
        let one_out = tmp.join("one.bitmap");
        let ten_out = format!("{}/", s(&tmp.join("ten")));
        let mk = |name, w: &str, many: bool| {
            let mut cmd: Vec<String> = [b, "dither", "-a", "dbs", "--shimmer-weight", w, "-j", "1"]
                .iter()
                .map(|s| s.to_string())
                .collect();
            if many {
                cmd.extend(ten.iter().cloned());
                cmd.extend(["-o".into(), ten_out.clone()]);
            } else {
                cmd.extend([s(&wood).to_string(), "-o".into(), s(&one_out).to_string()]);
            }
            Case::new(
                name,
                &cmd.iter().map(String::as_str).collect::<Vec<_>>(),
                if many { 10 } else { 1 },
            )
        };
        // The first process of a setting builds its tables and writes them
        // (the warm-up round); `-nofile`, with no table files, builds them
        // in every process.
        let nofile = |mut c: Case, name| {
            c.name = name;
            c.cache = "off".into();
            c
        };
        group(
            "dbs on wood, -j 1: one picture a process against ten in one",
            &[
                mk("dbs-1", "0", false),
                mk("dbs-10", "0", true),
                mk("wall-1", "1", false),
                mk("wall-10", "1", true),
                nofile(mk("", "0", false), "dbs-1-nofile"),
                nofile(mk("", "1", false), "wall-1-nofile"),
            ],
            7,
            &[
                ("dbs-1", "dbs-10", "<= 1.25x"),
                ("wall-1", "wall-10", "<= 1.25x"),
                ("dbs-1-nofile", "dbs-10", "-"),
                ("wall-1-nofile", "wall-10", "-"),
                ("wall-1", "dbs-1", "-"),
            ],
        );
    }

    if on("batch") {
        let list = std::fs::read_to_string(root.join("maps/arena1.textures")).expect("the demo's list");
        let mut cmd_plain: Vec<String> = [b, "dither", "-a", "dbs"].iter().map(|s| s.to_string()).collect();
        let mut pictures = Vec::new();
        for l in list.lines() {
            let f: Vec<&str> = l.split_whitespace().collect();
            if f.len() >= 2 && !f[0].starts_with('#') && f[0] != "default" && f[1].ends_with(".png") {
                pictures.push(s(&root.join("maps").join(f[1])).to_string());
            }
        }
        let mut cmd_wall = cmd_plain.clone();
        cmd_wall.extend(["--shimmer-weight".into(), "1".into()]);
        for (c, o) in [(&mut cmd_plain, "plain/"), (&mut cmd_wall, "wall/")] {
            c.extend(pictures.iter().cloned());
            c.extend(["-o".into(), format!("{}/{o}", s(tmp))]);
        }
        group(
            "the demo's textures, one process on every core",
            &[
                Case::new(
                    "batch-plain",
                    &cmd_plain.iter().map(String::as_str).collect::<Vec<_>>(),
                    1,
                ),
                Case::new(
                    "batch-wall",
                    &cmd_wall.iter().map(String::as_str).collect::<Vec<_>>(),
                    1,
                ),
            ],
            3,
            &[("batch-wall", "batch-plain", "<= 2.5x")],
        );
    }
}
