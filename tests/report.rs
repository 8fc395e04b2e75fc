//! `crazy-tools report`: the metrics on known cases, and the command.

use crate::util::{Scratch, root};
use crazy_tools::dither::{Method, Settings, dither};
use crazy_tools::far::{ShimmerSpec, shimmer};
use crazy_tools::map::{self, SymbolTable};
use crazy_tools::measure::compare;
use crazy_tools::poses::random_walk;
use crazy_tools::raycast::{Camera, Engine};
use std::path::Path;

#[test]
fn a_texture_with_no_dithering_shimmers_no_more_than_its_source() {
    // A source made of the four pens: nearest reproduces it, and its shimmer
    // equals the source's exactly (excess 0).
    let s = Settings::method(Method::Nearest);
    let src = image::RgbImage::from_fn(80, 160, |x, y| {
        image::Rgb(s.pens[((x / 5 + y / 7 + x * y / 50) % 4) as usize])
    });
    let t = dither(&src, &s);
    let spec = ShimmerSpec::default();
    let a = shimmer(|x, y| s.pens[t.pen(x, y) as usize].map(f64::from), spec);
    let b = shimmer(|x, y| src.get_pixel(x as u32, y as u32).0.map(f64::from), spec);
    assert!(a > 0.0, "the picture itself does shimmer when scaled");
    assert_eq!(a - b, 0.0);
    // A dithered texture of a smooth picture shimmers more than the picture.
    let smooth = image::RgbImage::from_fn(80, 160, |x, y| image::Rgb([(x * 3) as u8, y as u8, 120]));
    let fs = dither(&smooth, &Settings::default());
    let d = shimmer(
        |x, y| Settings::default().pens[fs.pen(x, y) as usize].map(f64::from),
        spec,
    );
    let s0 = shimmer(|x, y| smooth.get_pixel(x as u32, y as u32).0.map(f64::from), spec);
    assert!(d > s0 + 1.0, "{d} vs {s0}");
}

#[test]
fn the_exact_engine_against_itself_has_no_error() {
    let text = std::fs::read_to_string(root().join("maps/arena1.txt")).unwrap();
    let sym = std::fs::read_to_string(root().join("maps/arena1.sym")).unwrap();
    let table = SymbolTable::parse(Path::new("s"), &sym).unwrap();
    let m = map::compile(Path::new("m"), &text, &table, Default::default())
        .unwrap()
        .map;
    let poses = random_walk(&m, 300, 3);
    let e = compare(&m, &poses, &Camera::default(), Engine::Exact, Engine::Exact);
    assert_eq!(e.columns, 300 * 160);
    assert_eq!(e.mismatch_share(), 0.0);
    assert!(e.height_rel.iter().all(|&v| v == 0.0));
    assert!(e.tex.iter().all(|&v| v == 0));
}

/// Blanks the timing columns, so two runs can be compared.
fn without_timings(md: &str) -> String {
    let mut out = String::new();
    let mut table = "";
    for line in md.lines() {
        if line.starts_with("**Pareto-best**") {
            // Which points are Pareto-best on time depends on the timings.
            out.push_str("PARETO\n");
            continue;
        }
        if line.starts_with("| algorithm | time ms") {
            table = "dbs";
        } else if line.starts_with("| algorithm") {
            table = "dither";
        } else if line.starts_with("| engine") {
            table = "engine";
        } else if line.starts_with("| map") {
            table = "cost";
        } else if !line.starts_with('|') {
            table = "";
        }
        let masked: Vec<&str> = line
            .split('|')
            .enumerate()
            .map(|(i, c)| match (table, i) {
                ("dither", 4) | ("dbs", 2) | ("engine", 2) | ("cost", 4) | ("cost", 5)
                    if !c.contains("---") =>
                {
                    "T"
                }
                _ => c,
            })
            .collect();
        out.push_str(&masked.join("|"));
        out.push('\n');
    }
    out
}

