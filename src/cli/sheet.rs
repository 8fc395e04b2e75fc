//! `crazy-tools sheet`.

use super::args::{ColourArgs, shimmer_weight};
use super::{Ctx, Result, names, usage};
use clap::Args;
use crazy_tools::dither::options::Options;
use crazy_tools::dither::source::read_picture;
use crazy_tools::dither::source::{Alpha, Fit};
use crazy_tools::dither::{Algorithm, Settings, dither};
use crazy_tools::io;
use crazy_tools::report::sheet::{self, Entry};
use crazy_tools::textures::TextureList;
use crazy_tools::view::View;
use rayon::prelude::*;
use std::path::PathBuf;

const SHEET_HELP: &str = "\
Each texture is a block: its number and name, the source as the dither reads
it, then each result with its blurred CIEDE2000 error under it. Without
--algorithms each picture is dithered with its list line's options. With
--shimmer-weights, dbs among --algorithms is one tile per weight (\"dbs W=1\"):
a wall setting beside the still search.

Examples:
  crazy-tools sheet maps/arena1.textures -o out/sheet.png
  crazy-tools sheet maps/arena1.textures \\
      --algorithms nearest,floyd-steinberg,dbs -o compare.png
  crazy-tools sheet assets/photos/fine.textures \\
      --algorithms floyd-steinberg,dbs --shimmer-weights 0,1 -o fine.png";

/// Arguments of `crazy-tools sheet`.
#[derive(Debug, Args)]
#[command(after_long_help = SHEET_HELP)]
pub struct SheetArgs {
    /// Texture list (NUMBER PATH [OPTIONS] lines)
    #[arg(value_name = "list")]
    pub list: PathBuf,
    /// Write the sheet as a PNG
    #[arg(short, long, value_name = "file")]
    pub output: PathBuf,
    /// Show each texture through these algorithms, side by side [default: the list's options]
    #[arg(long, value_name = "a,b,..", value_delimiter = ',')]
    pub algorithms: Vec<Algorithm>,
    /// With dbs among --algorithms, one dbs tile per shimmer weight [default: 0]
    #[arg(long, value_name = "w,w,..", value_delimiter = ',', value_parser = shimmer_weight, requires = "algorithms")]
    pub shimmer_weights: Vec<f64>,
    /// Blocks per row [default: as many as make 8 tiles]
    #[arg(long, value_name = "n", value_parser = clap::value_parser!(u32).range(1..=64))]
    pub columns: Option<u32>,
    /// How far the viewer sits, for FLIP and dbs: tv (a TV at 2 m), far (the TV at 4 m), near (a monitor at 60 cm) or pixels per degree (28, 56, 13)
    #[arg(long, value_name = "view", default_value = "tv")]
    pub view: View,
    /// The screen the tiles are drawn and judged on: rgb (as they are) or pal (through a PAL decoder's chroma filters)
    #[arg(long, value_name = "display", default_value = "rgb")]
    pub display: crazy_tools::display::Display,
    #[command(flatten)]
    pub colours: ColourArgs,
    #[command(flatten)]
    pub jobs: super::args::Jobs,
}

/// Runs `crazy-tools sheet`.
pub fn run(a: SheetArgs, ctx: &Ctx) -> Result<()> {
    let list = TextureList::read(&a.list)?;
    if list.files.is_empty() {
        return Err(crazy_tools::Error::input(&a.list, "the list names no texture").into());
    }
    let mut inputs = vec![a.list.as_path()];
    inputs.extend(list.files.values().map(PathBuf::as_path));
    super::guard::check(&inputs, &[&a.output])?;
    let sheet = names::Out {
        option: "-o",
        exts: &["png"],
        writes: "a PNG picture of the textures",
    };
    names::output(&sheet, &a.output, &[names::DITHER])?;
    let pens = a.colours.rgb();
    if !a.shimmer_weights.is_empty() && !a.algorithms.contains(&Algorithm::Dbs) {
        return Err(usage("--shimmer-weights needs dbs among --algorithms"));
    }
    let weights = if a.shimmer_weights.is_empty() {
        vec![0.0]
    } else {
        a.shimmer_weights.clone()
    };
    let mut algorithms = Vec::new();
    for alg in &a.algorithms {
        let dbs = *alg == Algorithm::Dbs;
        for &w in if dbs { &weights[..] } else { &[0.0] } {
            let o = Options {
                algorithm: *alg,
                // The eye is the search's: the one-pass methods have none.
                view: if dbs { a.view } else { View::TV },
                shimmer_weight: w,
                ..Options::default()
            };
            algorithms.push((label(&o), o.mode().map_err(usage)?));
        }
    }
    let entries: Vec<Result<Entry>> = list
        .files
        .par_iter()
        .map(|(&n, path)| {
            let name = path
                .file_stem()
                .map(|s| s.to_string_lossy().into_owned())
                .unwrap_or_default();
            let picture = crazy_tools::textures::is_picture(path);
            if !picture {
                let t = io::read_texture(path).map_err(|e| list.explain(e))?;
                return Ok(Entry {
                    number: n,
                    name,
                    source: None,
                    results: vec![("bitmap".into(), t)],
                });
            }
            let src = read_picture(path, Fit::Stretch, Alpha::Over(pens[0])).map_err(|e| list.explain(e))?;
            let modes: Vec<(String, crazy_tools::dither::Mode)> = if algorithms.is_empty() {
                let o = list.options.get(&n).map(|(o, _)| *o).unwrap_or_default();
                // The list's parser checked that its options fit together.
                let m = o.mode().map_err(|e| crazy_tools::Error::input(&a.list, e))?;
                vec![(label(&o), m)]
            } else {
                algorithms.clone()
            };
            let results = modes
                .into_par_iter()
                .map(|(label, mode)| (label, dither(&src, &Settings { mode, pens })))
                .collect();
            Ok(Entry {
                number: n,
                name,
                source: Some(src),
                results,
            })
        })
        .collect();
    let entries: Vec<Entry> = entries.into_iter().collect::<Result<_>>()?;
    let tiles = 1 + entries.iter().map(|e| e.results.len()).max().unwrap_or(1);
    let columns = a.columns.map_or((8 / tiles).max(1), |c| c as usize);
    let png = sheet::sheet(&entries, &pens, columns, a.view, a.display)?;
    super::write_outputs(&[(a.output.clone(), png)])?;
    ctx.note(format_args!(
        "{} textures, {} blocks a row -> {}",
        entries.len(),
        columns,
        a.output.display()
    ));
    Ok(())
}

/// A tile's label: the algorithm, and a shimmer weight when it has one.
fn label(o: &Options) -> String {
    if o.shimmer_weight == 0.0 {
        o.algorithm.to_string()
    } else {
        format!("{} W={}", o.algorithm, o.shimmer_weight)
    }
}
