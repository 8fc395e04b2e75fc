//! Nothing lost, the second round (issue 21): the edge cases a command line
//! can reach, each on the real binary. Links, FIFOs and device files are
//! made or named inside the scratch folder; nothing writes to the system's
//! own `/dev/stdout`.

use crate::util::{Scratch, fixture, preview_demo, root};

/// A zero ray (column 0 of `--raw-dir 80,0 --raw-cam 1,0`) looks nowhere in
/// every engine: the frame is drawn, that column is empty.
#[test]
fn a_zero_ray_is_no_hit_in_every_engine() {
    let s = Scratch::new("edges-zero-ray");
    for engine in ["fixed", "fixed16", "fixed16-dda", "robust", "exact"] {
        let csv = format!("{engine}.csv");
        let args = [
            "--raw-dir",
            "80,0",
            "--raw-cam",
            "1,0",
            "--engine",
            engine,
            "--dump-rays",
            &csv,
        ];
        preview_demo(&s, &args).ok();
        let text = String::from_utf8(s.read(&csv)).unwrap();
        let column0 = text.lines().nth(1).unwrap();
        assert!(column0.starts_with("0,"), "{engine}: {column0}");
        assert!(
            column0.contains(",0,0,") && column0.ends_with(",0,,,,,,,"),
            "{engine}: column 0 hit: {column0}"
        );
    }
}

/// `-j` is bounded: past 256 a usage error naming it, before any work.
#[test]
fn worker_threads_are_bounded() {
    let s = Scratch::new("edges-jobs");
    let smiley = fixture("smiley-80x160.png");
    s.run(&[
        "dither",
        smiley.to_str().unwrap(),
        "-o",
        "x.bitmap",
        "-j",
        "16385",
    ])
    .fails(2, &["-j", "16385", "256"]);
    assert!(!s.path("x.bitmap").exists());
    s.run(&["dither", smiley.to_str().unwrap(), "-o", "x.bitmap", "-j", "0"])
        .fails(2, &["-j", "0"]);
    s.run(&["dither", smiley.to_str().unwrap(), "-o", "x.bitmap", "-j", "256"])
        .ok();
    assert_eq!(s.read("x.bitmap").len(), 6402);
}

/// A file that reports no size is still read through the limit:
/// `/dev/zero` ends with the usual one line, not a hung process.
#[cfg(unix)]
#[test]
fn reads_that_never_end_are_bounded() {
    let s = Scratch::new("edges-dev-zero");
    // Not a picture from its first byte; a PNG that goes on is below.
    s.run(&["dither", "/dev/zero", "-o", "x.bitmap"])
        .fails(1, &["/dev/zero", "byte 0", "not a picture"]);
    assert!(!s.path("x.bitmap").exists());
    s.run(&["mapmake", "/dev/zero", "--symbols", "/dev/zero", "-o", "x.map"])
        .fails(1, &["/dev/zero", "more than the 4194304 bytes allowed"]);
    assert!(!s.path("x.map").exists() && !s.path("x.key").exists());
}

/// A picture from a pipe that does not end: a 16384x16384 PNG header, then
/// one chunk that claims 2 GiB of valid, uncompressed deflate blocks that
/// keep coming. The count stops it at the same limit as a file's size.
#[cfg(unix)]
#[test]
fn a_picture_that_never_ends_is_bounded() {
    let s = Scratch::new("edges-endless-png");
    let fifo = s.path("endless.png");
    let made = std::process::Command::new("mkfifo").arg(&fifo).status();
    if !made.is_ok_and(|st| st.success()) {
        eprintln!("SKIPPED: mkfifo is not available");
        return;
    }
    let writer = {
        let fifo = fifo.clone();
        std::thread::spawn(move || {
            use std::io::Write;
            let mut head = crate::util::png_header_only(16384, 16384);
            // Keep the signature and IHDR (8 + 25 bytes), then an IDAT that
            // claims 2^31 - 1 bytes.
            head.truncate(33);
            head.extend(0x7fff_ffffu32.to_be_bytes());
            head.extend(b"IDAT");
            head.extend([0x78, 0x01]);
            let Ok(mut f) = std::fs::OpenOptions::new().write(true).open(&fifo) else {
                return;
            };
            // A stored block: not final, 65535 bytes (of zero rows).
            let mut block = vec![0x00, 0xff, 0xff, 0x00, 0x00];
            block.resize(5 + 65535, 0);
            // The reader hangs up at the limit; the write then fails.
            if f.write_all(&head).is_ok() {
                while f.write_all(&block).is_ok() {}
            }
        })
    };
    s.run(&["dither", "endless.png", "-o", "x.bitmap"]).fails(
        1,
        &["endless.png", "it goes on, more than the 67108864 bytes allowed"],
    );
    writer.join().unwrap();
    assert!(!s.path("x.bitmap").exists());
}

/// A 16384x16384 picture, the largest accepted, becomes a texture in
/// bounded memory: it is decoded a row at a time into the average, so the
/// process's peak stays under 64 MiB (it was 1.05 GB). Measured with GNU
/// `time`; skipped, visibly, where it is not installed.
#[cfg(unix)]
#[test]
fn the_largest_picture_takes_bounded_memory() {
    let s = Scratch::new("edges-big-picture");
    let time = std::path::Path::new("/usr/bin/time");
    if !time.exists() {
        eprintln!("SKIPPED: /usr/bin/time (Debian package time) is not installed");
        return;
    }
    let big = s.path("big.png");
    crate::util::big_grey_png(&big, 16384);
    let out = std::process::Command::new(time)
        .args(["-f", "%M"])
        .arg(env!("CARGO_BIN_EXE_crazy-tools"))
        .args(["dither", "big.png", "-o", "big.bitmap"])
        .current_dir(s.path(""))
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let stderr = String::from_utf8_lossy(&out.stderr);
    let kb: u64 = stderr.trim().lines().last().unwrap().parse().unwrap();
    assert!(kb <= 64 * 1024, "peak {kb} KiB");
    assert_eq!(s.read("big.bitmap").len(), 6402);
}

