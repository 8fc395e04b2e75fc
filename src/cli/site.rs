//! `crazy-tools site`: the world as a static web page (docs/site.md).

use super::args::{ColourArgs, pose_of, position, theta};
use super::{Ctx, Result, usage};
use clap::Args;
use crazy_tools::dither::Settings;
use crazy_tools::io;
use crazy_tools::map::MapSize;
use crazy_tools::scene::{Scene, Sources};
use crazy_tools::site;
use std::ffi::OsString;
use std::path::{Path, PathBuf};

const SITE_HELP: &str = "\
The folder: index.html, crazy.js, crazy.wasm (the engine, raycaster and
blaster as preview and walk run them), and world/: the map, the key and
every texture of the list as the C64 loads them, with world.txt naming them.
Serve it with any static file server, or `crazy-tools serve DIR`.

On the page: arrows or WASD walk and turn as walk's joystick does (25 frames
a second), M shows the map from above, E the next engine, P stops the clock.
The URL's fragment sets the view: #pos=X,Y&theta=T, #keys=F6 L3 (walk's
script, played from the pose), &scale=N, &engine=NAME, &map, &still, &bare.

Examples:
  crazy-tools site maps/arena1.textures --map out/arena1.map -k out/arena1.key \\
      --built out/textures -o out/site
  crazy-tools serve out/site        (then open http://127.0.0.1:8064/)";

/// The file beside the site that says how it was made, for `serve --watch`.
pub const SOURCES_FILE: &str = ".crazy-site";

/// Arguments of `crazy-tools site`.
#[derive(Debug, Args)]
#[command(after_help = SITE_HELP)]
#[command(override_usage = "crazy-tools site [OPTIONS] <list> --map <file> (-s <file> | -k <file>) -o <dir>")]
#[command(group(clap::ArgGroup::new("table").required(true).args(["symbols", "key"])))]
pub struct SiteArgs {
    /// Texture list (NUMBER PATH [OPTIONS] lines, animate lines)
    #[arg(value_name = "list")]
    pub list: PathBuf,
    /// The map: a .map file (with --key), or a text map (with --symbols)
    #[arg(long, value_name = "file")]
    pub map: PathBuf,
    /// Symbol table: compile the text --map as mapmake does
    #[arg(short, long, value_name = "file")]
    pub symbols: Option<PathBuf>,
    /// The key file of a .map --map
    #[arg(short, long, value_name = "file")]
    pub key: Option<PathBuf>,
    /// Map size in squares [default: the text's, or a square .map's]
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
    /// The page's engine module [default: the one cargo built beside this program,
    /// ../wasm32-unknown-unknown/wasm/crazy_web.wasm]
    #[arg(long, value_name = "file.wasm")]
    pub wasm: Option<PathBuf>,
    /// The folder to write the site into
    #[arg(short, long, value_name = "dir")]
    pub output: PathBuf,
}

/// Where `cargo build -p crazy-web --target wasm32-unknown-unknown
/// --profile wasm` puts the module, seen from this program's folder
/// (`target/release`).
const BUILT_WASM: &str = "../wasm32-unknown-unknown/wasm/crazy_web.wasm";

fn default_wasm() -> Option<PathBuf> {
    let exe = std::env::current_exe().ok()?;
    let dir = exe.parent()?;
    [dir.join("crazy.wasm"), dir.join(BUILT_WASM)]
        .into_iter()
        .find(|p| p.is_file())
}

/// Runs `crazy-tools site`.
pub fn run(a: SiteArgs, ctx: &Ctx) -> Result<()> {
    if a.output.is_file() {
        return Err(usage(format!(
            "-o {} is a file: site writes a folder of files",
            a.output.display()
        )));
    }
    let wasm_path = match &a.wasm {
        Some(p) => p.clone(),
        None => default_wasm().ok_or_else(|| {
            usage(
                "no page engine beside this program: build it with `make site` (or `cargo build -p crazy-web \
                 --target wasm32-unknown-unknown --profile wasm`), or name it with --wasm FILE",
            )
        })?,
    };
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
    let wasm = io::read(&wasm_path)?;
    site::check_wasm(&wasm_path, &wasm)?;
    let start = pose_of(a.pos, a.theta);
    let settings = Settings {
        pens: a.colours.rgb(),
        ..Settings::default()
    };
    let mut files: Vec<(PathBuf, Vec<u8>)> = site::files(&scene, start, a.colours.rgb(), &settings, &wasm)?
        .into_iter()
        .map(|(p, b)| (a.output.join(p), b))
        .collect();
    let mut inputs = scene.inputs();
    inputs.push(wasm_path.clone());
    files.push((a.output.join(SOURCES_FILE), sources_text(&inputs)?.into_bytes()));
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
    Ok(())
}

/// `.crazy-site`: the folder the command ran in, its arguments, and the
/// files it read (what `serve --watch` watches, and runs again on a
/// change). Arguments that are not one line of UTF-8 cannot be written.
fn sources_text(inputs: &[PathBuf]) -> Result<String> {
    let line = |what: &str, s: OsString| -> Result<String> {
        match s.into_string() {
            Ok(t) if !t.contains('\n') => Ok(t),
            _ => Err(usage(format!(
                "{what} is not one line of UTF-8: serve --watch could not read it back"
            ))),
        }
    };
    let cwd = std::env::current_dir().map_err(|e| crazy_tools::Error::io(".", e))?;
    let mut s = String::from("# How crazy-tools site made this folder (read by crazy-tools serve --watch)\n");
    s.push_str(&format!(
        "cwd {}\n",
        line("the current folder", cwd.into_os_string())?
    ));
    for arg in std::env::args_os().skip(1) {
        s.push_str(&format!("arg {}\n", line("an argument", arg)?));
    }
    for i in inputs {
        s.push_str(&format!(
            "input {}\n",
            line("an input's name", i.clone().into_os_string())?
        ));
    }
    Ok(s)
}

/// What `.crazy-site` says: the folder, the arguments, the inputs.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Made {
    /// The folder `site` ran in.
    pub cwd: PathBuf,
    /// Its arguments (after the program's name).
    pub args: Vec<String>,
    /// The files it read, relative to `cwd` as given.
    pub inputs: Vec<PathBuf>,
}

/// Reads `DIR/.crazy-site`.
pub fn read_made(dir: &Path) -> crazy_tools::Result<Made> {
    let path = dir.join(SOURCES_FILE);
    let text = io::read_text(&path)?;
    let mut m = Made::default();
    for (i, l) in text.lines().enumerate() {
        if l.starts_with('#') || l.is_empty() {
            continue;
        }
        match l.split_once(' ') {
            Some(("cwd", v)) => m.cwd = PathBuf::from(v),
            Some(("arg", v)) => m.args.push(v.to_string()),
            Some(("input", v)) => m.inputs.push(PathBuf::from(v)),
            _ => {
                return Err(crazy_tools::Error::input_at(
                    &path,
                    format!("{}:1", i + 1),
                    "expected cwd, arg or input and a value",
                ));
            }
        }
    }
    if m.cwd.as_os_str().is_empty() || m.args.is_empty() {
        return Err(crazy_tools::Error::input(
            &path,
            "no cwd or no arg line: not written by crazy-tools site",
        ));
    }
    Ok(m)
}
