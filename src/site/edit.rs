//! The editor's rules (`crazy-tools edit`; docs/site.md): what a file's
//! version is, how a saved text replaces the one on disk (only the lines
//! that changed), the text map compiled as `mapmake` compiles it, and a
//! dropped picture dithered as `dither` dithers its file, with the name and
//! the texture-list line it is saved under. Pure functions: the server and
//! the page's engine both call them.

use crate::c64::bitmap::Texture;
use crate::c64::palette::Rgb;
use crate::c64::{MAX_TEXTURE, MIN_TEXTURE};
use crate::dither::options::Options;
use crate::dither::source::{Alpha, Fit, fit_picture};
use crate::dither::{self, Settings};
use crate::error::{Error, Result};
use crate::io::PictureRows;
use crate::map::{self, CompileOptions, Compiled, MapSize, SymbolTable};
use crate::textures::TextureList;
use std::path::Path;

/// The most bytes a new picture may have: what the editor's server takes
/// (`PUT /_edit/picture/NAME`) and the page dithers.
pub const MAX_PICTURE: usize = 16 * 1024 * 1024;

/// The pictures the editor takes, by what their first bytes say
/// ([`PictureRows::format`]), with the extension a new one is saved
/// under. TIFF, which `dither` reads, is not offered: a browser does not
/// show it, and the page's module has no TIFF decoder ([`NO_TIFF`]).
pub const PICTURES: [(&str, &str); 5] = [
    ("PNG", "png"),
    ("JPEG", "jpg"),
    ("GIF", "gif"),
    ("BMP", "bmp"),
    ("WebP", "webp"),
];

/// What a TIFF dropped on the page is told.
pub const NO_TIFF: &str = "a TIFF picture: TIFF is read by `crazy-tools dither`, not in the page; \
                           save it as a PNG, JPEG, GIF, BMP or WebP";

/// The options a picture dropped on the page is dithered with: `chosen`
/// (a texture-list line's options, `-a dbs --shimmer-weight 1`), or when
/// that is empty the list's `default` line's, or `dither`'s defaults.
pub fn options(list: &TextureList, chosen: &str) -> std::result::Result<Options, String> {
    let tokens: Vec<&str> = chosen.split_whitespace().collect();
    if tokens.is_empty() {
        return Ok(list.default.map(|(o, _)| o).unwrap_or_default());
    }
    Options::parse(&tokens).map_err(|(_, e)| e)
}

/// A dropped picture, dithered.
#[derive(Debug, Clone)]
pub struct Dropped {
    /// The texture.
    pub texture: Texture,
    /// The extension its format is saved under.
    pub ext: &'static str,
    /// The picture as the dither read it: 80x160, stretched, transparency
    /// over pen 0 (another method dithers it again: [`dither_again`]).
    pub source: image::RgbImage,
}

/// A dropped picture's texture: `bytes` decoded by the library's bounded
/// reader (at most [`MAX_PICTURE`]), stretched to 80x160, transparency over
/// pen 0, and dithered with `options` in `pens`: the bytes `crazy-tools
/// dither` makes of the same file with the same options and colours.
/// `path` names the picture in messages.
pub fn dither_picture(path: &Path, bytes: Vec<u8>, options: &Options, pens: [Rgb; 4]) -> Result<Dropped> {
    if bytes.len() > MAX_PICTURE {
        return Err(Error::input(
            path,
            format!(
                "{} bytes is more than the editor takes ({MAX_PICTURE}, 16 MiB)",
                bytes.len()
            ),
        ));
    }
    let mode = options.mode().map_err(|e| Error::input(path, e))?;
    // Told by its first bytes, as the reader tells it, before any decoding
    // (the page's library has no TIFF decoder; the command line's has).
    if image::guess_format(&bytes).ok() == Some(image::ImageFormat::Tiff) {
        return Err(Error::input(path, NO_TIFF));
    }
    let rows = PictureRows::from_bytes(path, bytes)?;
    let ext = PICTURES
        .iter()
        .find(|(f, _)| *f == rows.format())
        .map(|(_, e)| *e)
        .ok_or_else(|| {
            Error::input(
                path,
                format!(
                    "a {} picture: the editor takes PNG, JPEG, GIF, BMP and WebP",
                    rows.format()
                ),
            )
        })?;
    let source = fit_picture(rows, Fit::Stretch, Alpha::Over(pens[0]))?;
    let texture = dither::dither(&source, &Settings { mode, pens });
    Ok(Dropped { texture, ext, source })
}

