//! The page's engine: `crazy_tools::site::Player` (Crazy's main loop,
//! raycaster and blaster, the code `preview` and `walk` run) behind plain
//! WebAssembly exports, for `crazy.js` (`src/site/crazy.js`) to drive.
//!
//! The page and this module share one byte buffer and one text: the page
//! asks for a buffer of n bytes ([`exports`]' `crazy_buffer`), writes into
//! it and calls the function that reads it; answers and messages come back
//! as UTF-8 in the text (`crazy_text`, `crazy_text_len`). Calls return 0
//! when they worked and -1 with the message in the text when not.
//!
//! No glue generator: the exports take and return numbers only, and the
//! page's script is hand-written (docs/site.md says why, and the sizes).

mod exports;

use crazy_tools::c64::bitmap::Texture;
use crazy_tools::c64::{MAX_TEXTURE, MIN_TEXTURE};
use crazy_tools::map::SymbolTable;
use crazy_tools::site::player::Player;
use crazy_tools::site::world::World;
use crazy_tools::site::{edit, fragment};
use crazy_tools::textures::TextureList;
use crazy_tools::walk::Input;
use std::collections::BTreeMap;
use std::path::Path;

/// What the page has loaded so far, and the player once it has all.
#[derive(Default)]
struct State {
    buffer: Vec<u8>,
    text: String,
    world: Option<World>,
    files: BTreeMap<String, Vec<u8>>,
    player: Option<Player>,
    pixels: Vec<u8>,
    /// Bytes an export hands the page (the map's file, a texture's pixels).
    bytes: Vec<u8>,
    /// The editor's symbol table, as text.
    symbols: Option<String>,
    /// The editor's texture list, as text.
    list: Option<String>,
    /// The editor's page: a map with an open border is walked too.
    editing: bool,
    bare: bool,
    still: bool,
}

/// The most bytes one buffer may hold: a texture is 6,402 and a map at most
/// 65,538, so this is room to spare, and a bound on what the page can ask
/// for. (A dropped picture goes to the editor's dither module,
/// `web-dither/`.)
const MAX_BUFFER: usize = 1 << 20;

impl State {
    fn buffer(&mut self, len: usize) -> Option<&mut Vec<u8>> {
        if len > MAX_BUFFER {
            return None;
        }
        self.buffer = vec![0; len];
        Some(&mut self.buffer)
    }

    fn buffer_text(&self) -> Result<&str, String> {
        std::str::from_utf8(&self.buffer).map_err(|e| format!("the text is not UTF-8: {e}"))
    }

    /// `world.txt` from the buffer; the text lists the files it names, one
    /// a line, for the page to fetch.
    fn world(&mut self) -> Result<(), String> {
        let w = World::parse(Path::new("world.txt"), self.buffer_text()?).map_err(|e| e.to_string())?;
        self.text = w.files().join("\n");
        self.files.clear();
        self.player = None;
        self.world = Some(w);
        Ok(())
    }

    /// The buffer is file `i` of the world's list.
    fn file(&mut self, i: usize) -> Result<(), String> {
        let w = self.world.as_ref().ok_or("no world loaded")?;
        let name = w.files().get(i).map(|s| s.to_string()).ok_or("no such file")?;
        self.files.insert(name, std::mem::take(&mut self.buffer));
        Ok(())
    }

    /// The player, from the world and its files; the text lists the
    /// engines' names, one a line.
    fn start(&mut self) -> Result<(), String> {
        let w = self.world.as_ref().ok_or("no world loaded")?;
        self.player = Some(Player::open_with(w, &self.files, self.editing).map_err(|e| e.to_string())?);
        self.files.clear();
        self.text = engines().join("\n");
        Ok(())
    }

    fn player(&mut self) -> Result<&mut Player, String> {
        self.player
            .as_mut()
            .ok_or_else(|| "the world is not loaded".to_string())
    }

    /// The buffer is a fragment (escapes decoded): shown, or refused with
    /// nothing changed.
    fn fragment(&mut self) -> Result<(), String> {
        let f = fragment::parse(self.buffer_text()?)?;
        self.player()?.show(&f)?;
        self.bare = f.bare;
        self.still = f.still;
        Ok(())
    }

    /// The status line's parts: x and y (8.8 raw), theta, frame, engine,
    /// and of the last frame drawn the columns that ran out of steps and the
    /// cap that reaches their walls (0 for none; 0 when no cap up to 255
    /// does).
    fn status(&mut self) -> Result<String, String> {
        let p = self.player()?;
        let (short, reach) = p.out_of_steps.map_or((0, 0), |(n, r)| (n, r.unwrap_or(0)));
        Ok(format!(
            "{} {} {} {} {} {short} {reach}",
            p.pose.x.raw(),
            p.pose.y.raw(),
            p.pose.theta,
            p.frame,
            p.engine
        ))
    }
}

impl State {
    /// The buffer is the editor's symbol table: kept for the text maps to
    /// come; the text lists its symbols, `CHAR VALUE X Y` a line (the
    /// character as its code).
    fn symbols(&mut self) -> Result<(), String> {
        let text = self.buffer_text()?.to_string();
        let t = SymbolTable::parse(Path::new(SYMBOLS), &text).map_err(|e| e.to_string())?;
        self.text = t
            .symbols
            .iter()
            .map(|s| format!("{} {} {} {}", s.ch, s.value, s.x_texture, s.y_texture))
            .collect::<Vec<_>>()
            .join("\n");
        self.symbols = Some(text);
        Ok(())
    }

