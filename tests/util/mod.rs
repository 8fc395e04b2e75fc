//! The test harness: a scratch folder per test under `target/`, the real
//! binary run from it, golden files with an update switch and readable diffs.

#![allow(dead_code)]

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

/// `rgb` as a baseline JPEG of quality 75, its colour not subsampled
/// (4:4:4, as `image`'s encoder wrote them: every plane whole, the most a
/// baseline JPEG's decoder holds), by jpeg-encoder: the library reads JPEGs
/// with jpeg-decoder alone, and `image`'s JPEG codec is not built.
pub fn jpeg_bytes(rgb: &image::RgbImage) -> Vec<u8> {
    let mut out = Vec::new();
    let (w, h) = (rgb.width() as u16, rgb.height() as u16);
    let mut e = jpeg_encoder::Encoder::new(&mut out, 75);
    e.set_sampling_factor(jpeg_encoder::SamplingFactor::R_4_4_4);
    e.encode(rgb.as_raw(), w, h, jpeg_encoder::ColorType::Rgb)
        .unwrap();
    out
}

/// The RGB pixels of the JPEG at `path`, by jpeg-decoder.
pub fn read_jpeg(path: &Path) -> image::RgbImage {
    let mut d = jpeg_decoder::Decoder::new(std::io::BufReader::new(std::fs::File::open(path).unwrap()));
    let px = d.decode().unwrap();
    let info = d.info().unwrap();
    assert_eq!(
        info.pixel_format,
        jpeg_decoder::PixelFormat::RGB24,
        "{}",
        path.display()
    );
    image::RgbImage::from_raw(u32::from(info.width), u32::from(info.height), px).unwrap()
}

/// The project root.
pub fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// Whether GNU make is on PATH (said visibly when not: the test skips).
pub fn gnu_make() -> bool {
    let gnu = std::process::Command::new("make")
        .arg("--version")
        .output()
        .is_ok_and(|o| o.status.success() && o.stdout.starts_with(b"GNU Make"));
    if !gnu {
        eprintln!("SKIPPED: GNU make is not on PATH");
    }
    gnu
}