/// `source` (a [`Dropped`]'s) dithered with other `options`: what
/// [`dither_picture`] gives with them, without decoding the picture again.
pub fn dither_again(
    source: &image::RgbImage,
    options: &Options,
    pens: [Rgb; 4],
) -> std::result::Result<Texture, String> {
    let mode = options.mode()?;
    Ok(dither::dither(source, &Settings { mode, pens }))
}

/// The blurred ΔE00 of `texture` against `source` in `pens`: the search's
/// own measure, which `sheet` prints under each result
/// ([`crate::metrics::blurred_ciede2000`]).
pub fn blurred_error(source: &image::RgbImage, texture: &Texture, pens: &[Rgb; 4]) -> f64 {
    use crate::c64::{TEXTURE_H, TEXTURE_W};
    use crate::metrics::{blurred_ciede2000, grid_of_image, grid_of_texture};
    blurred_ciede2000(
        &grid_of_image(source),
        &grid_of_texture(texture, pens),
        (TEXTURE_W, TEXTURE_H),
    )
}

/// The methods the editor's panel shows a dropped picture by, as a texture
/// list's options: the demo's wall setting and the still search, then the
/// one-pass methods from soft to none.
pub const PANEL: [&str; 7] = [
    "-a dbs --shimmer-weight 1",
    "-a dbs",
    "-a floyd-steinberg",
    "-a atkinson",
    "-a stucki",
    "-a bayer4",
    "-a nearest",
];

/// The lowest texture number no line of `list` gives and `taken` does not
/// hold (a picture dropped but not saved yet), or `None` when all 236 are.
pub fn free_texture(list: &TextureList, taken: impl Fn(u8) -> bool) -> Option<u8> {
    (MIN_TEXTURE..=MAX_TEXTURE).find(|n| !list.files.contains_key(n) && !taken(*n))
}

/// The name a dropped picture is saved under beside the list: its own
/// name's stem made plain (letters, digits, `.`, `-`, `_`; anything else
/// `_`; `picture` when nothing is left) and the extension of its format;
/// the `k`th try after a name is taken is `STEM-k.EXT`.
pub fn picture_name(dropped: &str, ext: &str, k: u32) -> String {
    let file = dropped.rsplit(['/', '\\']).next().unwrap_or("");
    let stem = file.rsplit_once('.').map_or(file, |(s, _)| s);
    let mut plain: String = stem
        .chars()
        .map(|c| match c {
            'a'..='z' | 'A'..='Z' | '0'..='9' | '.' | '-' | '_' => c,
            _ => '_',
        })
        .take(64)
        .collect();
    plain = plain.trim_start_matches('.').to_string();
    if plain.trim_matches('_').is_empty() {
        plain = "picture".to_string();
    }
    if k > 1 {
        plain = format!("{plain}-{k}");
    }
    format!("{plain}.{ext}")
}

/// `list` with one line more, at its end: texture `n` from the picture
/// `name` beside the list, with `chosen` options (none: the default line's
/// apply). The line is checked as the list's parser reads it.
pub fn add_texture_line(path: &Path, list: &str, n: u8, name: &str, chosen: &str) -> Result<String> {
    let mut out = list.to_string();
    if !out.is_empty() && !out.ends_with('\n') {
        out.push_str(if out.contains("\r\n") { "\r\n" } else { "\n" });
    }
    let chosen = chosen.split_whitespace().collect::<Vec<_>>().join(" ");
    out.push_str(&format!("{n} {name}"));
    if !chosen.is_empty() {
        out.push(' ');
        out.push_str(&chosen);
    }
    out.push('\n');
    let parsed = TextureList::parse(path, &out)?;
    if parsed.files.get(&n).and_then(|f| f.file_name()) != Some(std::ffi::OsStr::new(name)) {
        return Err(Error::input(
            path,
            format!("the line '{n} {name}' does not read back as that picture"),
        ));
    }
    Ok(out)
}

