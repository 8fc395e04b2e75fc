//! `crazy-tools walk`, `sheet` and `mapmake --png`: the animation's frames
//! against `preview` at the same poses, collisions, `Animate()`, the sheet's
//! layout, the map picture's colours, and every bad input the issue lists.

use crate::util::{Scratch, root};
use std::path::{Path, PathBuf};

/// The demo's texture list with nearest-colour dithering (fast) and
/// absolute paths, written into the scratch folder; its animate line kept.
fn fast_list(s: &Scratch) -> PathBuf {
    let text = std::fs::read_to_string(root().join("maps/arena1.textures")).unwrap();
    let assets = root().join("assets");
    let text = text
        .replace("default -a dbs --shimmer-weight 1", "default -a nearest")
        .replace("../assets", &assets.display().to_string());
    assert!(text.contains("animate 127="), "the demo list animates value 127");
    s.write("fast.textures", text.as_bytes())
}

fn scene_args(s: &Scratch) -> Vec<String> {
    let r = root();
    vec![
        "--map".into(),
        r.join("maps/arena1.txt").display().to_string(),
        "--symbols".into(),
        r.join("maps/arena1.sym").display().to_string(),
        "--textures".into(),
        fast_list(s).display().to_string(),
        // The seed's cap, given: the arena's long views run out of it, and
        // the default cap would add a warning (tests/newcomer.rs).
        "--max-steps".into(),
        "16".into(),
    ]
}

fn run(s: &Scratch, cmd: &str, scene: &[String], extra: &[&str]) -> crate::util::Run {
    let mut v: Vec<&str> = vec![cmd];
    v.extend(scene.iter().map(String::as_str));
    v.extend(extra);
    s.run(&v)
}

/// The GIF's frames as full RGB pictures: each frame drawn over the one
/// before (disposal "keep"), transparent pixels left as they were.
fn gif_frames(path: &Path) -> Vec<image::RgbImage> {
    let mut opts = gif::DecodeOptions::new();
    opts.set_color_output(gif::ColorOutput::RGBA);
    let mut dec = opts.read_info(std::fs::File::open(path).unwrap()).unwrap();
    let (w, h) = (u32::from(dec.width()), u32::from(dec.height()));
    let mut screen = image::RgbImage::new(w, h);
    let mut out = Vec::new();
    while let Some(f) = dec.read_next_frame().unwrap() {
        assert_eq!(f.dispose, gif::DisposalMethod::Keep);
        for y in 0..u32::from(f.height) {
            for x in 0..u32::from(f.width) {
                let i = ((y * u32::from(f.width) + x) * 4) as usize;
                if f.buffer[i + 3] != 0 {
                    let p = image::Rgb([f.buffer[i], f.buffer[i + 1], f.buffer[i + 2]]);
                    screen.put_pixel(u32::from(f.left) + x, u32::from(f.top) + y, p);
                }
            }
        }
        out.push(screen.clone());
    }
    out
}

/// The APNG's frames as full RGB pictures (each frame's rectangle drawn
/// over the one before).
fn apng_frames(path: &Path) -> Vec<image::RgbImage> {
    let dec = png::Decoder::new(std::io::BufReader::new(std::fs::File::open(path).unwrap()));
    let mut r = dec.read_info().unwrap();
    let (w, h) = (r.info().width, r.info().height);
    let palette = r.info().palette.clone().unwrap().into_owned();
    let n = r.info().animation_control().unwrap().num_frames;
    let mut screen = image::RgbImage::new(w, h);
    let mut buf = vec![0; r.output_buffer_size().unwrap()];
    let mut out = Vec::new();
    for _ in 0..n {
        r.next_frame(&mut buf).unwrap();
        let fc = *r.info().frame_control().unwrap();
        for y in 0..fc.height {
            for x in 0..fc.width {
                let i = buf[(y * fc.width + x) as usize] as usize;
                let p = image::Rgb([palette[3 * i], palette[3 * i + 1], palette[3 * i + 2]]);
                screen.put_pixel(fc.x_offset + x, fc.y_offset + y, p);
            }
        }
        out.push(screen.clone());
    }
    out
}

fn read_poses(path: &Path) -> Vec<(String, String, String)> {
    std::fs::read_to_string(path)
        .unwrap()
        .lines()
        .filter(|l| !l.starts_with('#'))
        .map(|l| {
            let f: Vec<&str> = l.split_whitespace().collect();
            (f[0].to_string(), f[1].to_string(), f[2].to_string())
        })
        .collect()
}

