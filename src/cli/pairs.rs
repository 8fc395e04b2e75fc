//! `crazy-tools pairs` and `crazy-tools tally`: blind pairs for viewers,
//! and their answers counted ([`crazy_tools::report::pairs`]).

use super::args::ColourArgs;
use super::{Ctx, Result, names, usage};
use clap::Args;
use crazy_tools::dither::options::Options;
use crazy_tools::dither::source::{Alpha, Fit, read_picture};
use crazy_tools::dither::{Settings, dither};
use crazy_tools::report::pairs;
use crazy_tools::textures::{TextureList, is_picture};
use crazy_tools::{Error, io};
use rayon::prelude::*;
use std::path::{Path, PathBuf};

const PAIRS_HELP: &str = "\
Every picture of the list by every two --method, as pairs: DIR/01.png,
DIR/02.png, ... each the left texture, the picture, the right texture, with
no names, in an order and on sides the seed shuffles. DIR/answers.txt is
the form a viewer fills in (the pair's number and L, R or =). The key that
says which method is on which side goes to --key-out, outside DIR: keep it
from the viewers, then count their answers with crazy-tools tally.

Examples:
  crazy-tools pairs assets/photos/test.textures --method '-a dbs' \\
      --method '-a atkinson' --method '-a nearest' -o pairs/
      (the key: pairs.key)
  crazy-tools tally pairs.key anna.txt ben.txt";

/// Arguments of `crazy-tools pairs`.
#[derive(Debug, Args)]
#[command(after_long_help = PAIRS_HELP)]
pub struct PairsArgs {
    /// Texture list: its pictures are the ones paired
    #[arg(value_name = "list")]
    pub list: PathBuf,
    /// A method, as a list line's dither options ('-a dbs --shimmer-weight 1'); two or more
    #[arg(
        long = "method",
        value_name = "options",
        allow_hyphen_values = true,
        required = true
    )]
    pub methods: Vec<String>,
    /// The folder of pairs (made if missing)
    #[arg(short, long, value_name = "dir")]
    pub output: PathBuf,
    /// Where the key goes [default: the folder's name with .key, beside it]
    #[arg(long, value_name = "file")]
    pub key_out: Option<PathBuf>,
    /// The shuffle's seed: the same seed, the same pairs
    #[arg(long, value_name = "n", default_value_t = 1)]
    pub seed: u64,
    /// Pixels per screen pixel
    #[arg(long, value_name = "n", default_value_t = 2, value_parser = clap::value_parser!(u32).range(1..=8))]
    pub scale: u32,
    /// The screen the tiles are drawn on: rgb (as they are) or pal (through a PAL decoder's chroma filters)
    #[arg(long, value_name = "display", default_value = "rgb")]
    pub display: crazy_tools::display::Display,
    #[command(flatten)]
    pub colours: ColourArgs,
    #[command(flatten)]
    pub jobs: super::args::Jobs,
}

/// Arguments of `crazy-tools tally`.
#[derive(Debug, Args)]
pub struct TallyArgs {
    /// The key crazy-tools pairs wrote
    #[arg(value_name = "key")]
    pub key: PathBuf,
    /// Each viewer's answers: one line a pair, its number and L, R or =
    #[arg(value_name = "answers", required = true)]
    pub answers: Vec<PathBuf>,
    /// Write the table to a file instead of standard output
    #[arg(short, long, value_name = "file")]
    pub output: Option<PathBuf>,
}

/// The form a viewer fills in.
fn answers_form(count: usize) -> String {
    let mut t = String::from(
        "# For each pair, which of the two textures looks more like the picture,\n\
         # seen from where you sit: L (left), R (right) or = (no preference).\n",
    );
    let digits = count.to_string().len().max(2);
    for k in 1..=count {
        t += &format!("{k:0digits$} \n");
    }
    t
}