/// A file's version as the page sends it back: FNV-1a (64 bits) of its
/// bytes and their length, in hex. A save whose base is not the file's
/// version now is refused: the file changed on disk since the page read it.
pub fn version(bytes: &[u8]) -> String {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for &b in bytes {
        h ^= u64::from(b);
        h = h.wrapping_mul(0x0000_0100_0000_01b3);
    }
    format!("{h:016x}-{}", bytes.len())
}

/// A new world's three files (`crazy-tools edit --new WxH`): the text map
/// (a room of `size`, walls `W` on the border, floor inside), its symbol
/// table (`W`: map value 1, textures 1 and 2, which no picture gives yet:
/// a picture dropped on a side is that number) and a texture list with
/// only its `default` line, the demo's wall setting. Each compiles and
/// reads as `mapmake` and the pipeline read them (a test).
pub fn starter(size: MapSize) -> [String; 3] {
    let mut map = String::with_capacity((size.w + 1) * size.h);
    for y in 0..size.h {
        for x in 0..size.w {
            let wall = x == 0 || y == 0 || x + 1 == size.w || y + 1 == size.h;
            map.push(if wall { 'W' } else { ' ' });
        }
        map.push('\n');
    }
    let symbols = "\
# SYMBOL VALUE X-TEXTURE Y-TEXTURE: the byte the map holds for the symbol,
# and the texture numbers of its two sides (crazy-tools mapmake --help).
# In the editor, drop a picture on a side to give that number a picture.
W 1 1 2
"
    .to_string();
    let list = "\
# NUMBER PICTURE [OPTIONS]: the picture each texture number is dithered
# from, its path relative to this list; the editor adds a line for each
# picture dropped. The default line's options are every line's that has
# none (crazy-tools dither --help).
default -a dbs --shimmer-weight 1
"
    .to_string();
    [map, symbols, list]
}

/// The files one save replaces, by name, as `PUT /_edit/save` sends them.
pub const SAVED: [&str; 3] = ["list", "symbols", "map"];

/// One file of a save: its name (one of [`SAVED`]), the version the page
/// loaded ([`version`]) and the text that replaces it.
#[derive(Debug, PartialEq, Eq)]
pub struct SavePart<'a> {
    /// `list`, `symbols` or `map`.
    pub name: &'a str,
    /// The version it replaces.
    pub base: &'a str,
    /// The new text.
    pub text: &'a str,
}

/// A save's body read: parts, each a head line `NAME BASE LENGTH` (LF
/// ended) and then LENGTH bytes of text, each name of [`SAVED`] at most
/// once, each text at most `most` bytes; nothing before, between or after
/// them. The error names the part and the byte offset where it went wrong.
pub fn save_parts(body: &str, most: usize) -> std::result::Result<Vec<SavePart<'_>>, String> {
    let mut parts: Vec<SavePart> = Vec::new();
    let mut at = 0;
    // Bounded: each pass consumes a head line, or ends.
    while at < body.len() {
        let rest = &body[at..];
        let Some(end) = rest.find('\n') else {
            return Err(format!("byte {at}: a part's head line has no end"));
        };
        let head = &rest[..end];
        let words: Vec<&str> = head.split(' ').collect();
        let [name, base, len] = words[..] else {
            return Err(format!(
                "byte {at}: a part's head is NAME BASE LENGTH, not {head:?}"
            ));
        };
        let Some(&name) = SAVED.iter().find(|&&n| n == name) else {
            return Err(format!(
                "byte {at}: {name:?} is not a file the editor saves (list, symbols, map)"
            ));
        };
        if parts.iter().any(|p| p.name == name) {
            return Err(format!("byte {at}: the {name} twice"));
        }
        let len: usize = len
            .parse()
            .map_err(|_| format!("byte {at}: the {name}'s length {len:?} is not a number"))?;
        if len > most {
            return Err(format!(
                "byte {at}: the {name} is {len} bytes, more than a file the editor saves ({most})"
            ));
        }
        let from = at + end + 1;
        let Some(text) = body.get(from..from + len) else {
            return Err(format!("byte {from}: the {name} is not {len} bytes of text"));
        };
        parts.push(SavePart { name, base, text });
        at = from + len;
    }
    Ok(parts)
}