fn decode(path: &Path) -> image::RgbImage {
    image::open(path).unwrap().to_rgb8()
}

#[test]
fn every_frame_is_preview_at_its_pose_pixel_for_pixel() {
    let s = Scratch::new("walk-frames");
    let scene = scene_args(&s);
    // North from the start, a turn, east along the corridor.
    let keys = "F12 L5 R21 F9 W2";
    run(
        &s,
        "walk",
        &scene,
        &[
            "--script", keys, "--pos", "2.5,3.5", "-o", "w.gif", "--apng", "w.png", "--poses", "w.path",
        ],
    )
    .ok();
    let frames = gif_frames(&s.path("w.gif"));
    assert_eq!(frames.len(), 12 + 5 + 21 + 9 + 2);
    assert!(frames.iter().all(|f| f.dimensions() == (320, 200)));
    let poses = read_poses(&s.path("w.path"));
    assert_eq!(poses.len(), frames.len());
    assert_eq!(poses[0], ("2.5".into(), "3.5".into(), "16".into()));
    for k in [0, 11, 12, 20, 38, 47, frames.len() - 1] {
        let (x, y, t) = &poses[k];
        let out = format!("p{k}.png");
        run(
            &s,
            "preview",
            &scene,
            &["--pos", &format!("{x},{y}"), "--theta", t, "-o", &out],
        )
        .ok();
        assert!(
            decode(&s.path(&out)) == frames[k],
            "frame {k} differs from preview at {x},{y} theta {t}"
        );
    }
    // The APNG has the same frames.
    let apng = apng_frames(&s.path("w.png"));
    assert_eq!(apng.len(), frames.len());
    assert!(apng == frames, "the APNG's frames differ from the GIF's");
    // The same bytes on one thread.
    let one = [
        "-j1", "--script", keys, "--pos", "2.5,3.5", "-o", "w1.gif", "--apng", "w1.png",
    ];
    run(&s, "walk", &scene, &one).ok();
    assert!(s.read("w1.gif") == s.read("w.gif") && s.read("w1.png") == s.read("w.png"));
    // --scale and --minimap change the size, not the frame count.
    run(
        &s,
        "walk",
        &scene,
        &["--script", "F3", "--scale", "2", "--minimap", "-o", "m.gif"],
    )
    .ok();
    let m = gif_frames(&s.path("m.gif"));
    assert_eq!(m.len(), 3);
    // The map beside: 64 squares of 400/64 = 6 pixels.
    assert_eq!(m[0].dimensions(), (640 + 64 * 6, 400));
    // --frames-dir writes the same frames as PNGs.
    run(&s, "walk", &scene, &["--script", "F3", "--frames-dir", "frames"]).ok();
    for k in 0..3 {
        let mut one = gif_frames(&s.path("m.gif"))[k].clone();
        one = image::imageops::crop_imm(&one, 0, 0, 640, 400).to_image();
        let small = decode(&s.path(&format!("frames/frame-{k:05}.png")));
        assert_eq!(small.dimensions(), (320, 200));
        assert!(image::imageops::resize(&small, 640, 400, image::imageops::FilterType::Nearest) == one);
    }
}

/// The map text's square (x, y): `y` counts up from the last line.
fn occupied(map: &[&str], x: i64, y: i64) -> bool {
    map[(63 - y) as usize].as_bytes()[x as usize] != b' '
}

#[test]
fn walking_into_walls_stops_at_them_and_64_turns_come_back() {
    let s = Scratch::new("walk-walls");
    let scene = scene_args(&s);
    // North into CRAZY's wall, then about, across the room into the east
    // wall, diagonals into corners, backwards into the south wall.
    let keys = "F120 L16 F200 R40 FL30 B150 L64 W";
    run(&s, "walk", &scene, &["--script", keys, "--poses", "p.path"]).ok();
    let text = std::fs::read_to_string(root().join("maps/arena1.txt")).unwrap();
    let map: Vec<&str> = text.lines().collect();
    let poses = read_poses(&s.path("p.path"));
    assert_eq!(poses.len(), 120 + 16 + 200 + 40 + 30 + 150 + 64 + 1);
    for (i, (x, y, _)) in poses.iter().enumerate() {
        let (x, y): (f64, f64) = (x.parse().unwrap(), y.parse().unwrap());
        assert!(
            !occupied(&map, x.floor() as i64, y.floor() as i64),
            "pose {i} at ({x}, {y}) is in a wall"
        );
    }
    // 120 steps north from y = 3.949 stop below the wall at y = 13.
    let y119: f64 = poses[119].1.parse().unwrap();
    assert!((12.875..13.0).contains(&y119), "{y119}");
    // The 64 turns bring theta back to what it was before them.
    let n = poses.len();
    assert_eq!(poses[n - 1].2, poses[n - 65].2);
}