/// An output that is a symbolic link is written through to its target: the
/// link stays a link, the target gets the bytes, nothing is left beside
/// either.
#[cfg(unix)]
#[test]
fn a_link_as_an_output_is_written_through() {
    let s = Scratch::new("edges-link-output");
    let smiley = fixture("smiley-80x160.png");
    std::fs::create_dir_all(s.path("real")).unwrap();
    std::fs::write(s.path("real/t.bitmap"), b"old").unwrap();
    std::os::unix::fs::symlink("real/t.bitmap", s.path("link.bitmap")).unwrap();
    // A dangling link too: its target is made.
    std::os::unix::fs::symlink("real/new.png", s.path("dangling.png")).unwrap();
    s.run(&[
        "dither",
        smiley.to_str().unwrap(),
        "-o",
        "link.bitmap",
        "--png",
        "dangling.png",
    ])
    .ok();
    for link in ["link.bitmap", "dangling.png"] {
        let meta = std::fs::symlink_metadata(s.path(link)).unwrap();
        assert!(meta.file_type().is_symlink(), "{link} was replaced");
    }
    assert_eq!(s.read("real/t.bitmap").len(), 6402);
    assert!(s.read("real/new.png").starts_with(b"\x89PNG"));
    let mut names: Vec<String> = crate::util::walk(&s.dir)
        .iter()
        .map(|p| p.strip_prefix(&s.dir).unwrap().display().to_string())
        .collect();
    names.sort();
    assert_eq!(
        names,
        ["dangling.png", "link.bitmap", "real/new.png", "real/t.bitmap"]
    );
}

/// A FIFO and a character device as outputs are written in place, never
/// renamed over: the FIFO is still a FIFO and its reader got the bytes, a
/// link to `/dev/null` is still a link and `/dev/null` a device.
#[cfg(unix)]
#[test]
fn a_fifo_or_a_device_as_an_output_is_written_in_place() {
    use std::os::unix::fs::FileTypeExt;
    let s = Scratch::new("edges-fifo-output");
    let smiley = fixture("smiley-80x160.png");
    let fifo = s.path("pipe.bitmap");
    let made = std::process::Command::new("mkfifo").arg(&fifo).status();
    if !made.is_ok_and(|st| st.success()) {
        eprintln!("skipped the FIFO half: no mkfifo");
    } else {
        let reader = {
            let fifo = fifo.clone();
            std::thread::spawn(move || std::fs::read(fifo).unwrap())
        };
        s.run(&["dither", smiley.to_str().unwrap(), "-o", "pipe.bitmap"])
            .ok();
        assert_eq!(reader.join().unwrap().len(), 6402);
        assert!(std::fs::symlink_metadata(&fifo).unwrap().file_type().is_fifo());
    }
    std::os::unix::fs::symlink("/dev/null", s.path("null.bitmap")).unwrap();
    s.run(&["dither", smiley.to_str().unwrap(), "-o", "null.bitmap"])
        .ok();
    assert!(
        std::fs::symlink_metadata(s.path("null.bitmap"))
            .unwrap()
            .file_type()
            .is_symlink()
    );
    assert!(
        std::fs::metadata("/dev/null")
            .unwrap()
            .file_type()
            .is_char_device()
    );
}

/// One rule for an output that names a folder: `dither --png DIR/` (or an
/// existing DIR) writes DIR/<stem>.png as `-o DIR/` does; every other
/// command refuses a folder as an output with a usage error, before any
/// output is written.
#[test]
fn a_folder_as_an_output() {
    let s = Scratch::new("edges-folder-output");
    let smiley = fixture("smiley-80x160.png");
    std::fs::create_dir_all(s.path("pngdir")).unwrap();
    for png in ["pngdir", "pngdir/"] {
        s.run(&["dither", smiley.to_str().unwrap(), "-o", "y.bitmap", "--png", png])
            .ok();
        assert!(s.read("pngdir/smiley-80x160.png").starts_with(b"\x89PNG"));
        std::fs::remove_file(s.path("pngdir/smiley-80x160.png")).unwrap();
    }
    std::fs::create_dir_all(s.path("kdir")).unwrap();
    for koala in ["kdir", "kdir/"] {
        preview_demo(&s, &["-o", "pv.png", "--koala", koala]).fails(2, &["--koala", koala, "is a folder"]);
        assert!(!s.path("pv.png").exists(), "--koala {koala}: pv.png was written");
    }
    // mapmake's -o as a folder: a usage error too, before the key is written.
    let (map, sym) = (root().join("maps/arena1.txt"), root().join("maps/arena1.sym"));
    std::fs::create_dir_all(s.path("mapdir")).unwrap();
    s.run(&[
        "mapmake",
        map.to_str().unwrap(),
        "--symbols",
        sym.to_str().unwrap(),
        "-o",
        "mapdir",
        "--key-out",
        "k.key",
    ])
    .fails(2, &["mapdir", "is a folder"]);
    assert!(!s.path("k.key").exists());
}

/// Decompiling never replaces a source: `--symbols` and `--key` are read
/// (compiling) and never change direction; the decompiled table is
/// `--symbols-out`, the key read `--key-in`; an existing text map or table
/// is replaced only with `--force`.
#[test]
fn decompiling_never_replaces_a_source() {
    let s = Scratch::new("edges-decompile");
    let map = std::fs::read(root().join("maps/arena1.txt")).unwrap();
    let sym = std::fs::read(root().join("maps/arena1.sym")).unwrap();
    s.write("arena1.txt", &map);
    s.write("arena1.sym", &sym);
    s.run(&["mapmake", "arena1.txt", "--symbols", "arena1.sym", "-o", "a.map"])
        .ok();
    // The table named the old way is refused, not written.
    s.run(&[
        "mapmake",
        "--decompile",
        "a.map",
        "-o",
        "d.txt",
        "-s",
        "arena1.sym",
    ])
    .fails(2, &["--symbols", "--decompile"]);
    s.run(&[
        "mapmake",
        "--decompile",
        "a.map",
        "--key-out",
        "a.key",
        "-o",
        "d.txt",
    ])
    .fails(2, &["--key-out", "--decompile"]);
    // An existing map or table is kept.
    s.run(&["mapmake", "--decompile", "a.map", "-o", "arena1.txt"])
        .fails(2, &["arena1.txt exists", "--force"]);
    s.run(&[
        "mapmake",
        "--decompile",
        "a.map",
        "-o",
        "d.txt",
        "--symbols-out",
        "arena1.sym",
    ])
    .fails(2, &["arena1.sym exists", "--force"]);
    assert_eq!(s.read("arena1.txt"), map);
    assert_eq!(s.read("arena1.sym"), sym);
    assert!(!s.path("d.txt").exists());
    // New names, or --force, write.
    s.run(&[
        "mapmake",
        "--decompile",
        "a.map",
        "--key-in",
        "a.key",
        "-o",
        "d.txt",
    ])
    .ok();
    assert!(s.path("d.sym").exists());
    s.run(&["mapmake", "--decompile", "a.map", "-o", "d.txt", "--force"])
        .ok();
}