    /// The buffer is the edited text map: compiled with the symbol table as
    /// `mapmake` compiles it (the border open or not), and walked from now
    /// on. The text is the border's first gap (`X Y`, squares from the left
    /// and from the bottom line), or empty when it is closed.
    fn edit_map(&mut self) -> Result<(), String> {
        let sym = self.symbols.as_deref().ok_or("no symbol table loaded")?;
        let text = self.buffer_text()?;
        let c =
            edit::compile(Path::new(MAP), text, Path::new(SYMBOLS), sym, true).map_err(|e| e.to_string())?;
        let gap = c.map.border_gaps().first().map(|(x, y)| format!("{x} {y}"));
        self.player()?.set_map(c.map, c.key)?;
        self.text = gap.unwrap_or_default();
        Ok(())
    }
}

impl State {
    /// The buffer is the editor's texture list: kept for the pictures to
    /// come; the text is its `default` line's options (empty: none).
    fn list(&mut self) -> Result<(), String> {
        let text = self.buffer_text()?.to_string();
        let l = TextureList::parse(Path::new(LIST), &text).map_err(|e| e.to_string())?;
        self.text = l
            .default
            .and_then(|(_, n)| text.lines().nth(n - 1))
            .map(|line| {
                let line = line.split('#').next().unwrap_or("").trim();
                line.strip_prefix("default").unwrap_or(line).trim().to_string()
            })
            .unwrap_or_default();
        self.list = Some(text);
        Ok(())
    }

    fn texture_list(&self) -> Result<TextureList, String> {
        let text = self.list.as_deref().ok_or("no texture list loaded")?;
        TextureList::parse(Path::new(LIST), text).map_err(|e| e.to_string())
    }

    /// The buffer is a `.bitmap` file: texture `n` of the world from now on.
    fn add_texture(&mut self, n: u32) -> Result<(), String> {
        let n = u8::try_from(n)
            .ok()
            .filter(|n| (MIN_TEXTURE..=MAX_TEXTURE).contains(n))
            .ok_or_else(|| format!("texture {n} is outside {MIN_TEXTURE}..{MAX_TEXTURE}"))?;
        let t = Texture::from_file_bytes(Path::new(PICTURE), &self.buffer).map_err(|e| e.to_string())?;
        self.player()?.set_texture(n, t);
        Ok(())
    }

    /// Texture `n` gone from the world (a drop undone).
    fn remove_texture(&mut self, n: u32) -> Result<(), String> {
        let n =
            u8::try_from(n).map_err(|_| format!("texture {n} is outside {MIN_TEXTURE}..{MAX_TEXTURE}"))?;
        self.player()?.remove_texture(n);
        Ok(())
    }

    /// A texture number no line of the list gives, the world does not have
    /// and no symbol of the table names (so a new picture's number shows
    /// nowhere else; 0: none is free).
    fn free_texture(&mut self) -> Result<u32, String> {
        let list = self.texture_list()?;
        let named: Vec<u8> = match self.symbols.as_deref() {
            Some(t) => SymbolTable::parse(Path::new(SYMBOLS), t)
                .map_err(|e| e.to_string())?
                .symbols
                .iter()
                .flat_map(|s| [s.x_texture, s.y_texture])
                .collect(),
            None => Vec::new(),
        };
        let p = self.player()?;
        Ok(edit::free_texture(&list, |n| p.texture(n).is_some() || named.contains(&n)).map_or(0, u32::from))
    }

    /// Every symbol of map value `value` is textured `x`, `y`: the text is
    /// the symbol table now (the map is compiled with it from now on).
    fn retexture(&mut self, value: u32, x: u32, y: u32) -> Result<(), String> {
        let byte = |v: u32| u8::try_from(v).map_err(|_| format!("{v} is not a byte"));
        let sym = self.symbols.as_deref().ok_or("no symbol table loaded")?;
        let new = SymbolTable::retexture(Path::new(SYMBOLS), sym, byte(value)?, byte(x)?, byte(y)?)
            .map_err(|e| e.to_string())?;
        self.symbols = Some(new.clone());
        self.text = new;
        Ok(())
    }

    /// The buffer is `NAME OPTIONS`: the list gets the line `N NAME
    /// OPTIONS` at its end; the text is the list now.
    fn add_line(&mut self, n: u32) -> Result<(), String> {
        let n =
            u8::try_from(n).map_err(|_| format!("texture {n} is outside {MIN_TEXTURE}..{MAX_TEXTURE}"))?;
        let line = self.buffer_text()?;
        let (name, chosen) = line.split_once(' ').unwrap_or((line, ""));
        let (name, chosen) = (name.to_string(), chosen.to_string());
        let list = self.list.as_deref().ok_or("no texture list loaded")?;
        let new =
            edit::add_texture_line(Path::new(LIST), list, n, &name, &chosen).map_err(|e| e.to_string())?;
        self.list = Some(new.clone());
        self.text = new;
        Ok(())
    }
}

/// The names the editor's files have in the module's messages.
const MAP: &str = "the map";
const SYMBOLS: &str = "the symbol table";
const LIST: &str = "the texture list";
const PICTURE: &str = "the texture";

fn engines() -> Vec<&'static str> {
    use crazy_tools::named::Named;
    crazy_tools::raycast::Engine::all()
        .iter()
        .map(|e| e.name())
        .collect()
}

/// One tick's joystick from the page's numbers (-1, 0, 1 each).
fn input(move_by: i32, turn: i32) -> Input {
    Input {
        move_by: move_by.clamp(-1, 1) as i8,
        turn: turn.clamp(-1, 1) as i8,
    }
}
