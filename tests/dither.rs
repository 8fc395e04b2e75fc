//! `crazy-tools dither`: goldens, properties, every error case of issue 2.

use crate::util::{Scratch, fixture, golden_bytes, golden_png, png_header_only, png_indexed};
use crazy_tools::c64::bitmap::Texture;
use image::{DynamicImage, ImageBuffer, Rgb, RgbImage};

const FIXTURES: [&str; 4] = ["smiley", "gradient", "redbrick", "noise"];
const SEED_ALGOS: [&str; 4] = ["floyd-steinberg", "sierra-lite", "stucki", "nearest"];
const ALL_ALGOS: [&str; 12] = [
    "floyd-steinberg",
    "sierra-lite",
    "stucki",
    "atkinson",
    "jarvis-judice-ninke",
    "burkes",
    "sierra",
    "two-row-sierra",
    "bayer2",
    "bayer4",
    "bayer8",
    "nearest",
];

fn png_bytes(img: &DynamicImage) -> Vec<u8> {
    let mut out = Vec::new();
    img.write_to(&mut std::io::Cursor::new(&mut out), image::ImageFormat::Png)
        .unwrap();
    out
}

/// The seed goldens were written by GNU Octave running the reconstructed
/// `dither_test.m` (tests/octave/); `--compat seed` must give the same bytes.
#[test]
fn compat_seed_matches_octave_bit_for_bit() {
    let s = Scratch::new("dither-compat-seed");
    for f in FIXTURES {
        for a in SEED_ALGOS {
            let out = format!("{f}-{a}.bitmap");
            let input = fixture(&format!("{f}-80x160.png"));
            s.run(&[
                "dither",
                "--compat",
                "seed",
                "-a",
                a,
                input.to_str().unwrap(),
                "-o",
                &out,
            ])
            .ok();
            golden_bytes(&format!("dither/seed-{f}-{a}.bitmap"), &s.read(&out));
        }
    }
}

#[test]
fn default_mode_goldens_for_every_algorithm() {
    let s = Scratch::new("dither-default-goldens");
    let input = fixture("smiley-80x160.png");
    for a in ALL_ALGOS {
        let out = format!("{a}.bitmap");
        s.run(&["dither", "-a", a, input.to_str().unwrap(), "-o", &out])
            .ok();
        golden_bytes(&format!("dither/smiley-{a}.bitmap"), &s.read(&out));
    }
    s.run(&[
        "dither",
        "--serpentine",
        "--distance",
        "oklab",
        input.to_str().unwrap(),
        "-o",
        "so.bitmap",
    ])
    .ok();
    golden_bytes("dither/smiley-fs-serpentine-oklab.bitmap", &s.read("so.bitmap"));
}

#[test]
fn png_preview_and_decode_show_the_same_pixels() {
    let s = Scratch::new("dither-png");
    let input = fixture("redbrick-80x160.png");
    s.run(&[
        "dither",
        input.to_str().unwrap(),
        "-o",
        "b.bitmap",
        "--png",
        "b.png",
    ])
    .ok();
    golden_png("dither/redbrick-preview.png", &s.path("b.png"));
    s.run(&["dither", "--decode", "b.bitmap", "-o", "d.png"]).ok();
    let a = image::open(s.path("b.png")).unwrap().to_rgb8();
    let b = image::open(s.path("d.png")).unwrap().to_rgb8();
    assert_eq!(a.dimensions(), (160, 160));
    assert_eq!(a, b);
}

#[test]
fn bitmap_to_pixels_to_bitmap_round_trips() {
    let s = Scratch::new("dither-roundtrip");
    let input = fixture("smiley-80x160.png");
    s.run(&[
        "dither",
        "-a",
        "stucki",
        input.to_str().unwrap(),
        "-o",
        "a.bitmap",
    ])
    .ok();
    // Decode with the exact palette, then dither that picture with `nearest`
    // in the same palette: every pixel is already a pen, so the bytes return.
    s.run(&["dither", "--decode", "a.bitmap", "-o", "a.png"]).ok();
    let wide = image::open(s.path("a.png")).unwrap().to_rgb8();
    let narrow = RgbImage::from_fn(80, 160, |x, y| *wide.get_pixel(2 * x, y));
    s.write("n.png", &png_bytes(&DynamicImage::ImageRgb8(narrow)));
    s.run(&["dither", "-a", "nearest", "n.png", "-o", "b.bitmap"])
        .ok();
    assert_eq!(s.read("a.bitmap"), s.read("b.bitmap"));
}

