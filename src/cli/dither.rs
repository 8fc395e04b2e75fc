//! `crazy-tools dither`.

use super::args::{
    ColourArgs, blur_sigma, calm, choice, max_passes, rgb_list, row_steps, shimmer_weight, strength,
};
use super::names::Out;
use super::{Ctx, Result, names, usage};
use clap::{Args, ValueEnum};
use crazy_tools::c64::bitmap::texture_file_bytes;
use crazy_tools::c64::palette::{Rgb, SEED_GENERAL_COLORMAP};
use crazy_tools::dither::dbs::Search;
use crazy_tools::dither::options::Options;
use crazy_tools::dither::source::read_picture;
use crazy_tools::dither::source::{Alpha, Fit};
use crazy_tools::dither::{self as dith, Algorithm, Distance, Eye, Mode, SeedMethod, Settings, Strength};
use crazy_tools::io::{self, encode_png};
use crazy_tools::textures::TextureList;
use crazy_tools::view::View;
use rayon::prelude::*;
use std::path::{Path, PathBuf};

const DITHER_HELP: &str = "\
Examples:
  crazy-tools dither assets/redbrick.png -o out/redbrick.bitmap
  crazy-tools dither -a stucki assets/smiley.png -o out/smiley.bitmap \\
      --png out/smiley.png
  crazy-tools dither photo.jpg -o photo.bitmap     (JPEG, GIF, BMP, WebP, TIFF)
  crazy-tools dither assets/*.png -o out/          (batch, in parallel)
  crazy-tools dither --decode out/redbrick.bitmap -o redbrick.png
Makefile:
  out/%.bitmap: assets/%.png ; crazy-tools dither $< -o $@
  With a texture list, each texture remade only when its picture or its
  line's options change: --stamp (the README's \"In a Makefile\" has the rules)
Environment:
  CRAZY_TOOLS_CACHE  where -a dbs --shimmer-weight W keeps the tables its
                     wall terms need, so that the next process need not
                     build them again (default: $XDG_CACHE_HOME/crazy-tools,
                     else ~/.cache/crazy-tools; off: none; docs/speed.md)";

/// Compatibility modes.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum Compat {
    /// dither_test.m bit for bit, its quirks included
    Seed,
}

/// Arguments of `crazy-tools dither`.
#[derive(Debug, Args)]
#[command(after_long_help = DITHER_HELP)]
#[command(override_usage = "crazy-tools dither [OPTIONS] <input>... -o <path>\n       \
                      crazy-tools dither --options-from <list> <input>... --stamp <path>")]
pub struct DitherArgs {
    /// Pictures: PNG, JPEG, GIF, BMP, WebP or TIFF (with --decode: .bitmap files)
    #[arg(required_unless_present = "stamp", value_name = "input")]
    pub inputs: Vec<PathBuf>,
    /// Output file, or folder (several inputs: <folder>/<stem>.bitmap); - for standard output (one input, no --png)
    #[arg(short, long, value_name = "path", required_unless_present = "stamp")]
    pub output: Option<PathBuf>,
    /// Dithering algorithm
    #[arg(short, long, value_parser = choice::<Algorithm>(), value_name = "name", default_value_t)]
    pub algorithm: Algorithm,
    #[command(flatten)]
    pub colours: ColourArgs,
    #[command(flatten)]
    pub jobs: super::args::Jobs,
    /// Four explicit sRGB colours instead: rrggbb,rrggbb,rrggbb,rrggbb
    #[arg(long, value_name = "list", conflicts_with = "colors", value_parser = rgb_list)]
    pub rgb: Option<[Rgb; 4]>,
    /// Colour distance that picks the nearest pen
    #[arg(long, value_parser = choice::<Distance>(), value_name = "space", default_value_t, long_help = DISTANCE_HELP)]
    pub distance: Distance,
    /// Scan odd rows right to left (mirrored kernel)
    #[arg(long)]
    pub serpentine: bool,
    /// Fraction of the error diffused, 0..1
    #[arg(long, value_name = "f", default_value = "1", allow_negative_numbers = true, value_parser = strength)]
    pub strength: Strength,
    /// dbs: how far the viewer sits: tv (a TV at 2 m), far (the TV at 4 m), near (a monitor at 60 cm) or pixels per degree (28, 56, 13)
    #[arg(long, value_name = "view", default_value = "tv", long_help = VIEW_HELP)]
    pub view: View,
    /// dbs: one blur for every channel instead, σ in multicolor pixels (σ across, 2σ rows down)
    #[arg(long, value_name = "sigma", allow_negative_numbers = true, value_parser = blur_sigma, conflicts_with = "view")]
    pub blur: Option<f64>,
    /// dbs: the eye the search sees through, at --view's distance
    #[arg(long, value_parser = choice::<Eye>(), value_name = "eye", default_value_t, long_help = EYE_HELP)]
    pub eye: Eye,
    /// dbs: flat areas within this CIEDE2000 of a pen are that pen, grey areas grey pens only (0 = off)
    #[arg(long, value_name = "de", default_value = "0", allow_negative_numbers = true, value_parser = calm)]
    pub calm: f64,
    /// dbs: weight of the error's steps from row to row, against streaks (0 = off)
    #[arg(long, value_name = "w", default_value = "0", allow_negative_numbers = true, value_parser = row_steps)]
    pub row_steps: f64,
    /// dbs: upper bound on search passes
    #[arg(long, value_name = "n", default_value_t = Search::MAX_PASSES, allow_negative_numbers = true, value_parser = max_passes)]
    pub max_passes: u32,
    /// dbs: weight of walls at every height, far and jumping (0 = off)
    #[arg(long, value_name = "w", default_value = "0", allow_negative_numbers = true, value_parser = shimmer_weight, long_help = SHIMMER_HELP)]
    pub shimmer_weight: f64,
    /// Each input's dither options from its line in this texture list
    #[arg(
        long,
        value_name = "list",
        conflicts_with_all = ["algorithm", "distance", "serpentine", "strength", "blur", "view", "eye", "calm", "row_steps", "max_passes", "shimmer_weight", "compat", "decode"]
    )]
    pub options_from: Option<PathBuf>,
    /// Instead of textures: what decides each input's texture, its options from --options-from's list, written only when they change (several inputs: <folder>/<stem>.options)
    #[arg(
        long,
        value_name = "path",
        requires = "options_from",
        conflicts_with_all = ["output", "png"],
        long_help = STAMP_HELP
    )]
    pub stamp: Option<PathBuf>,
    /// How a picture that is not 80x160 is resized
    #[arg(long, value_parser = choice::<Fit>(), value_name = "how", default_value_t)]
    pub fit: Fit,
    /// Reproduce a reference implementation exactly
    #[arg(long, value_enum, value_name = "mode", long_help = COMPAT_HELP)]
    pub compat: Option<Compat>,
    /// Also write a PNG of the texture (a folder for several inputs)
    #[arg(long, value_name = "path")]
    pub png: Option<PathBuf>,
    /// Turn .bitmap files back into PNG pictures
    #[arg(long)]
    pub decode: bool,
}

const STAMP_HELP: &str = "\
Instead of textures: what decides each input's texture, the options of its
line in --options-from's list (or of the default line, when it has none),
in one spelling (`-a dbs --shimmer-weight 1`), to this file, named .options
(several inputs: a folder, <folder>/<stem>.options; - for standard output).
A file that holds those bytes already is not written, so its time stays: a
texture rule that depends on its picture and this file, not the list, is
remade by make only when its picture or its options change, not when
another line of the list does. The README's \"In a Makefile\" has the rules.";

const EYE_HELP: &str = "\
The eye -a dbs minimises its error through, at --view's distance:
  lobes  S-CIELAB's narrowest Gaussian lobe per channel, on the texel grid
         (the default)
  csf    contrast sensitivity with a measured tail: Näsänen's exponential
         for luminance, Kolpatzik and Bouman's for colour, sampled on the
         screen's pixels (a texel two across, one down). Alternating rows
         cost what they look like, not nothing
See docs/dither.md for what each does to the test photos.";

const DISTANCE_HELP: &str = "\
Colour distance that picks the nearest pen. The default, srgb, is the seed's
squared 8-bit sRGB distance: bit-exact with dither_test.m, the fastest, and
with four widely spaced pens it seldom differs from the perceptual spaces
(crazy-tools report measures how often). linear compares in linear light,
oklab in OKLab. The diffused error is the sRGB difference in every case.";

const SHIMMER_HELP: &str = "\
dbs: weight of the texture as the blaster shows it on walls of every height
from 16 to 159 rows: far walls should look like the picture, and a wall
should not jump as it grows by a row when the player steps (shimmer); a
structure term then keeps the picture's lines. 0 searches for the still
picture alone (a median of 9 ms a texture). At 1, the demo's, on its 40
pictures against floyd-steinberg: shimmer 0.69x, far walls 0.90x, the
still picture's blurred error 0.93x, FLIP at TV distance 0.997x (a median
of 24 ms a texture; docs/report.md has the trade-off). Where the picture
is grey only grey pens are used.";

const VIEW_HELP: &str = "\
dbs: the distance its eye sees the texture from, in hires pixels per degree
of visual angle: tv (28, a PAL TV at about 2 m, the default), far (56, the
same TV at about 4 m), near (13, an emulator window at 3x on a monitor at
60 cm), or a number 4..200. The eye blurs luminance, red-green and
blue-yellow by S-CIELAB's narrowest lobes (0.05, 0.0685 and 0.092 degrees):
at TV distance it sees the dither's luminance pattern and averages its
colours. --blur replaces it by one Gaussian for every channel. With
--shimmer-weight above 0 a quarter of the still picture is seen through
--blur's one Gaussian (σ 1), which the far walls and the jump are seen
through too.";

const COMPAT_HELP: &str = "\
seed: reproduce dither_test.m (appendix A.2) bit for bit: 8-bit working image
rounded and saturated at every step, its kernel tables as printed (its
Floyd-Steinberg and Sierra-lite send part of the error to the pixel on the
left, which is lost), ties to the lowest colour, alpha ignored, and its
general colormap 000000,c0311d,000096,bbbbbb unless colours are given. Only
floyd-steinberg, sierra-lite, stucki and nearest exist in this mode.";

impl DitherArgs {
    fn pens(&self, seed: bool) -> [Rgb; 4] {
        if let Some(rgb) = self.rgb {
            rgb
        } else if seed && self.colours.colors.is_none() {
            SEED_GENERAL_COLORMAP
        } else {
            self.colours.rgb()
        }
    }

    fn options(&self) -> Options {
        Options {
            algorithm: self.algorithm,
            distance: self.distance,
            serpentine: self.serpentine,
            strength: self.strength,
            blur: self.blur,
            view: self.view,
            max_passes: self.max_passes,
            shimmer_weight: self.shimmer_weight,
            eye: self.eye,
            calm: self.calm,
            row_steps: self.row_steps,
        }
    }

    fn settings(&self) -> Result<Settings> {
        let options = self.options();
        let mode = match self.compat {
            Some(Compat::Seed) => {
                let m = options.method().and_then(SeedMethod::of).ok_or_else(|| {
                    usage(format!(
                        "--compat seed has only floyd-steinberg, sierra-lite, stucki and nearest, not {}",
                        self.algorithm
                    ))
                })?;
                if options
                    != (Options {
                        algorithm: self.algorithm,
                        ..Options::default()
                    })
                {
                    return Err(usage(
                        "--compat seed reproduces dither_test.m, which has no --serpentine, --strength or --distance",
                    ));
                }
                Mode::Seed(m)
            }
            None => options.mode().map_err(usage)?,
        };
        let pens = self.pens(matches!(mode, Mode::Seed(_)));
        // Only the options choose the pens: two alike is a usage error.
        dith::check_pens(&pens).map_err(usage)?;
        Ok(Settings { mode, pens })
    }
}

/// Where each input's outputs go.
struct Job {
    input: PathBuf,
    output: PathBuf,
    png: Option<PathBuf>,
}

/// The jobs of `a`'s inputs, each writing `out_ext` to `output` (given as
/// `option`: -o, or --stamp) and maybe a PNG.
fn plan(a: &DitherArgs, option: &str, output: &Path, out_ext: &str) -> Result<Vec<Job>> {
    let batch = a.inputs.len() > 1 || output.is_dir() || io::names_folder(output);
    if batch && output.as_os_str() == super::STDOUT {
        return Err(usage(format!("{option} - (standard output) takes one input")));
    }
    // A name with an extension is a file: several inputs go into a folder
    // that exists or is written with a trailing /.
    for (option, p) in [(option, Some(output)), ("--png", a.png.as_deref())] {
        if let Some(p) = p
            && a.inputs.len() > 1
            && p.extension().is_some()
            && !p.is_dir()
            && !io::names_folder(p)
        {
            return Err(usage(format!(
                "{option} {}: {} inputs write one file each into a folder; name a folder without an \
                 extension, or end the name with / (it is made if missing)",
                p.display(),
                a.inputs.len()
            )));
        }
    }
    let stem = |p: &Path| -> Result<String> {
        p.file_stem()
            .map(|s| s.to_string_lossy().into_owned())
            .ok_or_else(|| usage(format!("{}: input has no file name", p.display())))
    };
    let mut jobs = Vec::new();
    let mut seen = std::collections::HashMap::new();
    for input in &a.inputs {
        let (output, png) = if batch {
            let s = stem(input)?;
            if let Some(prev) = seen.insert(s.clone(), input.clone()) {
                return Err(usage(format!(
                    "{} and {} would both write {s}.{out_ext}",
                    prev.display(),
                    input.display()
                )));
            }
            (
                output.join(format!("{s}.{out_ext}")),
                a.png.as_ref().map(|d| d.join(format!("{s}.png"))),
            )
        } else {
            // `--png DIR/` means DIR/<stem>.png, as `-o DIR/` does for a
            // batch: one rule for every output that names a folder.
            let png = match &a.png {
                Some(d) if d.is_dir() || io::names_folder(d) => Some(d.join(format!("{}.png", stem(input)?))),
                p => p.clone(),
            };
            (output.to_path_buf(), png)
        };
        jobs.push(Job {
            input: input.clone(),
            output,
            png,
        });
    }
    Ok(jobs)
}

/// No output over an input, no two jobs writing one file, and every
/// output named for what it holds (`out_ext`'s format; --png's a PNG).
fn check_jobs(jobs: &[Job], out_ext: &str) -> Result<()> {
    let inputs: Vec<&Path> = jobs.iter().map(|j| j.input.as_path()).collect();
    let outputs: Vec<&Path> = jobs
        .iter()
        .flat_map(|j| std::iter::once(j.output.as_path()).chain(j.png.as_deref()))
        .collect();
    super::guard::check(&inputs, &outputs)?;
    const TEXTURE: Out = Out {
        option: "-o",
        exts: &["bitmap", "prg"],
        writes: "a texture (load $8000)",
    };
    const PNG: Out = Out {
        option: "--png",
        exts: &["png"],
        writes: "a PNG of the texture",
    };
    // --decode writes a PNG to -o; a texture is made from a picture
    // without it.
    const DECODED: Out = Out {
        option: "-o",
        exts: &["png"],
        writes: "a PNG picture",
    };
    const DITHERED: Out = Out {
        option: "without --decode, crazy-tools dither PICTURE -o",
        ..names::DITHER
    };
    const STAMP: Out = Out {
        option: "--stamp",
        exts: &["options"],
        writes: "what decides a texture, its options",
    };
    for j in jobs {
        match out_ext {
            "png" => names::output(&DECODED, &j.output, &[DITHERED])?,
            "options" => names::output(&STAMP, &j.output, &[TEXTURE, PNG])?,
            _ => names::output(&TEXTURE, &j.output, &[PNG, STAMP])?,
        }
        names::optional(&PNG, j.png.as_deref(), &[TEXTURE])?;
    }
    Ok(())
}

/// The options of each job's input from the list at `list_path`: its
/// line's, or the default line's. An input that is not there is an error
/// naming it; one the list names no line for, an input error naming both.
fn list_options(list: &TextureList, list_path: &Path, jobs: &[Job]) -> Result<Vec<Options>> {
    jobs.iter()
        .map(|j| {
            let input = j
                .input
                .canonicalize()
                .map_err(|e| crazy_tools::Error::io(&j.input, e))?;
            let n = list
                .files
                .iter()
                .find(|(_, f)| f.canonicalize().is_ok_and(|f| f == input))
                .map(|(n, _)| *n)
                .ok_or_else(|| {
                    crazy_tools::Error::input(
                        list_path,
                        match list.folder.as_os_str().is_empty() {
                            true => format!("names no line for {}", j.input.display()),
                            false => format!(
                                "names no line for {} (paths in a list are relative to the list's folder, {}/)",
                                j.input.display(),
                                list.folder.display()
                            ),
                        },
                    )
                })?;
            Ok(list.options.get(&n).map(|(o, _)| *o).unwrap_or_default())
        })
        .collect()
}

/// The list of `--options-from` and every picture it names are inputs: no
/// output of `jobs` may land on one (one the run does not read included).
fn check_list(list_path: &Path, list: &TextureList, jobs: &[Job]) -> Result<()> {
    let outputs: Vec<&Path> = jobs
        .iter()
        .flat_map(|j| std::iter::once(j.output.as_path()).chain(j.png.as_deref()))
        .collect();
    let mut inputs = vec![list_path];
    inputs.extend(list.files.values().map(PathBuf::as_path));
    super::guard::check(&inputs, &outputs)
}

/// `dither --options-from LIST --stamp PATH`: each input's options, in
/// one spelling and a line end, to its stamp; only the stamps whose bytes
/// change are written (all of them or none), so the others keep their time.
fn stamps(a: &DitherArgs, stamp: &Path, list_path: &Path, ctx: &Ctx) -> Result<()> {
    let jobs = plan(a, "--stamp", stamp, "options")?;
    check_jobs(&jobs, "options")?;
    let list = TextureList::read(list_path)?;
    check_list(list_path, &list, &jobs)?;
    let options = list_options(&list, list_path, &jobs)?;
    let mut changed = Vec::new();
    for (j, o) in jobs.iter().zip(&options) {
        let bytes = format!("{o}\n").into_bytes();
        let same = j.output.as_os_str() != super::STDOUT && io::unchanged(&j.output, &bytes);
        ctx.note(format_args!(
            "{} -> {} ({o}{})",
            j.input.display(),
            j.output.display(),
            if same { ", unchanged" } else { "" }
        ));
        if !same {
            changed.push((j.output.clone(), bytes));
        }
    }
    super::write_outputs(&changed)
}

/// Runs `crazy-tools dither`.
pub fn run(a: DitherArgs, ctx: &Ctx) -> Result<()> {
    let s = a.settings()?;
    if let (Some(stamp), Some(list)) = (&a.stamp, &a.options_from) {
        return stamps(&a, stamp, list, ctx);
    }
    // clap requires -o without --stamp.
    let output = a.output.clone().ok_or_else(|| usage("-o names the output"))?;
    if a.decode {
        if a.png.is_some() {
            return Err(usage("--decode writes the PNG to -o; --png is not used with it"));
        }
        let jobs = plan(&a, "-o", &output, "png")?;
        check_jobs(&jobs, "png")?;
        return for_each(&jobs, ctx, |j| {
            let tex = io::read_texture(&j.input)?;
            super::write_outputs(&[(j.output.clone(), encode_png(&tex.to_rgb(&s.pens)))])?;
            ctx.note(format_args!("{} -> {}", j.input.display(), j.output.display()));
            Ok(())
        });
    }
    let jobs = plan(&a, "-o", &output, "bitmap")?;
    check_jobs(&jobs, "bitmap")?;
    // Each job's mode: the list's line for its input, or the options.
    let modes: Vec<Mode> = match &a.options_from {
        None => vec![s.mode; jobs.len()],
        Some(list_path) => {
            let list = TextureList::read(list_path)?;
            check_list(list_path, &list, &jobs)?;
            list_options(&list, list_path, &jobs)?
                .iter()
                // The list's parser checked that they fit together.
                .map(|o| o.mode().unwrap_or(s.mode))
                .collect()
        }
    };
    let mode_of = |j: &Job| modes[jobs.iter().position(|k| std::ptr::eq(k, j)).unwrap_or(0)];
    let seed = matches!(s.mode, Mode::Seed(_));
    let alpha = if seed {
        Alpha::Ignore
    } else {
        Alpha::Over(s.pens[0])
    };
    // The searches' tables from an earlier process's file, when there is
    // one (cli::tables), and written for the next when there was not.
    let searches: Vec<Search> = modes
        .iter()
        .filter_map(|m| match m {
            Mode::Dbs(s) => Some(*s),
            _ => None,
        })
        .collect();
    let tables = super::tables::Tables::open(&searches, ctx);
    let done = for_each(&jobs, ctx, |j| {
        let src = read_picture(&j.input, a.fit, alpha)?;
        let settings = Settings {
            mode: mode_of(j),
            pens: s.pens,
        };
        let tex = dith::dither(&src, &settings);
        let mut files = vec![(j.output.clone(), texture_file_bytes(&tex))];
        if let Some(p) = &j.png {
            files.push((p.clone(), encode_png(&tex.to_rgb(&s.pens))));
        }
        super::write_outputs(&files)?;
        ctx.note(format_args!(
            "{} -> {} ({}{})",
            j.input.display(),
            j.output.display(),
            mode_of(j).name(),
            if seed { ", compat seed" } else { "" }
        ));
        Ok(())
    });
    tables.keep(ctx);
    done
}

/// Runs `f` on every job in parallel. Every job is attempted; outputs of the
/// ones that succeed are complete; the failure reported is that of the first
/// failing input in command-line order, so the message does not depend on
/// thread timing.
fn for_each(jobs: &[Job], ctx: &Ctx, f: impl Fn(&Job) -> Result<()> + Sync) -> Result<()> {
    let bar = ctx
        .bar(jobs.len() as u64, "{bar:40} {pos}/{len} {wide_msg}")
        .filter(|_| jobs.len() > 1);
    let step = |j: &Job| {
        let r = f(j);
        if let Some(b) = &bar {
            b.set_message(j.input.display().to_string());
            b.inc(1);
        }
        r
    };
    // One input: no thread pool to start (it costs a millisecond).
    let results: Vec<Result<()>> = if jobs.len() == 1 {
        jobs.iter().map(step).collect()
    } else {
        jobs.par_iter().map(step).collect()
    };
    if let Some(b) = bar {
        b.finish_and_clear();
    }
    let failed = results.iter().filter(|r| r.is_err()).count();
    match results.into_iter().find_map(|r| r.err()) {
        Some(e) if failed > 1 => {
            ctx.note(format_args!(
                "{failed} of {} inputs failed; the first:",
                jobs.len()
            ));
            Err(e)
        }
        Some(e) => Err(e),
        None => Ok(()),
    }
}