/// `-o -` writes a command's one output to standard output: a dithered
/// texture, a preview frame; beside a second output it is a usage error.
/// No file named `-` is ever made.
#[test]
fn a_dash_is_standard_output_for_the_one_output() {
    let s = Scratch::new("edges-stdout");
    let smiley = fixture("smiley-80x160.png");
    let r = s.run(&["dither", smiley.to_str().unwrap(), "-o", "-"]);
    assert!(r.out.status.success(), "{}", r.stderr());
    s.run(&["dither", smiley.to_str().unwrap(), "-o", "file.bitmap"])
        .ok();
    assert_eq!(r.out.stdout, s.read("file.bitmap"));
    s.run(&["dither", smiley.to_str().unwrap(), "-o", "-", "--png", "p.png"])
        .fails(2, &["standard output", "several"]);
    assert!(!s.path("p.png").exists());
    let r = preview_demo(&s, &["-o", "-"]);
    assert!(
        r.out.status.success() && r.out.stdout.starts_with(b"\x89PNG"),
        "{}",
        r.stderr()
    );
    assert!(!s.path("-").exists(), "a file named - was made");
}

/// Peak resident memory of `dither -j 1 -a nearest PICTURE` in `s`, in KiB,
/// with its exit code and stderr; `None` where GNU `time` is not installed.
fn peak_of(s: &Scratch, picture: &str) -> Option<(u64, i32, String)> {
    peak_of_all(s, &[picture], "x.bitmap")
}

/// [`peak_of`] for several pictures, one after the other (`-j 1`), into
/// `out` (a folder for several).
fn peak_of_all(s: &Scratch, pictures: &[&str], to: &str) -> Option<(u64, i32, String)> {
    let time = std::path::Path::new("/usr/bin/time");
    if !time.exists() {
        return None;
    }
    let out = std::process::Command::new(time)
        .args(["-f", "%M"])
        .arg(env!("CARGO_BIN_EXE_crazy-tools"))
        .args(["dither", "-j", "1", "-a", "nearest"])
        .args(pictures)
        .args(["-o", to])
        .current_dir(s.path(""))
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr).to_string();
    let mut lines: Vec<&str> = stderr.trim().lines().collect();
    let kb: u64 = lines.pop().unwrap().trim().parse().unwrap();
    // GNU time says so when the command failed; the tool's own line is
    // before that.
    lines.retain(|l| !l.starts_with("Command exited"));
    let _ = std::fs::remove_file(s.path(to));
    Some((kb, out.status.code().unwrap_or(-1), lines.join("\n")))
}

/// A picture of `side`² in `format` (an RGB gradient with a little
/// noise, or indexed for GIF), written to `path`.
fn picture_of(path: &std::path::Path, format: &str, side: u32) {
    use image::{ImageBuffer, Rgb};
    let rgb: ImageBuffer<Rgb<u8>, Vec<u8>> = ImageBuffer::from_fn(side, side, |x, y| {
        let n = (x.wrapping_mul(2_654_435_761) ^ y.wrapping_mul(40_503)) >> 7;
        Rgb([(x * 255 / side) as u8, (y * 255 / side) as u8, (n & 63) as u8])
    });
    match format {
        "gif" => {
            // Indexed, as a GIF is: no quantiser in the way.
            let file = std::io::BufWriter::new(std::fs::File::create(path).unwrap());
            let palette: Vec<u8> = (0..=255u8).flat_map(|i| [i, 255 - i, i / 2]).collect();
            let mut e = gif::Encoder::new(file, side as u16, side as u16, &palette).unwrap();
            let pixels: Vec<u8> = (0..side * side).map(|i| (i % side * 255 / side) as u8).collect();
            let frame = gif::Frame::from_indexed_pixels(side as u16, side as u16, pixels, None);
            e.write_frame(&frame).unwrap();
        }
        "png-interlaced" => {
            // The head of an interlaced RGB PNG and one chunk of image data:
            // the size is refused before the data is read.
            let mut b = b"\x89PNG\r\n\x1a\n".to_vec();
            let chunk = |b: &mut Vec<u8>, kind: &[u8], data: &[u8]| {
                b.extend((data.len() as u32).to_be_bytes());
                let start = b.len();
                b.extend(kind);
                b.extend(data);
                let crc = crc32(&b[start..]);
                b.extend(crc.to_be_bytes());
            };
            let mut ihdr = side.to_be_bytes().to_vec();
            ihdr.extend(side.to_be_bytes());
            ihdr.extend([8, 2, 0, 0, 1]);
            chunk(&mut b, b"IHDR", &ihdr);
            chunk(&mut b, b"IDAT", &[0x78, 0x01, 0x01, 0x00, 0x00, 0xff, 0xff]);
            std::fs::write(path, b).unwrap();
        }
        "jpg" => std::fs::write(path, crate::util::jpeg_bytes(&rgb)).unwrap(),
        "bmp" => rgb.save_with_format(path, image::ImageFormat::Bmp).unwrap(),
        "tif" => rgb.save_with_format(path, image::ImageFormat::Tiff).unwrap(),
        "webp" => rgb.save_with_format(path, image::ImageFormat::WebP).unwrap(),
        "webp-animated" => std::fs::write(path, animated_webp(side)).unwrap(),
        "webp-lossy-alpha" => std::fs::write(path, lossy_webp(side, side, true)).unwrap(),
        "webp-lossy" => std::fs::write(path, lossy_webp(side, side, false)).unwrap(),
        _ => unreachable!("{format}"),
    }
}

