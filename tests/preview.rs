//! `crazy-tools preview`: numerical stability against the exact engine on
//! the hard cases, the blaster against a direct renderer, goldens, and every
//! error of issue 4. Each bound is stated where it is asserted.

use crate::util::{Scratch, demo_scene as demo, golden_bytes, golden_png, root};
use crazy_tools::blaster::Bank;
use crazy_tools::blaster::{draw_column_direct, table_height};
use crazy_tools::c64::MAX_HEIGHT;
use crazy_tools::c64::bitmap::{ScreenBitmap, Texture};
use crazy_tools::fixed::Fx;
use crazy_tools::map::Map;
use crazy_tools::map::Side;
use crazy_tools::measure::compare;
use crazy_tools::poses::random_poses;
use crazy_tools::preview::{self, Ray};
use crazy_tools::raycast::{Camera, Engine, Pose, cast, cast_frame};

/// The test oracle for the blaster: every pixel computed from the hit and
/// the texture, no tables.
fn render_direct(rays: &[Ray], textures: &Bank) -> ScreenBitmap {
    let mut bitmap = ScreenBitmap::default();
    for r in rays {
        if let Some(w) = r.wall()
            && let Some(tex) = textures.get(w.texture)
        {
            draw_column_direct(&mut bitmap, r.cast.column, tex, w.hit.tex_x, w.hit.drawn_height);
        }
    }
    bitmap
}

fn pose(x: f64, y: f64, theta: u8) -> Pose {
    Pose {
        x: Fx::from_f64(x),
        y: Fx::from_f64(y),
        theta,
    }
}

/// Height bound used throughout: the fixed engine truncates to whole rows and
/// its projection is good to 1/128, so |h - h_exact| <= 1 + h_exact/100.
fn height_ok(h: f64, exact: f64) -> bool {
    (h - exact).abs() <= 1.0 + exact / 100.0
}

/// Casts column `c` with both engines and says whether they hit the same
/// square and side, with heights within the bound.
fn agree(m: &Map, p: Pose, c: usize, cam: &Camera) -> bool {
    let ray = cam.ray(p.theta, c);
    let (_, a) = cast(m, p, ray, cam, Engine::Fixed);
    let (_, b) = cast(m, p, ray, cam, Engine::Exact);
    match (a, b) {
        (None, None) => true,
        (Some(a), Some(b)) => {
            (a.map_x, a.map_y, a.side) == (b.map_x, b.map_y, b.side)
                && (!b.height.is_finite() || a.drawn_height == MAX_HEIGHT || height_ok(a.height, b.height))
        }
        _ => false,
    }
}

#[test]
fn axis_parallel_rays_do_not_divide_by_zero_and_hit_the_right_square() {
    let s = demo();
    let cam = Camera::default();
    // Column 80 at theta 0, 16, 32, 48 has dy = 0 or dx = 0 exactly.
    for theta in [0u8, 16, 32, 48] {
        let (dx, dy) = cam.ray(theta, 80);
        assert!(dx.raw() == 0 || dy.raw() == 0);
        let mut agreeing = 0;
        let poses = random_poses(&s.map, 2000, 7);
        for p in &poses {
            let p = Pose { theta, ..*p };
            agreeing += usize::from(agree(&s.map, p, 80, &cam));
        }
        // Bound: 1/0 saturates at $ffff, so the zero axis looks crossable
        // about every 1.0 ray units instead of never; deltaXY then turns
        // positive after about ly/4 steps along the other axis and the ray
        // takes a false step when the position is within 1/4 square of that
        // edge and the wall is farther than that. Measured: 8.7% of random
        // poses at theta 0; the bound is 12%. (The exact engine never steps
        // along a zero component.)
        assert!(
            agreeing * 100 >= poses.len() * 88,
            "theta {theta}: {agreeing} of {}",
            poses.len()
        );
    }
}

#[test]
fn positions_on_grid_lines_and_corners_follow_the_lx_rule() {
    let s = demo();
    let cam = Camera::default();
    let mut cols = 0;
    let mut ok = 0;
    // Exactly on lines and corners of free squares in the start room and hall.
    for (x, y) in [
        (3.0, 3.0),
        (2.0, 5.5),
        (5.5, 4.0),
        (9.0, 9.0),
        (20.0, 16.0),
        (30.0, 16.5),
        (1.0, 2.0),
    ] {
        for theta in 0..64u8 {
            let p = pose(x, y, theta);
            s.check_pose(p).unwrap();
            for c in 0..160 {
                cols += 1;
                ok += usize::from(agree(&s.map, p, c, &cam));
            }
        }
    }
    // Bound: 99% of columns agree with the exact engine (the rest are
    // near-axis rays whose 1/d saturates, as above).
    assert!(ok * 100 >= cols * 99, "{ok} of {cols}");
}