#[test]
fn batch_writes_each_stem_and_is_independent_of_thread_count() {
    let s = Scratch::new("dither-batch");
    let inputs: Vec<String> = FIXTURES
        .iter()
        .map(|f| fixture(&format!("{f}-80x160.png")).display().to_string())
        .collect();
    let mut args1 = vec!["dither", "-j", "1", "-o", "one/", "--png", "png1"];
    args1.extend(inputs.iter().map(String::as_str));
    s.run(&args1).ok();
    let mut args2 = vec!["dither", "-j", "2", "-o", "two", "--png", "png2"];
    args2.extend(inputs.iter().map(String::as_str));
    s.run(&args2).ok();
    for f in FIXTURES {
        let a = s.read(&format!("one/{f}-80x160.bitmap"));
        assert_eq!(a.len(), 6402);
        assert_eq!(a, s.read(&format!("two/{f}-80x160.bitmap")));
        assert!(s.path(&format!("png1/{f}-80x160.png")).exists());
    }
}

#[test]
fn verbose_reports_on_stderr_only() {
    let s = Scratch::new("dither-verbose");
    let input = fixture("smiley-80x160.png");
    let r = s.run(&["dither", "-v", input.to_str().unwrap(), "-o", "a.bitmap"]);
    assert!(r.out.status.success());
    assert!(r.stdout().is_empty());
    assert!(r.stderr().contains("a.bitmap"), "{}", r.stderr());
}

#[test]
fn other_png_kinds_work() {
    let s = Scratch::new("dither-png-kinds");
    let grey = DynamicImage::ImageLuma8(ImageBuffer::from_fn(80, 160, |x, y| {
        image::Luma([(x * 3 + y) as u8])
    }));
    let grey16 = DynamicImage::ImageLuma16(ImageBuffer::from_fn(80, 160, |x, y| {
        image::Luma([((x * 3 + y) as u8) as u16 * 257])
    }));
    let rgb16 = DynamicImage::ImageRgb16(ImageBuffer::from_fn(80, 160, |x, y| {
        image::Rgb([(x * 800) as u16, (y * 400) as u16, 30000])
    }));
    let rgba = DynamicImage::ImageRgba8(ImageBuffer::from_fn(200, 120, |x, _| {
        image::Rgba([255, 255, 255, (x % 256) as u8])
    }));
    s.write("grey.png", &png_bytes(&grey));
    s.write("grey16.png", &png_bytes(&grey16));
    s.write("rgb16.png", &png_bytes(&rgb16));
    s.write("rgba.png", &png_bytes(&rgba));
    // A real palette PNG: 80x160, 2-entry palette, 8 bits per index.
    let indices: Vec<u8> = (0..160)
        .flat_map(|y| (0..80).map(move |x| ((x / 8 + y / 8) % 2) as u8))
        .collect();
    let pal = png_indexed(80, 160, &[0, 0, 0, 187, 187, 187], &indices);
    s.write("pal.png", &pal);
    for f in ["grey", "grey16", "rgb16", "rgba", "pal"] {
        s.run(&["dither", &format!("{f}.png"), "-o", &format!("{f}.bitmap")])
            .ok();
        assert_eq!(s.read(&format!("{f}.bitmap")).len(), 6402, "{f}");
    }
    // 8- and 16-bit versions of the same grey picture give the same texture.
    assert_eq!(s.read("grey.bitmap"), s.read("grey16.bitmap"));
    // The palette picture is black and light grey squares: nearest keeps them.
    s.run(&["dither", "-a", "nearest", "pal.png", "-o", "paln.bitmap"])
        .ok();
    let t = texture(&s.read("paln.bitmap"));
    for y in 0..160 {
        for x in 0..80 {
            assert_eq!(t.pen(x, y), if (x / 8 + y / 8) % 2 == 0 { 0 } else { 3 });
        }
    }
    // Fully transparent pixels become the background pen (pen 0).
    s.run(&[
        "dither",
        "-a",
        "nearest",
        "--fit",
        "crop",
        "rgba.png",
        "-o",
        "rgban.bitmap",
    ])
    .ok();
    let t = texture(&s.read("rgban.bitmap"));
    assert_eq!(t.pen(0, 80), 0);
}