/// `report --quick` of the demo's list and map into `out`, no outside tools.
fn quick_report(out: &str) -> Vec<String> {
    let r = root();
    vec![
        "report".to_string(),
        "--quick".into(),
        "--no-outside".into(),
        "-o".into(),
        out.into(),
        "--textures".into(),
        r.join("maps/arena1.textures").display().to_string(),
        "--map".into(),
        r.join("maps/arena1.txt").display().to_string(),
        "--symbols".into(),
        r.join("maps/arena1.sym").display().to_string(),
    ]
}

#[test]
fn quick_report_writes_tables_and_plots_and_is_deterministic_but_for_timings() {
    let s = Scratch::new("report-quick");
    for out in ["a", "b"] {
        let a = quick_report(out);
        let refs: Vec<&str> = a.iter().map(String::as_str).collect();
        s.run(&refs).ok();
    }
    let md = String::from_utf8(s.read("a/report.md")).unwrap();
    for needle in [
        "## Dithering",
        "Pareto-best",
        "| floyd-steinberg | srgb | no |",
        "ΔE00 blur",
        "far wall",
        "| dbs W=0 | srgb | no |",
        "| dbs W=1 | srgb | no |",
        "### The search against its shimmer weight and its eye",
        "| dbs view=13 |",
        "| dbs blur=0.25 |",
        "### Against the targets",
        "| dbs W=0 | FLIP 28 | ≤ the best one-pass |",
        "| dbs W=0 | flat spread | ≤ atkinson | ",
        "| dbs W=0 | streaks | floyd-steinberg ± 10% | ",
        "| dbs W=1 | far wall | ≤ 0.9x floyd-steinberg |",
        "| dbs W=1 | greys | ≤ 1.5 | ",
        "### What viewers penalise",
        "| algorithm | FLIP of walls | flat spread | streaks | structure | greys |",
        "## The engine",
        "| fixed16 |",
        "| fixed16-dda |",
        "### Cost against work",
        "| 128x128 | 64 |",
    ] {
        assert!(md.contains(needle), "report.md lacks {needle:?}");
    }
    for png in [
        "dither-error-vs-time.png",
        "dither-shimmer-vs-error.png",
        "engine-cost.png",
        "dither-weight-front.png",
        "dither-far-front.png",
        "dither-eye-front.png",
    ] {
        let img = image::open(s.path(&format!("a/{png}"))).unwrap();
        assert_eq!((img.width(), img.height()), (900, 560), "{png}");
    }
    // Three pictures by four algorithms.
    let cmp = image::open(s.path("a/dither-compare.png")).unwrap();
    assert_eq!(
        (cmp.width(), cmp.height()),
        (12 + 4 * (160 + 12 + 56 + 12), 22 + 3 * (160 + 22 + 12) + 12)
    );
    // The search beats Floyd–Steinberg on the headline error, and its
    // shimmer falls as its weight rises.
    let row = |name: &str| -> Vec<f64> {
        let line = md
            .lines()
            .find(|l| l.starts_with(&format!("| {name} | srgb | no |")))
            .unwrap();
        line.split('|').filter_map(|c| c.trim().parse().ok()).collect()
    };
    let (fs, w0, w1, w2) = (
        row("floyd-steinberg"),
        row("dbs W=0"),
        row("dbs W=1"),
        row("dbs W=2"),
    );
    // Cells: time, FLIP 28, FLIP 56, PSNR, ΔE00 blur, PSNR blur, ΔE_OK
    // blur, far wall, shimmer.
    let (flip28, flip56, de00, far, shimmer) = (1, 2, 4, 7, 8);
    assert!(
        w0[de00] < 0.88 * fs[de00],
        "dbs {} against floyd-steinberg {}",
        w0[de00],
        fs[de00]
    );
    // The independent judge: the still search beats floyd-steinberg at
    // both distances.
    assert!(
        w0[flip28] < fs[flip28] && w0[flip56] < fs[flip56],
        "FLIP: dbs {w0:?} against floyd-steinberg {fs:?}"
    );
    assert!(
        w1[de00] < fs[de00] && w1[far] < fs[far] && w1[shimmer] < fs[shimmer],
        "dbs W=1 {w1:?} against floyd-steinberg {fs:?}"
    );
    assert!(
        w2[shimmer] < w1[shimmer] && w1[shimmer] < w0[shimmer],
        "shimmer falls as W rises: {} {} {}",
        w0[shimmer],
        w1[shimmer],
        w2[shimmer]
    );
    assert!(
        md.contains("`dbs` searches for the eye at 28 ppd"),
        "the view is stated"
    );
    let md_b = String::from_utf8(s.read("b/report.md")).unwrap();
    assert_eq!(without_timings(&md), without_timings(&md_b));
}

