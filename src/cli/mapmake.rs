//! `crazy-tools mapmake`.

use super::args::{ColourArgs, pose_of, position, theta};
use super::names::Out;
use super::{Ctx, Result, hint, names, usage};
use clap::Args;
use crazy_tools::c64::{KEY_LOAD, MAP_LOAD};
use crazy_tools::dither::Settings;
use crazy_tools::error::Problem;
use crazy_tools::map::{self, CompileOptions, Key, Map, MapSize, SymbolTable};
use crazy_tools::minimap::{Minimap, averages, wall_textures};
use crazy_tools::raycast::Camera;
use crazy_tools::textures::TextureList;
use crazy_tools::{Error, io, scene};
use std::path::PathBuf;

const MAPMAKE_HELP: &str = "\
Examples:
  crazy-tools mapmake maps/arena1.txt -s maps/arena1.sym -o out/arena1.map
      (writes out/arena1.key too: --key-out names it)
  crazy-tools mapmake --decompile out/arena1.map -o arena1.txt
      (reads out/arena1.key, writes arena1.sym too)
  crazy-tools mapmake --decompile a.map -k a.key -o a.txt --symbols-out a.sym
  crazy-tools mapmake maps/arena1.txt -s maps/arena1.sym \\
      --textures maps/arena1.textures --png arena1-map.png  (the map from above)
Makefile:
  out/arena1.map: maps/arena1.txt maps/arena1.sym
  \tcrazy-tools mapmake $< --symbols maps/arena1.sym -o $@";

/// The map compiled (`-o`).
const MAP: Out = Out {
    option: "-o",
    exts: &["map", "prg"],
    writes: "the map (load $c000)",
};
/// Its key.
const KEY: Out = Out {
    option: "--key-out",
    exts: &["key", "prg"],
    writes: "the key (load $5000)",
};
/// The map from above.
const MINIMAP: Out = Out {
    option: "--png",
    exts: &["png"],
    writes: "the map from above (with --textures LIST)",
};
/// What compiling writes, and the text map decompiling does (for `-o
/// r.txt`).
const COMPILED: [Out; 4] = [
    MAP,
    KEY,
    MINIMAP,
    Out {
        option: "crazy-tools mapmake --decompile MAP -o",
        exts: &["txt"],
        writes: "the text map of a .map",
    },
];
/// The text map decompiled (`-o` with `--decompile`).
const TEXT: Out = Out {
    option: "-o",
    exts: &["txt"],
    writes: "the text map",
};
/// What decompiling writes, and the map compiling does (for `-o x.map`).
const DECOMPILED: [Out; 3] = [
    TEXT,
    Out {
        option: "--symbols-out",
        exts: &["sym", "txt"],
        writes: "the symbol table",
    },
    Out {
        option: "without --decompile, crazy-tools mapmake TEXT -s SYMBOLS -o",
        exts: &["map", "prg"],
        writes: "the map",
    },
];

/// Arguments of `crazy-tools mapmake`.
#[derive(Debug, Args)]
#[command(after_long_help = MAPMAKE_HELP)]
pub struct MapmakeArgs {
    /// Text map (with --decompile: a .map file)
    #[arg(value_name = "map")]
    pub input: PathBuf,
    /// Symbol table to read
    #[arg(short, long, value_name = "file", conflicts_with = "decompile")]
    pub symbols: Option<PathBuf>,
    /// Output .map file (with --decompile: the text map)
    #[arg(short, long, value_name = "file", required_unless_present = "png")]
    pub output: Option<PathBuf>,
    /// The key file to write [default: <output>.key]
    #[arg(long, value_name = "file", conflicts_with = "decompile")]
    pub key_out: Option<PathBuf>,
    /// With --decompile: the key file to read [default: <map>.key]; -k reads a key in every command
    #[arg(short, long, value_name = "file", alias = "key-in")]
    pub key: Option<PathBuf>,
    /// With --decompile: the symbol table to write [default: <output>.sym]
    #[arg(long, value_name = "file", requires = "decompile")]
    pub symbols_out: Option<PathBuf>,
    /// With --decompile: replace outputs that exist (never a source: the guard still refuses inputs)
    #[arg(long, requires = "decompile")]
    pub force: bool,
    /// Map size in squares, 3..128 a side [default: the text's lines and their length; a .map's, from its key]
    #[arg(long, value_name = "WxH")]
    pub size: Option<MapSize>,
    /// A map over 4,096 bytes: let it run past $cfff, for a game that switches ROM and I/O out at $d000-$ffff
    #[arg(long, conflicts_with = "decompile")]
    pub rom_out: bool,
    /// Accept empty squares on the map's outer ring
    #[arg(long)]
    pub allow_open_border: bool,
    /// Texture list (NUMBER PATH lines): warn about textures it lacks
    #[arg(long, value_name = "list")]
    pub textures: Option<PathBuf>,
    /// Treat warnings as errors
    #[arg(long)]
    pub deny_warnings: bool,
    /// Turn a .map and .key back into a text map and symbol table
    #[arg(long, conflicts_with = "png")]
    pub decompile: bool,
    /// Draw the map from above as a PNG: squares in their textures' average colour (needs --textures)
    #[arg(long, value_name = "file", requires = "textures")]
    pub png: Option<PathBuf>,
    /// Pixels per square in --png
    #[arg(long, value_name = "n", default_value_t = 8, value_parser = clap::value_parser!(u32).range(1..=64), requires = "png")]
    pub square: u32,
    /// The player marked in --png, in squares X,Y [default: the seed's 2,3.94921875]
    #[arg(long, value_name = "X,Y", allow_hyphen_values = true, value_parser = position, requires = "png")]
    pub pos: Option<(f64, f64)>,
    /// The look direction marked in --png, 0..63
    #[arg(long, value_name = "t", default_value_t = 16, allow_negative_numbers = true, value_parser = theta, requires = "png")]
    pub theta: u8,
    /// Folder of the pipeline's .bitmaps for --png: a listed PNG is read from DIR/<stem>.bitmap when there
    #[arg(long, value_name = "dir", requires = "png")]
    pub built: Option<PathBuf>,
    #[command(flatten)]
    pub colours: ColourArgs,
    #[command(flatten)]
    pub jobs: super::args::Jobs,
}