/// Runs `crazy-tools pairs`.
pub fn run(a: PairsArgs, ctx: &Ctx) -> Result<()> {
    if a.methods.len() < 2 {
        return Err(usage("pairs needs two --method at least: a pair shows two"));
    }
    let mut options = Vec::new();
    for m in &a.methods {
        let tokens: Vec<&str> = m.split_whitespace().collect();
        let o = Options::parse(&tokens).map_err(|(_, e)| usage(format!("--method '{m}': {e}")))?;
        options.push((
            m.split_whitespace().collect::<Vec<_>>().join(" "),
            o.mode().map_err(usage)?,
        ));
    }
    let list = TextureList::read(&a.list)?;
    let pictures: Vec<(String, &PathBuf)> = list
        .files
        .values()
        .filter(|p| is_picture(p))
        .map(|p| {
            (
                p.file_stem()
                    .map(|s| s.to_string_lossy().into_owned())
                    .unwrap_or_default(),
                p,
            )
        })
        .collect();
    if pictures.is_empty() {
        return Err(Error::input(&a.list, "the list names no pictures to pair").into());
    }
    let key_out = a.key_out.clone().unwrap_or_else(|| {
        let name = a.output.file_name().map(|n| n.to_string_lossy().into_owned());
        a.output
            .with_file_name(format!("{}.key", name.as_deref().unwrap_or("pairs")))
    });
    if key_out.starts_with(&a.output) {
        return Err(usage(format!(
            "--key-out {}: the key goes outside {}, which the viewers see",
            key_out.display(),
            a.output.display()
        )));
    }
    let plan = pairs::plan(pictures.len(), options.len(), a.seed);
    let mut outputs: Vec<PathBuf> = (0..plan.len())
        .map(|k| a.output.join(pairs::file_name(k, plan.len())))
        .collect();
    outputs.push(a.output.join("answers.txt"));
    outputs.push(key_out.clone());
    {
        let mut inputs: Vec<&Path> = vec![a.list.as_path()];
        inputs.extend(pictures.iter().map(|(_, p)| p.as_path()));
        let o: Vec<&Path> = outputs.iter().map(PathBuf::as_path).collect();
        super::guard::check(&inputs, &o)?;
    }
    let pens = a.colours.rgb();
    // Every texture once: picture by method.
    type Made = (image::RgbImage, Vec<crazy_tools::c64::bitmap::Texture>);
    let made: Vec<Made> = pictures
        .par_iter()
        .map(|(_, path)| -> Result<Made> {
            let src = read_picture(path, Fit::Stretch, Alpha::Over(pens[0])).map_err(|e| list.explain(e))?;
            let textures = options
                .iter()
                .map(|(_, mode)| dither(&src, &Settings { mode: *mode, pens }))
                .collect();
            Ok((src, textures))
        })
        .collect::<Result<_>>()?;
    let pngs: Vec<Vec<u8>> = plan
        .par_iter()
        .map(|p| {
            let (src, t) = &made[p.picture];
            pairs::picture(src, &t[p.left], &t[p.right], &pens, a.display, a.scale)
        })
        .collect();
    let names: Vec<String> = pictures.iter().map(|(n, _)| n.clone()).collect();
    let methods: Vec<String> = options.iter().map(|(m, _)| m.clone()).collect();
    let mut files: Vec<(PathBuf, Vec<u8>)> = outputs[..plan.len()].iter().cloned().zip(pngs).collect();
    files.push((
        a.output.join("answers.txt"),
        answers_form(plan.len()).into_bytes(),
    ));
    files.push((
        key_out.clone(),
        pairs::key_text(&plan, &names, &methods).into_bytes(),
    ));
    super::write_outputs(&files)?;
    ctx.note(format_args!(
        "{} pairs of {} pictures by {} methods; the key: {}",
        plan.len(),
        names.len(),
        methods.len(),
        key_out.display()
    ));
    Ok(())
}

/// Runs `crazy-tools tally`.
pub fn tally(a: TallyArgs) -> Result<()> {
    if let Some(o) = &a.output {
        let mut inputs: Vec<&Path> = vec![a.key.as_path()];
        inputs.extend(a.answers.iter().map(PathBuf::as_path));
        super::guard::check(&inputs, &[o.as_path()])?;
        let table = names::Out {
            option: "-o",
            exts: &["md", "txt"],
            writes: "a Markdown table",
        };
        names::output(&table, o, &[])?;
    }
    let key = io::read_text(&a.key)?;
    let answers = a
        .answers
        .iter()
        .map(|p| io::read_text(p).map(|t| (p.clone(), t)))
        .collect::<std::result::Result<Vec<_>, _>>()?;
    let t = pairs::tally(&a.key, &key, &answers)?;
    match &a.output {
        Some(o) => super::write_outputs(&[(o.clone(), t.to_string().into_bytes())]),
        None => {
            print!("{t}");
            Ok(())
        }
    }
}