fn texture(file: &[u8]) -> Texture {
    assert_eq!(&file[..2], &[0x00, 0x80]);
    Texture::from_bitmap_bytes(&file[2..])
}

/// Every bad input: one line naming the file and cause, non-zero exit, and
/// neither a new file nor a changed old one.
#[test]
fn bad_inputs_fail_cleanly_and_write_nothing() {
    let s = Scratch::new("dither-errors");
    let good = png_bytes(&DynamicImage::ImageRgb8(RgbImage::from_pixel(
        80,
        160,
        Rgb([1, 2, 3]),
    )));
    s.write("notpng.png", b"GIF89a this is not a png");
    s.write("empty.png", b"");
    s.write("truncated.png", &good[..good.len() / 2]);
    // A header that claims 100000x100000 pixels: refused before decoding.
    let bomb = png_header_only(100_000, 100_000);
    s.write("bomb.png", &bomb);
    s.write("good.png", &good);
    s.write("old.bitmap", b"old contents");

    let cases: &[(&[&str], i32, &[&str])] = &[
        (
            &["dither", "notpng.png", "-o", "old.bitmap"],
            1,
            &["notpng.png", "GIF image is 29728x26984, larger than"],
        ),
        (
            &["dither", "empty.png", "-o", "old.bitmap"],
            1,
            &["empty.png", "empty file"],
        ),
        (
            &["dither", "truncated.png", "-o", "old.bitmap"],
            1,
            &["truncated.png", "truncated"],
        ),
        (
            &["dither", "missing.png", "-o", "old.bitmap"],
            1,
            &["missing.png", "no such file"],
        ),
        (
            &["dither", "bomb.png", "-o", "old.bitmap"],
            1,
            &["bomb.png", "100000x100000", "larger than"],
        ),
        (
            &[
                "dither",
                "--colors",
                "black,mauve,blue,red",
                "good.png",
                "-o",
                "old.bitmap",
            ],
            2,
            &["unknown colour 'mauve'"],
        ),
        (
            &[
                "dither",
                "--colors",
                "black,red,blue",
                "good.png",
                "-o",
                "old.bitmap",
            ],
            2,
            &["exactly four", "got 3"],
        ),
        (
            &[
                "dither",
                "--rgb",
                "000000,c0311d,000096",
                "good.png",
                "-o",
                "old.bitmap",
            ],
            2,
            &["exactly four"],
        ),
        (
            &[
                "dither",
                "--rgb",
                "000000,c0311d,000096,zzzzzz",
                "good.png",
                "-o",
                "old.bitmap",
            ],
            2,
            &["zzzzzz"],
        ),
        (
            &[
                "dither",
                "--colors",
                "black,red,red,blue",
                "good.png",
                "-o",
                "old.bitmap",
            ],
            2,
            &["colours 2 and 3 are the same"],
        ),
        (
            &["dither", "-a", "random", "good.png", "-o", "old.bitmap"],
            2,
            &["invalid value 'random'"],
        ),
        (
            &["dither", "--strength", "1.5", "good.png", "-o", "old.bitmap"],
            2,
            &["--strength 1.5", "out of range"],
        ),
        (
            &["dither", "--strength", "-0.1", "good.png", "-o", "old.bitmap"],
            2,
            &["out of range"],
        ),
        (
            &[
                "dither",
                "--compat",
                "seed",
                "-a",
                "atkinson",
                "good.png",
                "-o",
                "old.bitmap",
            ],
            2,
            &["compat seed"],
        ),
        (
            &["dither", "--decode", "good.png", "-o", "old.png"],
            1,
            &["good.png", "expected 6402"],
        ),
    ];
    for (args, code, needles) in cases {
        s.run(args).fails(*code, needles);
        assert_eq!(
            s.read("old.bitmap"),
            b"old contents",
            "{args:?} touched the output"
        );
    }
    assert!(!s.path("old.png").exists());
    let names: Vec<_> = crate::util::walk(&s.dir);
    assert_eq!(names.len(), 6, "stray files: {}", s.listing());
}

