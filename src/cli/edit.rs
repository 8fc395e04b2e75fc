//! `crazy-tools edit`: the page in edit mode, served as `serve` serves a
//! site, and the editor's saves to the three files named here (docs/site.md).

use super::Result;
use super::args::{ColourArgs, pose_of, position, theta};
use super::serve::{self, edit::Edit};
use clap::Args;
use crazy_tools::dither::Settings;
use crazy_tools::map::MapSize;
use crazy_tools::scene::{Scene, Sources};
use crazy_tools::{io, site};
use std::io::Write;
use std::path::PathBuf;
use std::sync::Arc;
use std::sync::atomic::AtomicU64;

const EDIT_HELP: &str = "\
Serves the page of the world (as site writes it) on 127.0.0.1 only, in edit
mode: the map from above beside the frame; click or drag on it to paint
squares with the symbol table's symbols (the palette shows each one's x
and y textures), right-click to pick a symbol up, drag the player to move
it, Ctrl+Z and Ctrl+Y (or the buttons) to undo and redo a stroke or a
drop. The frame is drawn by the same engine after every change. Drop a picture (PNG, JPEG, GIF, BMP,
WebP) on a symbol's texture in the palette, or on a wall in the frame: it is
dithered in the page by the library (the bytes dither makes of the file,
with the options typed in the page's box, or the list's default) and that
side of the symbol gets a new texture number at once. Save writes the
pictures beside the list (under a free name), one list line each, the
symbol table and the text map.

It prints one line: the address, with a token only that page holds. A save
must carry it, and writes only the text map, the symbol table and the
texture list named here, together (all of them or none), changing only the
lines that changed; when a file changed on disk since the page loaded it,
none is written (the page says so and offers to reload). A saved map must
compile with the saved table as mapmake compiles it: an open border needs
--allow-open-border. A new picture (PUT /_edit/picture/NAME, at most 16 MiB)
is written beside the list, never over a file. Everything else is as serve:
its bounds, its paths, nothing else written. Each file saved is at most
256 KiB.

With --new WxH it first writes a new world to the three files, none of
which may exist: a WxH room walled with W, whose x and y sides are textures
1 and 2 with no picture yet (drop one on each), and a list whose default
is the demo's wall setting; the player starts in the room's middle.

Examples:
  crazy-tools edit world.textures --map world.txt -s world.sym --new 16x16
  crazy-tools edit maps/arena1.textures --map maps/arena1.txt -s maps/arena1.sym
  crazy-tools edit room.textures --map room.txt -s room.sym --port 0";

/// Arguments of `crazy-tools edit`.
#[derive(Debug, Args)]
#[command(after_long_help = EDIT_HELP)]
pub struct EditArgs {
    /// Texture list (NUMBER PATH [OPTIONS] lines, animate lines)
    #[arg(value_name = "list")]
    pub list: PathBuf,
    /// The text map to edit
    #[arg(long, value_name = "file")]
    pub map: PathBuf,
    /// Its symbol table
    #[arg(short, long, value_name = "file")]
    pub symbols: PathBuf,
    /// Folder of the pipeline's .bitmaps: a listed picture is taken from DIR/<stem>.bitmap when there
    #[arg(long, value_name = "dir")]
    pub built: Option<PathBuf>,
    /// Where the page starts, in map squares, X,Y [default: the seed's 2,3.94921875]
    #[arg(long, value_name = "X,Y", allow_hyphen_values = true, value_parser = position)]
    pub pos: Option<(f64, f64)>,
    /// The start's look direction, 0..63 [default: 16, north]
    #[arg(long, value_name = "t", allow_negative_numbers = true, value_parser = theta)]
    pub theta: Option<u8>,
    /// Start a new world: write a WxH room (walls W on the border, floor inside; W's sides are textures 1 and 2, for the first two pictures dropped), its symbol table and a list with only a default line to the three files named, none of which may exist yet
    #[arg(long, value_name = "WxH")]
    pub new: Option<MapSize>,
    /// Save a map whose outer ring has an empty square (as mapmake's)
    #[arg(long)]
    pub allow_open_border: bool,
    #[command(flatten)]
    pub colours: ColourArgs,
    #[command(flatten)]
    pub jobs: super::args::Jobs,
    /// The port on 127.0.0.1 (0: any free one; the line printed names it)
    #[arg(long, value_name = "n", default_value_t = serve::PORT)]
    pub port: u16,
}