/// A texture list with no pictures, and a map that cannot be read: one
/// line, exit 1, nothing written.
#[test]
fn report_input_errors_exit_1() {
    let s = Scratch::new("report-errors");
    s.write("none.textures", b"1 a.bitmap\n");
    let map = root().join("maps/arena1.txt").display().to_string();
    let sym = root().join("maps/arena1.sym").display().to_string();
    s.run(&[
        "report",
        "--quick",
        "--no-outside",
        "none.textures",
        "--map",
        &map,
        "-s",
        &sym,
        "-o",
        "r",
    ])
    .fails(1, &["none.textures", "names no pictures"]);
    let list = root().join("maps/arena1.textures").display().to_string();
    s.run(&[
        "report",
        "--quick",
        "--no-outside",
        "--textures",
        &list,
        "--map",
        "missing.map",
        "-o",
        "r",
    ])
    .fails(1, &["missing.map", "no such file"]);
    // A view that is not one: a usage error.
    s.run(&["report", "--quick", "--view", "tele", "-o", "r"])
        .fails(2, &["tele", "not a view"]);
    assert!(!s.path("r").exists());
}

#[test]
fn a_report_through_pal_says_so_and_judges_otherwise() {
    let s = Scratch::new("report-pal");
    let run = |out: &str, extra: &[&str]| {
        let mut a = quick_report(out);
        a.extend(extra.iter().map(|e| e.to_string()));
        let refs: Vec<&str> = a.iter().map(String::as_str).collect();
        s.run(&refs).ok();
        String::from_utf8(s.read(&format!("{out}/report.md"))).unwrap()
    };
    let (rgb, pal) = (run("rgb", &[]), run("pal", &["--display", "pal"]));
    assert!(pal.contains("crazy-tools report --quick ") && pal.contains(" --display pal"));
    assert!(pal.contains("through a PAL decoder") && !rgb.contains("through a PAL decoder"));
    let row = |md: &str| {
        without_timings(md)
            .lines()
            .find(|l| l.starts_with("| floyd-steinberg | srgb | no |"))
            .unwrap()
            .to_string()
    };
    // The same textures, judged on another screen.
    assert_ne!(row(&rgb), row(&pal));
}

/// The report's targets name the demo list's wall setting: the weight the
/// list's default line gives is the one `report::targets` holds to the
/// wall targets.
#[test]
fn the_wall_targets_are_held_by_the_demo_lists_weight() {
    use crazy_tools::report::targets::{WALL, WALL_WEIGHT};
    let list = std::fs::read_to_string(root().join("maps/arena1.textures")).unwrap();
    let default = list
        .lines()
        .find(|l| l.starts_with("default "))
        .expect("the demo list has a default line");
    let words: Vec<&str> = default.split_whitespace().collect();
    let at = words
        .iter()
        .position(|&w| w == "--shimmer-weight")
        .expect("the default line sets a shimmer weight");
    let weight: f64 = words[at + 1].parse().unwrap();
    assert_eq!(weight, WALL_WEIGHT, "{default}");
    assert_eq!(WALL, format!("dbs W={weight}"));
}
