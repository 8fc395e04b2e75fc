//! `crazy-tools preview`.

use super::Ctx;
use super::dither::ColourArgs;
use clap::Args;
use crazy_tools::c64::BUFFER_1;
use crazy_tools::c64::koala::koala;
use crazy_tools::c64::prg::Prg;
use crazy_tools::dither::Settings;
use crazy_tools::fixed::Fx;
use crazy_tools::map::MapSize;
use crazy_tools::preview::{self, Scene, Textures};
use crazy_tools::raycast::{Camera, Engine, Pose};
use crazy_tools::textures::TextureList;
use crazy_tools::{Error, Result, fsx};
use rayon::prelude::*;
use std::collections::BTreeMap;
use std::path::PathBuf;

const PREVIEW_HELP: &str = "\
Examples:
  crazy-tools preview --map out/arena1.map --textures maps/arena1.textures -o out/frame.png
  crazy-tools preview --map maps/arena1.txt --symbols maps/arena1.sym \\
      --textures maps/arena1.textures --pos 20.5,16.5 --theta 0 -o hall.png --koala hall.koa
  crazy-tools preview ... --engine exact --dump-rays rays.csv";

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
    #[arg(long = "texture", value_name = "N=PATH")]
    pub texture: Vec<String>,
    /// Position in map squares, X,Y [default: the seed's 2,3.94921875]
    #[arg(
        long,
        value_name = "X,Y",
        conflicts_with = "raw_pos",
        allow_hyphen_values = true
    )]
    pub pos: Option<String>,
    /// Position in the seed's 8.8 form, X,Y (512,1011 = 2,3.949)
    #[arg(long, value_name = "X,Y", allow_hyphen_values = true)]
    pub raw_pos: Option<String>,
    /// Look direction, 0..63 (64 steps a turn; 0 east, 16 north)
    #[arg(long, value_name = "t", default_value_t = 16, allow_negative_numbers = true)]
    pub theta: i64,
    #[command(flatten)]
    pub colours: ColourArgs,
    /// The seed's fixed point, fixed16 (16-bit reciprocals), fixed16-dda, exact
    #[arg(long, value_enum, value_name = "name", default_value_t)]
    pub engine: Engine,
    /// Iteration cap of the ray stepper (the seed's 16)
    #[arg(long, value_name = "n", default_value_t = 16, value_parser = clap::value_parser!(u32).range(1..=255))]
    pub max_steps: u32,
    /// Magnification g of h = g*dx/(N+lx) (the seed's 4 suits 64 degrees)
    #[arg(long, value_name = "g", default_value_t = 4, value_parser = clap::value_parser!(u32).range(1..=15))]
    pub g: u32,
    /// Field of view in degrees [default: the seed's dir/128 step, 64.01]
    #[arg(long, value_name = "deg")]
    pub fov: Option<f64>,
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

fn parse_pair(s: &str, what: &str) -> Result<(f64, f64)> {
    let (a, b) = s
        .split_once(',')
        .ok_or_else(|| Error::usage(format!("{what} '{s}' is not X,Y")))?;
    let num = |t: &str| -> Result<f64> {
        t.trim()
            .parse::<f64>()
            .ok()
            .filter(|v| v.is_finite())
            .ok_or_else(|| Error::usage(format!("{what} '{s}': '{}' is not a number", t.trim())))
    };
    Ok((num(a)?, num(b)?))
}

impl PreviewArgs {
    fn pose(&self) -> Result<Pose> {
        if !(0..64).contains(&self.theta) {
            return Err(Error::Input {
                path: self.map.clone(),
                at: None,
                msg: format!("--theta {} is out of range 0..63", self.theta),
            });
        }
        let theta = self.theta as u8;
        let (x, y) = if let Some(p) = &self.pos {
            let (x, y) = parse_pair(p, "--pos")?;
            (Fx::from_f64(x), Fx::from_f64(y))
        } else if let Some(p) = &self.raw_pos {
            let (x, y) = parse_pair(p, "--raw-pos")?;
            if x.fract() != 0.0
                || y.fract() != 0.0
                || !(0.0..=65535.0).contains(&x)
                || !(0.0..=65535.0).contains(&y)
            {
                return Err(Error::usage(format!(
                    "--raw-pos '{p}' needs two integers 0..65535"
                )));
            }
            (Fx(x as i32), Fx(y as i32))
        } else {
            (Pose::SEED_START.x, Pose::SEED_START.y)
        };
        Ok(Pose { x, y, theta })
    }

