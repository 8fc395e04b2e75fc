//! `crazy-tools walk`.

use super::args::{ColourArgs, pose_of, position, theta};
use super::scene_args::{CameraArgs, SceneArgs, load_textures};
use super::{Ctx, Result, usage};
use clap::Args;
use crazy_tools::error::Error;
use crazy_tools::io;
use crazy_tools::minimap::{Minimap, averages, wall_textures};
use crazy_tools::raycast::Pose;
use crazy_tools::scene::Scene;
use crazy_tools::textures::Animation;
use crazy_tools::walk::encode;
use crazy_tools::walk::{self, Look, Walk};
use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

const WALK_HELP: &str = "\
Joystick script (--script, --script-file): F forward, B back, L turn left, R turn right,
FL/FR/BL/BR both, W wait; each followed by a count of frames (default 1).
One frame per input; frame k shows the pose after the first k inputs, as
Crazy's main loop draws before it reads the joystick. A step is 1/8 square
along the look direction, taken only into an empty square (the seed's
rule: no sliding, never into a wall); a turn is one of 64 steps.

Path (--path): one pose a line, X Y THETA (X, Y in squares, THETA 0..63).

Examples:
  crazy-tools walk --map out/arena1.map --textures maps/arena1.textures \\
      --script 'F20 L16 F40' -o walk.gif --minimap
  crazy-tools walk ... --path tour.path -o tour.png --frames-dir frames/
      (.png: an APNG)
  crazy-tools walk ... --script-file maps/arena1.walk \\
      --animate 127=16,17,18/8 -o w.gif";

/// Arguments of `crazy-tools walk`.
#[derive(Debug, Args)]
#[command(after_long_help = WALK_HELP)]
#[command(
    override_usage = "crazy-tools walk [OPTIONS] --map <file> -o <file> MOVES\n       \
                      MOVES: --script <moves>, --script-file <file> or --path <file>"
)]
#[command(group(clap::ArgGroup::new("moves").required(true).args(["script", "script_file", "path"])))]
pub struct WalkArgs {
    #[command(flatten)]
    pub scene: SceneArgs,
    /// Joystick script, one frame per input: 'F12 L4 F30 R16 B3'
    #[arg(long, value_name = "moves", alias = "keys")]
    pub script: Option<String>,
    /// Joystick script from a file (# comments)
    #[arg(long, value_name = "file", alias = "keys-file")]
    pub script_file: Option<PathBuf>,
    /// Poses from a file, one frame a line: X Y THETA
    #[arg(long, value_name = "file", conflicts_with_all = ["pos", "theta"])]
    pub path: Option<PathBuf>,
    /// Start of a --script walk, in squares X,Y [default: the seed's 2,3.94921875]
    #[arg(long, value_name = "X,Y", allow_hyphen_values = true, value_parser = position)]
    pub pos: Option<(f64, f64)>,
    /// Start direction of a --script walk, 0..63 [default: the seed's 16, north]
    #[arg(long, value_name = "t", allow_negative_numbers = true, value_parser = theta)]
    pub theta: Option<u8>,
    /// Animate(): map VALUE cycles through textures, one step every N frames (repeatable; over the list's)
    #[arg(long, value_name = "V=T1,T2,../N", value_parser = Animation::parse)]
    pub animate: Vec<Animation>,
    #[command(flatten)]
    pub colours: ColourArgs,
    #[command(flatten)]
    pub jobs: super::args::Jobs,
    #[command(flatten)]
    pub camera: CameraArgs,
    /// Write the walk: .gif an animated GIF, .png or .apng an APNG (- for a GIF on standard output)
    #[arg(short, long, value_name = "file")]
    pub output: Option<PathBuf>,
    /// Write an APNG too (.png or .apng), beside -o
    #[arg(long, value_name = "file")]
    pub apng: Option<PathBuf>,
    /// Write each frame as DIR/frame-NNNNN.png too
    #[arg(long, value_name = "dir")]
    pub frames_dir: Option<PathBuf>,
    /// Write the walk's poses as a --path file
    #[arg(long, value_name = "file")]
    pub poses: Option<PathBuf>,
    /// Draw the map from above beside each frame: pose, field of view, path so far
    #[arg(long)]
    pub minimap: bool,
    /// Scale the frames by n in both directions
    #[arg(long, value_name = "n", default_value_t = 1, value_parser = clap::value_parser!(u32).range(1..=8))]
    pub scale: u32,
    /// Frames a second, 1..=100 (25: about Crazy's rate on a SuperCPU); a GIF holds 1, 2, 4, 5, 10, 20, 25, 50 or 100 exactly
    #[arg(long, value_name = "n", default_value_t = walk::DEFAULT_FPS, value_parser = clap::value_parser!(u32).range(1..=100))]
    pub fps: u32,
}

