//! `crazy-tools disk`.

use super::args::ColourArgs;
use super::{Ctx, Result, names};
use clap::Args;
use crazy_tools::c64::disk_image::{self, Format};
use crazy_tools::dither::Settings;
use crazy_tools::map::MapSize;
use crazy_tools::scene::{Scene, Sources};
use crazy_tools::{disk, io};
use std::path::{Path, PathBuf};

const DISK_HELP: &str = "\
The disk holds, in this order: <map>.map and <map>.key (the bytes mapmake
writes; a map wider or taller than 64 adds <map>.rows, the row table for
$5e00, and one past $cfff, with --rom-out, its parts <map>.mpd and
<map>.mpe for $d000 and $e000: docs/formats.md), each texture of the list
in number order as <picture>.bitmap (from --built DIR when the pipeline made
it, else dithered with the list line's options), then each --add file under its own stem. Names are PETSCII as a
cross-assembler stores lowercase text, at most 16 characters.

The format follows -o's extension. A .d64 (1541) holds 664 blocks: a texture
takes 26, a map up to 64x64 17 and its key 2, so 24 textures; a .d81 (1581,
as CMD FD and SD2IEC drives read it) holds 3,160, the demo's 40 textures and
more.

Examples:
  crazy-tools disk maps/arena1.textures --map maps/arena1.txt \\
      -s maps/arena1.sym --built out/textures -o out/arena1.d81 \\
      --slang out/loadgfx.s
  crazy-tools disk maps/arena1.textures --map out/arena1.map \\
      --add out/frame.prg -o arena1.d81     (the key: out/arena1.key)";

/// Arguments of `crazy-tools disk`.
#[derive(Debug, Args)]
#[command(after_long_help = DISK_HELP)]
#[command(
    override_usage = "crazy-tools disk [OPTIONS] <list> --map <file> -o <file>\n       \
                      crazy-tools disk [OPTIONS] <list> --map <text map> -s <file> -o <file>"
)]
pub struct DiskArgs {
    /// Texture list (NUMBER PATH [OPTIONS] lines): the textures, in number order
    #[arg(value_name = "list")]
    pub list: PathBuf,
    /// The map: a .map file, or a text map with --symbols
    #[arg(long, value_name = "file")]
    pub map: PathBuf,
    /// Symbol table: compile the text --map as mapmake does
    #[arg(short, long, value_name = "file", conflicts_with = "key")]
    pub symbols: Option<PathBuf>,
    /// The key file [default: the map's name with .key]
    #[arg(short, long, value_name = "file")]
    pub key: Option<PathBuf>,
    /// Map size in squares [default: the text's, or a .map's, from its key]
    #[arg(long, value_name = "WxH")]
    pub size: Option<MapSize>,
    /// A map over 4,096 bytes: let it run past $cfff, for a game that switches ROM and I/O out at $d000-$ffff
    #[arg(long)]
    pub rom_out: bool,
    /// Folder of the pipeline's .bitmaps: a listed picture is taken from DIR/<stem>.bitmap when there
    #[arg(long, value_name = "dir")]
    pub built: Option<PathBuf>,
    /// A program file to put on the disk too, under its stem (repeatable)
    #[arg(long, value_name = "file.prg")]
    pub add: Vec<PathBuf>,
    /// Write the disk image: a 1541 .d64 (664 blocks) or a 1581 .d81 (3,160), by its extension
    #[arg(short, long, value_name = "file")]
    pub output: PathBuf,
    /// Write the Slang that loads this disk: InitMap() and LoadGfx()
    #[arg(long, value_name = "file")]
    pub slang: Option<PathBuf>,
    /// The disk's name, at most 16 characters [default: the map's stem]
    #[arg(long, value_name = "text")]
    pub name: Option<String>,
    /// The disk's two-character ID
    #[arg(long, value_name = "xy", default_value = "ct")]
    pub id: String,
    #[command(flatten)]
    pub colours: ColourArgs,
    #[command(flatten)]
    pub jobs: super::args::Jobs,
}