    /// Texture number -> file: the list, then each --texture over it.
    fn texture_files(&self) -> Result<BTreeMap<u8, PathBuf>> {
        let mut files = match &self.textures {
            Some(l) => TextureList::read(l)?.files,
            None => BTreeMap::new(),
        };
        for t in &self.texture {
            let (n, p) = t
                .split_once('=')
                .ok_or_else(|| Error::usage(format!("--texture '{t}' is not N=PATH")))?;
            let n: u8 = n
                .trim()
                .parse()
                .ok()
                .filter(|n| (1..=236).contains(n))
                .ok_or_else(|| Error::usage(format!("--texture '{t}': the number must be 1..236")))?;
            files.insert(n, PathBuf::from(p));
        }
        Ok(files)
    }
}

/// Runs `crazy-tools preview`.
pub fn run(a: PreviewArgs, ctx: &Ctx) -> Result<()> {
    if a.output.is_none() && a.koala.is_none() && a.prg.is_none() && a.dump_rays.is_none() {
        return Err(Error::usage(
            "preview needs an output: -o PNG, --koala, --prg or --dump-rays",
        ));
    }
    if let Some(f) = a.fov
        && !(10.0..=150.0).contains(&f)
    {
        return Err(Error::usage(format!("--fov {f} is out of range 10..150 degrees")));
    }
    let colours = a.colours.colours()?;
    let pal = a.colours.c64_palette;
    let rgb = colours.map(|c| pal.rgb(c));
    let pose = a.pose()?;
    let scene = Scene::load(&a.map, a.key.as_deref(), a.symbols.as_deref(), a.size)?;
    scene.check_border()?;
    scene.check_pose(pose)?;
    let cam = Camera {
        g: a.g,
        fov: a.fov,
        max_steps: a.max_steps,
    };
    let rays = preview::cast(&scene, pose, &cam, a.engine);

    // Load only what the visible walls need; list every missing number.
    let files = a.texture_files()?;
    let needed = rays.needed();
    let missing: Vec<String> = needed
        .iter()
        .filter(|n| !files.contains_key(n))
        .map(|n| n.to_string())
        .collect();
    if !missing.is_empty() {
        return Err(Error::input(
            &scene.key_path,
            format!(
                "the walls in view need texture{} {}, which no file provides (--textures LIST or --texture N=PATH)",
                if missing.len() == 1 { "" } else { "s" },
                missing.join(", ")
            ),
        ));
    }
    let settings = Settings {
        pens: rgb,
        ..Settings::default()
    };
    let loaded: Vec<Result<(u8, crazy_tools::c64::bitmap::Texture)>> = needed
        .par_iter()
        .map(|&n| Ok((n, preview::load_texture(&files[&n], &settings)?)))
        .collect();
    let mut textures = Textures::default();
    for r in loaded {
        let (n, t) = r?;
        textures.add(n, t);
    }
    let bitmap = preview::render(&rays, &textures);

    let mut out = Vec::new();
    if let Some(p) = &a.output {
        let img = bitmap.to_rgb(&rgb, a.scale);
        let mut png = Vec::new();
        img.write_to(&mut std::io::Cursor::new(&mut png), image::ImageFormat::Png)
            .map_err(|e| Error::input(p, format!("encoding the PNG failed: {e}")))?;
        out.push((p.clone(), png));
    }
    if let Some(p) = &a.koala {
        out.push((p.clone(), koala(&bitmap, colours).to_bytes()));
    }
    if let Some(p) = &a.prg {
        out.push((p.clone(), Prg::new(BUFFER_1, bitmap.bytes.clone()).to_bytes()));
    }
    if let Some(p) = &a.dump_rays {
        out.push((p.clone(), rays.to_csv(pose, &cam).into_bytes()));
    }
    fsx::write_all(&out)?;
    let hits = rays.columns.iter().filter(|c| c.hit.is_some()).count();
    ctx.note(format_args!(
        "pose ({}, {}) theta {} {:?}: {hits} of 160 columns hit, {} textures loaded",
        pose.x,
        pose.y,
        pose.theta,
        a.engine,
        needed.len()
    ));
    Ok(())
}
