//! `crazy-tools preview`.

use super::args::{ColourArgs, pose_of, position, raw_cam, raw_dir, raw_position, theta};
use super::scene_args::{CameraArgs, SceneArgs, load_textures};
use super::{Ctx, Result, names, usage};
use clap::Args;
use crazy_tools::c64::BUFFER_1;
use crazy_tools::c64::koala::koala;
use crazy_tools::c64::prg::Prg;
use crazy_tools::fixed::Fx;
use crazy_tools::io;
use crazy_tools::preview::{self, csv};
use crazy_tools::raycast::{Fan, Pose};
use std::path::PathBuf;

const PREVIEW_HELP: &str = "\
Examples:
  crazy-tools preview --map out/arena1.map --textures maps/arena1.textures \\
      -o out/frame.png                      (the key: out/arena1.key)
  crazy-tools preview --map maps/arena1.txt --symbols maps/arena1.sym \\
      --textures maps/arena1.textures --pos 20.5,16.5 --theta 0 \\
      -o hall.png --koala hall.koa
  crazy-tools preview ... --engine exact --dump-rays rays.csv";

pub const PREVIEW_ABOUT: &str = "\
A frame as the seed's engine computes it: raycaster + emulated blaster

As the seed's engine computes it, with these choices where the seed is
silent (docs/engine.md, \"How the engine computes\"), each beside what it changes:
  g = 4                      every wall height, in proportion
  |dir| = 64, cam = dir/128  the field of view (64 degrees), the edge columns
  1/d: 16 fractional bits from an 8-bit table, $ffff for |d| <= 1.0
                             which square a near-axis ray hits
  g/z table, 16 fractional bits, whole rows
                             wall heights, by up to a row
  height table round(80 + (r-80)*159/(h-1)), half up, the seed's quirks
                             which texture rows a wall shows
Exact: the blaster's bytes for given hits, and the file formats.";

/// Arguments of `crazy-tools preview`.
#[derive(Debug, Args)]
#[command(after_long_help = PREVIEW_HELP)]
pub struct PreviewArgs {
    #[command(flatten)]
    pub scene: SceneArgs,
    /// Position in map squares, X,Y [default: the seed's 2,3.94921875]
    #[arg(
        long,
        value_name = "X,Y",
        conflicts_with = "raw_pos",
        allow_hyphen_values = true,
        value_parser = position
    )]
    pub pos: Option<(f64, f64)>,
    /// Position in the seed's 8.8 form, X,Y (512,1011 = 2,3.949)
    #[arg(long, value_name = "X,Y", allow_hyphen_values = true, value_parser = raw_position)]
    pub raw_pos: Option<(u16, u16)>,
    /// Look direction, 0..63 (64 steps a turn; 0 east, 16 north)
    #[arg(long, value_name = "t", default_value_t = 16, allow_negative_numbers = true, value_parser = theta)]
    pub theta: u8,
    /// Centre ray as the engine holds it, raw 8.8 (256 = 1.0), instead of --theta
    #[arg(long, value_name = "DX,DY", allow_hyphen_values = true, value_parser = raw_dir, requires = "raw_cam", conflicts_with = "theta")]
    pub raw_dir: Option<(i32, i32)>,
    /// Per-column camera step with --raw-dir, raw 8.8: column c casts dir+(c-80)*cam
    #[arg(long, value_name = "CX,CY", allow_hyphen_values = true, value_parser = raw_cam, requires = "raw_dir")]
    pub raw_cam: Option<(i32, i32)>,
    #[command(flatten)]
    pub colours: ColourArgs,
    #[command(flatten)]
    pub jobs: super::args::Jobs,
    #[command(flatten)]
    pub camera: CameraArgs,
    /// Write the 320x200 screen as a PNG (- for standard output, when it is the one output)
    #[arg(short, long, value_name = "file")]
    pub output: Option<PathBuf>,
    /// Scale the PNG by n in both directions
    #[arg(long, value_name = "n", default_value_t = 1, value_parser = clap::value_parser!(u32).range(1..=8))]
    pub scale: u32,
    /// Write a Koala Painter file (load $6000, 10003 bytes)
    #[arg(long, value_name = "file")]
    pub koala: Option<PathBuf>,
    /// Write the raw bitmap buffer with load address $6000 (8002 bytes)
    #[arg(long, value_name = "file")]
    pub prg: Option<PathBuf>,
    /// Write one CSV row per screen column with the ray and its hit
    #[arg(long, value_name = "file")]
    pub dump_rays: Option<PathBuf>,
    /// Write a program that shows the frame on a C64: LOAD"NAME",8 and RUN, a key returns to BASIC
    #[arg(long, value_name = "file.prg")]
    pub viewer: Option<PathBuf>,
}

