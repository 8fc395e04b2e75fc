//! The arguments `preview` and `walk` share: the scene's sources (map, key,
//! texture files) and the camera (engine, caps, field of view).

use super::args::{choice, fov, texture};
use super::{Result, hint};
use clap::Args;
use crazy_tools::blaster::Bank;
use crazy_tools::error::Problem;
use crazy_tools::map::MapSize;
use crazy_tools::raycast::{Camera, Engine, Fan};
use crazy_tools::scene::{Scene, Sources};
use std::collections::BTreeSet;
use std::path::PathBuf;

/// Where the scene comes from.
#[derive(Debug, Args)]
pub struct SceneArgs {
    /// The map: a .map file, or a text map with --symbols
    #[arg(long, value_name = "file")]
    pub map: PathBuf,
    /// The key file [default: the map's name with .key]
    #[arg(short, long, value_name = "file")]
    pub key: Option<PathBuf>,
    /// Symbol table: compile a text --map in memory
    #[arg(short, long, value_name = "file", conflicts_with = "key")]
    pub symbols: Option<PathBuf>,
    /// Map size in squares [default: a text map's lines and their length; the size a .map's key holds]
    #[arg(long, value_name = "WxH")]
    pub size: Option<MapSize>,
    /// Texture list (NUMBER PATH lines; .bitmap or .png files)
    #[arg(long, value_name = "list")]
    pub textures: Option<PathBuf>,
    /// One texture: N=PATH (repeatable; overrides the list)
    #[arg(long = "texture", value_name = "N=PATH", value_parser = texture)]
    pub texture: Vec<(u8, PathBuf)>,
    /// Folder of the pipeline's .bitmaps: a listed PNG is read from DIR/<stem>.bitmap when there
    #[arg(long, value_name = "dir")]
    pub built: Option<PathBuf>,
}

/// The camera and the engine.
#[derive(Debug, Args)]
pub struct CameraArgs {
    /// The engine: fixed (the seed's), fixed16, fixed16-dda, robust, exact
    #[arg(long, value_parser = choice::<Engine>(), value_name = "name", default_value_t)]
    pub engine: Engine,
    /// Iteration cap of the ray stepper [default: the seed's 16; a column that runs out is said once on stderr unless given]
    #[arg(long, value_name = "n", value_parser = clap::value_parser!(u32).range(1..=255))]
    pub max_steps: Option<u32>,
    /// Magnification g of h = g*dx/(N+lx) (the seed's 4 suits 64 degrees)
    #[arg(long, value_name = "g", default_value_t = 4, value_parser = clap::value_parser!(u32).range(1..=15))]
    pub g: u32,
    /// Field of view in degrees [default: the seed's dir/128 step, 64.01]
    #[arg(long, value_name = "deg", value_parser = fov, allow_negative_numbers = true)]
    pub fov: Option<f64>,
}

impl CameraArgs {
    /// The line said once when columns ran out of the seed's cap, which
    /// the command line did not choose: `short` columns of `frames`
    /// (frames with any, of all), and the cap that reaches every wall.
    pub fn out_of_steps_warning(
        &self,
        short: usize,
        frames: Option<(usize, usize)>,
        reach: Option<u32>,
    ) -> Option<String> {
        if self.max_steps.is_some() || short == 0 {
            return None;
        }
        let what = match frames {
            None => format!("{short} of 160 columns ran out of steps"),
            Some((with, all)) => {
                format!("in {with} of {all} frames, up to {short} of 160 columns ran out of steps")
            }
        };
        let cap = crazy_tools::raycast::DEFAULT_MAX_STEPS;
        Some(match reach {
            Some(n) => {
                format!("warning: {what} (the seed's cap, {cap}); --max-steps {n} reaches the far walls")
            }
            None => format!("warning: {what} (the seed's cap, {cap}); no cap up to 255 reaches them all"),
        })
    }

    /// The camera, with `fan` for a given ray fan.
    pub fn camera(&self, fan: Option<Fan>) -> Camera {
        Camera {
            g: self.g,
            fov: self.fov,
            max_steps: self.max_steps.unwrap_or(crazy_tools::raycast::DEFAULT_MAX_STEPS),
            fan,
        }
    }
}

impl SceneArgs {
    /// The scene's sources, as the flags give them.
    pub fn sources(&self) -> Sources {
        Sources {
            map: self.map.clone(),
            key: self.key.clone(),
            symbols: self.symbols.clone(),
            size: self.size,
            list: self.textures.clone(),
            overrides: self.texture.clone(),
            built: self.built.clone(),
        }
    }

    /// Opens the scene the flags name ([`Scene::open`]).
    pub fn open(&self) -> Result<Scene> {
        use crazy_tools::error::Problem;
        super::hint(Scene::open(&self.sources()), |p| match p {
            Problem::WrongLength { load, .. } | Problem::TooLong { load, .. }
                if *load == crazy_tools::c64::MAP_LOAD =>
            {
                Some(super::args::MAP_LENGTH_HINT)
            }
            Problem::LineCount { .. } => Some("the size is --size's; without it, the text's"),
            _ => None,
        })
    }
}

/// Loads the textures `needed` ([`Scene::load_textures`]), naming the
/// options that provide a missing one.
pub fn load_textures(scene: &Scene, needed: &BTreeSet<u8>, pens: [[u8; 3]; 4]) -> Result<Bank> {
    hint(scene.load_textures(needed, pens), |p| {
        matches!(p, Problem::MissingTextures(_))
            .then_some("--textures LIST or --texture N=PATH provides them")
    })
}