#[test]
fn a_position_on_a_wall_face_looking_away_and_towards_it() {
    // (1.0, 2.5): on the border's east face. Looking west (theta 32) the wall
    // is at distance 0: exact height is infinite, fixed caps at 1023.
    let s = demo();
    let cam = Camera::default();
    let p = pose(1.0, 2.5, 32);
    s.check_pose(p).unwrap();
    let (_, e) = cast(&s.map, p, cam.ray(32, 80), &cam, Engine::Exact);
    let (_, f) = cast(&s.map, p, cam.ray(32, 80), &cam, Engine::Fixed);
    let (e, f) = (e.unwrap(), f.unwrap());
    assert_eq!((e.map_x, f.map_x, e.side, f.side), (0, 0, Side::X, Side::X));
    assert!(e.height.is_infinite());
    assert_eq!((e.drawn_height, f.drawn_height), (MAX_HEIGHT, MAX_HEIGHT));
    // Looking east from there the first x edge is a whole square away (lx = 1.0).
    let (_, f) = cast(&s.map, pose(1.0, 2.5, 0), cam.ray(0, 80), &cam, Engine::Fixed);
    let (_, e) = cast(&s.map, pose(1.0, 2.5, 0), cam.ray(0, 80), &cam, Engine::Exact);
    assert_eq!(f.unwrap().map_x, e.unwrap().map_x);
}

#[test]
fn rays_through_exact_grid_corners_tie_to_y_in_both_engines() {
    // From a square's centre, theta 8 column 80 has dx = dy: the ray passes
    // through every grid corner exactly. Both engines step y on the tie.
    let s = demo();
    let cam = Camera {
        max_steps: 64,
        ..Camera::default()
    };
    let (dx, dy) = cam.ray(8, 80);
    assert_eq!(dx, dy);
    for p in [pose(2.5, 2.5, 8), pose(14.5, 20.5, 8), pose(6.5, 30.5, 8)] {
        let f = cast_frame(&s.map, p, &cam, Engine::Fixed)[80];
        let e = cast_frame(&s.map, p, &cam, Engine::Exact)[80];
        let (f, e) = (f.hit.unwrap(), e.hit.unwrap());
        assert_eq!((f.map_x, f.map_y, f.side), (e.map_x, e.map_y, e.side), "{p:?}");
        assert!(
            height_ok(f.height, e.height),
            "{p:?}: {} vs {}",
            f.height,
            e.height
        );
    }
}

#[test]
fn walls_nearer_than_a_quarter_square_cap_at_1023_without_overflow() {
    let s = demo();
    let cam = Camera::default();
    // (1.1, 5.5) looking west: the border face is 0.1 squares away.
    for (x, theta) in [(1.1, 32u8), (1.2, 32), (1.01, 32), (1.24, 28)] {
        let p = pose(x, 5.5, theta);
        for c in 0..160 {
            let f = cast_frame(&s.map, p, &cam, Engine::Fixed)[c];
            let e = cast_frame(&s.map, p, &cam, Engine::Exact)[c];
            let (f, e) = (f.hit.unwrap(), e.hit.unwrap());
            assert_eq!((f.map_x, f.map_y), (e.map_x, e.map_y));
            assert!(f.drawn_height <= MAX_HEIGHT && e.drawn_height <= MAX_HEIGHT);
            if e.height > 1023.0 {
                assert_eq!(f.drawn_height, MAX_HEIGHT, "{p:?} column {c}: {f:?}");
            }
            // Bound: the uncapped fixed height keeps the 1 row + 1% bound even
            // past 1023 (it is computed in 16+ bits before the cap).
            assert!(
                height_ok(f.height, e.height),
                "{p:?} column {c}: {} vs {}",
                f.height,
                e.height
            );
        }
    }
}