/// `new` laid over `old` a line at a time: a line whose text is the same is
/// `old`'s, byte for byte (its CR LF or LF kept); a changed or added line
/// is `new`'s, ended as `old`'s line at that place was (or as `old`'s first
/// line, LF when `old` has none). Lines past `new`'s end are dropped; the
/// text ends with a line end when `new` does, or, when `new`'s last line is
/// `old`'s last, as `old` ends.
pub fn merge_lines(old: &str, new: &str) -> String {
    let olds: Vec<&str> = old.split_inclusive('\n').collect();
    let ending = |l: &str| {
        if l.ends_with("\r\n") { "\r\n" } else { "\n" }
    };
    let first_end = olds
        .first()
        .filter(|l| l.ends_with('\n'))
        .map_or("\n", |l| ending(l));
    let news: Vec<&str> = new.split_inclusive('\n').collect();
    let mut out = String::with_capacity(new.len() + news.len());
    for (i, n) in news.iter().enumerate() {
        let n_text = n.trim_end_matches('\n').trim_end_matches('\r');
        let n_ended = n.ends_with('\n');
        match olds.get(i) {
            Some(o) if o.trim_end_matches('\n').trim_end_matches('\r') == n_text => {
                if n_ended && !o.ends_with('\n') {
                    // `old`'s last line, with no end: a line follows now.
                    out.push_str(o);
                    out.push_str(first_end);
                } else if n_ended || !o.ends_with('\n') || i + 1 == olds.len() {
                    out.push_str(o);
                } else {
                    out.push_str(n_text);
                }
            }
            Some(o) => {
                out.push_str(n_text);
                if n_ended {
                    out.push_str(if o.ends_with('\n') { ending(o) } else { first_end });
                }
            }
            None => {
                out.push_str(n_text);
                if n_ended {
                    out.push_str(first_end);
                }
            }
        }
    }
    out
}