#[test]
fn a_failing_input_in_a_batch_is_named_and_the_others_are_complete() {
    let s = Scratch::new("dither-batch-error");
    let good = png_bytes(&DynamicImage::ImageRgb8(RgbImage::from_pixel(
        80,
        160,
        Rgb([200, 50, 30]),
    )));
    s.write("a.png", &good);
    s.write("b.png", b"");
    s.write("c.png", &good);
    s.write("d.png", b"nope");
    s.run(&["dither", "a.png", "b.png", "c.png", "d.png", "-o", "out"])
        .fails(1, &["b.png", "empty file"]);
    assert_eq!(s.read("out/a.bitmap").len(), 6402);
    assert_eq!(s.read("out/c.bitmap").len(), 6402);
    assert!(!s.path("out/b.bitmap").exists() && !s.path("out/d.bitmap").exists());
    // Two inputs with the same stem would overwrite each other: refused.
    std::fs::create_dir_all(s.path("x")).unwrap();
    s.write("x/a.png", &good);
    s.run(&["dither", "a.png", "x/a.png", "-o", "out2"])
        .fails(2, &["a.bitmap"]);
}

mod properties {
    use crazy_tools::c64::bitmap::{Texture, texture_file_bytes};
    use crazy_tools::dither::{Method, Mode, OnePass, SeedMethod, Settings, dither};
    use image::RgbImage;
    use proptest::prelude::*;

    fn image_strategy() -> impl Strategy<Value = RgbImage> {
        (any::<u64>(), 0u8..4).prop_map(|(seed, kind)| {
            let mut z = seed;
            RgbImage::from_fn(80, 160, |x, y| {
                z = z
                    .wrapping_mul(6364136223846793005)
                    .wrapping_add(1442695040888963407);
                let r = (z >> 33) as u8;
                match kind {
                    0 => image::Rgb([r, r.wrapping_mul(3), r ^ 0x55]),
                    1 => image::Rgb([(x * 3) as u8, y as u8, r / 4]),
                    2 => image::Rgb([if r > 127 { 255 } else { 0 }; 3]),
                    _ => image::Rgb([r / 2 + 64, (x + y) as u8, 128]),
                }
            })
        })
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(48))]

        #[test]
        fn every_output_is_6402_bytes_with_the_right_half_zero(img in image_strategy(), m in 0usize..12, seed in any::<bool>(), serp in any::<bool>()) {
            let method = Method::ALL[m];
            let mode = match SeedMethod::of(method) {
                Some(sm) if seed => Mode::Seed(sm),
                _ => Mode::OnePass(OnePass { method, serpentine: serp, ..OnePass::default() }),
            };
            let s = Settings { mode, ..Settings::default() };
            let bytes = texture_file_bytes(&dither(&img, &s));
            prop_assert_eq!(bytes.len(), 6402);
            prop_assert_eq!(&bytes[..2], &[0x00, 0x80]);
            for row in 0..20 {
                let start = 2 + row * 320;
                prop_assert!(bytes[start + 160..start + 320].iter().all(|&b| b == 0));
            }
            let t = Texture::from_bitmap_bytes(&bytes[2..]);
            prop_assert_eq!(texture_file_bytes(&t), bytes);
        }

        #[test]
        fn nearest_reproduces_an_image_made_of_the_four_colours(img in image_strategy()) {
            let s = Settings::method(Method::Nearest);
            let pens: Vec<u8> = img.pixels().map(|p| p.0[0] % 4).collect();
            let made = RgbImage::from_fn(80, 160, |x, y| image::Rgb(s.pens[pens[(y * 80 + x) as usize] as usize]));
            let t = dither(&made, &s);
            prop_assert_eq!(t.pens(), &pens[..]);
        }
    }
}

