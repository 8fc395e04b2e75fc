//! What the trial examples share: the pictures of a folder, read as the
//! dither reads them, and one-pass textures (grids of colours are
//! `metrics::grid_of_image` and `grid_of_texture`).
#![allow(dead_code)] // each trial uses its part

use crazy_tools::c64::bitmap::Texture;
use crazy_tools::c64::palette::{C64Palette, CRAZY_COLOURS, Rgb};
use crazy_tools::dither::source::{Alpha, Fit, read_picture};
use crazy_tools::dither::{self, Method, Mode, OnePass};
use std::path::{Path, PathBuf};

/// The PNG and JPEG files of `dir`, sorted.
pub fn pictures(dir: &Path) -> Vec<PathBuf> {
    let mut names: Vec<_> = std::fs::read_dir(dir)
        .expect("a folder of pictures")
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "png" || e == "jpg"))
        .collect();
    names.sort();
    names
}

/// A picture stretched to 80x160, alpha over black: the dither's default.
pub fn read(path: &Path) -> image::RgbImage {
    read_picture(path, Fit::Stretch, Alpha::Over([0; 3])).unwrap()
}

/// The default pens (Crazy's black, red, blue, light grey) in the palette
/// the environment variable `var` names (`pepto`, say), else the default
/// palette's.
pub fn pens(var: &str) -> [Rgb; 4] {
    let palette: C64Palette = std::env::var(var)
        .map(|p| crazy_tools::named::parse(&p).unwrap())
        .unwrap_or_default();
    CRAZY_COLOURS.map(|c| palette.rgb(c))
}

/// The one-pass dither `method` of `img` with `pens`.
pub fn one_pass(img: &image::RgbImage, method: Method, pens: [Rgb; 4]) -> Texture {
    dither::dither(
        img,
        &dither::Settings {
            mode: Mode::OnePass(OnePass {
                method,
                ..OnePass::default()
            }),
            pens,
        },
    )
}