/// A still lossy WebP of `w`x`h` (a gradient with a little noise), with
/// `alpha` half transparent at the left (its VP8X, ALPH and VP8 chunks),
/// else RGB (a VP8 chunk).
fn lossy_webp(w: u32, h: u32, alpha: bool) -> Vec<u8> {
    let channels = if alpha { 4 } else { 3 };
    let rgba: Vec<u8> = (0..w * h)
        .flat_map(|i| {
            let (x, y) = (i % w, i / w);
            let n = (x.wrapping_mul(2_654_435_761) ^ y.wrapping_mul(40_503)) >> 7;
            let a = if x < w / 2 { 128 } else { 255 };
            let px = [(x * 255 / w) as u8, (y * 255 / h) as u8, (n & 63) as u8, a];
            px.into_iter().take(channels)
        })
        .collect();
    let mut still = Vec::new();
    let mut e = image_webp::WebPEncoder::new(&mut still);
    let mut params = image_webp::EncoderParams::default();
    params.use_lossy = true;
    params.lossy_quality = 80;
    e.set_params(params);
    let colour = if alpha {
        image_webp::ColorType::Rgba8
    } else {
        image_webp::ColorType::Rgb8
    };
    e.encode(&rgba, w, h, colour).unwrap();
    still
}

/// An animated WebP of `side`² with alpha, as a camera or a converted GIF
/// makes one: two lossy frames with their alpha, the first the whole
/// canvas (a gradient with a little noise), the second 16x16 at the corner.
fn animated_webp(side: u32) -> Vec<u8> {
    // A still lossy WebP with alpha's ALPH and VP8 chunks (headers and
    // padding included): all of it after its VP8X chunk (12 + 18 bytes).
    let frame_chunks = |w: u32, h: u32| {
        let still = lossy_webp(w, h, true);
        assert_eq!(&still[12..16], b"VP8X", "an extended WebP");
        assert_eq!(&still[30..34], b"ALPH", "alpha first");
        still[30..].to_vec()
    };
    let three = |v: u32| v.to_le_bytes()[..3].to_vec();
    let chunk = |kind: &[u8], data: &[u8]| {
        let mut c = kind.to_vec();
        c.extend((data.len() as u32).to_le_bytes());
        c.extend(data);
        if data.len() % 2 == 1 {
            c.push(0);
        }
        c
    };
    let frame = |w: u32, h: u32| {
        // At 0,0; 100 ms; no blending, no disposal.
        let mut d = [three(0), three(0), three(w - 1), three(h - 1), three(100)].concat();
        d.push(0b10);
        d.extend(frame_chunks(w, h));
        chunk(b"ANMF", &d)
    };
    // Animation and alpha.
    let mut vp8x = vec![0b0001_0010, 0, 0, 0];
    vp8x.extend(three(side - 1));
    vp8x.extend(three(side - 1));
    let mut body = b"WEBP".to_vec();
    body.extend(chunk(b"VP8X", &vp8x));
    body.extend(chunk(b"ANIM", &[0, 0, 0, 0, 0, 0]));
    body.extend(frame(side, side));
    body.extend(frame(16.min(side), 16.min(side)));
    let mut file = b"RIFF".to_vec();
    file.extend((body.len() as u32).to_le_bytes());
    file.extend(body);
    file
}

/// The CRC of a PNG chunk (ISO 3309, as the PNG specification gives it).
fn crc32(bytes: &[u8]) -> u32 {
    let mut c = 0xffff_ffffu32;
    for &b in bytes {
        c ^= u32::from(b);
        for _ in 0..8 {
            c = if c & 1 != 0 {
                0xedb8_8320 ^ (c >> 1)
            } else {
                c >> 1
            };
        }
    }
    !c
}