#[test]
fn walls_more_than_16_steps_away_leave_a_blank_column() {
    // The long hall: from (2.5, 16.5) looking east the far wall is 59 squares
    // away; the centre columns see nothing within 16 steps, in both engines.
    let s = demo();
    let cam = Camera::default();
    let p = pose(2.5, 16.5, 0);
    let f = cast_frame(&s.map, p, &cam, Engine::Fixed);
    let e = cast_frame(&s.map, p, &cam, Engine::Exact);
    for c in 76..=84 {
        assert!(f[c].hit.is_none() && e[c].hit.is_none(), "column {c}");
        assert_eq!(f[c].steps, 16);
    }
    // With a larger cap the wall appears: the cap is what hides it.
    let far = Camera { max_steps: 80, ..cam };
    assert!(cast_frame(&s.map, p, &far, Engine::Fixed)[80].hit.is_some());
}

#[test]
fn poses_next_to_the_border_and_every_theta() {
    let s = demo();
    let cam = Camera::default();
    let mut cols = 0;
    let mut ok = 0;
    for (x, y) in [
        (1.01, 1.01),
        (62.99, 1.01),
        (1.01, 62.5),
        (62.9, 62.9),
        (2.0, 3.94921875),
    ] {
        for theta in 0..64u8 {
            let p = pose(x, y, theta);
            if s.check_pose(p).is_err() {
                continue;
            }
            for c in 0..160 {
                cols += 1;
                ok += usize::from(agree(&s.map, p, c, &cam));
            }
        }
    }
    assert!(cols > 10_000);
    // Bound: 99% of columns agree.
    assert!(ok * 100 >= cols * 99, "{ok} of {cols}");
}

/// 100,000 random poses in the demo map: no panic, steps within the cap, and
/// the fixed engine's error against the exact one within the bounds measured
/// for it (`cargo run --release --example engine_stats` prints them).
#[test]
fn hundred_thousand_random_poses_stay_within_the_stated_bounds() {
    let s = demo();
    let cam = Camera::default();
    let poses = random_poses(&s.map, 100_000, 1);
    for (engine, max_mismatch) in [(Engine::Fixed, 0.006), (Engine::Fixed16, 0.0025)] {
        let e = compare(&s.map, &poses, &cam, engine, Engine::Exact);
        assert_eq!(e.columns, 16_000_000);
        assert!(e.max_steps <= 16);
        // Share of columns hitting a different square: measured 0.42% (fixed),
        // 0.15% (16-bit reciprocals).
        assert!(
            e.mismatch_share() <= max_mismatch,
            "{engine:?}: {}",
            e.mismatch_share()
        );
        // Height: mean 0.6%, 99th percentile 3.4% (one row of truncation at
        // far walls), worst 6%.
        assert!(e.height_mean() <= 0.008, "{engine:?}: {}", e.height_mean());
        assert!(
            e.height_quantile(0.99) <= 0.04,
            "{engine:?}: {}",
            e.height_quantile(0.99)
        );
        assert!(
            e.height_quantile(1.0) <= 0.07,
            "{engine:?}: {}",
            e.height_quantile(1.0)
        );
        // Texture column, the seed's way (offset from the integer height):
        // mean about 3 columns, more than one column off in about 26% of
        // columns, worst 79 (a seam: 0 against 79).
        assert!(e.tex_mean() <= 4.0, "{engine:?}: {}", e.tex_mean());
        assert!(e.tex_over_one() <= 0.30, "{engine:?}: {}", e.tex_over_one());
    }
    // The proposal: texture columns from the stepper's state. Measured: mean
    // 0.33 columns, more than one off in 0.20% of columns.
    let e = compare(&s.map, &poses, &cam, Engine::Fixed16Dda, Engine::Exact);
    assert!(e.mismatch_share() <= 0.0025, "{}", e.mismatch_share());
    assert!(e.tex_mean() <= 0.5, "{}", e.tex_mean());
    assert!(e.tex_over_one() <= 0.005, "{}", e.tex_over_one());
    // The near-axis columns are where fixed16 goes wrong most.
    let f16 = compare(&s.map, &poses, &cam, Engine::Fixed16, Engine::Exact);
    assert!(
        f16.near_axis_share() > 5.0 * f16.mismatch_share(),
        "{}",
        f16.near_axis_share()
    );
    // robust: the targets are a different square in at most 0.02%
    // of columns, a texture column off by more than one in at most 0.2%,
    // and a height p99 no worse than fixed16's. Measured: no column hits a
    // different square (it steps as exact does), texture mean 0.001 and
    // none more than one off but seams, height p99 1.9% (rounded rows).
    let r = compare(&s.map, &poses, &cam, Engine::Robust, Engine::Exact);
    assert_eq!(r.hit_mismatch + r.different_square, 0);
    assert!(r.tex_over_one() <= 0.002, "{}", r.tex_over_one());
    assert!(
        r.height_quantile(0.99) <= f16.height_quantile(0.99),
        "{}",
        r.height_quantile(0.99)
    );
}

