//! `crazy-tools site`: the world as a static web page (docs/site.md).

use super::args::{ColourArgs, pose_of, position, theta};
use super::serve::{self, watch};
use super::{Ctx, Result, usage};
use clap::Args;
use crazy_tools::dither::Settings;
use crazy_tools::io;
use crazy_tools::map::MapSize;
use crazy_tools::scene::{Scene, Sources};
use crazy_tools::site;
use std::borrow::Cow;
use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::sync::atomic::AtomicU64;
use std::time::SystemTime;

const SITE_HELP: &str = "\
The folder: index.html, crazy.js, crazy.wasm (the engine, raycaster and
blaster as preview and walk run them; this program carries it), and world/:
the map, the key and every texture of the list as the C64 loads them, with
world.txt naming them. Serve it with any static file server, or
`crazy-tools serve DIR`; or give --serve to serve it from here once built
(as serve does), and --watch too to build it again, from this same command
line, when the map, the key or symbol table, the texture list, a picture or
the --wasm module changes: the page reloads itself (it asks /_watch for the
build's number). A failed build is reported here and the page keeps the
last good one.

On the page: arrows or WASD walk and turn as walk's joystick does (25 frames
a second), M shows the map from above, E the next engine, P stops the clock.
The URL's fragment sets the view: #pos=X,Y&theta=T, #keys=F6 L3 (walk's
script, played from the pose), &scale=N, &engine=NAME, &map, &still, &bare.

Examples:
  crazy-tools site maps/arena1.textures --map out/arena1.map \\
      --built out/textures -o out/site      (the key: out/arena1.key)
  crazy-tools serve out/site        (then open http://127.0.0.1:8064/)
  crazy-tools site maps/arena1.textures --map maps/arena1.txt \\
      -s maps/arena1.sym -o out/site --serve --watch";

/// Arguments of `crazy-tools site`.
#[derive(Debug, Args)]
#[command(after_long_help = SITE_HELP)]
#[command(
    override_usage = "crazy-tools site [OPTIONS] <list> --map <file> -o <dir>\n       \
                      crazy-tools site [OPTIONS] <list> --map <text map> -s <file> -o <dir>\n       \
                      crazy-tools site ... -o <dir> --serve [--port <n>] [--watch]"
)]
pub struct SiteArgs {
    /// Texture list (NUMBER PATH [OPTIONS] lines, animate lines)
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
    /// Map size in squares [default: the text's, or the one a .map's key holds]
    #[arg(long, value_name = "WxH")]
    pub size: Option<MapSize>,
    /// Folder of the pipeline's .bitmaps: a listed picture is taken from DIR/<stem>.bitmap when there
    #[arg(long, value_name = "dir")]
    pub built: Option<PathBuf>,
    /// Where the page starts, in map squares, X,Y [default: the seed's 2,3.94921875]
    #[arg(long, value_name = "X,Y", allow_hyphen_values = true, value_parser = position)]
    pub pos: Option<(f64, f64)>,
    /// The start's look direction, 0..63 [default: 16, north]
    #[arg(long, value_name = "t", allow_negative_numbers = true, value_parser = theta)]
    pub theta: Option<u8>,
    #[command(flatten)]
    pub colours: ColourArgs,
    #[command(flatten)]
    pub jobs: super::args::Jobs,
    /// The page's engine module, for one rebuilt from web/ [default: the one built into this
    /// program]
    #[arg(long, value_name = "file.wasm")]
    pub wasm: Option<PathBuf>,
    /// The folder to write the site into
    #[arg(short, long, value_name = "dir")]
    pub output: PathBuf,
    /// Then serve the folder on 127.0.0.1, as `crazy-tools serve` does
    #[arg(long)]
    pub serve: bool,
    /// With --serve: the port (0: any free one; the line printed names it) [default: 8064]
    #[arg(long, value_name = "n", requires = "serve")]
    pub port: Option<u16>,
    /// With --serve: build again when a file read changes, and reload the page
    #[arg(long, requires = "serve")]
    pub watch: bool,
}

/// The page's engine: the `web/` crate built for wasm32-unknown-unknown
/// with the `wasm` profile, committed beside this file so that the
/// installed program needs no toolchain target (docs/site.md says why;
/// `.ci/run` builds it again and checks the bytes are these, `make
/// wasm-commit` refreshes it).
pub(super) const ENGINE: &[u8] = include_bytes!("crazy.wasm");

/// Runs `crazy-tools site`: builds, and with `--serve` serves (until
/// stopped), with `--watch` building again on a change.
pub fn run(a: SiteArgs, ctx: &Ctx) -> Result<()> {
    let began = SystemTime::now();
    let inputs = build(&a, ctx)?;
    if !a.serve {
        return Ok(());
    }
    let root = serve::root_of(&a.output)?;
    // What the watch compares against, taken before the address is
    // printed: a change made once a client can know the server is up is a
    // change.
    let seen = watch::first_stamps(&inputs, began);
    let listener = serve::listen(&a.output, a.port.unwrap_or(serve::PORT))?;
    let number = Arc::new(AtomicU64::new(u64::from(a.watch)));
    if a.watch {
        let n = Arc::clone(&number);
        let ctx = Ctx {
            verbose: ctx.verbose,
            progress: false,
        };
        std::thread::spawn(move || {
            watch::watch(inputs, seen, &n, || build(&a, &ctx).map_err(|e| e.to_string()));
        });
    }
    serve::serve(listener, root, number, None);
    Ok(())
}

/// Writes the site; the files it read.
fn build(a: &SiteArgs, ctx: &Ctx) -> Result<Vec<PathBuf>> {
    if a.output.is_file() {
        return Err(usage(format!(
            "-o {} is a file: site writes a folder of files",
            a.output.display()
        )));
    }
    let sources = Sources {
        map: a.map.clone(),
        key: a.key.clone(),
        symbols: a.symbols.clone(),
        size: a.size,
        list: Some(a.list.clone()),
        overrides: Vec::new(),
        built: a.built.clone(),
    };
    let scene = Scene::open(&sources)?;
    let wasm: Cow<[u8]> = match &a.wasm {
        Some(p) => {
            let w = io::read(p)?;
            site::check_wasm(p, &w)?;
            Cow::Owned(w)
        }
        None => Cow::Borrowed(ENGINE),
    };
    let start = pose_of(a.pos, a.theta);
    let settings = Settings {
        pens: a.colours.rgb(),
        ..Settings::default()
    };
    let files: Vec<(PathBuf, Vec<u8>)> = site::files(&scene, start, a.colours.rgb(), &settings, &wasm)?
        .into_iter()
        .map(|(p, b)| (a.output.join(p), b))
        .collect();
    let mut inputs = scene.inputs();
    inputs.extend(a.wasm.clone());
    {
        let i: Vec<&Path> = inputs.iter().map(PathBuf::as_path).collect();
        let o: Vec<&Path> = files.iter().map(|(p, _)| p.as_path()).collect();
        super::guard::check(&i, &o)?;
    }
    super::write_outputs(&files)?;
    ctx.note(format_args!(
        "{} files in {}, the engine {} KiB",
        files.len(),
        a.output.display(),
        wasm.len().div_ceil(1024)
    ));
    Ok(inputs)
}