/// What `--add` takes: files that start with their load address (the
/// formats this tool writes, and any program). Anything else (a photo, a
/// text) would go on the disk as a program that loads its first two bytes
/// as an address.
const ADDABLE: [&str; 6] = ["prg", "bitmap", "map", "key", "koa", "kla"];

/// The Slang that loads the disk.
const SLANG: names::Out = names::Out {
    option: "--slang",
    exts: &["s"],
    writes: "Slang source",
};

/// What a name `disk` refuses may be meant for: the disk (`--slang
/// x.d64`), the Slang (`-o x.s`), a frame or the map from above (`-o
/// x.png`, which the disk has no picture for), or a texture.
const DISK_OTHERS: [names::Out; 5] = [
    names::Out {
        option: "-o",
        exts: &["d64", "d81"],
        writes: "the disk image",
    },
    SLANG,
    names::Out {
        option: "crazy-tools preview --map MAP ... -o",
        exts: &["png"],
        writes: "a frame of the scene",
    },
    names::Out {
        option: "crazy-tools mapmake TEXT -s SYMBOLS --textures LIST --png",
        exts: &["png"],
        writes: "the map from above",
    },
    names::DITHER,
];

/// Runs `crazy-tools disk`.
pub fn run(a: DiskArgs, ctx: &Ctx) -> Result<()> {
    let sources = Sources {
        map: a.map.clone(),
        key: a.key.clone(),
        symbols: a.symbols.clone(),
        size: a.size,
        list: Some(a.list.clone()),
        overrides: Vec::new(),
        built: a.built.clone(),
    };
    let Some(format) = Format::of_name(&a.output) else {
        return Err(super::usage(format!(
            "-o {}: the format comes from the name: .d64 for a 1541 disk, .d81 for a 1581{}",
            a.output.display(),
            names::hint("-o", &a.output, &DISK_OTHERS)
        )));
    };
    let scene = Scene::open(&sources)?;
    crazy_tools::map::check_fits(&scene.map_path, scene.map.size, a.rom_out)?;
    let mut inputs = scene.inputs();
    inputs.extend(a.add.iter().cloned());
    let outputs: Vec<PathBuf> = std::iter::once(a.output.clone()).chain(a.slang.clone()).collect();
    {
        let i: Vec<&Path> = inputs.iter().map(PathBuf::as_path).collect();
        let o: Vec<&Path> = outputs.iter().map(PathBuf::as_path).collect();
        super::guard::check(&i, &o)?;
    }
    names::optional(&SLANG, a.slang.as_deref(), &DISK_OTHERS)?;
    for p in &a.add {
        if !ADDABLE.contains(&names::extension(p).as_str()) {
            return Err(super::usage(format!(
                "--add {}: --add takes C64 files that start with their load address, named {}",
                p.display(),
                ADDABLE.map(|e| format!(".{e}")).join(", ")
            )));
        }
    }
    let added: Vec<(PathBuf, Vec<u8>)> = a
        .add
        .iter()
        .map(|p| io::read(p).map(|b| (p.clone(), b)))
        .collect::<std::result::Result<_, _>>()?;
    let settings = Settings {
        pens: a.colours.rgb(),
        ..Settings::default()
    };
    let entries = disk::entries(&scene, &added, &settings)?;
    let name = a.name.clone().unwrap_or_else(|| {
        a.map
            .file_stem()
            .map(|s| s.to_string_lossy().into_owned())
            .unwrap_or_default()
    });
    let image = disk::image(&scene, &entries, format, &name, &a.id)?;
    let mut files = vec![(a.output.clone(), image)];
    if let Some(s) = &a.slang {
        files.push((s.clone(), disk::slang(&entries).into_bytes()));
    }
    super::write_outputs(&files)?;
    let blocks: usize = entries.iter().map(|e| disk_image::blocks(e.bytes.len())).sum();
    ctx.note(format_args!(
        "{} files, {blocks} blocks, {} blocks free",
        entries.len(),
        format.free_on_empty() - blocks
    ));
    Ok(())
}
