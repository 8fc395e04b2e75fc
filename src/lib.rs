//! crazy-tools: the asset pipeline of *Crazy*, Steve Judd's texture-mapped
//! raycaster for the Commodore 64 + SuperCPU.
//!
//! The pipeline, in the order a build runs it:
//!
//! 1. [`dither`] — PNG pictures to 80x160 four-pen textures (`.bitmap`, load
//!    address `$8000`), replacing the seed's `dither_test.m` (appendix A.2).
//! 2. `map` — a text map and a symbol table to the map (`$c000`) and key
//!    (`$5000`) files, replacing `mapmaker.m` (appendix A.3, §5.2).
//! 3. `preview` — a frame as the seed's engine computes it, with stated
//!    choices where the seed is silent (§2–4).
//!
//! The library never prints and never exits; the `crazy-tools` binary turns
//! its [`Result`] into messages and exit codes.

pub mod blaster;
pub mod c64;
pub mod canvas;
pub mod colour;
pub mod csf;
pub mod disk;
pub mod display;
pub mod dither;
pub mod error;
pub mod far;
pub mod fixed;
pub mod http;
pub mod io;
pub mod map;
pub mod measure;
pub mod metrics;
pub mod minimap;
pub mod named;
pub mod poses;
pub mod preview;
pub mod raycast;
#[cfg(feature = "report")]
pub mod report;
pub mod resample;
pub mod rng;
pub mod scene;
pub mod site;
pub mod textures;
pub mod view;
pub mod walk;

pub use error::{Error, Result};