/// The text map compiled with the symbol table's text as `mapmake` compiles
/// it: the size the text's lines give, the border closed unless
/// `allow_open_border`.
pub fn compile(
    map_path: &Path,
    map_text: &str,
    symbols_path: &Path,
    symbols_text: &str,
    allow_open_border: bool,
) -> Result<Compiled> {
    let table = SymbolTable::parse(symbols_path, symbols_text)?;
    let size = MapSize::of_text(map_path, map_text)?;
    map::compile(
        map_path,
        map_text,
        &table,
        CompileOptions {
            size,
            allow_open_border,
        },
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn only_the_lines_that_changed_change() {
        assert_eq!(merge_lines("a\r\nb\r\nc\r\n", "a\nB\nc\n"), "a\r\nB\r\nc\r\n");
        assert_eq!(merge_lines("a\nb\nc", "a\nB\nc"), "a\nB\nc");
        assert_eq!(merge_lines("a\nb\n", "a\nb\nc\n"), "a\nb\nc\n");
        assert_eq!(merge_lines("a\nb\nc\n", "a\nb\n"), "a\nb\n");
        assert_eq!(merge_lines("a\nb\n", "a\nb"), "a\nb\n");
        assert_eq!(merge_lines("", "x\n"), "x\n");
        assert_eq!(merge_lines("a\r\n", "a\r\nb\r\n"), "a\r\nb\r\n");
        // A line added after a last line that had no end: that line ends.
        assert_eq!(merge_lines("a\nb", "a\nb\nc\n"), "a\nb\nc\n");
        assert_eq!(merge_lines("a\r\nb", "a\r\nb\r\nc\n"), "a\r\nb\r\nc\r\n");
    }

    #[test]
    fn a_dropped_picture_gets_a_plain_free_name_and_one_line() {
        assert_eq!(picture_name("frowny.png", "png", 1), "frowny.png");
        assert_eq!(picture_name("My photo (1).JPG", "jpg", 1), "My_photo__1_.jpg");
        assert_eq!(picture_name("../../.hidden.gif", "gif", 1), "hidden.gif");
        assert_eq!(picture_name("???", "bmp", 3), "picture-3.bmp");
        assert_eq!(picture_name("a.tar.webp", "png", 2), "a.tar-2.png");
        let p = Path::new("room/room.textures");
        let list = "# the room\r\n\r\n1 a.bitmap\r\ndefault -a dbs";
        let l = TextureList::parse(p, list).unwrap();
        assert_eq!(free_texture(&l, |n| n == 2), Some(3));
        let t = add_texture_line(p, list, 3, "new.png", " -a  stucki ").unwrap();
        assert_eq!(t, format!("{list}\r\n3 new.png -a stucki\n"));
        assert_eq!(add_texture_line(p, "", 7, "x.png", "").unwrap(), "7 x.png\n");
        assert!(add_texture_line(p, list, 1, "x.png", "").is_err());
        assert!(add_texture_line(p, list, 4, "x.png", "-a fancy").is_err());
        let o = options(&l, "").unwrap();
        assert_eq!(o.algorithm, crate::dither::Algorithm::Dbs);
        assert_eq!(
            options(&l, "-a nearest").unwrap().method(),
            Some(crate::dither::Method::Nearest)
        );
        assert!(
            options(&l, "-a nearest --calm 1")
                .unwrap_err()
                .contains("options of -a dbs")
        );
    }

    #[test]
    fn a_dropped_tiff_is_one_message_whatever_the_build() {
        // Little- and big-endian TIFF headers, and no more: refused by
        // their first bytes, before a decoder sees them.
        for head in [&b"II*\0\x08\0\0\0"[..], b"MM\0*\0\0\0\x08"] {
            let e = dither_picture(
                Path::new("p.tif"),
                head.to_vec(),
                &Options::default(),
                [[0; 3]; 4],
            )
            .unwrap_err()
            .to_string();
            assert_eq!(e, format!("p.tif: {NO_TIFF}"));
        }
    }

    #[test]
    fn a_save_is_its_parts_each_named_once_and_whole() {
        let b = "map 1-2 3\nab\nlist 0-0 0\n";
        assert_eq!(
            save_parts(b, 10).unwrap(),
            [
                SavePart {
                    name: "map",
                    base: "1-2",
                    text: "ab\n"
                },
                SavePart {
                    name: "list",
                    base: "0-0",
                    text: ""
                },
            ]
        );
        assert_eq!(save_parts("", 10).unwrap(), []);
        // A length counts bytes: "é" is two.
        assert_eq!(save_parts("symbols v 2\né", 10).unwrap()[0].text, "é");
        for (bad, says) in [
            ("map 1-2 3\nab", "byte 10: the map is not 3 bytes"),
            ("map 1-2 3\nab\nmap 1-2 0\n", "byte 13: the map twice"),
            ("key 1-2 0\n", "\"key\" is not a file"),
            ("map 1-2\n", "NAME BASE LENGTH"),
            ("map 1-2 x\n", "length \"x\" is not a number"),
            ("map 1-2 11\n", "more than a file the editor saves (10)"),
            ("map 1-2 0", "byte 0: a part's head line has no end"),
            ("symbols v 1\né", "not 1 bytes of text"),
            ("\n", "not \"\""),
        ] {
            let e = save_parts(bad, 10).unwrap_err();
            assert!(e.contains(says), "{bad:?}: {e}");
        }
    }

    #[test]
    fn a_new_world_compiles_and_its_list_reads() {
        for (w, h) in [(3, 3), (16, 16), (5, 128), (128, 128)] {
            let [map, sym, list] = starter(MapSize { w, h });
            compile(Path::new("m.txt"), &map, Path::new("m.sym"), &sym, false).unwrap();
            assert_eq!(
                MapSize::of_text(Path::new("m.txt"), &map).unwrap(),
                MapSize { w, h }
            );
            let walls = map.bytes().filter(|&b| b == b'W').count();
            assert_eq!(walls, 2 * w + 2 * h - 4, "{w}x{h}");
            let l = TextureList::parse(Path::new("m.textures"), &list).unwrap();
            assert!(l.files.is_empty());
            assert_eq!(
                options(&l, "").unwrap().shimmer_weight,
                1.0,
                "the wall setting by default"
            );
        }
    }

    #[test]
    fn a_version_changes_with_any_byte() {
        assert_eq!(version(b""), "cbf29ce484222325-0");
        assert_ne!(version(b"ab"), version(b"ba"));
        assert_ne!(version(b"a"), version(b"a\n"));
    }
}