/// The blaster (pre-shifted copies, height tables, the seed's quirks) against
/// a renderer that computes every pixel from the hit and the texture: the
/// same bytes except in columns whose height the seed's table quirks change.
#[test]
fn blaster_matches_the_direct_renderer_except_where_the_quirks_apply() {
    let s = demo();
    let cam = Camera::default();
    let mut textures = Bank::default();
    let mut z = 12345u64;
    for n in 1..=236u8 {
        let pens = (0..12800)
            .map(|_| {
                z = z.wrapping_mul(6364136223846793005).wrapping_add(1);
                (z >> 62) as u8
            })
            .collect();
        textures.add(n, Texture::from_pens(pens));
    }
    let mut quirk_columns = 0;
    let mut differing_quirk_columns = 0;
    let mut poses = random_poses(&s.map, 3000, 99);
    // Add near-wall poses so that heights over 238 are common.
    poses.extend((0..64).map(|t| pose(1.05, 5.5, t)));
    poses.extend((0..64).map(|t| pose(3.5, 12.3, t)));
    for p in poses {
        let rays = preview::cast(&s, p, &cam, Engine::Fixed);
        let a = preview::render(&rays, &textures);
        let b = render_direct(&rays, &textures);
        for c in &rays {
            let x = c.cast.column;
            let differs = (0..200).any(|r| a.pen(x, r) != b.pen(x, r));
            let quirk = c.wall().is_some_and(|w| {
                let h = w.hit.drawn_height;
                table_height(h) != h && h > 0
            });
            if quirk {
                quirk_columns += 1;
                differing_quirk_columns += usize::from(differs);
            } else {
                assert!(
                    !differs,
                    "{p:?} column {x}: blaster and direct renderer differ, hit {:?}",
                    c.wall()
                );
            }
        }
        // Rows 160..199 stay free.
        assert!((160..200).all(|r| (0..160).all(|x| a.pen(x, r) == 0)));
    }
    assert!(
        quirk_columns > 100,
        "the test reaches the quirks: {quirk_columns}"
    );
    assert!(differing_quirk_columns > 0, "the quirks change some pixels");
    eprintln!("quirk columns: {quirk_columns}, of which differ: {differing_quirk_columns}");
}

// ---- the command line ----

use crate::util::preview_demo as run;

#[test]
fn goldens_for_three_poses() {
    let s = Scratch::new("preview-goldens");
    for (name, pos) in [
        ("start", &[][..]),
        ("hall", &["--pos", "3.5,16.5", "--theta", "0"][..]),
        ("corner", &["--pos", "9.5,11.5", "--theta", "40"][..]),
    ] {
        let png = format!("{name}.png");
        let prg = format!("{name}.prg");
        let koa = format!("{name}.koa");
        let csv = format!("{name}.csv");
        let mut a = vec!["-o", &png, "--prg", &prg, "--koala", &koa, "--dump-rays", &csv];
        a.extend_from_slice(pos);
        run(&s, &a).ok();
        golden_bytes(&format!("preview/{name}.prg"), &s.read(&prg));
        golden_png(&format!("preview/{name}.png"), &s.path(&png));
        golden_bytes(&format!("preview/{name}.csv"), &s.read(&csv));
        let koala = s.read(&koa);
        assert_eq!(koala.len(), 10003);
        assert_eq!(&koala[..2], &[0x00, 0x60]);
        assert_eq!(
            &koala[2..8002],
            &s.read(&prg)[2..],
            "Koala's bitmap is the buffer"
        );
    }
}