/// `-a dbs`: goldens, the same bytes whatever the thread count, and its
/// options refused where they mean nothing.
#[test]
fn dbs_is_deterministic_and_its_options_are_checked() {
    let s = Scratch::new("dither-dbs");
    let input = fixture("smiley-80x160.png");
    let input = input.to_str().unwrap();
    s.run(&["dither", "-a", "dbs", input, "-o", "dbs.bitmap"]).ok();
    golden_bytes("dither/smiley-dbs.bitmap", &s.read("dbs.bitmap"));
    s.run(&[
        "dither",
        "-a",
        "dbs",
        "--shimmer-weight",
        "1",
        input,
        "-o",
        "dbs-w1.bitmap",
    ])
    .ok();
    golden_bytes("dither/smiley-dbs-w1.bitmap", &s.read("dbs-w1.bitmap"));
    let inputs: Vec<String> = FIXTURES
        .iter()
        .map(|f| fixture(&format!("{f}-80x160.png")).display().to_string())
        .collect();
    for w in ["0", "1"] {
        let mut outs = Vec::new();
        for j in ["1", "2"] {
            let dir = format!("w{w}-j{j}");
            let mut args = vec!["dither", "-a", "dbs", "--shimmer-weight", w, "-j", j, "-o", &dir];
            args.extend(inputs.iter().map(String::as_str));
            s.run(&args).ok();
            outs.push(FIXTURES.map(|f| s.read(&format!("{dir}/{f}-80x160.bitmap"))));
        }
        assert!(outs[0] == outs[1], "W = {w}: -j 1 and -j 2 differ");
    }
    let cases: &[(&[&str], &[&str])] = &[
        (&["--compat", "seed", "-a", "dbs"], &["--compat seed", "not dbs"]),
        (&["--blur", "2"], &["options of -a dbs", "floyd-steinberg"]),
        (
            &["-a", "nearest", "--shimmer-weight", "1"],
            &["options of -a dbs"],
        ),
        (&["-a", "dbs", "--serpentine"], &["one-pass", "not of dbs"]),
        (&["-a", "dbs", "--distance", "oklab"], &["not of dbs"]),
        (
            &["-a", "dbs", "--shimmer-weight", "-1"],
            &["--shimmer-weight -1", "out of range"],
        ),
        (&["-a", "dbs", "--blur", "0"], &["--blur 0", "out of range"]),
        (&["-a", "dbs", "--max-passes", "0"], &["--max-passes", "0"]),
    ];
    for (opts, needles) in cases {
        let mut args = vec!["dither"];
        args.extend_from_slice(opts);
        args.extend([input, "-o", "refused.bitmap"]);
        s.run(&args).fails(2, needles);
        assert!(!s.path("refused.bitmap").exists(), "{opts:?} wrote its output");
    }
}

/// `--options-from LIST`: each input dithered with its line's options; an
/// input the list does not name is an input error naming both, options
/// given beside it a usage error.
#[test]
fn options_from_a_texture_list() {
    let s = Scratch::new("dither-options-from");
    let smiley = fixture("smiley-80x160.png");
    let gradient = fixture("gradient-80x160.png");
    let noise = fixture("noise-80x160.png");
    s.write(
        "t.textures",
        format!(
            "1 {}\n2 {} -a nearest\ndefault -a stucki --serpentine\n",
            smiley.display(),
            gradient.display()
        )
        .as_bytes(),
    );
    s.run(&[
        "dither",
        "--options-from",
        "t.textures",
        smiley.to_str().unwrap(),
        gradient.to_str().unwrap(),
        "-o",
        "out/",
    ])
    .ok();
    s.run(&[
        "dither",
        "-a",
        "stucki",
        "--serpentine",
        smiley.to_str().unwrap(),
        "-o",
        "s.bitmap",
    ])
    .ok();
    s.run(&[
        "dither",
        "-a",
        "nearest",
        gradient.to_str().unwrap(),
        "-o",
        "g.bitmap",
    ])
    .ok();
    assert_eq!(
        s.read("out/smiley-80x160.bitmap"),
        s.read("s.bitmap"),
        "the default line"
    );
    assert_eq!(
        s.read("out/gradient-80x160.bitmap"),
        s.read("g.bitmap"),
        "its own line"
    );
    s.run(&[
        "dither",
        "--options-from",
        "t.textures",
        noise.to_str().unwrap(),
        "-o",
        "n.bitmap",
    ])
    .fails(1, &["t.textures", "names no line for", "noise-80x160.png"]);
    s.run(&[
        "dither",
        "--options-from",
        "t.textures",
        "-a",
        "atkinson",
        smiley.to_str().unwrap(),
        "-o",
        "n.bitmap",
    ])
    .fails(2, &["--options-from", "cannot be used with"]);
    assert!(!s.path("n.bitmap").exists());
}

