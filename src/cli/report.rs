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
#[command(after_long_help = REPORT_HELP)]
pub struct ReportArgs {
    /// Texture list whose pictures are dithered [default: the demo's maps/arena1.textures, where it is]
    #[arg(value_name = "list")]
    pub list: Option<PathBuf>,
    /// Output folder: report.md and the plots
    #[arg(short, long, value_name = "dir", default_value = "out/report")]
    pub output: PathBuf,
    /// A smaller run: 4 textures, fewer configurations and poses (about 10 s of processor time: 5 s on two free cores), as CI uses
    #[arg(long)]
    pub quick: bool,
    /// How far the viewer sits, for dbs: tv (a TV at 2 m), far (the TV at 4 m), near (a monitor at 60 cm) or pixels per degree (28, 56, 13); FLIP judges at 28 and 56 whatever it is
    #[arg(long, value_name = "view", default_value = "tv")]
    pub view: crazy_tools::view::View,
    /// The screen the judges see source and texture on: rgb (as they are) or pal (through a PAL decoder's chroma filters; docs/dither.md)
    #[arg(long, value_name = "display", default_value = "rgb")]
    pub display: crazy_tools::display::Display,
    /// The list, as an option (older command lines)
    #[arg(long, value_name = "list", hide = true, conflicts_with = "list")]
    pub textures: Option<PathBuf>,
    /// The map the engine part walks: a .map file, or a text map with --symbols [default: the demo's maps/arena1.txt, where it is]
    #[arg(long, value_name = "file")]
    pub map: Option<PathBuf>,
    /// Symbol table: compile the text --map as mapmake does
    #[arg(short, long, value_name = "file", conflicts_with = "key")]
    pub symbols: Option<PathBuf>,
    /// The key file [default: the map's name with .key]
    #[arg(short, long, value_name = "file")]
    pub key: Option<PathBuf>,
    #[command(flatten)]
    pub colours: ColourArgs,
    #[command(flatten)]
    pub jobs: super::args::Jobs,
    /// Do not run outside tools (ImageMagick) even when installed
    #[arg(long)]
    pub no_outside: bool,
}

const REPORT_HELP: &str = "\
Examples:
  crazy-tools report --quick -o out/quick/   (the demo, in the repository)
  crazy-tools report my.textures --map my.txt -s my.sym -o my-report/
  crazy-tools report my.textures --map out/my.map -o my-report/
      (the key: out/my.key)
  make report       (the demo's whole report, about 2 min)";

/// The demo's list, map and symbol table, which `report` takes when run in
/// the repository without a list or a map.
const DEMO: [&str; 3] = ["maps/arena1.textures", "maps/arena1.txt", "maps/arena1.sym"];

/// The list, the map and the table or key `a` names, the demo's where it
/// names none and the demo is here.
fn sources(a: &ReportArgs) -> Result<(PathBuf, PathBuf, Option<PathBuf>, Option<PathBuf>)> {
    let list = match a.list.clone().or_else(|| a.textures.clone()) {
        Some(l) => l,
        None if Path::new(DEMO[0]).exists() => PathBuf::from(DEMO[0]),
        None => {
            return Err(super::usage(format!(
                "report needs a texture list: crazy-tools report LIST --map MAP [-s SYMBOLS] (the demo's {} is not in this folder)",
                DEMO[0]
            )));
        }
    };
    let (map, symbols) = match &a.map {
        Some(m) => (m.clone(), a.symbols.clone()),
        None if Path::new(DEMO[1]).exists() => (PathBuf::from(DEMO[1]), Some(PathBuf::from(DEMO[2]))),
        None => {
            return Err(super::usage(format!(
                "report {} needs --map FILE too (a .map, or a text map with -s SYMBOLS): the engine part walks it",
                list.display()
            )));
        }
    };
    Ok((list, map, symbols, a.key.clone()))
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
    let (list_path, map, symbols, key) = sources(&a)?;
    let list = TextureList::read(&list_path)?;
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
    let symbols = symbols.as_deref();
    let scene_files = Scene::files(&map, key.as_deref(), symbols);
    let mut inputs = vec![list_path.as_path()];
    inputs.extend(scene_files.iter().map(PathBuf::as_path));
    inputs.extend(list.files.values().map(PathBuf::as_path));
    let outs: Vec<&Path> = outputs.iter().map(PathBuf::as_path).collect();
    super::guard::check(&inputs, &outs)?;
    let mut sources = Vec::new();
    for (n, path) in &list.files {
        if crazy_tools::textures::is_picture(path) {
            let img = read_picture(path, Fit::Stretch, Alpha::Over(pens[0])).map_err(|e| list.explain(e))?;
            let name = path
                .file_stem()
                .map(|s| s.to_string_lossy().into_owned())
                .unwrap_or_else(|| n.to_string());
            sources.push((name, img));
        }
    }
    if sources.is_empty() {
        return Err(Error::input(&list_path, "the list names no pictures to dither").into());
    }
    if a.quick {
        sources.truncate(4);
    }
    let scene = Scene::load(&map, key.as_deref(), symbols, None)?;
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
    if list_path != Path::new(DEMO[0]) {
        command += &format!(" {} --map {}", list_path.display(), map.display());
        if let Some(s) = symbols {
            command += &format!(" -s {}", s.display());
        }
    }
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