/// The editor's dither: the `web-dither/` crate built for
/// wasm32-unknown-unknown and committed (as [`super::site::ENGINE`] is),
/// served beside the page's engine in edit mode only: the page that walks
/// does not load its picture decoders (docs/site.md).
pub(super) const DITHER: &[u8] = include_bytes!("dither.wasm");
/// Its name in the page's folder.
const DITHER_NAME: &str = "dither.wasm";

/// `--new`: the starter world's three files, each new (written over
/// nothing); all of them or none.
fn start_new(a: &EditArgs, size: MapSize) -> Result<()> {
    let texts = site::edit::starter(size);
    let paths = [&a.map, &a.symbols, &a.list];
    for p in paths {
        if std::fs::symlink_metadata(p).is_ok() {
            return Err(crazy_tools::Error::input(
                p,
                "a file is there already: --new starts a world in files that do not exist yet (leave --new out to edit it)",
            )
            .into());
        }
    }
    for (i, (p, t)) in paths.iter().zip(&texts).enumerate() {
        if let Err(e) = io::write_new(p, t.as_bytes()) {
            // None or all: the ones made just now go again.
            for made in &paths[..i] {
                let _ = std::fs::remove_file(made);
            }
            return Err(e.into());
        }
    }
    Ok(())
}

/// Runs `crazy-tools edit` (until stopped).
pub fn run(mut a: EditArgs) -> Result<()> {
    // The port first: a taken one refuses before --new writes anything.
    let (listener, port) = serve::bind(a.port)?;
    if let Some(size) = a.new {
        start_new(&a, size)?;
        // The room's middle, where the player can stand.
        a.pos = a.pos.or(Some((size.w as f64 / 2.0, size.h as f64 / 2.0)));
    } else if [&a.map, &a.symbols, &a.list]
        .iter()
        .all(|p| std::fs::symlink_metadata(p).is_err())
    {
        return Err(crazy_tools::Error::input(
            &a.map,
            "no such file, nor the table or the list: --new WxH starts a new world in them",
        )
        .into());
    }
    let made = a.new.is_some();
    let page = (|| -> Result<_> {
        let sources = Sources {
            map: a.map.clone(),
            key: None,
            symbols: Some(a.symbols.clone()),
            size: None,
            list: Some(a.list.clone()),
            overrides: Vec::new(),
            built: a.built.clone(),
        };
        let scene = Scene::open_with(&sources, a.allow_open_border)?;
        let settings = Settings {
            pens: a.colours.rgb(),
            ..Settings::default()
        };
        let files = site::files(
            &scene,
            pose_of(a.pos, a.theta),
            a.colours.rgb(),
            &settings,
            super::site::ENGINE,
        )?;
        // The page is served from a folder of its own that this process made
        // and removes when it ends; the editor's files are reached only by
        // /_edit/.
        let dir = tempfile::Builder::new()
            .prefix("crazy-tools-edit-")
            .tempdir()
            .map_err(|e| crazy_tools::Error::io("a temporary folder", e))?;
        super::remove_on_signal(dir.path());
        let mut files: Vec<_> = files.into_iter().map(|(p, b)| (dir.path().join(p), b)).collect();
        files.push((dir.path().join(DITHER_NAME), DITHER.to_vec()));
        io::write_all(&files)?;
        let root = serve::root_of(dir.path())?;
        let mut secret = [0u8; 16];
        getrandom::fill(&mut secret)
            .map_err(|e| crazy_tools::Error::input("the system's random source", format!("no token: {e}")))?;
        let token: String = secret.iter().map(|b| format!("{b:02x}")).collect();
        Ok((dir, root, token))
    })();
    let (dir, root, token) = match page {
        Ok(p) => p,
        Err(e) => {
            // --new's files go again: all of the command's outputs or none.
            if made {
                for p in [&a.map, &a.symbols, &a.list] {
                    let _ = std::fs::remove_file(p);
                }
            }
            return Err(e);
        }
    };
    println!(
        "editing {} at http://127.0.0.1:{port}/?token={token}",
        a.map.display()
    );
    let _ = std::io::stdout().flush();
    let edit = Edit {
        map: a.map,
        symbols: a.symbols,
        list: a.list,
        token,
        allow_open_border: a.allow_open_border,
        saving: Default::default(),
    };
    serve::serve(listener, root, Arc::new(AtomicU64::new(0)), Some(edit));
    drop(dir);
    Ok(())
}