/// `dither --options-from LIST --stamp PATH`: each input's options from its
/// line (or the default line), in one spelling, written only when its
/// bytes change, so the file keeps its time; the stamps that change are
/// written, the others are not touched; a missing picture, a picture
/// without a line, a stamp over an input and a misnamed stamp are refused
/// with nothing written.
#[test]
fn stamp_writes_a_pictures_options_only_when_they_change() {
    let s = Scratch::new("dither-stamp");
    s.write(
        "maps/a.png",
        &std::fs::read(fixture("smiley-80x160.png")).unwrap(),
    );
    s.write(
        "assets/b.png",
        &std::fs::read(fixture("gradient-80x160.png")).unwrap(),
    );
    let list = |text: &str| s.write("maps/t.textures", text.as_bytes());
    list("default -a stucki --serpentine\n1 a.png\n2 ../assets/b.png --view tv -a dbs --shimmer-weight 1\n");
    let stamp = |inputs: &[&str], to: &str| {
        let mut args = vec!["dither", "--options-from", "maps/t.textures"];
        args.extend(inputs);
        args.extend(["--stamp", to]);
        s.run(&args)
    };
    stamp(&["maps/a.png", "assets/b.png"], "out/").ok();
    assert_eq!(
        s.read("out/a.options"),
        b"-a stucki --serpentine\n",
        "the default line's"
    );
    assert_eq!(
        s.read("out/b.options"),
        b"-a dbs --shimmer-weight 1\n",
        "its own, in one spelling"
    );
    assert!(!s.path("out/a.bitmap").exists(), "no texture is made");
    // Set both back in time: a run that changes nothing leaves them so.
    let old = std::time::SystemTime::UNIX_EPOCH + std::time::Duration::from_secs(1_000_000_000);
    let set_old = |name: &str| {
        std::fs::File::options()
            .write(true)
            .open(s.path(name))
            .unwrap()
            .set_modified(old)
            .unwrap()
    };
    let time = |name: &str| std::fs::metadata(s.path(name)).unwrap().modified().unwrap();
    set_old("out/a.options");
    set_old("out/b.options");
    // Another line, comments, the same options in other words, a number
    // changed: nothing that decides either texture.
    list(
        "# walls\n3 ../assets/wall.bitmap\ndefault --serpentine -a stucki\n1 a.png\n7 ../assets/b.png -a dbs --shimmer-weight 1\n",
    );
    stamp(&["maps/a.png", "assets/b.png"], "out/").ok();
    assert_eq!((time("out/a.options"), time("out/b.options")), (old, old));
    // The default line changed: a's stamp, which takes it, and only that.
    list("default -a atkinson\n1 a.png\n2 ../assets/b.png -a dbs --shimmer-weight 1\n");
    stamp(&["maps/a.png", "assets/b.png"], "out/").ok();
    assert_eq!(s.read("out/a.options"), b"-a atkinson\n");
    assert!(time("out/a.options") > old && time("out/b.options") == old);
    // b's line changed: b's stamp only (a set back again).
    set_old("out/a.options");
    list("default -a atkinson\n1 a.png\n2 ../assets/b.png -a dbs\n");
    stamp(&["maps/a.png", "assets/b.png"], "out/").ok();
    assert_eq!(s.read("out/b.options"), b"-a dbs\n");
    assert!(time("out/a.options") == old && time("out/b.options") > old);
    // One input: a file, or standard output; -v says which were written.
    stamp(&["maps/a.png"], "one.options").ok();
    assert_eq!(s.read("one.options"), b"-a atkinson\n");
    let r = stamp(&["assets/b.png"], "-");
    r.ok();
    assert_eq!(r.stdout(), "-a dbs\n");
    let v = s.run(&[
        "-v",
        "dither",
        "--options-from",
        "maps/t.textures",
        "maps/a.png",
        "--stamp",
        "one.options",
    ]);
    assert!(
        v.out.status.success() && v.stderr().contains("unchanged") && !v.stderr().contains("wrote"),
        "{}",
        v.stderr()
    );
    // Refused, nothing written: a picture that is not there, one the list
    // has no line for, a stamp that would be the list or a picture it names,
    // a stamp named as something else, --stamp with -o or without a list,
    // two inputs with one name.
    let before = s.listing();
    stamp(&["maps/gone.png"], "gone.options").fails(1, &["maps/gone.png"]);
    s.write("c.png", &std::fs::read(fixture("noise-80x160.png")).unwrap());
    stamp(&["c.png"], "c.options").fails(1, &["maps/t.textures", "names no line for c.png"]);
    s.write("maps/l.options", b"1 a.png\n");
    s.run(&[
        "dither",
        "--options-from",
        "maps/l.options",
        "maps/a.png",
        "--stamp",
        "maps/l.options",
    ])
    .fails(2, &["maps/l.options"]);
    s.write("maps/x.options", b"");
    s.write("maps/m.textures", b"1 a.png\n2 x.options\n");
    s.run(&[
        "dither",
        "--options-from",
        "maps/m.textures",
        "maps/a.png",
        "--stamp",
        "maps/x.options",
    ])
    .fails(2, &["maps/x.options"]);
    assert_eq!(s.read("maps/x.options"), b"", "the file the list names is kept");
    stamp(&["maps/a.png"], "a.bitmap").fails(
        2,
        &["--stamp a.bitmap", ".options", "-o a.bitmap writes a texture"],
    );
    stamp(&["maps/a.png", "assets/b.png"], "two.options").fails(2, &["--stamp two.options", "a folder"]);
    s.run(&["dither", "maps/a.png", "--stamp", "x.options"])
        .fails(2, &["--options-from"]);
    s.run(&[
        "dither",
        "--options-from",
        "maps/t.textures",
        "maps/a.png",
        "--stamp",
        "x.options",
        "-o",
        "x.bitmap",
    ])
    .fails(2, &["--stamp", "cannot be used with"]);
    s.write(
        "assets/a.png",
        &std::fs::read(fixture("smiley-80x160.png")).unwrap(),
    );
    s.write("maps/t.textures", b"1 a.png\n2 ../assets/a.png\n");
    stamp(&["maps/a.png", "assets/a.png"], "out/").fails(2, &["would both write a.options"]);
    let after = s.listing();
    let new: Vec<&str> = [
        "c.png",
        "maps/l.options",
        "maps/x.options",
        "maps/m.textures",
        "assets/a.png",
    ]
    .to_vec();
    for name in after
        .trim_start_matches(|c| c != '[')
        .trim_matches(['[', ']'])
        .split(", ")
    {
        let name = name.trim_matches('"');
        assert!(
            before.contains(&format!("\"{name}\"")) || new.contains(&name),
            "{name} was written\n{after}"
        );
    }
}