/// Every picture decoded whole stays under 64 MiB with `-j 1`: each format
/// at the largest size its budget accepts becomes a texture under it, and
/// one a pixel wider each way is refused with one line naming the budget
/// (a JPEG is decoded at a smaller scale instead, under 64 MiB too).
/// Measured with GNU `time`; skipped, visibly, where it is not installed.
#[cfg(unix)]
#[test]
fn every_format_decoded_whole_stays_under_64_mib() {
    use image::ImageFormat as F;
    let s = Scratch::new("edges-whole-memory");
    if peak_of(&s, "none.png").is_none() {
        eprintln!("SKIPPED: /usr/bin/time (Debian package time) is not installed");
        return;
    }
    // Format, its file's extension, its decoded bytes a pixel.
    for (format, ext, bytes) in [
        (F::Bmp, "bmp", 3u64),
        (F::Jpeg, "jpg", 3),
        (F::Gif, "gif", 4),
        (F::Tiff, "tif", 3),
        (F::WebP, "webp", 3),
        (F::WebP, "webp-lossy", 3),
        // Lossy with alpha (RGBA): the alpha plane is decoded apart, as an
        // RGBA picture and then the plane: 4 + 5 bytes a pixel.
        (F::WebP, "webp-lossy-alpha", 9),
        // Animated, lossy with alpha: the canvas and first frame (RGBA, at
        // most the canvas) count too: 4 + 5 + 8.
        (F::WebP, "webp-animated", 17),
        (F::Png, "png-interlaced", 3),
    ] {
        let budget = crazy_tools::io::whole_budget(format) as u64;
        let largest = (budget / bytes).isqrt() as u32;
        for side in [largest, largest + 1] {
            if ext == "png-interlaced" && side == largest {
                // An interlaced PNG at the edge is too slow to write here:
                // docs/dither.md has its peak, measured by hand.
                continue;
            }
            let name = match ext {
                "png-interlaced" => format!("i{side}.png"),
                "webp-animated" => format!("a{side}.webp"),
                "webp-lossy-alpha" => format!("l{side}.webp"),
                "webp-lossy" => format!("y{side}.webp"),
                _ => format!("p{side}.{ext}"),
            };
            picture_of(&s.path(&name), ext, side);
            let (kb, code, stderr) = peak_of(&s, &name).unwrap();
            eprintln!("{name}: peak {kb} KiB, exit {code}");
            assert!(kb <= 64 * 1024, "{name}: peak {kb} KiB, past 64 MiB");
            if side == largest {
                // Three in a row take no more than one: what the first
                // freed is given back before the next is decoded.
                for copy in ["a", "b"] {
                    std::fs::copy(s.path(&name), s.path(&format!("{copy}{name}"))).unwrap();
                }
                let (a, b) = (format!("a{name}"), format!("b{name}"));
                let (kb, code, stderr) = peak_of_all(&s, &[&name, &a, &b], "three/").unwrap();
                eprintln!("three {name}: peak {kb} KiB");
                assert!(
                    kb <= 64 * 1024 && code == 0,
                    "three {name}: peak {kb} KiB, {stderr}"
                );
                let _ = std::fs::remove_dir_all(s.path("three"));
                // From a pipe, with 10 MB after the picture: spooled to a
                // temporary file, not held in memory beside the pixels.
                let script = format!(
                    "(cat {name}; head -c 10000000 /dev/zero) | /usr/bin/time -f %M {} dither -j 1 -a nearest \
                     /dev/stdin -o piped.bitmap",
                    env!("CARGO_BIN_EXE_crazy-tools")
                );
                let out = std::process::Command::new("bash")
                    .args(["-c", &script])
                    .current_dir(s.path(""))
                    .output()
                    .unwrap();
                let err = String::from_utf8_lossy(&out.stderr);
                let kb: u64 = err.trim().lines().last().unwrap().parse().unwrap();
                eprintln!("piped {name}: peak {kb} KiB");
                assert!(
                    out.status.success() && kb <= 64 * 1024,
                    "piped {name}: {kb} KiB, {err}"
                );
                let _ = std::fs::remove_file(s.path("piped.bitmap"));
                for f in [a, b] {
                    let _ = std::fs::remove_file(s.path(&f));
                }
            }
            if side == largest || format == F::Jpeg {
                assert_eq!(code, 0, "{name}: {stderr}");
            } else {
                assert_eq!(code, 1, "{name} was not refused");
                assert!(
                    stderr.contains(&name) && stderr.contains(&format!("{} MiB", budget >> 20)),
                    "{name}: {stderr}"
                );
                assert_eq!(stderr.lines().count(), 1, "{stderr}");
            }
            let _ = std::fs::remove_file(s.path(&name));
        }
    }
    // An animated WebP of 2048x2048 (a tester's peaked at 66,040 KiB when
    // only its pixels counted): refused under the bound.
    picture_of(&s.path("anim.webp"), "webp-animated", 2048);
    let (kb, code, stderr) = peak_of(&s, "anim.webp").unwrap();
    eprintln!("anim.webp (2048x2048): peak {kb} KiB, exit {code}");
    assert!(kb <= 64 * 1024 && code == 1, "anim.webp: {kb} KiB, {stderr}");
    assert!(stderr.contains("animated"), "{stderr}");
    // And a JPEG four times past the budget each way, at 1/4.
    picture_of(&s.path("big.jpg"), "jpg", 6000);
    let (kb, code, stderr) = peak_of(&s, "big.jpg").unwrap();
    eprintln!("big.jpg (6000x6000): peak {kb} KiB");
    assert!(kb <= 64 * 1024 && code == 0, "big.jpg: {kb} KiB, {stderr}");
}

/// A file given where another kind belongs is named for what it is, with
/// the option that takes it (issue 35): a text map where a `.map` is read,
/// a picture where a text is read, a `.bitmap` given to `dither`.
#[test]
fn a_file_of_another_kind_is_named_for_what_it_is() {
    let s = Scratch::new("edges-other-kind");
    std::fs::copy(fixture("small-8x6.txt"), s.path("room.txt")).unwrap();
    std::fs::copy(fixture("redbrick-80x160.png"), s.path("photo.png")).unwrap();
    s.run(&["preview", "--map", "room.txt", "-o", "f.png"])
        .fails(1, &["room.txt", "is a text map", "--symbols FILE"]);
    s.run(&["preview", "--map", "room.txt", "-s", "photo.png", "-o", "f.png"])
        .fails(
            1,
            &[
                "photo.png",
                "is a PNG picture, not a text file",
                "--texture N=PATH",
            ],
        );
    s.run(&["sheet", "photo.png", "-o", "s.png"])
        .fails(1, &["photo.png", "is a PNG picture", "--texture N=PATH"]);
    s.run(&["dither", "photo.png", "-o", "p.bitmap"]).ok();
    s.run(&["dither", "p.bitmap", "-o", "q.bitmap"])
        .fails(1, &["p.bitmap:byte 0", "a .bitmap texture", "dither --decode"]);
    assert!(!s.path("f.png").exists() && !s.path("s.png").exists() && !s.path("q.bitmap").exists());
}

/// A GIF whose first frame is moved on its screen, or larger than it, is
/// decoded apart and then placed: both count against the GIF's budget (a
/// tester's screen of 2896x2896 with the frame at 1,1 peaked at 88,900
/// KiB, a 1x1 screen with a 3540x3540 frame at 76,856).
#[cfg(unix)]
#[test]
fn a_gif_frame_apart_from_its_screen_counts() {
    let s = Scratch::new("edges-gif-apart");
    let gif = |name: &str, screen: u16, at: u16, side: u16| {
        let file = std::io::BufWriter::new(std::fs::File::create(s.path(name)).unwrap());
        let palette: Vec<u8> = (0..=255u8).flat_map(|i| [i, 255 - i, i / 2]).collect();
        let mut e = gif::Encoder::new(file, screen, screen, &palette).unwrap();
        let pixels: Vec<u8> = (0..u32::from(side) * u32::from(side))
            .map(|i| (i % 251) as u8)
            .collect();
        let mut frame = gif::Frame::from_indexed_pixels(side, side, pixels, None);
        (frame.left, frame.top) = (at, at);
        e.write_frame(&frame).unwrap();
    };
    gif("moved.gif", 2896, 1, 2895);
    gif("larger.gif", 1, 0, 3540);
    gif("small-moved.gif", 400, 8, 300);
    for name in ["moved.gif", "larger.gif"] {
        let Some((kb, code, stderr)) = peak_of(&s, name) else {
            eprintln!("SKIPPED: /usr/bin/time (Debian package time) is not installed");
            return;
        };
        assert!(kb <= 64 * 1024, "{name}: peak {kb} KiB");
        assert_eq!(code, 1, "{name}: {stderr}");
        assert!(stderr.contains("more than the 32 MiB a GIF may"), "{stderr}");
    }
    let (kb, code, stderr) = peak_of(&s, "small-moved.gif").unwrap();
    assert!(code == 0 && kb <= 64 * 1024, "{kb} KiB {stderr}");
}