/// `make ARGS` in `dir` with `PATH` set to `path` (an installed binary
/// first: [`Scratch::installed_path`]): its standard output, once it has
/// exited 0.
pub fn make_ok(dir: &Path, path: &str, args: &[&str]) -> String {
    let out = std::process::Command::new("make")
        .args(args)
        .env("PATH", path)
        .current_dir(dir)
        .output()
        .expect("run make");
    assert!(
        out.status.success(),
        "make {}: {}",
        args.join(" "),
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8(out.stdout).unwrap()
}

/// The README's Makefile block ("In a Makefile"), as written.
pub fn readme_makefile() -> String {
    let readme = std::fs::read_to_string(root().join("README.md")).unwrap();
    let section = &readme[readme
        .find("## In a Makefile")
        .expect("the README's Makefile section")..];
    let start = section.find("```make\n").expect("a make block") + "```make\n".len();
    section[start..start + section[start..].find("```").unwrap()].to_string()
}

/// The demo arena (`maps/arena1.txt` with its symbol table), compiled in
/// memory: the map and key alone, no textures (the tests' and the
/// benchmarks').
pub fn demo_scene() -> crazy_tools::scene::Scene {
    let r = root();
    crazy_tools::scene::Scene::load(
        &r.join("maps/arena1.txt"),
        None,
        Some(&r.join("maps/arena1.sym")),
        Default::default(),
    )
    .unwrap()
}

/// Runs `crazy-tools preview` of the demo arena (its text map, symbol
/// table and texture list) with `extra` arguments, in `s`.
pub fn preview_demo(s: &Scratch, extra: &[&str]) -> Run {
    let r = root();
    let (map, sym, list) = (
        r.join("maps/arena1.txt"),
        r.join("maps/arena1.sym"),
        r.join("maps/arena1.textures"),
    );
    let mut args = vec![
        "preview",
        "--map",
        map.to_str().unwrap(),
        "--symbols",
        sym.to_str().unwrap(),
    ];
    args.extend(["--textures", list.to_str().unwrap()]);
    // The seed's cap, given unless the test gives one: the arena's long
    // views run out of it, and the default cap adds a warning.
    if !extra.contains(&"--max-steps") {
        args.extend(["--max-steps", "16"]);
    }
    args.extend_from_slice(extra);
    s.run(&args)
}

/// A fixture in `tests/fixtures/`.
pub fn fixture(name: &str) -> PathBuf {
    root().join("tests/fixtures").join(name)
}

/// A fresh, empty folder for one test, under `target/test-scratch/`.
pub struct Scratch {
    pub dir: PathBuf,
    /// The program `run` runs.
    pub bin: PathBuf,
    /// A folder outside the repository, removed when the test ends.
    outside: bool,
}

impl Scratch {
    pub fn new(name: &str) -> Scratch {
        let dir = root().join("target/test-scratch").join(name);
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).unwrap();
        Scratch {
            dir,
            bin: PathBuf::from(env!("CARGO_BIN_EXE_crazy-tools")),
            outside: false,
        }
    }

    /// A folder outside the repository (in the system's temporary folder)
    /// holding `bin/crazy-tools`, the binary alone, as `cargo install`
    /// leaves it: nothing of the repository beside it or above the folder.
    /// `run` runs that copy from `DIR/work`, which `dir` is.
    pub fn outside(name: &str) -> Scratch {
        let top = std::env::temp_dir().join(format!("crazy-tools-test-{name}-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&top);
        std::fs::create_dir_all(top.join("bin")).unwrap();
        std::fs::create_dir_all(top.join("work")).unwrap();
        let bin = top.join("bin/crazy-tools");
        let built = Path::new(env!("CARGO_BIN_EXE_crazy-tools"));
        if std::fs::hard_link(built, &bin).is_err() {
            std::fs::copy(built, &bin).unwrap();
        }
        Scratch {
            dir: top.join("work"),
            bin,
            outside: true,
        }
    }

    /// The folder `sub` of this one (made), run in with the same program.
    pub fn within(&self, sub: &str) -> Scratch {
        let dir = self.dir.join(sub);
        std::fs::create_dir_all(&dir).unwrap();
        Scratch {
            dir,
            bin: self.bin.clone(),
            outside: false,
        }
    }

    pub fn path(&self, name: &str) -> PathBuf {
        self.dir.join(name)
    }

    pub fn write(&self, name: &str, bytes: &[u8]) -> PathBuf {
        let p = self.path(name);
        if let Some(parent) = p.parent() {
            std::fs::create_dir_all(parent).unwrap();
        }
        std::fs::write(&p, bytes).unwrap();
        p
    }

    pub fn read(&self, name: &str) -> Vec<u8> {
        std::fs::read(self.path(name)).unwrap_or_else(|e| panic!("{name}: {e}\n{}", self.listing()))
    }

    /// The folder's files, for failure messages.
    /// `PATH` with this folder's copy of the binary first: the tool as a
    /// user installed it.
    pub fn installed_path(&self) -> String {
        format!(
            "{}:{}",
            self.bin.parent().unwrap().display(),
            std::env::var("PATH").unwrap_or_default()
        )
    }

    pub fn listing(&self) -> String {
        let mut names: Vec<String> = walk(&self.dir)
            .into_iter()
            .map(|p| p.strip_prefix(&self.dir).unwrap().display().to_string())
            .collect();
        names.sort();
        format!("files in {}: {names:?}", self.dir.display())
    }

    /// Runs crazy-tools with `args`, in this folder. The search's table
    /// files go to `target/tmp/tables` (CARGO_TARGET_TMPDIR), not the
    /// user's cache.
    pub fn run(&self, args: &[&str]) -> Run {
        let cache = Path::new(env!("CARGO_TARGET_TMPDIR")).join("tables");
        self.run_env(args, &[("CRAZY_TOOLS_CACHE", cache.to_str().unwrap())])
    }

    /// [`Scratch::run`] with `env` set in its environment.
    pub fn run_env(&self, args: &[&str], env: &[(&str, &str)]) -> Run {
        let out = Command::new(&self.bin)
            .args(args)
            .envs(env.iter().copied())
            .current_dir(&self.dir)
            .output()
            .expect("run crazy-tools");
        Run {
            cmd: format!("crazy-tools {}", args.join(" ")),
            cwd: self.dir.clone(),
            out,
        }
    }
}

impl Drop for Scratch {
    fn drop(&mut self) {
        if self.outside
            && let Some(top) = self.dir.parent()
        {
            let _ = std::fs::remove_dir_all(top);
        }
    }
}

pub fn walk(dir: &Path) -> Vec<PathBuf> {
    let mut out = Vec::new();
    if let Ok(rd) = std::fs::read_dir(dir) {
        for e in rd.flatten() {
            let p = e.path();
            if p.is_dir() {
                out.extend(walk(&p));
            } else {
                out.push(p);
            }
        }
    }
    out
}

/// One finished run of the binary.
pub struct Run {
    pub cmd: String,
    pub cwd: PathBuf,
    pub out: Output,
}

impl Run {
    pub fn stdout(&self) -> String {
        String::from_utf8_lossy(&self.out.stdout).into_owned()
    }
    pub fn stderr(&self) -> String {
        String::from_utf8_lossy(&self.out.stderr).into_owned()
    }
    fn report(&self) -> String {
        format!(
            "command: {}\ncwd: {}\nexit: {:?}\n--- stdout ---\n{}\n--- stderr ---\n{}",
            self.cmd,
            self.cwd.display(),
            self.out.status.code(),
            self.stdout(),
            self.stderr()
        )
    }
    /// Exit 0 and nothing on stderr (silent on success).
    pub fn ok(&self) -> &Self {
        assert!(self.out.status.success(), "expected success\n{}", self.report());
        assert!(
            self.out.stderr.is_empty(),
            "expected silence on stderr\n{}",
            self.report()
        );
        self
    }
    /// Exit `code`, one line on stderr starting `crazy-tools: ` and containing
    /// every one of `needles`.
    pub fn fails(&self, code: i32, needles: &[&str]) -> &Self {
        assert_eq!(
            self.out.status.code(),
            Some(code),
            "wrong exit code\n{}",
            self.report()
        );
        let err = self.stderr();
        assert_eq!(
            err.lines().count(),
            1,
            "expected one line on stderr\n{}",
            self.report()
        );
        assert!(err.starts_with("crazy-tools: "), "{}", self.report());
        for n in needles {
            assert!(err.contains(n), "stderr lacks {n:?}\n{}", self.report());
        }
        self
    }
}

/// Compares `actual` with the golden file `tests/golden/<name>` byte for
/// byte. With `UPDATE_GOLDEN=1` the golden file is rewritten instead. On a
/// mismatch the actual bytes go to `target/golden-actual/<name>` and the
/// first differing offsets are printed.
pub fn golden_bytes(name: &str, actual: &[u8]) {
    let path = root().join("tests/golden").join(name);
    if std::env::var_os("UPDATE_GOLDEN").is_some() {
        std::fs::create_dir_all(path.parent().unwrap()).unwrap();
        std::fs::write(&path, actual).unwrap();
        return;
    }
    let expected = std::fs::read(&path)
        .unwrap_or_else(|e| panic!("{}: {e} (run with UPDATE_GOLDEN=1 to create it)", path.display()));
    if expected == actual {
        return;
    }
    let keep = root().join("target/golden-actual").join(name);
    std::fs::create_dir_all(keep.parent().unwrap()).unwrap();
    std::fs::write(&keep, actual).unwrap();
    let mut diffs = Vec::new();
    for i in 0..expected.len().max(actual.len()) {
        let (e, a) = (expected.get(i), actual.get(i));
        if e != a {
            diffs.push(format!(
                "${i:04x}: expected {} got {}",
                e.map_or("--".into(), |v| format!("${v:02x}")),
                a.map_or("--".into(), |v| format!("${v:02x}"))
            ));
        }
    }
    let n = diffs.len();
    diffs.truncate(8);
    panic!(
        "{name}: {n} bytes differ (expected {} bytes, got {}); actual written to {}\n  {}",
        expected.len(),
        actual.len(),
        keep.display(),
        diffs.join("\n  ")
    );
}

/// Compares the decoded pixels of a PNG with a golden PNG (never PNG bytes).
pub fn golden_png(name: &str, actual_png: &Path) {
    let actual = image::open(actual_png).unwrap().to_rgb8();
    let path = root().join("tests/golden").join(name);
    if std::env::var_os("UPDATE_GOLDEN").is_some() {
        std::fs::create_dir_all(path.parent().unwrap()).unwrap();
        actual.save(&path).unwrap();
        return;
    }
    let expected = image::open(&path)
        .unwrap_or_else(|e| panic!("{}: {e} (run with UPDATE_GOLDEN=1 to create it)", path.display()))
        .to_rgb8();
    assert_eq!(expected.dimensions(), actual.dimensions(), "{name}: size differs");
    let diff: Vec<_> = expected
        .enumerate_pixels()
        .zip(actual.pixels())
        .filter(|((_, _, e), a)| e != a)
        .map(|((x, y, e), a)| format!("({x},{y}) expected {:?} got {:?}", e.0, a.0))
        .collect();
    if !diff.is_empty() {
        let keep = root().join("target/golden-actual").join(name);
        std::fs::create_dir_all(keep.parent().unwrap()).unwrap();
        actual.save(&keep).unwrap();
        panic!(
            "{name}: {} pixels differ; actual at {}\n  {}",
            diff.len(),
            keep.display(),
            diff[..diff.len().min(8)].join("\n  ")
        );
    }
}

/// A palette PNG: `w`x`h`, 8-bit indices into `palette` (RGB triples).
pub fn png_indexed(w: u32, h: u32, palette: &[u8], indices: &[u8]) -> Vec<u8> {
    let mut out = Vec::new();
    let mut e = png::Encoder::new(&mut out, w, h);
    e.set_color(png::ColorType::Indexed);
    e.set_depth(png::BitDepth::Eight);
    e.set_palette(palette.to_vec());
    let mut wr = e.write_header().unwrap();
    wr.write_image_data(indices).unwrap();
    wr.finish().unwrap();
    out
}

/// A PNG whose header claims `w`x`h` RGB pixels and whose one IDAT chunk
/// is an empty zlib stream: what a decompression bomb's header looks like.
pub fn png_header_only(w: u32, h: u32) -> Vec<u8> {
    let mut out = Vec::new();
    let mut e = png::Encoder::new(&mut out, w, h);
    e.set_color(png::ColorType::Rgb);
    let mut wr = e.write_header().unwrap();
    wr.write_chunk(
        png::chunk::IDAT,
        &[0x78, 0x9c, 0x03, 0x00, 0x00, 0x00, 0x00, 0x01],
    )
    .unwrap();
    drop(wr);
    out
}

/// Writes a `side`x`side` 8-bit grey PNG to `path` a row at a time (never
/// held whole): soft gradients in steps of 16 pixels with a stripe every
/// 5 rows, so the average has something to average and the file stays
/// small (5.8 MB for 16384x16384).
pub fn big_grey_png(path: &Path, side: u32) {
    let file = std::io::BufWriter::new(std::fs::File::create(path).unwrap());
    let mut e = png::Encoder::new(file, side, side);
    e.set_color(png::ColorType::Grayscale);
    e.set_depth(png::BitDepth::Eight);
    e.set_compression(png::Compression::Fast);
    let mut wr = e.write_header().unwrap();
    let mut stream = wr.stream_writer().unwrap();
    let mut row = vec![0u8; side as usize];
    for y in 0..side {
        for (x, v) in row.iter_mut().enumerate() {
            let x = x as u32;
            *v = ((x / 16 * 16 * 255 / side + y * 255 / side) / 2 + y % 5 * 20) as u8;
        }
        std::io::Write::write_all(&mut stream, &row).unwrap();
    }
    stream.finish().unwrap();
}
