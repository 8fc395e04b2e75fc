//! `crazy-tools mapmake`.

use super::{Ctx, Result, hint, usage};
use clap::Args;
use crazy_tools::error::Problem;
use crazy_tools::map::{self, CompileOptions, Key, Map, MapSize, SymbolTable};
use crazy_tools::{Error, io};
use std::path::PathBuf;

const MAPMAKE_HELP: &str = "\
Examples:
  crazy-tools mapmake maps/arena1.txt --symbols maps/arena1.sym -o out/arena1.map
  crazy-tools mapmake --decompile out/arena1.map -o arena1.txt   (writes arena1.sym too)
Makefile:
  out/arena1.map: maps/arena1.txt maps/arena1.sym
  \tcrazy-tools mapmake $< --symbols maps/arena1.sym -o $@";

/// Arguments of `crazy-tools mapmake`.
#[derive(Debug, Args)]
#[command(after_help = MAPMAKE_HELP)]
pub struct MapmakeArgs {
    /// Text map (with --decompile: a .map file)
    #[arg(value_name = "map")]
    pub input: PathBuf,
    /// Symbol table (with --decompile: where to write it) [default: <output>.sym]
    #[arg(short, long, value_name = "file")]
    pub symbols: Option<PathBuf>,
    /// Output .map file (with --decompile: the text map)
    #[arg(short, long, value_name = "file")]
    pub output: PathBuf,
    /// Key file to write (with --decompile: to read) [default: <map>.key]
    #[arg(short, long, value_name = "file")]
    pub key: Option<PathBuf>,
    /// Map size in squares, up to 128x128
    #[arg(long, value_name = "WxH", default_value = "64x64")]
    pub size: MapSize,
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
    #[arg(long)]
    pub decompile: bool,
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
    let key_path = a.key.clone().unwrap_or_else(|| a.output.with_extension("key"));
    let mut inputs = vec![a.input.as_path(), symbols_path.as_path()];
    inputs.extend(a.textures.as_deref());
    super::guard::check(&inputs, &[&a.output, &key_path])?;
    let table = SymbolTable::parse(&symbols_path, &io::read_text(&symbols_path)?)?;
    let text = io::read_text(&a.input)?;
    let opt = CompileOptions {
        size: a.size,
        allow_open_border: a.allow_open_border,
    };
    let c = hint(map::compile(&a.input, &text, &table, opt), |p| match p {
        Problem::LineCount { .. } => Some("--size WxH for other sizes"),
        Problem::OpenBorder(_) => Some("--allow-open-border to accept"),
        _ => None,
    })?;
    let mut warnings: Vec<String> = c
        .warnings
        .iter()
        .map(|w| format!("{}: {}", symbols_path.display(), w.msg))
        .collect();
    if let Some(list_path) = &a.textures {
        let list = io::read_texture_list(list_path)?;
        for s in &table.symbols {
            for (side, t) in [("x", s.x_texture), ("y", s.y_texture)] {
                if !list.files.contains_key(&t) {
                    warnings.push(format!(
                        "{}:{}: texture {t} ({side} side of {}) has no file in {}",
                        symbols_path.display(),
                        s.line,
                        map::symbols::show(s.ch),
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
    io::write_all(&[
        (a.output.clone(), c.map.to_prg().to_bytes()),
        (key_path.clone(), c.key.to_prg().to_bytes()),
    ])?;
    ctx.note(format_args!(
        "{} -> {} and {} ({}x{})",
        a.input.display(),
        a.output.display(),
        key_path.display(),
        a.size.w,
        a.size.h
    ));
    Ok(())
}

fn decompile(a: MapmakeArgs, ctx: &Ctx) -> Result<()> {
    let key_path = a.key.clone().unwrap_or_else(|| a.input.with_extension("key"));
    let sym_path = a
        .symbols
        .clone()
        .unwrap_or_else(|| a.output.with_extension("sym"));
    super::guard::check(&[&a.input, &key_path], &[&a.output, &sym_path])?;
    let map = Map::from_file_bytes(&a.input, &io::read(&a.input)?, a.size)?;
    let key = Key::from_file_bytes(&key_path, &io::read(&key_path)?)?;
    let (text, table) = map::decompile(&a.input, &key_path, &map, &key)?;
    io::write_all(&[
        (a.output.clone(), text.into_bytes()),
        (sym_path.clone(), table.to_text().into_bytes()),
    ])?;
    if !map.border_gaps().is_empty() {
        ctx.note("the map's border is open: compile it back with --allow-open-border");
    }
    ctx.note(format_args!(
        "{} -> {} and {}",
        a.input.display(),
        a.output.display(),
        sym_path.display()
    ));
    Ok(())
}
