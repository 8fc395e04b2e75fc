//! The arguments `preview` and `walk` share: the scene (map, key, texture
//! files) and the camera (engine, caps, field of view), and the loading
//! both do with them.

use super::args::{choice, fov, texture};
use super::{Result, hint};
use clap::Args;
use crazy_tools::blaster::Bank;
use crazy_tools::dither::{Mode, Settings};
use crazy_tools::error::Problem;
use crazy_tools::map::MapSize;
use crazy_tools::raycast::{Camera, Engine, Fan};
use crazy_tools::scene::{self, Scene};
use crazy_tools::textures::TextureList;
use std::collections::{BTreeMap, BTreeSet};
use std::path::PathBuf;

/// Where the scene comes from.
#[derive(Debug, Args)]
pub struct SceneArgs {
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
    /// Iteration cap of the ray stepper (the seed's 16)
    #[arg(long, value_name = "n", default_value_t = 16, value_parser = clap::value_parser!(u32).range(1..=255))]
    pub max_steps: u32,
    /// Magnification g of h = g*dx/(N+lx) (the seed's 4 suits 64 degrees)
    #[arg(long, value_name = "g", default_value_t = 4, value_parser = clap::value_parser!(u32).range(1..=15))]
    pub g: u32,
    /// Field of view in degrees [default: the seed's dir/128 step, 64.01]
    #[arg(long, value_name = "deg", value_parser = fov, allow_negative_numbers = true)]
    pub fov: Option<f64>,
}

impl CameraArgs {
    /// The camera, with `fan` for a given ray fan.
    pub fn camera(&self, fan: Option<Fan>) -> Camera {
        Camera {
            g: self.g,
            fov: self.fov,
            max_steps: self.max_steps,
            fan,
        }
    }
}

/// The texture files of a scene, and what was read to find them.
#[derive(Debug)]
pub struct TextureFiles {
    /// Texture number -> file: the list, then each --texture over it.
    pub files: BTreeMap<u8, PathBuf>,
    /// The list's dither options for the numbers it still provides.
    pub modes: BTreeMap<u8, Mode>,
    /// The list as read (empty without --textures).
    pub list: TextureList,
    /// The pipeline's .bitmaps that stand in for listed PNGs.
    pub built: Vec<PathBuf>,
}

impl SceneArgs {
    /// Reads the texture list (if any) and applies the --texture options.
    pub fn texture_files(&self) -> Result<TextureFiles> {
        let list = match &self.textures {
            Some(l) => TextureList::read(l)?,
            None => Default::default(),
        };
        let mut files = list.files.clone();
        let mut modes = list.modes();
        for (n, p) in &self.texture {
            files.insert(*n, p.clone());
            modes.remove(n);
        }
        let built = files
            .values()
            .filter_map(|f| scene::built_bitmap(self.built.as_deref(), f))
            .collect();
        Ok(TextureFiles {
            files,
            modes,
            list,
            built,
        })
    }

    /// Every file the scene reads: for the output guard.
    pub fn inputs(&self, t: &TextureFiles) -> Vec<PathBuf> {
        let mut inputs: Vec<PathBuf> =
            Scene::files(&self.map, self.key.as_deref(), self.symbols.as_deref()).into();
        inputs.extend(self.textures.clone());
        inputs.extend(t.files.values().cloned());
        inputs.extend(t.built.iter().cloned());
        inputs
    }

    /// The map and key (or symbol table), with the border checked.
    pub fn load(&self) -> Result<Scene> {
        let scene = Scene::load(&self.map, self.key.as_deref(), self.symbols.as_deref(), self.size)?;
        scene.check_border()?;
        Ok(scene)
    }

    /// Loads the textures `needed`, the list's PNGs dithered as the list
    /// says (or read from --built).
    pub fn load_textures(
        &self,
        needed: &BTreeSet<u8>,
        t: &TextureFiles,
        scene: &Scene,
        pens: [[u8; 3]; 4],
    ) -> Result<Bank> {
        let settings = Settings {
            pens,
            ..Settings::default()
        };
        hint(
            scene::load_textures(
                needed,
                &t.files,
                &t.modes,
                self.built.as_deref(),
                &scene.key_path,
                &settings,
            ),
            |p| {
                matches!(p, Problem::MissingTextures(_))
                    .then_some("--textures LIST or --texture N=PATH provides them")
            },
        )
    }
}