#[test]
fn the_animated_texture_steps_through_its_cycle() {
    let s = Scratch::new("walk-animate");
    // Three textures as .bitmaps, so walk and preview show the same bytes.
    let assets = root().join("assets");
    for name in ["smiley", "frowny", "logo"] {
        s.run(&[
            "dither",
            &assets.join(format!("{name}.png")).display().to_string(),
            "-a",
            "nearest",
            "-o",
            &format!("{name}.bitmap"),
        ])
        .ok();
    }
    let mut scene = scene_args(&s);
    for (n, name) in [(16, "smiley"), (17, "frowny"), (18, "logo")] {
        scene.push("--texture".into());
        scene.push(format!("{n}={}", s.path(&format!("{name}.bitmap")).display()));
    }
    // In front of the pillar '?' (value 127) in the room of pillars.
    let pose = ["--pos", "20.5,19.5", "--theta", "16"];
    let mut args = vec!["--script", "W36", "--animate", "127=16,17,18/12", "-o", "a.gif"];
    args.extend(pose);
    run(&s, "walk", &scene, &args).ok();
    let frames = gif_frames(&s.path("a.gif"));
    assert_eq!(frames.len(), 36);
    for (step, name) in [(0, "smiley"), (1, "frowny"), (2, "logo")] {
        // preview shows the key's own entry (texture 16): give 16 the file
        // of the cycle's step.
        let mut sc = scene.clone();
        sc.push("--texture".into());
        sc.push(format!("16={}", s.path(&format!("{name}.bitmap")).display()));
        let out = format!("{name}.png");
        let mut a = pose.to_vec();
        a.extend(["-o", out.as_str()]);
        run(&s, "preview", &sc, &a).ok();
        let want = decode(&s.path(&out));
        for k in [12 * step, 12 * step + 11] {
            assert!(frames[k] == want, "frame {k} does not show {name}");
        }
    }
    assert!(frames[0] != frames[12] && frames[12] != frames[24]);
}

#[test]
fn the_sheet_lays_out_tiles_and_the_map_picture_has_average_colours() {
    let s = Scratch::new("sheet");
    let red = image::RgbImage::from_pixel(80, 160, image::Rgb([181, 40, 40]));
    let blue = image::RgbImage::from_pixel(80, 160, image::Rgb([20, 20, 160]));
    red.save(s.path("red.png")).unwrap();
    blue.save(s.path("blue.png")).unwrap();
    s.write("t.textures", b"default -a nearest\n1 red.png\n2 blue.png\n");
    s.run(&[
        "sheet",
        "t.textures",
        "-o",
        "sheet.png",
        "--algorithms",
        "nearest,floyd-steinberg",
    ])
    .ok();
    let img = decode(&s.path("sheet.png"));
    // Two blocks of three tiles (source, two results) a row of 8 tiles: 2
    // blocks, side by side; tile (b, t) at x = 10 + b*520 + t*170, y = 30.
    assert_eq!(
        img.dimensions(),
        (10 + 2 * (3 * 170 - 10 + 20), 10 + 20 + 160 + 34 + 10)
    );
    let colodore_red = [0x81, 0x33, 0x38];
    let colodore_blue = [0x2e, 0x2c, 0x9b];
    assert_eq!(
        img.get_pixel(10 + 50, 30 + 80).0,
        [181, 40, 40],
        "block 0's source"
    );
    assert_eq!(
        img.get_pixel(10 + 170 + 50, 30 + 80).0,
        colodore_red,
        "block 0's nearest"
    );
    assert_eq!(
        img.get_pixel(10 + 340 + 50, 30 + 80).0,
        colodore_red,
        "block 0's floyd-steinberg"
    );
    assert_eq!(
        img.get_pixel(10 + 520 + 50, 30 + 80).0,
        [20, 20, 160],
        "block 1's source"
    );
    assert_eq!(
        img.get_pixel(10 + 520 + 170 + 50, 30 + 80).0,
        colodore_blue,
        "block 1's nearest"
    );

    // A bordered 8x8 map of texture 1 with one square of texture 2.
    let mut rows = vec!["11111111".to_string(); 1];
    rows.extend(std::iter::repeat_n("1      1".to_string(), 6));
    rows.push("11111111".into());
    rows[2] = "1   2  1".into(); // the text's third line: y = 5
    s.write("m.txt", (rows.join("\n") + "\n").as_bytes());
    s.write("m.sym", b"1 1 1 1\n2 2 2 2\n");
    s.run(&[
        "mapmake",
        "m.txt",
        "--symbols",
        "m.sym",
        "--size",
        "8x8",
        "--textures",
        "t.textures",
        "--png",
        "m.png",
        "--square",
        "4",
        "--pos",
        "2.5,2.5",
    ])
    .ok();
    let m = decode(&s.path("m.png"));
    assert_eq!(m.dimensions(), (32, 32));
    // Square (x, y) is at pixels (4x.., 4(7-y)..): north is up.
    assert_eq!(m.get_pixel(4 * 4 + 2, 4 * (7 - 5) + 2).0, colodore_blue);
    assert_eq!(m.get_pixel(2, 2).0, colodore_red);
    assert_eq!(
        m.get_pixel(4 * 6 + 1, 4 * (7 - 2) + 1).0,
        crazy_tools::minimap::FLOOR
    );
    assert_eq!(m.get_pixel(10, 32 - 10).0, crazy_tools::minimap::PLAYER);
    assert!(!s.path("m.map").exists(), "--png alone writes no map");
}