/// What an animation output is, from its name.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Movie {
    Gif,
    Apng,
}

/// The format `path` names: `.gif` a GIF, `.png` or `.apng` an APNG, `-`
/// (standard output) a GIF; anything else is a usage error naming `option`.
fn movie(option: &str, path: &Path) -> Result<Movie> {
    if path.as_os_str() == super::STDOUT {
        return Ok(Movie::Gif);
    }
    let ext = path
        .extension()
        .and_then(|e| e.to_str())
        .map(str::to_ascii_lowercase);
    match ext.as_deref() {
        Some("gif") => Ok(Movie::Gif),
        Some("png" | "apng") => Ok(Movie::Apng),
        _ => Err(usage(format!(
            "{option} {}: the format comes from the name: .gif for a GIF, .png or .apng for an APNG",
            path.display()
        ))),
    }
}

/// The rates a GIF holds exactly: its frame delay counts hundredths of a
/// second, so the rate must divide 100.
fn gif_rate_ok(fps: u32) -> bool {
    fps > 0 && 100 % fps == 0
}

/// The name of frame `k`'s PNG in --frames-dir.
pub fn frame_name(k: usize) -> String {
    format!("frame-{k:05}.png")
}

/// The poses of the walk, checked against the scene.
fn poses(a: &WalkArgs, scene: &Scene) -> Result<Vec<Pose>> {
    if let Some(p) = &a.path {
        let poses = walk::parse_path(p, &io::read_text(p)?)?;
        for pp in &poses {
            if let Err(e) = scene.check_pose(pp.pose) {
                let why = e.input_problem().map(ToString::to_string).unwrap_or_default();
                return Err(Error::input_at(
                    p,
                    format!("{}:1", pp.line),
                    format!("{why} (in {})", scene.map_path.display()),
                )
                .into());
            }
        }
        return Ok(poses.into_iter().map(|pp| pp.pose).collect());
    }
    let inputs = match (&a.script, &a.script_file) {
        (Some(k), _) => walk::parse_keys(Path::new("--script"), k).map_err(|e| {
            // A file named where the script goes.
            if Path::new(k).is_file() {
                usage(format!(
                    "--script {k}: --script takes the moves themselves; for a file use --script-file {k}"
                ))
            } else {
                usage(e.to_string())
            }
        })?,
        (None, Some(f)) => walk::parse_keys(f, &io::read_text(f)?)?,
        (None, None) => unreachable!("clap requires one of --script, --script-file, --path"),
    };
    let start = pose_of(a.pos, a.theta);
    scene.check_pose(start)?;
    Ok(walk::poses_of_inputs(&scene.map, start, &inputs))
}

/// The animations: the texture list's lines, each --animate over them (by
/// value); every texture they name must have a file.
fn animations(a: &WalkArgs, scene: &Scene) -> Result<Vec<Animation>> {
    let (list, files) = (&scene.textures, &scene.textures.files);
    // Each animation with the list line it is from (None: --animate).
    let mut by_value: BTreeMap<u8, (Animation, Option<usize>)> = BTreeMap::new();
    for (an, line) in &list.animations {
        by_value.insert(an.value, (an.clone(), Some(*line)));
    }
    for an in &a.animate {
        by_value.insert(an.value, (an.clone(), None));
    }
    for (an, line) in by_value.values() {
        if let Some(t) = an.textures.iter().find(|t| !files.contains_key(t)) {
            let msg = format!("animation {an} names texture {t}, which no file provides");
            return Err(match (line, &scene.list_path) {
                (Some(l), Some(list_path)) => Error::input_at(list_path, l, msg).into(),
                _ => usage(format!(
                    "--animate {an}: {msg} (--textures LIST or --texture {t}=PATH)"
                )),
            });
        }
    }
    Ok(by_value.into_values().map(|(an, _)| an).collect())
}