/// A progressive JPEG is bounded by its pixels: its decoder keeps every
/// coefficient first (a tester's 4000x4000 one peaked at 145 MB). The
/// largest accepted (4:4:4, every plane whole) stays under 64 MiB, one
/// pixel more is refused.
#[cfg(unix)]
#[test]
fn a_progressive_jpeg_is_bounded_by_its_pixels() {
    let s = Scratch::new("edges-progressive");
    let side = (crazy_tools::io::MAX_PROGRESSIVE_JPEG_PIXELS.isqrt()) as u16;
    for (name, side) in [("p.jpg", side), ("q.jpg", side + 1), ("r.jpg", 4000)] {
        let n = usize::from(side);
        let px: Vec<u8> = (0..n * n)
            .flat_map(|i| [(i % n * 255 / n) as u8, (i / n * 255 / n) as u8, (i & 63) as u8])
            .collect();
        let mut e = jpeg_encoder::Encoder::new_file(s.path(name), 90).unwrap();
        e.set_progressive(true);
        e.set_sampling_factor(jpeg_encoder::SamplingFactor::R_4_4_4);
        e.encode(&px, side, side, jpeg_encoder::ColorType::Rgb).unwrap();
    }
    let Some((kb, code, stderr)) = peak_of(&s, "p.jpg") else {
        eprintln!("SKIPPED: /usr/bin/time (Debian package time) is not installed");
        return;
    };
    eprintln!("progressive {side}x{side}: peak {kb} KiB");
    assert!(code == 0 && kb <= 64 * 1024, "{kb} KiB {stderr}");
    for name in ["q.jpg", "r.jpg"] {
        let (kb, code, stderr) = peak_of(&s, name).unwrap();
        assert!(code == 1 && kb <= 64 * 1024, "{name}: {kb} KiB {stderr}");
        assert!(
            stderr.contains("progressive JPEG") && stderr.contains("baseline"),
            "{stderr}"
        );
    }
}

/// A progressive CMYK JPEG keeps four planes of coefficients: it may have
/// three quarters of an RGB one's pixels (1870x1870 CMYK peaked at 64,936
/// KiB). The largest accepted stays under 64 MiB, one row more is refused.
#[cfg(unix)]
#[test]
fn a_progressive_cmyk_jpeg_is_bounded_by_its_planes() {
    let s = Scratch::new("edges-progressive-cmyk");
    let side = (crazy_tools::io::MAX_PROGRESSIVE_JPEG_PIXELS * 3 / 4).isqrt() as u16;
    for (name, h) in [("p.jpg", side), ("q.jpg", side + 1)] {
        let (w, h) = (usize::from(side), usize::from(h));
        let px: Vec<u8> = (0..w * h)
            .flat_map(|i| {
                [
                    (i % w * 255 / w) as u8,
                    (i / w * 255 / h) as u8,
                    (i & 63) as u8,
                    40,
                ]
            })
            .collect();
        let mut e = jpeg_encoder::Encoder::new_file(s.path(name), 90).unwrap();
        e.set_progressive(true);
        e.set_sampling_factor(jpeg_encoder::SamplingFactor::R_4_4_4);
        e.encode(&px, side, h as u16, jpeg_encoder::ColorType::Cmyk)
            .unwrap();
    }
    let Some((kb, code, stderr)) = peak_of(&s, "p.jpg") else {
        eprintln!("SKIPPED: /usr/bin/time (Debian package time) is not installed");
        return;
    };
    eprintln!("progressive CMYK {side}x{side}: peak {kb} KiB");
    assert!(code == 0 && kb <= 64 * 1024, "{kb} KiB {stderr}");
    let (kb, code, stderr) = peak_of(&s, "q.jpg").unwrap();
    assert!(code == 1 && kb <= 64 * 1024, "{kb} KiB {stderr}");
    assert!(stderr.contains("progressive CMYK JPEG"), "{stderr}");
}

/// A lossless JPEG (SOF3), whose decoder holds about 15 bytes a pixel and
/// ignores the scale (a reviewer's 8000x8000 one of 24 MB peaked at 1.4 GB),
/// is refused before any pixel, small or large, in one line.
#[test]
fn a_lossless_jpeg_is_refused_before_any_pixel() {
    let s = Scratch::new("edges-lossless-jpeg");
    // One grey component, predictor 1, one Huffman code ("0": no
    // difference), so every pixel costs one bit.
    let lossless = |w: u16, h: u16| -> Vec<u8> {
        let mut b = vec![0xff, 0xd8, 0xff, 0xc3, 0x00, 0x0b, 0x08];
        b.extend(h.to_be_bytes());
        b.extend(w.to_be_bytes());
        b.extend([0x01, 0x01, 0x11, 0x00]);
        b.extend([0xff, 0xc4, 0x00, 0x14, 0x00, 0x01]);
        b.extend([0u8; 15]);
        b.push(0x00);
        b.extend([0xff, 0xda, 0x00, 0x08, 0x01, 0x01, 0x00, 0x01, 0x00, 0x00]);
        b.extend(vec![0u8; (usize::from(w) * usize::from(h)).div_ceil(8)]);
        b.extend([0xff, 0xd9]);
        b
    };
    s.write("small.jpg", &lossless(16, 16));
    s.write("large.jpg", &lossless(8000, 8000));
    for name in ["small.jpg", "large.jpg"] {
        s.run(&["dither", name, "-o", "x.bitmap"])
            .fails(1, &[name, "a lossless JPEG: not read", "PNG"]);
        assert!(!s.path("x.bitmap").exists());
    }
}