#[test]
fn bad_walks_name_the_file_and_line_and_write_nothing() {
    let s = Scratch::new("walk-errors");
    let scene = scene_args(&s);
    s.write("wall.path", b"2.5 3.5 16\n# a comment\n1.5 12.5 16\n0.5 0.5 0\n");
    s.write("off.path", b"2.5 3.5 16\n70 3 16\n");
    s.write("empty.path", b"# nothing\n\n");
    s.write("theta.path", b"2.5 3.5 64\n");
    s.write("bad.keys", b"F12 L4\n  F3 X2\n");
    s.write("nolist.textures", b"1 x.png\nanimate 127=1,200/4\n");
    let gif = ["-o", "w.gif"];
    let cases: Vec<(Vec<&str>, i32, Vec<&str>)> = vec![
        (
            vec!["--path", "wall.path"],
            1,
            vec!["wall.path:4:1", "is inside a wall", "arena1.txt"],
        ),
        (
            vec!["--path", "off.path"],
            1,
            vec!["off.path:2:1", "outside the 64x64 map"],
        ),
        (vec!["--path", "empty.path"], 1, vec!["empty.path", "no pose"]),
        (
            vec!["--path", "theta.path"],
            1,
            vec!["theta.path:1:9", "theta '64'"],
        ),
        (
            vec!["--script-file", "bad.keys"],
            1,
            vec!["bad.keys:2:6", "unknown key 'X'"],
        ),
        (
            vec!["--script", "F2 Q1"],
            2,
            vec!["--script:1:4", "unknown key 'Q'"],
        ),
        (
            vec!["--script", "F2", "--theta", "64"],
            2,
            vec!["--theta 64", "0..63"],
        ),
        (
            vec!["--script", "F2", "--animate", "127=16,99/4"],
            2,
            vec!["--animate 127=16,99/4", "texture 99", "no file"],
        ),
        (
            vec!["--script", "F2", "--pos", "0.5,0.5"],
            1,
            vec!["inside a wall"],
        ),
        (
            vec!["--script", "F2", "--animate", "127=16/0"],
            2,
            vec!["--animate", "frames per step '0'"],
        ),
    ];
    for (extra, code, needles) in cases {
        let mut a = extra.clone();
        a.extend(gif);
        run(&s, "walk", &scene, &a).fails(code, &needles);
        assert!(!s.path("w.gif").exists(), "{extra:?} wrote the GIF");
    }
    // An animate line of the texture list naming a texture no file provides.
    let r = root();
    s.run(&[
        "walk",
        "--map",
        &r.join("maps/arena1.txt").display().to_string(),
        "--symbols",
        &r.join("maps/arena1.sym").display().to_string(),
        "--textures",
        "nolist.textures",
        "--script",
        "F1",
        "-o",
        "w.gif",
    ])
    .fails(1, &["nolist.textures:2", "texture 200", "no file provides"]);
    // No script, no output: usage errors.
    run(&s, "walk", &scene, &["-o", "w.gif"]).fails(2, &["--script"]);
    run(&s, "walk", &scene, &["--script", "F1"]).fails(2, &["needs an output"]);
    assert!(!s.path("w.gif").exists());
}