/// Runs `crazy-tools mapmake`.
pub fn run(a: MapmakeArgs, ctx: &Ctx) -> Result<()> {
    if a.decompile {
        return decompile(a, ctx);
    }
    let symbols_path = a
        .symbols
        .clone()
        .ok_or_else(|| usage("mapmake needs --symbols FILE (the symbol table)"))?;
    if let Some(k) = &a.key {
        return Err(usage(format!(
            "-k {}: -k names a key to read (with --decompile), as in every command; the key mapmake writes is --key-out FILE [default: <output>.key]",
            k.display()
        )));
    }
    let key_path = a
        .key_out
        .clone()
        .or_else(|| a.output.as_ref().map(|o| o.with_extension("key")));
    let text = io::read_text(&a.input)?;
    let size = match a.size {
        Some(s) => s,
        None => MapSize::of_text(&a.input, &text)?,
    };
    // Only a map file can overrun $cfff: the map from above (--png) alone
    // is drawn at any size.
    if a.output.is_some() {
        map::check_fits(&a.input, size, a.rom_out)?;
    }
    // A map outside the seed's 64x64 array brings the row table Crazy finds
    // its rows by, beside the map.
    let rows_path = match (&a.output, map::row_table(size)) {
        (Some(o), Some(_)) => Some(o.with_extension("rows")),
        _ => None,
    };
    // The list's pictures and the pipeline's .bitmaps for them are inputs
    // too: no output may land on one.
    let listed: Vec<PathBuf> = match &a.textures {
        Some(p) => {
            let list = TextureList::parse(p, &io::read_text(p)?)?;
            let files: Vec<PathBuf> = list.files.values().cloned().collect();
            let built = files
                .iter()
                .filter_map(|f| scene::built_bitmap(a.built.as_deref(), f))
                .collect::<Vec<_>>();
            files.into_iter().chain(built).collect()
        }
        None => Vec::new(),
    };
    let mut inputs = vec![a.input.as_path(), symbols_path.as_path()];
    inputs.extend(a.textures.as_deref());
    inputs.extend(listed.iter().map(PathBuf::as_path));
    let outputs: Vec<&std::path::Path> = [&a.output, &key_path, &rows_path, &a.png]
        .into_iter()
        .flatten()
        .map(PathBuf::as_path)
        .collect();
    super::guard::check(&inputs, &outputs)?;
    names::optional(&MAP, a.output.as_deref(), &COMPILED)?;
    names::optional(&KEY, key_path.as_deref(), &COMPILED)?;
    names::optional(&MINIMAP, a.png.as_deref(), &COMPILED)?;
    let table = SymbolTable::parse(&symbols_path, &io::read_text(&symbols_path)?)?;
    let opt = CompileOptions {
        size,
        allow_open_border: a.allow_open_border,
    };
    let c = hint(map::compile(&a.input, &text, &table, opt), |p| match p {
        Problem::LineCount { .. } => Some("the size is --size's; without it, the text's"),
        Problem::OpenBorder(_) => Some("--allow-open-border to accept"),
        _ => None,
    })?;
    let mut warnings: Vec<String> = c
        .warnings
        .iter()
        .map(|w| format!("{}: {}", symbols_path.display(), w.msg))
        .collect();
    if let Some(list_path) = &a.textures {
        let list = TextureList::read(list_path)?;
        for s in &table.symbols {
            for (side, t) in [("x", s.x_texture), ("y", s.y_texture)] {
                if !list.files.contains_key(&t) {
                    warnings.push(format!(
                        "{}:{}: texture {t} ({side} side of {}) has no file in {}",
                        symbols_path.display(),
                        s.line,
                        crazy_tools::error::show_char(s.ch),
                        list_path.display()
                    ));
                }
            }
        }
    }
    if a.deny_warnings && !warnings.is_empty() {
        return Err(Error::input(
            &symbols_path,
            format!(
                "{} warning{} with --deny-warnings; the first: {}",
                warnings.len(),
                if warnings.len() == 1 { "" } else { "s" },
                warnings[0]
            ),
        )
        .into());
    }
    for w in &warnings {
        eprintln!("crazy-tools: warning: {w}");
    }
    let mut out = Vec::new();
    if let Some(o) = &a.output {
        out.push((o.clone(), c.map.to_prg().to_bytes()));
    }
    if let Some(k) = &key_path
        && a.output.is_some()
    {
        out.push((k.clone(), c.key.to_prg().to_bytes()));
    }
    if let (Some(r), Some(table)) = (&rows_path, map::row_table(size)) {
        out.push((r.clone(), table.to_bytes()));
    }
    if let Some(p) = &a.png {
        out.push((p.clone(), map_picture(&a, &c.map, &c.key, &symbols_path)?));
    }
    super::write_outputs(&out)?;
    ctx.note(format_args!(
        "{} -> {} ({}x{})",
        a.input.display(),
        out.iter()
            .map(|(p, _)| p.display().to_string())
            .collect::<Vec<_>>()
            .join(", "),
        size.w,
        size.h
    ));
    Ok(())
}