/// A JPEG's metadata segments are bounded: its decoder keeps every ICC
/// profile chunk it reads (60 MB of them peaked at 68,776 KiB). 1 MiB of
/// them is read, and the texture is the one without them; 5 MiB is
/// refused in one line before the decoder sees the file.
#[test]
fn a_jpeg_s_metadata_is_bounded() {
    let s = Scratch::new("edges-jpeg-metadata");
    let rgb = image::RgbImage::from_fn(80, 160, |x, y| image::Rgb([x as u8 * 3, y as u8, 90]));
    let jpeg = crate::util::jpeg_bytes(&rgb);
    let with_icc = |mib: usize| -> Vec<u8> {
        let mut chunk = b"ICC_PROFILE\0".to_vec();
        chunk.extend([1, 255]);
        chunk.resize(65_000, 0);
        let app2: Vec<u8> = [
            &[0xff, 0xe2][..],
            &((chunk.len() + 2) as u16).to_be_bytes(),
            &chunk,
        ]
        .concat();
        let mut b = jpeg[..2].to_vec();
        for _ in 0..(mib << 20).div_ceil(app2.len()) {
            b.extend(&app2);
        }
        b.extend(&jpeg[2..]);
        b
    };
    s.write("plain.jpg", &jpeg);
    s.write("one.jpg", &with_icc(1));
    s.write("five.jpg", &with_icc(5));
    s.run(&["dither", "plain.jpg", "-o", "plain.bitmap"]).ok();
    s.run(&["dither", "one.jpg", "-o", "one.bitmap"]).ok();
    assert_eq!(s.read("one.bitmap"), s.read("plain.bitmap"));
    s.run(&["dither", "five.jpg", "-o", "five.bitmap"]).fails(
        1,
        &[
            "five.jpg",
            "MiB of metadata",
            "more than the 4 MiB a JPEG may have",
        ],
    );
    assert!(!s.path("five.bitmap").exists());
}

/// A TIFF whose strips are JPEGs is refused: the JPEG inside may be of any
/// size whatever the TIFF says (a tester's 80x160 TIFF held a 16384x16384
/// JPEG and peaked at 817 MB).
#[test]
fn a_jpeg_compressed_tiff_is_refused() {
    let s = Scratch::new("edges-tiff-jpeg");
    // Little-endian TIFF, one IFD at 8: 80x160, 3 samples of 8 bits,
    // compression 7 (JPEG), YCbCr, one strip of 16 bytes at 200.
    let entries: [(u16, u16, u32); 9] = [
        (256, 3, 80),
        (257, 3, 160),
        (258, 3, 8),
        (259, 3, 7),
        (262, 3, 6),
        (273, 4, 200),
        (277, 3, 3),
        (278, 3, 160),
        (279, 4, 16),
    ];
    let mut b = b"II*\0".to_vec();
    b.extend(8u32.to_le_bytes());
    b.extend((entries.len() as u16).to_le_bytes());
    for (tag, kind, value) in entries {
        b.extend(tag.to_le_bytes());
        b.extend(kind.to_le_bytes());
        b.extend(1u32.to_le_bytes());
        b.extend(value.to_le_bytes());
    }
    b.extend(0u32.to_le_bytes());
    b.resize(200, 0);
    b.extend([0xff, 0xd8, 0xff, 0xd9]);
    b.resize(216, 0);
    s.write("j.tif", &b);
    s.run(&["dither", "j.tif", "-o", "j.bitmap"])
        .fails(1, &["j.tif", "JPEG-compressed"]);
    assert!(!s.path("j.bitmap").exists());
}

/// A PNG's metadata chunks are bounded with the rest of its decoder: an
/// `eXIf` chunk (which the PNG decoder keeps, whatever it is told) of
/// 45 MiB is refused with one line under 64 MiB (it peaked at 66,596 KiB
/// when the decoder had 16 MiB: the chunk's buffer grown by doubling, each
/// old copy still resident), one of half the decoder's memory is read; the
/// chunks the decoder is told to skip (text, ICC profiles, private ones)
/// take nothing whatever their size. Each three times, at `-j 2` and `-j 1`
/// (a worker thread's freed memory lingered longer).
#[cfg(unix)]
#[test]
fn a_png_s_metadata_chunks_are_bounded() {
    let s = Scratch::new("edges-png-chunks");
    if peak_of(&s, "none.png").is_none() {
        eprintln!("SKIPPED: /usr/bin/time (Debian package time) is not installed");
        return;
    }
    // A 16x16 PNG with one chunk of `len` bytes after its header.
    let png = |name: &str, kind: &[u8; 4], len: usize| {
        let mut small = Vec::new();
        image::RgbImage::from_fn(16, 16, |x, y| image::Rgb([x as u8 * 16, y as u8 * 16, 7]))
            .write_to(&mut std::io::Cursor::new(&mut small), image::ImageFormat::Png)
            .unwrap();
        // The signature and IHDR: 8 + 25 bytes.
        let mut b = small[..33].to_vec();
        b.extend((len as u32).to_be_bytes());
        let start = b.len();
        b.extend(kind);
        b.resize(b.len() + len, 0);
        let crc = crc32(&b[start..]);
        b.extend(crc.to_be_bytes());
        b.extend(&small[33..]);
        std::fs::write(s.path(name), b).unwrap();
    };
    let decoder = crazy_tools::io::picture::MAX_DECODER_BYTES;
    png("exif45.png", b"eXIf", 45 << 20);
    png("exif-half.png", b"eXIf", decoder / 2 - 1024);
    png("text45.png", b"tEXt", 45 << 20);
    png("private45.png", b"prIv", 45 << 20);
    let peak = |name: &str, jobs: &str| {
        let out = std::process::Command::new("/usr/bin/time")
            .args(["-f", "%M"])
            .arg(env!("CARGO_BIN_EXE_crazy-tools"))
            .args(["dither", "-j", jobs, "-a", "nearest", name, "-o", "x.bitmap"])
            .current_dir(s.path(""))
            .output()
            .unwrap();
        let stderr = String::from_utf8_lossy(&out.stderr).to_string();
        let mut lines: Vec<&str> = stderr.trim().lines().collect();
        let kb: u64 = lines.pop().unwrap().trim().parse().unwrap();
        lines.retain(|l| !l.starts_with("Command exited"));
        let _ = std::fs::remove_file(s.path("x.bitmap"));
        (kb, out.status.code().unwrap_or(-1), lines.join("\n"))
    };
    for name in ["exif45.png", "exif-half.png", "text45.png", "private45.png"] {
        for jobs in ["2", "1"] {
            for _ in 0..3 {
                let (kb, code, stderr) = peak(name, jobs);
                eprintln!("{name} -j {jobs}: peak {kb} KiB, exit {code}");
                assert!(kb <= 64 * 1024, "{name} -j {jobs}: peak {kb} KiB, {stderr}");
                if name == "exif45.png" {
                    assert_eq!(code, 1, "{name}: {stderr}");
                    assert_eq!(stderr.lines().count(), 1, "{stderr}");
                    assert!(
                        stderr.contains("exif45.png") && stderr.contains("eXIf"),
                        "{stderr}"
                    );
                } else {
                    assert_eq!(code, 0, "{name}: {stderr}");
                }
            }
        }
    }
}