#[test]
fn the_calm_setting_has_a_golden_and_its_options_are_checked() {
    // The calm setting of issue 34 (report::dithering::CALM_OPTIONS),
    // byte for byte; and each of its options refused where it does not
    // belong, one line, exit 2, nothing written.
    let s = Scratch::new("dither-calm");
    let input = fixture("smiley-80x160.png");
    let i = input.to_str().unwrap();
    let calm = [
        "-a",
        "dbs",
        "--eye",
        "csf",
        "--view",
        "near",
        "--calm",
        "20",
        "--row-steps",
        "0.025",
    ];
    let mut args = vec!["dither", i, "-o", "calm.bitmap"];
    args.extend(calm);
    s.run(&args).ok();
    golden_bytes("dither/smiley-dbs-calm.bitmap", &s.read("calm.bitmap"));
    // The same options from a texture list's line give the same bytes.
    std::fs::copy(&input, s.path("smiley.png")).unwrap();
    s.write(
        "l.textures",
        format!("1 smiley.png {}\n", calm.join(" ")).as_bytes(),
    );
    s.run(&[
        "dither",
        "smiley.png",
        "--options-from",
        "l.textures",
        "-o",
        "from-list.bitmap",
    ])
    .ok();
    assert_eq!(s.read("from-list.bitmap"), s.read("calm.bitmap"));
    for (extra, says) in [
        (&["-a", "atkinson", "--calm", "3"][..], "options of -a dbs"),
        (&["-a", "nearest", "--row-steps", "0.1"][..], "options of -a dbs"),
        (&["-a", "dbs", "--eye", "sharp"][..], "lobes, csf"),
        (
            &["-a", "dbs", "--eye", "csf", "--blur", "1"][..],
            "exclude each other",
        ),
        (&["-a", "dbs", "--calm", "101"][..], "out of range"),
    ] {
        let mut args = vec!["dither", i, "-o", "bad.bitmap"];
        args.extend(extra);
        let r = s.run(&args);
        r.fails(2, &[says]);
        assert_eq!(r.stderr().lines().count(), 1, "{extra:?}: {}", r.stderr());
        assert!(!s.path("bad.bitmap").exists(), "{extra:?}");
    }
}