/// `--png`: the map from above, each wall square in its textures' average
/// colour, the player at --pos/--theta.
fn map_picture(a: &MapmakeArgs, map: &Map, key: &Key, symbols_path: &std::path::Path) -> Result<Vec<u8>> {
    let list_path = a.textures.as_ref().expect("clap requires --textures with --png");
    let list = TextureList::read(list_path)?;
    let mut needed = wall_textures(map, key);
    needed.retain(|t| list.files.contains_key(t));
    let pens = a.colours.rgb();
    let settings = Settings {
        pens,
        ..Settings::default()
    };
    let textures = scene::load_textures(
        &needed,
        &list.files,
        &list.modes(),
        a.built.as_deref(),
        symbols_path,
        &settings,
    )
    .map_err(|e| list.explain(e))?;
    let averages = averages(&textures, &needed, &pens);
    let pic = Minimap::new(map, key, &averages, &pens, a.square as usize);
    let pose = pose_of(a.pos, Some(a.theta));
    let mut canvas = pic.canvas.clone();
    pic.mark(&mut canvas, (0, 0), pose, &Camera::default(), &[]);
    Ok(io::encode_png(&canvas.to_rgb(&pic.palette)))
}

fn decompile(a: MapmakeArgs, ctx: &Ctx) -> Result<()> {
    let output = a.output.clone().expect("clap requires -o without --png");
    let key_path = a.key.clone().unwrap_or_else(|| a.input.with_extension("key"));
    let sym_path = a
        .symbols_out
        .clone()
        .unwrap_or_else(|| output.with_extension("sym"));
    super::guard::check(&[&a.input, &key_path], &[&output, &sym_path])?;
    names::output(&TEXT, &output, &DECOMPILED)?;
    names::output(&DECOMPILED[1], &sym_path, &DECOMPILED)?;
    // A decompiled map and table are new text: they never replace a file a
    // person may have written by hand, unless asked to.
    if !a.force
        && let Some(there) = [&output, &sym_path].into_iter().find(|p| p.exists())
    {
        return Err(usage(format!(
            "{} exists: --decompile does not replace a file (a hand-written map or table) without --force",
            there.display()
        )));
    }
    // Each read no further than one byte past its longest.
    let length = |p: &Problem| match p {
        Problem::WrongLength { .. } | Problem::TooLong { .. } => Some(super::args::MAP_LENGTH_HINT),
        _ => None,
    };
    let bytes = hint(
        io::read_c64(&a.input, MAP_LOAD, map::MAX_MAP_FILE_BYTES, false),
        length,
    )?;
    let key = Key::from_file_bytes(
        &key_path,
        &io::read_c64(&key_path, KEY_LOAD, map::KEY_FILE_BYTES, true)?,
    )?;
    let size = key.size_for(&key_path, a.size)?;
    let map = hint(Map::from_file_bytes(&a.input, &bytes, size), length)?;
    let (text, table) = map::decompile(&a.input, &key_path, &map, &key)?;
    super::write_outputs(&[
        (output.clone(), text.into_bytes()),
        (sym_path.clone(), table.to_text().into_bytes()),
    ])?;
    if !map.border_gaps().is_empty() {
        ctx.note("the map's border is open: compile it back with --allow-open-border");
    }
    ctx.note(format_args!(
        "{} -> {} and {}",
        a.input.display(),
        output.display(),
        sym_path.display()
    ));
    Ok(())
}