#[test]
fn dump_rays_follows_its_contract() {
    let s = Scratch::new("preview-csv");
    run(&s, &["--engine", "exact", "--dump-rays", "r.csv"]).ok();
    let csv = String::from_utf8(s.read("r.csv")).unwrap();
    let mut lines = csv.lines();
    assert_eq!(
        lines.next(),
        Some("column,px,py,dx,dy,g,hit,map_x,map_y,value,side,height,tex_x,texture")
    );
    let rows: Vec<Vec<&str>> = lines.map(|l| l.split(',').collect()).collect();
    assert_eq!(rows.len(), 160);
    for (i, r) in rows.iter().enumerate() {
        assert_eq!(r.len(), 14);
        assert_eq!(r[0], i.to_string());
        assert_eq!((r[1], r[2]), ("2", "3.94921875"));
        if r[6] == "1" {
            // height = g/t for the hit point p + t*d, checked from the row itself.
            let (px, py, dx, dy, g): (f64, f64, f64, f64, f64) = (
                r[1].parse().unwrap(),
                r[2].parse().unwrap(),
                r[3].parse().unwrap(),
                r[4].parse().unwrap(),
                r[5].parse().unwrap(),
            );
            let (mx, my): (f64, f64) = (r[7].parse().unwrap(), r[8].parse().unwrap());
            let t = if r[10] == "x" {
                let edge = if dx > 0.0 { mx } else { mx + 1.0 };
                (edge - px) / dx
            } else {
                let edge = if dy > 0.0 { my } else { my + 1.0 };
                (edge - py) / dy
            };
            let h: f64 = r[11].parse().unwrap();
            assert!((h - g / t).abs() < 1e-9 * h.max(1.0), "row {i}: {h} vs {}", g / t);
            let tex: u32 = r[12].parse().unwrap();
            assert!(tex < 80);
        }
    }
}

#[test]
fn errors_are_one_line_exit_1_and_write_nothing() {
    let s = Scratch::new("preview-errors");
    let cases: &[(&[&str], &[&str])] = &[
        (
            &["--pos", "5.5,13.5", "-o", "f.png"],
            &["inside a wall", "square (5, 13) holds value"],
        ),
        (&["--pos", "70,3", "-o", "f.png"], &["outside the 64x64 map"]),
        (&["--pos", "-1,3", "-o", "f.png"], &["outside"]),
    ];
    for (extra, needles) in cases {
        run(&s, extra).fails(1, needles);
    }
    // An open border.
    let mut text = std::fs::read_to_string(root().join("maps/arena1.txt")).unwrap();
    text.replace_range(10..11, " ");
    s.write("open.txt", text.as_bytes());
    let sym = root().join("maps/arena1.sym").display().to_string();
    let tex = root().join("maps/arena1.textures").display().to_string();
    s.run(&[
        "preview",
        "--map",
        "open.txt",
        "--symbols",
        &sym,
        "--textures",
        &tex,
        "-o",
        "f.png",
    ])
    .fails(1, &["open.txt", "open border", "square (10, 63)"]);
    // Missing textures: list every number the view needs.
    s.write(
        "few.textures",
        format!("1 {}\n", root().join("assets/greybrick.png").display()).as_bytes(),
    );
    let map = root().join("maps/arena1.txt").display().to_string();
    s.run(&[
        "preview",
        "--map",
        &map,
        "--symbols",
        &sym,
        "--textures",
        "few.textures",
        "-o",
        "f.png",
    ])
    .fails(1, &["need textures 4, 64, 66, 81, 88, 89", "--texture N=PATH"]);
    // A .bitmap of the wrong size and one with the wrong load address.
    s.write("short.bitmap", &[0x00, 0x80, 1, 2, 3]);
    let mut bad = vec![0u8; 6402];
    bad[1] = 0x60;
    s.write("badload.bitmap", &bad);
    for (f, needle) in [
        ("short.bitmap", "byte 5: file is 5 bytes, expected 6402"),
        ("badload.bitmap", "byte 1: load address is $6000, expected $8000"),
    ] {
        let t = format!("4={f}");
        run(&s, &["--texture", &t, "-o", "f.png"]).fails(1, &[f, needle]);
    }
    // Unreadable files.
    s.run(&["preview", "--map", "nope.map", "-o", "f.png"])
        .fails(1, &["nope.map", "no such file"]);
    std::fs::write(s.path("m.map"), vec![0u8; 4098]).unwrap();
    // A map's key (beside it) comes first: it holds the room's size.
    s.run(&["preview", "--map", "m.map", "-o", "f.png"])
        .fails(1, &["m.key", "no such file"]);
    let mut key = vec![0u8; 258];
    key[1] = 0x50;
    s.write("m.key", &key);
    s.run(&["preview", "--map", "m.map", "-o", "f.png"])
        .fails(1, &["m.map", "byte 1: load address is $0000"]);
    // A map value the key has no entry for (128..255).
    let mut big = vec![0u8; 4098];
    big[1] = 0xc0;
    big[2 + 64 * 5 + 7] = 200;
    s.write("big.map", &big);
    let mut key = vec![0u8; 258];
    key[1] = 0x50;
    s.write("big.key", &key);
    s.run(&["preview", "--map", "big.map", "-o", "f.png"]).fails(
        1,
        &["big.map:byte 329", "square (7, 5) holds value 200, above 127"],
    );
    // No output asked for is a usage error.
    run(&s, &[]).fails(2, &["needs an output"]);
    assert!(!s.path("f.png").exists(), "{}", s.listing());
}

