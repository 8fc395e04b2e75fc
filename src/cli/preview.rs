//! `crazy-tools preview`.

use super::args::{ColourArgs, choice, fov, position, raw_cam, raw_dir, raw_position, texture, theta};
use super::{Ctx, Result, hint, usage};
use clap::Args;
use crazy_tools::c64::BUFFER_1;
use crazy_tools::c64::koala::koala;
use crazy_tools::c64::prg::Prg;
use crazy_tools::dither::{Mode, Settings};
use crazy_tools::error::Problem;
use crazy_tools::fixed::Fx;
use crazy_tools::io;
use crazy_tools::map::MapSize;
use crazy_tools::preview::{self, csv};
use crazy_tools::raycast::{Camera, Engine, Fan, Pose};
use crazy_tools::scene::{self, Scene};
use std::collections::BTreeMap;
use std::path::PathBuf;

const PREVIEW_HELP: &str = "\
Examples:
  crazy-tools preview --map out/arena1.map --textures maps/arena1.textures -o out/frame.png
  crazy-tools preview --map maps/arena1.txt --symbols maps/arena1.sym \\
      --textures maps/arena1.textures --pos 20.5,16.5 --theta 0 -o hall.png --koala hall.koa
  crazy-tools preview ... --engine exact --dump-rays rays.csv";

pub const PREVIEW_ABOUT: &str = "\
A frame as the seed's engine computes it: raycaster + emulated blaster

As the seed's engine computes it, with these choices where the seed is
silent (README, \"How the engine computes\"), each beside what it changes:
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
#[command(after_help = PREVIEW_HELP)]
pub struct PreviewArgs {
    /// The map: a .map file, or a text map with --symbols
    #[arg(long, value_name = "file")]
    pub map: PathBuf,
    /// The key file [default: the map's name with .key]
    #[arg(long, value_name = "file")]
    pub key: Option<PathBuf>,
    /// Symbol table: compile a text --map in memory
    #[arg(long, value_name = "file", conflicts_with = "key")]
    pub symbols: Option<PathBuf>,
    /// Map size in squares
    #[arg(long, value_name = "WxH", default_value = "64x64")]
    pub size: MapSize,
    /// Texture list (NUMBER PATH lines; .bitmap or .png files)
    #[arg(long, value_name = "list")]
    pub textures: Option<PathBuf>,
    /// One texture: N=PATH (repeatable; overrides the list)
    #[arg(long = "texture", value_name = "N=PATH", value_parser = texture)]
    pub texture: Vec<(u8, PathBuf)>,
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
    /// The seed's fixed point, fixed16 (16-bit reciprocals), fixed16-dda, exact
    #[arg(long, value_parser = choice::<Engine>(), value_name = "name", default_value_t)]
    pub engine: Engine,
    /// Iteration cap of the ray stepper (the seed's 16)
    #[arg(long, value_name = "n", default_value_t = 16, value_parser = clap::value_parser!(u32).range(1..=255))]
    pub max_steps: u32,
    /// Magnification g of h = g*dx/(N+lx) (the seed's 4 suits 64 degrees)
    #[arg(long, value_name = "g", default_value_t = 4, value_parser = clap::value_parser!(u32).range(1..=15))]
    pub g: u32,
    /// Field of view in degrees [default: the seed's dir/128 step, 64.01]
    #[arg(long, value_name = "deg", value_parser = fov, allow_negative_numbers = true)]
    pub fov: Option<f64>,
    /// Folder of the pipeline's .bitmaps: a listed PNG is read from DIR/<stem>.bitmap when there
    #[arg(long, value_name = "dir")]
    pub built: Option<PathBuf>,
    /// Write the 320x200 screen as a PNG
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
}

impl PreviewArgs {
    fn pose(&self) -> Pose {
        let (x, y) = if let Some((x, y)) = self.pos {
            (Fx::from_f64(x), Fx::from_f64(y))
        } else if let Some((x, y)) = self.raw_pos {
            (Fx(x.into()), Fx(y.into()))
        } else {
            (Pose::SEED_START.x, Pose::SEED_START.y)
        };
        Pose {
            x,
            y,
            theta: self.theta,
        }
    }

    /// Texture number -> file: the list, then each --texture over it; and
    /// the list's dither options for the numbers it still provides.
    fn texture_files(&self) -> Result<(BTreeMap<u8, PathBuf>, BTreeMap<u8, Mode>)> {
        let list = match &self.textures {
            Some(l) => io::read_texture_list(l)?,
            None => Default::default(),
        };
        let mut files = list.files;
        let mut modes: BTreeMap<u8, Mode> = BTreeMap::new();
        for (n, (o, _)) in &list.options {
            // The list's parser checked that they fit together.
            if let Ok(m) = o.mode() {
                modes.insert(*n, m);
            }
        }
        for (n, p) in &self.texture {
            files.insert(*n, p.clone());
            modes.remove(n);
        }
        Ok((files, modes))
    }
}

/// Runs `crazy-tools preview`.
pub fn run(a: PreviewArgs, ctx: &Ctx) -> Result<()> {
    if a.output.is_none() && a.koala.is_none() && a.prg.is_none() && a.dump_rays.is_none() {
        return Err(usage(
            "preview needs an output: -o PNG, --koala, --prg or --dump-rays",
        ));
    }
    let (files, modes) = a.texture_files()?;
    let scene_files = Scene::files(&a.map, a.key.as_deref(), a.symbols.as_deref());
    let mut inputs: Vec<&std::path::Path> = scene_files.iter().map(PathBuf::as_path).collect();
    inputs.extend(a.textures.as_deref());
    inputs.extend(files.values().map(PathBuf::as_path));
    let built: Vec<PathBuf> = files
        .values()
        .filter_map(|f| scene::built_bitmap(a.built.as_deref(), f))
        .collect();
    inputs.extend(built.iter().map(PathBuf::as_path));
    let outputs: Vec<&std::path::Path> = [&a.output, &a.koala, &a.prg, &a.dump_rays]
        .into_iter()
        .flatten()
        .map(PathBuf::as_path)
        .collect();
    super::guard::check(&inputs, &outputs)?;
    let colours = a.colours.colours();
    let rgb = a.colours.rgb();
    let pose = a.pose();
    let scene = Scene::load(&a.map, a.key.as_deref(), a.symbols.as_deref(), a.size)?;
    scene.check_border()?;
    scene.check_pose(pose)?;
    let cam = Camera {
        g: a.g,
        fov: a.fov,
        max_steps: a.max_steps,
        fan: a.raw_dir.zip(a.raw_cam).map(|(dir, step)| Fan { dir, step }),
    };
    let rays = preview::cast(&scene, pose, &cam, a.engine);

    // Load only what the visible walls need.
    let needed = preview::needed(&rays);
    let settings = Settings {
        pens: rgb,
        ..Settings::default()
    };
    let textures = hint(
        scene::load_textures(
            &needed,
            &files,
            &modes,
            a.built.as_deref(),
            &scene.key_path,
            &settings,
        ),
        |p| {
            matches!(p, Problem::MissingTextures(_))
                .then_some("--textures LIST or --texture N=PATH provides them")
        },
    )?;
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
    io::write_all(&out)?;
    let hits = rays.iter().filter(|r| r.wall.is_some()).count();
    ctx.note(format_args!(
        "pose ({}, {}) theta {} {}: {hits} of 160 columns hit, {} textures loaded",
        pose.x,
        pose.y,
        pose.theta,
        a.engine,
        needed.len()
    ));
    Ok(())
}
