//! `crazy-tools report`.

use super::args::ColourArgs;
use super::{Ctx, Result};
use clap::Args;
use crazy_tools::dither::source::read_picture;
use crazy_tools::dither::source::{Alpha, Fit};
use crazy_tools::report::{self, Input, OutsideResult, fronts, plot};
use crazy_tools::scene::Scene;
use crazy_tools::textures::TextureList;
use crazy_tools::{Error, io};
use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::Instant;

/// Arguments of `crazy-tools report`.
#[derive(Debug, Args)]
#[command(
    after_help = "Examples:\n  crazy-tools report -o out/report/          (make report: about a minute on two cores)\n  crazy-tools report --quick -o out/quick/   (about 4 s)"
)]
pub struct ReportArgs {
    /// Output folder: report.md and the plots
    #[arg(short, long, value_name = "dir", default_value = "out/report")]
    pub output: PathBuf,
    /// A smaller run (4 textures, fewer configurations and poses; about 7 s), as CI uses
    #[arg(long)]
    pub quick: bool,
    /// The distance dbs searches for: tv (28 pixels per degree), far (56), near (13) or a number; FLIP judges at 28 and 56 whatever it is
    #[arg(long, value_name = "view", default_value = "tv")]
    pub view: crazy_tools::view::View,
    /// The screen the judges see source and texture on: rgb (as they are) or pal (through a PAL decoder's chroma filters; docs/dither.md)
    #[arg(long, value_name = "display", default_value = "rgb")]
    pub display: crazy_tools::display::Display,
    /// Texture list whose pictures are the ones to dither
    #[arg(long, value_name = "list", default_value = "maps/arena1.textures")]
    pub textures: PathBuf,
    /// The map for the engine part: .map, or a text map with --symbols
    #[arg(long, value_name = "file", default_value = "maps/arena1.txt")]
    pub map: PathBuf,
    /// Symbol table of a text --map
    #[arg(short, long, value_name = "file", default_value = "maps/arena1.sym")]
    pub symbols: PathBuf,
    /// Key file when --map is a .map file [default: the map's name with .key]
    #[arg(short, long, value_name = "file")]
    pub key: Option<PathBuf>,
    #[command(flatten)]
    pub colours: ColourArgs,
    /// Do not run outside tools (ImageMagick) even when installed
    #[arg(long)]
    pub no_outside: bool,
}

fn machine() -> String {
    let cores = std::thread::available_parallelism().map(|n| n.get()).unwrap_or(1);
    let cpu = std::fs::read_to_string("/proc/cpuinfo")
        .ok()
        .and_then(|s| {
            s.lines()
                .find(|l| l.starts_with("model name"))
                .map(|l| l.split(':').nth(1).unwrap_or("").trim().to_string())
        })
        .unwrap_or_else(|| "unknown CPU".into());
    format!(
        "{cpu}, {cores} cores, {}-{}",
        std::env::consts::OS,
        std::env::consts::ARCH
    )
}

/// ImageMagick's `convert`, if the real one is installed.
fn imagemagick() -> Option<&'static str> {
    ["magick", "convert"].into_iter().find(|cmd| {
        Command::new(cmd)
            .arg("-version")
            .output()
            .is_ok_and(|out| String::from_utf8_lossy(&out.stdout).contains("ImageMagick"))
    })
}

fn run_imagemagick(
    cmd: &str,
    sources: &[(String, image::RgbImage)],
    pens: &[[u8; 3]; 4],
) -> Result<OutsideResult> {
    let dir = tempfile::tempdir().map_err(|e| Error::io(std::env::temp_dir(), e))?;
    let pal_path = dir.path().join("palette.png");
    let pal = image::RgbImage::from_fn(4, 1, |x, _| image::Rgb(pens[x as usize]));
    io::write(&pal_path, &io::encode_png(&pal))?;
    let mut textures = Vec::new();
    let start = Instant::now();
    for (i, (_, img)) in sources.iter().enumerate() {
        let src = dir.path().join(format!("s{i}.png"));
        let out = dir.path().join(format!("o{i}.png"));
        io::write(&src, &io::encode_png(img))?;
        let status = Command::new(cmd)
            .arg(&src)
            .args(["-dither", "FloydSteinberg", "-remap"])
            .arg(&pal_path)
            .arg(&out)
            .status()
            .map_err(|e| Error::io(Path::new(cmd), e))?;
        if !status.success() {
            return Err(Error::input(&src, format!("{cmd} failed: {status}")).into());
        }
        let got = read_picture(&out, Fit::Stretch, Alpha::Ignore)?;
        textures.push(report::snap(&got, pens));
    }
    let ms = start.elapsed().as_secs_f64() * 1000.0 / sources.len().max(1) as f64;
    Ok(OutsideResult {
        label: format!("imagemagick {cmd} -dither FloydSteinberg -remap (whole process)"),
        ms_per_picture: ms,
        textures,
    })
}