#[test]
fn the_sheet_through_pal_mixes_neighbouring_colours_and_keeps_brightness() {
    let s = Scratch::new("sheet-pal");
    // Red and blue columns a texel wide: nearest keeps them apart.
    let stripes = image::RgbImage::from_fn(80, 160, |x, _| {
        image::Rgb(if x % 2 == 0 { [181, 40, 40] } else { [20, 20, 160] })
    });
    stripes.save(s.path("stripes.png")).unwrap();
    s.write("t.textures", b"default -a nearest\n1 stripes.png\n");
    s.run(&["sheet", "t.textures", "-o", "rgb.png"]).ok();
    s.run(&["sheet", "t.textures", "-o", "pal.png", "--display", "pal"])
        .ok();
    let (rgb, pal) = (decode(&s.path("rgb.png")), decode(&s.path("pal.png")));
    assert_eq!(rgb.dimensions(), pal.dimensions());
    let luma = |p: [u8; 3]| 0.299 * p[0] as f64 + 0.587 * p[1] as f64 + 0.114 * p[2] as f64;
    // The result tile (x from 10 + 170, y from 30), a red texel (even).
    let at = |img: &image::RgbImage| img.get_pixel(10 + 170 + 2 * 40, 30 + 80).0;
    let (a, b) = (at(&rgb), at(&pal));
    assert_eq!(a, [0x81, 0x33, 0x38], "nearest's red as it is");
    assert!(
        b != a && b[2] > a[2] && b[0] < a[0],
        "red mixed toward blue: {b:?}"
    );
    assert!((luma(a) - luma(b)).abs() < 1.5, "brightness kept: {a:?} {b:?}");
    s.run(&["sheet", "t.textures", "-o", "x.png", "--display", "ntsc"])
        .fails(2, &["ntsc", "rgb or pal"]);
    assert!(!s.path("x.png").exists());
}

#[test]
fn the_sheet_shows_dbs_once_per_shimmer_weight() {
    let s = Scratch::new("sheet-weights");
    let ramp = image::RgbImage::from_fn(80, 160, |x, y| {
        image::Rgb([(x * 3) as u8, (y + 40) as u8, ((x * y) % 200) as u8])
    });
    ramp.save(s.path("ramp.png")).unwrap();
    s.write("t.textures", b"1 ramp.png\n");
    let sheet = |out: &str, more: &[&str]| {
        let mut args = vec!["sheet", "t.textures", "-o", out];
        args.extend(more);
        s.run(&args)
    };
    sheet("two.png", &["--algorithms", "nearest,dbs"]).ok();
    sheet(
        "three.png",
        &["--algorithms", "nearest,dbs", "--shimmer-weights", "0,1"],
    )
    .ok();
    let (two, three) = (decode(&s.path("two.png")), decode(&s.path("three.png")));
    // One tile more, as wide as the others (a tile and its gap: the
    // distance from the first result tile to the second).
    let tile = 170;
    assert_eq!(
        three.width(),
        two.width() + tile,
        "{:?} {:?}",
        two.dimensions(),
        three.dimensions()
    );
    assert_eq!(three.height(), two.height());
    // The first three tiles are the same; the wall setting's differs.
    let tile_px = |img: &image::RgbImage, k: u32| -> Vec<[u8; 3]> {
        (0..160)
            .flat_map(|y| (0..160).map(move |x| (x, y)))
            .map(|(x, y)| img.get_pixel(10 + k * tile + x, 30 + y).0)
            .collect()
    };
    for k in 0..3 {
        assert_eq!(tile_px(&two, k), tile_px(&three, k), "tile {k}");
    }
    assert_ne!(tile_px(&three, 2), tile_px(&three, 3), "W=1 searches otherwise");
    // A weight needs dbs among the algorithms, and is a weight.
    sheet("x.png", &["--shimmer-weights", "1"]).fails(2, &["--algorithms"]);
    sheet("x.png", &["--algorithms", "nearest", "--shimmer-weights", "1"]).fails(2, &["needs dbs"]);
    sheet("x.png", &["--algorithms", "dbs", "--shimmer-weights", "-1"]).fails(2, &["-1"]);
    assert!(!s.path("x.png").exists());
}