/// A corrupt JPEG is one line too: zune-jpeg's I/O errors ended with a line
/// break, which made the message's second line blank (`crazy-tools: c.jpg:
/// corrupt or truncated JPEG: … expected 12 but found 8` and an empty
/// line), when it decoded the smaller JPEGs. Scans cut off by a marker
/// segment that runs past the end, as a fuzzer found them (jpeg-decoder,
/// which decodes every JPEG now, passes on `read_exact`'s "failed to fill
/// whole buffer": the tool says the file ends inside a segment).
#[test]
fn a_corrupt_jpeg_is_one_line() {
    let s = Scratch::new("edges-corrupt-jpeg");
    let rgb = image::RgbImage::from_fn(256, 256, |x, y| {
        let n = (x.wrapping_mul(2_654_435_761) ^ y.wrapping_mul(40_503)) >> 9;
        image::Rgb([x as u8, y as u8, n as u8])
    });
    let jpeg = crate::util::jpeg_bytes(&rgb);
    let sos = jpeg.windows(2).position(|w| w == [0xff, 0xda]).unwrap();
    let mut names = Vec::new();
    for (i, cut) in [sos + 20, (sos + jpeg.len()) / 2, jpeg.len() - 40]
        .into_iter()
        .enumerate()
    {
        for (j, tail) in [
            &[
                0xff, 0xe2, 0x60, 0xce, 0xc3, 0x05, 0xff, 0xda, 0x00, 0x08, 0xff, 0xd9,
            ][..],
            &[0xff, 0xc4, 0x40, 0x00, 0xff, 0xda, 0x00, 0x08, 0xff, 0xd9][..],
            &[0xff, 0xfe, 0x10, 0x00, 0x01, 0xff, 0xd9][..],
        ]
        .into_iter()
        .enumerate()
        {
            let name = format!("c{i}{j}.jpg");
            let mut b = jpeg[..cut].to_vec();
            b.extend(tail);
            s.write(&name, &b);
            names.push(name);
        }
    }
    let mut short = 0;
    for name in &names {
        let run = s.run(&["dither", name, "-o", "c.bitmap"]);
        if run.out.status.success() {
            let _ = std::fs::remove_file(s.path("c.bitmap"));
            continue;
        }
        run.fails(1, &[name.as_str(), "JPEG"]);
        short += usize::from(run.stderr().contains("the file ends inside a segment"));
        assert!(!run.stderr().contains("failed to fill"), "{}", run.stderr());
    }
    assert!(short > 0, "no JPEG ran short inside a segment");
    assert!(!s.path("c.bitmap").exists());
}

/// A C64 file is read no further than one byte past its longest (issue
/// 33): a texture 6,402 bytes, a key 258, a map 16,386 (128x128 and its
/// load address). Each from a FIFO that never ends, which took 64 MiB
/// before the length was checked (218,408 KiB peak for `dither --decode
/// /dev/zero`): now the writer gets at most that and a pipe's buffer in,
/// and the one line says the file is too long.
#[cfg(unix)]
#[test]
fn a_c64_file_is_read_no_further_than_its_length() {
    let s = Scratch::new("edges-c64-lengths");
    let r = root();
    for f in ["arena1.txt", "arena1.sym"] {
        s.write(f, &std::fs::read(r.join("maps").join(f)).unwrap());
    }
    s.run(&["mapmake", "arena1.txt", "-s", "arena1.sym", "-o", "a.map"])
        .ok();
    s.write("z.textures", b"1 z.bitmap\n");
    let cases: [(&str, &[&str], &[&str]); 5] = [
        (
            "z.bitmap",
            &["dither", "--decode", "z.bitmap", "-o", "x.png"],
            &["z.bitmap:byte 6402", "too long", "expected 6402"],
        ),
        (
            "z.bitmap",
            &["sheet", "z.textures", "-o", "s.png"],
            &["z.bitmap", "too long", "expected 6402"],
        ),
        (
            "z.map",
            &["preview", "--map", "z.map", "-k", "a.key", "-o", "f.png"],
            &["z.map:byte 16386", "too long", "expected at most 16386"],
        ),
        (
            "z.key",
            &["preview", "--map", "a.map", "-k", "z.key", "-o", "f.png"],
            &["z.key:byte 258", "too long", "expected 258"],
        ),
        (
            "z.map",
            &[
                "mapmake",
                "--decompile",
                "z.map",
                "--key-in",
                "a.key",
                "-o",
                "x.txt",
            ],
            &["z.map:byte 16386", "too long", "expected at most 16386"],
        ),
    ];
    for (fifo, args, needles) in cases {
        let path = s.path(fifo);
        let _ = std::fs::remove_file(&path);
        let made = std::process::Command::new("mkfifo").arg(&path).status();
        if !made.is_ok_and(|st| st.success()) {
            eprintln!("SKIPPED: mkfifo is not available");
            return;
        }
        let writer = std::thread::spawn(move || {
            use std::io::Write;
            let Ok(mut f) = std::fs::OpenOptions::new().write(true).open(&path) else {
                return 0;
            };
            // Zeros until the reader hangs up (at most 64 MiB and a bit).
            let block = [0u8; 4096];
            let mut written = 0usize;
            while written <= 65 << 20 && f.write_all(&block).is_ok() {
                written += block.len();
            }
            written
        });
        s.run(args).fails(1, needles);
        let written = writer.join().unwrap();
        // What was read, and at most a pipe's buffer (64 KiB) more.
        assert!(written < 256 << 10, "{args:?}: {written} bytes went in");
        let _ = std::fs::remove_file(s.path(fifo));
    }
    assert!(!s.path("x.png").exists() && !s.path("f.png").exists() && !s.path("x.txt").exists());
}