/// Runs `crazy-tools report`.
pub fn run(a: ReportArgs, ctx: &Ctx) -> Result<()> {
    let pens = a.colours.rgb();
    let list = TextureList::read(&a.textures)?;
    let names = [
        "report.md",
        "dither-error-vs-time.png",
        "dither-shimmer-vs-error.png",
        "dither-compare.png",
        "engine-cost.png",
        "dither-weight-front.png",
        "dither-far-front.png",
        "dither-eye-front.png",
    ];
    let outputs: Vec<PathBuf> = names.iter().map(|n| a.output.join(n)).collect();
    let is_text = a.map.extension().is_some_and(|e| e == "txt");
    let symbols = is_text.then_some(a.symbols.as_path());
    let scene_files = Scene::files(&a.map, a.key.as_deref(), symbols);
    let mut inputs = vec![a.textures.as_path()];
    inputs.extend(scene_files.iter().map(PathBuf::as_path));
    inputs.extend(list.files.values().map(PathBuf::as_path));
    let outs: Vec<&Path> = outputs.iter().map(PathBuf::as_path).collect();
    super::guard::check(&inputs, &outs)?;
    let mut sources = Vec::new();
    for (n, path) in &list.files {
        if crazy_tools::textures::is_picture(path) {
            let img = read_picture(path, Fit::Stretch, Alpha::Over(pens[0]))?;
            let name = path
                .file_stem()
                .map(|s| s.to_string_lossy().into_owned())
                .unwrap_or_else(|| n.to_string());
            sources.push((name, img));
        }
    }
    if sources.is_empty() {
        return Err(Error::input(&a.textures, "the list names no pictures to dither").into());
    }
    if a.quick {
        sources.truncate(4);
    }
    let scene = Scene::load(&a.map, a.key.as_deref(), symbols, None)?;
    scene.check_border()?;
    let mut outside = Vec::new();
    let mut notes = Vec::new();
    match (a.no_outside, imagemagick()) {
        (true, _) => notes.push("outside tools skipped (`--no-outside`).".to_string()),
        (false, Some(cmd)) => outside.push(run_imagemagick(cmd, &sources, &pens)?),
        (false, None) => notes.push(
            "ImageMagick is not installed: its row is skipped (`apt-get install imagemagick` adds it)."
                .to_string(),
        ),
    }
    let t = Instant::now();
    let input = Input {
        sources,
        pens,
        scene,
        quick: a.quick,
        view: a.view,
        display: a.display,
        outside,
        notes,
    };
    let bar = ctx.bar(report::steps(&input), "{bar:40} {pos}/{len} measuring {elapsed}");
    let r = report::run(&input, &|| {
        if let Some(b) = &bar {
            b.inc(1);
        }
    });
    if let Some(b) = bar {
        b.finish_and_clear();
    }
    ctx.note(format_args!("measured in {:.1} s", t.elapsed().as_secs_f64()));
    let mut command = format!("crazy-tools report{}", if a.quick { " --quick" } else { "" });
    if a.display != crazy_tools::display::Display::Rgb {
        command += &format!(" --display {}", a.display);
    }
    let head = r.headline();
    let contents = [
        r.markdown(&machine(), &command).into_bytes(),
        plot::error_vs_time(&head, &r.dither)?,
        plot::shimmer_vs_error(&head, &r.dither)?,
        plot::compare(&r.compare, &pens)?,
        plot::engine_cost(&r.engines.cost)?,
        fronts::weight_front(&head)?,
        fronts::far_front(&head)?,
        fronts::eye_front(&head)?,
    ];
    let files: Vec<(PathBuf, Vec<u8>)> = outputs.into_iter().zip(contents).collect();
    super::write_outputs(&files)?;
    ctx.note(format_args!("wrote {}", a.output.join("report.md").display()));
    Ok(())
}