#[test]
fn the_binary_map_and_key_render_like_the_text_map() {
    let s = Scratch::new("preview-binary");
    let r = root();
    let m = r.join("maps/arena1.txt").display().to_string();
    let sym = r.join("maps/arena1.sym").display().to_string();
    let tex = r.join("maps/arena1.textures").display().to_string();
    s.run(&["mapmake", &m, "--symbols", &sym, "-o", "a.map"]).ok();
    s.run(&[
        "preview",
        "--map",
        "a.map",
        "--textures",
        &tex,
        "--prg",
        "bin.prg",
    ])
    .ok();
    run(&s, &["--prg", "text.prg"]).ok();
    assert_eq!(s.read("bin.prg"), s.read("text.prg"));
    // .bitmap textures made by dither with the list's options (as the
    // Makefile makes them) give the same frame as the PNGs dithered in
    // memory with the same options.
    let mut args = vec![
        "preview".to_string(),
        "--map".into(),
        "a.map".into(),
        "--prg".into(),
        "bm.prg".into(),
    ];
    let list = crazy_tools::textures::TextureList::read(&r.join("maps/arena1.textures")).unwrap();
    assert!(!list.options.is_empty(), "the demo list gives dither options");
    for (n, png) in &list.files {
        let out = format!("t{n}.bitmap");
        s.run(&[
            "dither",
            "--options-from",
            &tex,
            png.to_str().unwrap(),
            "-o",
            &out,
        ])
        .ok();
        args.push("--texture".into());
        args.push(format!("{n}={out}"));
    }
    let refs: Vec<&str> = args.iter().map(String::as_str).collect();
    s.run(&refs).ok();
    assert_eq!(s.read("bm.prg"), s.read("text.prg"));
}

/// `--raw-dir/--raw-cam` cast the fan as given: the same frame as the
/// theta it equals, and any ray one asks for (one LSB off the x axis here).
#[test]
fn a_raw_ray_fan_is_cast_as_given() {
    let s = Scratch::new("preview-raw-fan");
    // theta 16 is dir (0, 64.0) with the seed's step (dir/128 turned).
    let cam = Camera::default();
    for theta in [0u8, 16, 37] {
        let (dx, dy) = cam.ray(theta, 80);
        let (d81x, d81y) = cam.ray(theta, 81);
        let (cx, cy) = (d81x.raw() - dx.raw(), d81y.raw() - dy.raw());
        run(
            &s,
            &[
                "--theta",
                &theta.to_string(),
                "-o",
                "t.png",
                "--dump-rays",
                "t.csv",
            ],
        )
        .ok();
        run(
            &s,
            &[
                "--raw-dir",
                &format!("{},{}", dx.raw(), dy.raw()),
                "--raw-cam",
                &format!("{cx},{cy}"),
                "-o",
                "r.png",
                "--dump-rays",
                "r.csv",
            ],
        )
        .ok();
        assert_eq!(s.read("t.png"), s.read("r.png"), "theta {theta}");
        assert_eq!(s.read("t.csv"), s.read("r.csv"), "theta {theta}");
    }
    run(
        &s,
        &[
            "--raw-dir",
            "16384,1",
            "--raw-cam",
            "0,-128",
            "--dump-rays",
            "lsb.csv",
        ],
    )
    .ok();
    let csv = String::from_utf8(s.read("lsb.csv")).unwrap();
    let rows: Vec<Vec<&str>> = csv.lines().skip(1).map(|l| l.split(',').collect()).collect();
    assert_eq!(rows.len(), 160);
    // Column 80 is the centre ray, one LSB (1/256) off the x axis; column
    // c is dir + (c - 80)·cam.
    assert_eq!((rows[80][3], rows[80][4]), ("64", "0.00390625"));
    assert_eq!((rows[81][3], rows[81][4]), ("64", "-0.49609375"));
    assert_eq!((rows[0][3], rows[0][4]), ("64", "40.00390625"));
}