/// The animations and frame files the walk's options ask for (none for
/// `--poses` alone: then no texture is loaded and no frame drawn).
fn frames(a: &WalkArgs, ctx: &Ctx, scene: &Scene, w: &Walk) -> Result<Vec<(PathBuf, Vec<u8>)>> {
    let passes = [a.output.is_some(), a.apng.is_some(), a.frames_dir.is_some()]
        .into_iter()
        .filter(|&p| p)
        .count();
    let mut out: Vec<(PathBuf, Vec<u8>)> = Vec::new();
    if passes == 0 {
        return Ok(out);
    }
    let count = w.poses.len();
    let rgb = a.colours.rgb();
    let mut needed = w.needed();
    // The minimap colours every wall by its textures' average.
    let mut map_textures = BTreeSet::new();
    if a.minimap {
        map_textures = wall_textures(&scene.map, &scene.key);
        map_textures.retain(|t| scene.textures.files.contains_key(t));
        needed.extend(&map_textures);
    }
    let textures = load_textures(scene, &needed, rgb)?;
    ctx.note(format_args!("{} textures loaded", needed.len()));
    let scale = a.scale as usize;
    let picture = a.minimap.then(|| {
        let square = (200 * scale / scene.map.size.h).max(1);
        Minimap::new(
            &scene.map,
            &scene.key,
            &averages(&textures, &map_textures, &rgb),
            &rgb,
            square,
        )
    });
    let look = Look {
        pens: rgb,
        scale,
        minimap: picture.as_ref(),
    };
    let palette = look.palette();
    let frame = |k: usize| look.frame(w, &textures, k);

    let bar = ctx.bar((count * passes) as u64, "{bar:40} {pos}/{len} frames {elapsed}");
    let done = || {
        if let Some(b) = &bar {
            b.inc(1);
        }
    };
    fn fail(what: &Path) -> impl Fn(String) -> super::Failure + '_ {
        move |e| Error::input(what, e).into()
    }
    for (option, p) in [("-o", &a.output), ("--apng", &a.apng)] {
        let Some(p) = p else { continue };
        let bytes = match movie(option, p)? {
            Movie::Gif => encode::gif(count, frame, &palette, a.fps, &done),
            Movie::Apng => encode::apng(count, frame, &palette, a.fps, &done),
        };
        out.push((p.clone(), bytes.map_err(fail(p))?));
    }
    if let Some(d) = &a.frames_dir {
        use rayon::prelude::*;
        let pngs: Vec<(PathBuf, Vec<u8>)> = (0..count)
            .into_par_iter()
            .map(|k| {
                let png = io::encode_png(&frame(k).to_rgb(&palette));
                done();
                (d.join(frame_name(k)), png)
            })
            .collect();
        out.extend(pngs);
    }
    if let Some(b) = &bar {
        b.finish_and_clear();
    }
    Ok(out)
}

/// Runs `crazy-tools walk`.
pub fn run(a: WalkArgs, ctx: &Ctx) -> Result<()> {
    if a.output.is_none() && a.apng.is_none() && a.frames_dir.is_none() && a.poses.is_none() {
        return Err(usage(
            "walk needs an output: -o GIF or APNG, --frames-dir or --poses",
        ));
    }
    let mut gif = false;
    if let Some(p) = &a.output {
        gif |= movie("-o", p)? == Movie::Gif;
    }
    if let Some(p) = &a.apng
        && movie("--apng", p)? != Movie::Apng
    {
        return Err(usage(format!(
            "--apng {}: an APNG is named .png or .apng (-o {0} writes a GIF)",
            p.display()
        )));
    }
    if gif && !gif_rate_ok(a.fps) {
        return Err(usage(format!(
            "--fps {}: a GIF counts frame times in hundredths of a second and cannot hold it; \
             use 1, 2, 4, 5, 10, 20, 25, 50 or 100, or an APNG (-o NAME.png), which holds any rate",
            a.fps
        )));
    }
    let scene = a.scene.open()?;
    let mut inputs = scene.inputs();
    inputs.extend(a.path.clone());
    inputs.extend(a.script_file.clone());
    let poses = poses(&a, &scene)?;
    let mut outputs: Vec<PathBuf> = [&a.output, &a.apng, &a.poses]
        .into_iter()
        .flatten()
        .cloned()
        .collect();
    if let Some(d) = &a.frames_dir {
        outputs.extend((0..poses.len()).map(|k| d.join(frame_name(k))));
    }
    {
        let i: Vec<&Path> = inputs.iter().map(PathBuf::as_path).collect();
        let o: Vec<&Path> = outputs.iter().map(PathBuf::as_path).collect();
        super::guard::check(&i, &o)?;
    }
    let anims = animations(&a, &scene)?;
    let w = Walk {
        map: &scene.map,
        key: &scene.key,
        poses: &poses,
        animations: &anims,
        cam: a.camera.camera(None),
        engine: a.camera.engine,
    };
    let mut out = frames(&a, ctx, &scene, &w)?;
    if let Some(p) = &a.poses {
        out.push((p.clone(), walk::path_text(&poses).into_bytes()));
    }
    super::write_outputs(&out)?;
    // Said of the frames drawn (a walk to --poses alone draws none).
    let drawn = a.output.is_some() || a.apng.is_some() || a.frames_dir.is_some();
    if drawn
        && a.camera.max_steps.is_none()
        && let Some((frames, short, reach)) = w.out_of_steps()
        && let Some(line) = a
            .camera
            .out_of_steps_warning(short, Some((frames, poses.len())), reach)
    {
        eprintln!("crazy-tools: {line}");
    }
    let last = poses[poses.len() - 1];
    ctx.note(format_args!(
        "{} frames at {} fps; last pose ({}, {}) theta {}",
        poses.len(),
        a.fps,
        last.x,
        last.y,
        last.theta
    ));
    Ok(())
}