impl PreviewArgs {
    fn pose(&self) -> Pose {
        match self.raw_pos {
            Some((x, y)) => Pose {
                x: Fx(x.into()),
                y: Fx(y.into()),
                theta: self.theta,
            },
            None => pose_of(self.pos, Some(self.theta)),
        }
    }
}

/// What preview writes, in the order of its options: `-o`, `--koala`,
/// `--prg`, `--viewer`, `--dump-rays`.
const FRAME_OUTPUTS: [names::Out; 5] = [
    names::Out {
        option: "-o",
        exts: &["png"],
        writes: "a PNG picture",
    },
    names::Out {
        option: "--koala",
        exts: &["koa", "kla"],
        writes: "a Koala Painter picture",
    },
    names::Out {
        option: "--prg",
        exts: &["prg"],
        writes: "the bitmap with its load address",
    },
    names::Out {
        option: "--viewer",
        exts: &["prg"],
        writes: "a C64 program that shows the frame",
    },
    names::Out {
        option: "--dump-rays",
        exts: &["csv"],
        writes: "a CSV table of the rays",
    },
];

/// Runs `crazy-tools preview`.
pub fn run(a: PreviewArgs, ctx: &Ctx) -> Result<()> {
    if a.output.is_none()
        && a.koala.is_none()
        && a.prg.is_none()
        && a.dump_rays.is_none()
        && a.viewer.is_none()
    {
        return Err(usage(
            "preview needs an output: -o PNG, --koala, --prg, --viewer or --dump-rays",
        ));
    }
    let scene = a.scene.open()?;
    let inputs = scene.inputs();
    let inputs: Vec<&std::path::Path> = inputs.iter().map(PathBuf::as_path).collect();
    let outputs: Vec<&std::path::Path> = [&a.output, &a.koala, &a.prg, &a.dump_rays, &a.viewer]
        .into_iter()
        .flatten()
        .map(PathBuf::as_path)
        .collect();
    for (p, opt) in [
        (&a.output, "-o"),
        (&a.koala, "--koala"),
        (&a.prg, "--prg"),
        (&a.viewer, "--viewer"),
        (&a.dump_rays, "--dump-rays"),
    ] {
        if let Some(p) = p
            && (p.is_dir() || io::names_folder(p))
        {
            return Err(usage(format!(
                "{opt} {} is a folder: preview writes one frame, so name the file ({opt} FOLDER/NAME)",
                p.display()
            )));
        }
    }
    super::guard::check(&inputs, &outputs)?;
    for (out, path) in FRAME_OUTPUTS
        .iter()
        .zip([&a.output, &a.koala, &a.prg, &a.viewer, &a.dump_rays])
    {
        names::optional(out, path.as_deref(), &FRAME_OUTPUTS)?;
    }
    let colours = a.colours.colours();
    let rgb = a.colours.rgb();
    let pose = a.pose();
    scene.check_pose(pose)?;
    let cam = a
        .camera
        .camera(a.raw_dir.zip(a.raw_cam).map(|(dir, step)| Fan { dir, step }));
    let rays = preview::cast(&scene, pose, &cam, a.camera.engine);

    // Load only what the visible walls need.
    let needed = preview::needed(&rays);
    let textures = load_textures(&scene, &needed, rgb)?;
    let bitmap = preview::render(&rays, &textures);

    let mut out = Vec::new();
    if let Some(p) = &a.output {
        out.push((p.clone(), io::encode_png(&bitmap.to_rgb(&rgb, a.scale))));
    }
    if let Some(p) = &a.koala {
        out.push((p.clone(), koala(&bitmap, colours).to_bytes()));
    }
    if let Some(p) = &a.prg {
        out.push((p.clone(), Prg::new(BUFFER_1, bitmap.bytes.clone()).to_bytes()));
    }
    if let Some(p) = &a.dump_rays {
        out.push((p.clone(), csv::to_csv(&rays, pose, &cam).into_bytes()));
    }
    if let Some(p) = &a.viewer {
        out.push((
            p.clone(),
            crazy_tools::c64::viewer::program(&bitmap, colours).to_bytes(),
        ));
    }
    super::write_outputs(&out)?;
    if let Some((short, reach)) = preview::out_of_steps(&scene.map, pose, &cam, a.camera.engine, &rays)
        && let Some(w) = a.camera.out_of_steps_warning(short, None, reach)
    {
        eprintln!("crazy-tools: {w}");
    }
    let hits = rays.iter().filter(|r| r.wall().is_some()).count();
    ctx.note(format_args!(
        "pose ({}, {}) theta {} {}: {hits} of 160 columns hit, {} textures loaded",
        pose.x,
        pose.y,
        pose.theta,
        a.camera.engine,
        needed.len()
    ));
    Ok(())
}