/// Every word on the demo's walls reads left to right from inside its room:
/// from poses along the wall, the letter textures the frame shows, left to
/// right, are each time a run of the word in its order, and together they
/// cover the whole word. (Found by reading the text map: every word is on a
/// north wall, which the player sees looking north, east to the right.)
#[test]
fn the_demo_maps_words_read_left_to_right() {
    let s = demo();
    let text = std::fs::read_to_string(root().join("maps/arena1.txt")).unwrap();
    let lines: Vec<&str> = text.lines().collect();
    let letter = |c: u8| -> u8 { if c == b'.' { 90 } else { 64 + (c - b'A') } };
    let cam = Camera::default();
    let words = ["THE.LAST.ROOM", "HELLO.WORLD", "CRAZY", "RAYCASTER", "SUPER.CPU"];
    for word in words {
        // Where the word's letters are, written either way round: the frame
        // must show them in the word's order.
        let reversed: String = word.chars().rev().collect();
        let (line, col) = lines
            .iter()
            .enumerate()
            .find_map(|(i, l)| l.find(word).or_else(|| l.find(&reversed)).map(|c| (i, c)))
            .unwrap_or_else(|| panic!("{word} is not in the map"));
        // Text line i is y = 63 - i; the room is below (south of) the word.
        let wall_y = 63 - line as i32;
        let want: Vec<u8> = word.bytes().map(letter).collect();
        let mut seen = std::collections::BTreeSet::new();
        for k in 0..word.len() {
            let x = (col + k) as f64 + 0.5;
            // The nearest free square 1.5 to 3.5 squares from the wall.
            let Some(p) = (1..=3)
                .map(|d| pose(x, wall_y as f64 - d as f64 - 0.5, 16))
                .find(|p| s.check_pose(*p).is_ok())
            else {
                continue;
            };
            let mut shown: Vec<u8> = preview::cast(&s, p, &cam, Engine::Exact)
                .iter()
                .filter_map(|r| r.wall().filter(|w| w.hit.map_y == wall_y).map(|w| w.texture))
                .filter(|t| want.contains(t))
                .collect();
            shown.dedup();
            if shown.is_empty() {
                continue;
            }
            // Runs of one letter (HELLO's LL) show as one run.
            let mut runs = want.clone();
            runs.dedup();
            assert!(
                runs.windows(shown.len()).any(|w| w == shown.as_slice()),
                "{word} from ({x}, {}): the wall shows {shown:?}, not a run of {want:?}",
                p.y
            );
            seen.extend(shown);
        }
        let all: std::collections::BTreeSet<u8> = want.iter().copied().collect();
        assert_eq!(seen, all, "{word}: not every letter was seen");
    }
}

/// `--built DIR`: a listed PNG is read from DIR/<stem>.bitmap when that is
/// there (what the pipeline built, what the C64 loads), and dithered with
/// its list line's options when it is not.
#[test]
fn preview_reads_the_pipelines_bitmaps_when_they_are_there() {
    let s = Scratch::new("preview-built");
    let r = root();
    // No built folder yet: the same frame as without --built.
    std::fs::create_dir_all(s.path("built")).unwrap();
    run(&s, &["--built", "built", "--prg", "none.prg"]).ok();
    run(&s, &["--prg", "plain.prg"]).ok();
    assert_eq!(s.read("none.prg"), s.read("plain.prg"));
    // A built greybrick (texture 1, the border in view at the start) that
    // differs from what the list's options would make: the frame shows it.
    let grey = r.join("assets/greybrick.png");
    s.run(&[
        "dither",
        "-a",
        "nearest",
        grey.to_str().unwrap(),
        "-o",
        "built/greybrick.bitmap",
    ])
    .ok();
    run(&s, &["--built", "built", "--prg", "built.prg"]).ok();
    run(
        &s,
        &["--texture", "1=built/greybrick.bitmap", "--prg", "texture.prg"],
    )
    .ok();
    assert_eq!(s.read("built.prg"), s.read("texture.prg"));
    assert_ne!(s.read("built.prg"), s.read("plain.prg"));
}
