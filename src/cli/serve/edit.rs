//! The editor's requests (`crazy-tools edit`): `/_edit/map`, `/_edit/symbols`
//! and `/_edit/list`, the three files named on the command line, read with
//! GET, and saved together with one `PUT /_edit/save`; nothing else is
//! written. Every request under `/_edit/` needs the token the server
//! printed (`X-Crazy-Token`). A save names, for each file it changes, the
//! version it replaces (what the GET gave in `X-Crazy-Version`) and is
//! refused whole (409) when a file is no longer that one. The files as
//! they would be saved are checked together as `mapmake` would read them,
//! each laid over the file on disk a line at a time (only changed lines
//! change), and written all or none (`crazy_tools::io::write_all`). A new picture for the
//! list is `PUT /_edit/picture/NAME`: a plain name with a picture's
//! extension, written beside the list as a new file, never over one
//! (`crazy_tools::io::write_new`).

use super::conn::{short, text_answer};
use crazy_tools::http::{Head, Method};
use crazy_tools::site::edit;
use crazy_tools::textures::TextureList;
use std::io::{ErrorKind, Read};
use std::net::TcpStream;
use std::path::PathBuf;
use std::sync::Mutex;
use std::time::Instant;

/// The most bytes a file the editor saves may have (a 128x128 text map is
/// 16,512).
pub const MAX_UPLOAD: usize = 256 * 1024;
/// The most bytes one save may send: its three files and their heads.
pub const MAX_SAVE: usize = 3 * MAX_UPLOAD + 3 * 64;
/// The most bytes a new picture may have (what the page dithers).
pub use crazy_tools::site::edit::MAX_PICTURE;
/// The pictures a new one may be, by its name's extension (what `dither`
/// reads; TIFF is not offered to a browser's drop).
const PICTURES: [(&str, image::ImageFormat); 6] = [
    ("png", image::ImageFormat::Png),
    ("jpg", image::ImageFormat::Jpeg),
    ("jpeg", image::ImageFormat::Jpeg),
    ("gif", image::ImageFormat::Gif),
    ("bmp", image::ImageFormat::Bmp),
    ("webp", image::ImageFormat::WebP),
];

/// What the editor may write, and the secret a request must carry.
pub struct Edit {
    /// The text map.
    pub map: PathBuf,
    /// The symbol table.
    pub symbols: PathBuf,
    /// The texture list.
    pub list: PathBuf,
    /// Hex; printed once, in the address.
    pub token: String,
    /// `--allow-open-border`.
    pub allow_open_border: bool,
    /// One save at a time: read, compare, write.
    pub saving: Mutex<()>,
}

/// A file the editor names: which one, by the request's path.
#[derive(Clone, Copy, PartialEq, Eq)]
enum Which {
    Map,
    Symbols,
    List,
}

impl Which {
    /// Its name in a save ([`edit::SAVED`]) and under `/_edit/`.
    fn name(self) -> &'static str {
        match self {
            Which::Map => "map",
            Which::Symbols => "symbols",
            Which::List => "list",
        }
    }
}

impl Edit {
    fn path(&self, w: Which) -> &PathBuf {
        match w {
            Which::Map => &self.map,
            Which::Symbols => &self.symbols,
            Which::List => &self.list,
        }
    }

    /// The file's text and its version, as it is on disk now.
    fn read(&self, w: Which) -> Result<(String, String), String> {
        let p = self.path(w);
        let bytes = crazy_tools::io::read(p).map_err(|e| e.to_string())?;
        if bytes.len() > MAX_UPLOAD {
            return Err(format!(
                "{}: {} bytes, more than the editor takes ({MAX_UPLOAD})",
                p.display(),
                bytes.len()
            ));
        }
        let v = edit::version(&bytes);
        let t = String::from_utf8(bytes).map_err(|_| format!("{}: not UTF-8 text", p.display()))?;
        Ok((t, v))
    }

    /// The three files as they would be saved are good together: the list
    /// reads, and the text map compiles with the table (its border closed
    /// unless allowed), as `mapmake` reads them.
    fn check(&self, list: &str, symbols: &str, map: &str) -> Result<(), String> {
        let e = |e: crazy_tools::Error| e.to_string();
        TextureList::parse(&self.list, list).map_err(e)?;
        edit::compile(&self.map, map, &self.symbols, symbols, self.allow_open_border).map_err(e)?;
        Ok(())
    }
}

/// The same bytes, compared in a time that does not depend on where they
/// differ.
fn same_secret(a: &str, b: &str) -> bool {
    a.len() == b.len() && a.bytes().zip(b.bytes()).fold(0u8, |d, (x, y)| d | (x ^ y)) == 0
}

/// Answers a request under `/_edit/`; `rest` is what followed its head in
/// the bytes read so far (the start of a PUT's body).
pub(super) fn answer(
    stream: &TcpStream,
    head: &Head,
    rest: &[u8],
    ed: &Edit,
    until: Instant,
) -> std::io::Result<()> {
    let no = |code, msg: &str| short(stream, code, msg, &[]);
    if !head.token.as_deref().is_some_and(|t| same_secret(t, &ed.token)) {
        return no(
            403,
            "no token: only the page the editor printed may read and save",
        );
    }
    let which = match head.path.strip_prefix("/_edit/") {
        Some("map") => Which::Map,
        Some("symbols") => Which::Symbols,
        Some("list") => Which::List,
        Some("save") => return save(stream, head, rest, ed, until),
        Some(p) if p.starts_with("picture/") => {
            return picture(stream, head, rest, ed, until, &p["picture/".len()..]);
        }
        _ => {
            return no(
                404,
                "the editor writes only its map, symbol table and texture list",
            );
        }
    };
    match head.method {
        Method::Get | Method::Head => match ed.read(which) {
            Ok((text, version)) => {
                let v = [("X-Crazy-Version", version)];
                if head.method == Method::Get {
                    short(stream, 200, &text, &v)
                } else {
                    text_answer(stream, 200, text.len(), &v)
                }
            }
            Err(e) => no(500, &e),
        },
        Method::Put => no(
            405,
            "a save is one PUT to /_edit/save: the changed files together, written all or none",
        ),
    }
}

/// `PUT /_edit/save`: the files that changed, together ([`edit::save_parts`]),
/// each over the version the page loaded. Checked together (the map with
/// the table it is saved with), then written all or none
/// (`crazy_tools::io::write_all`), each only its changed lines. The answer
/// names every file's version now (`X-Crazy-Versions: list=… symbols=… map=…`).
fn save(stream: &TcpStream, head: &Head, rest: &[u8], ed: &Edit, until: Instant) -> std::io::Result<()> {
    let no = |code, msg: &str| short(stream, code, msg, &[]);
    if head.method != Method::Put {
        return no(405, "a save is sent with PUT");
    }
    let len = match length(head, MAX_SAVE) {
        Ok(l) => l,
        Err((code, msg)) => return no(code, &msg),
    };
    let body = match body(stream, rest, len, until) {
        Ok(b) => b,
        Err(e) if e.kind() == ErrorKind::TimedOut => {
            return no(408, "the body did not arrive in time");
        }
        Err(e) => return Err(e),
    };
    let Ok(body) = String::from_utf8(body) else {
        return no(400, "the save is not UTF-8 text");
    };
    let parts = match edit::save_parts(&body, MAX_UPLOAD) {
        Ok(p) => p,
        Err(e) => return no(400, &format!("the save: {e}")),
    };
    let _one = ed.saving.lock().unwrap_or_else(|p| p.into_inner());
    // Every file as it is now, and as it would be saved.
    let mut files = Vec::with_capacity(3);
    for w in [Which::List, Which::Symbols, Which::Map] {
        let (old, now) = match ed.read(w) {
            Ok(r) => r,
            Err(e) => return no(500, &e),
        };
        let new = match parts.iter().find(|p| p.name == w.name()) {
            Some(p) if p.base != now => {
                return no(
                    409,
                    &format!(
                        "{} changed on disk since the page loaded it: reload to see it (nothing was written)",
                        ed.path(w).display()
                    ),
                );
            }
            Some(p) => edit::merge_lines(&old, p.text),
            None => old.clone(),
        };
        files.push((w, old, new));
    }
    if let Err(e) = ed.check(&files[0].2, &files[1].2, &files[2].2) {
        return no(422, &format!("{e} (nothing was written)"));
    }
    let changed: Vec<_> = files
        .iter()
        .filter(|(_, old, new)| old != new)
        .map(|(w, _, new)| (ed.path(*w).clone(), new.clone().into_bytes()))
        .collect();
    // write_all renames only once every file is staged: a failure is
    // nothing written, short of one between two renames.
    if let Err(e) = crazy_tools::io::write_all(&changed) {
        return no(500, &e.to_string());
    }
    let versions = files
        .iter()
        .map(|(w, _, new)| format!("{}={}", w.name(), edit::version(new.as_bytes())))
        .collect::<Vec<_>>()
        .join(" ");
    short(stream, 200, "saved", &[("X-Crazy-Versions", versions)])
}

/// The length a PUT announces, within `most`; else the answer to give.
fn length(head: &Head, most: usize) -> Result<usize, (u16, String)> {
    if head.transfer_encoding.is_some() {
        return Err((411, "a save sends its Content-Length, not chunks".into()));
    }
    let len = head
        .content_length
        .as_deref()
        .ok_or((411, "a save sends its Content-Length".to_string()))?;
    let len: u64 = len
        .parse()
        .map_err(|_| (400, "Content-Length is not a number".to_string()))?;
    if len > most as u64 {
        return Err((413, format!("{len} bytes is more than a save may send ({most})")));
    }
    Ok(len as usize)
}

/// `PUT /_edit/picture/NAME`: a new picture beside the list.
fn picture(
    stream: &TcpStream,
    head: &Head,
    rest: &[u8],
    ed: &Edit,
    until: Instant,
    name: &str,
) -> std::io::Result<()> {
    let no = |code, msg: &str| short(stream, code, msg, &[]);
    if head.method != Method::Put {
        return no(405, "a new picture is sent with PUT");
    }
    let ext = name.rsplit_once('.').map(|(_, e)| e.to_ascii_lowercase());
    let Some(&(_, format)) = PICTURES.iter().find(|(e, _)| Some(*e) == ext.as_deref()) else {
        return no(
            400,
            "a new picture's name is NAME.png, .jpg, .jpeg, .gif, .bmp or .webp",
        );
    };
    if !crazy_tools::site::world::is_plain_name(name) {
        return no(
            400,
            "a new picture's name is plain: letters, digits, '.', '-', '_', not first a '.'",
        );
    }
    let len = match length(head, MAX_PICTURE) {
        Ok(l) => l,
        Err((code, msg)) => return no(code, &msg),
    };
    let bytes = match body(stream, rest, len, until) {
        Ok(b) => b,
        Err(e) if e.kind() == ErrorKind::TimedOut => return no(408, "the body did not arrive in time"),
        Err(e) => return Err(e),
    };
    if image::guess_format(&bytes).ok() != Some(format) {
        return no(
            415,
            &format!("the bytes are not the picture {name} says ({format:?})"),
        );
    }
    let dir = ed.list.parent().filter(|d| !d.as_os_str().is_empty());
    let path = dir.map_or_else(|| PathBuf::from(name), |d| d.join(name));
    let _one = ed.saving.lock().unwrap_or_else(|p| p.into_inner());
    // A name is taken, too, when a picture of the list or one beside it has
    // its stem: a texture's files are named by the stem (`<stem>.bitmap`,
    // `<stem>.options`), so two such pictures would make one texture's.
    if let Some(other) = same_stem(ed, dir, name) {
        return no(
            409,
            &format!(
                "{name}: {} has its stem (a texture's files are named by it)",
                other.display()
            ),
        );
    }
    match crazy_tools::io::write_new(&path, &bytes) {
        Ok(()) => short(stream, 201, "saved", &[]),
        Err(e) if std::fs::symlink_metadata(&path).is_ok() => no(409, &e.to_string()),
        Err(e) => no(500, &e.to_string()),
    }
}

/// A picture of the list, or a picture file beside it, whose stem is
/// `name`'s (case as written), if any.
fn same_stem(ed: &Edit, dir: Option<&std::path::Path>, name: &str) -> Option<PathBuf> {
    let stem = |p: &std::path::Path| p.file_stem().map(|s| s.to_os_string());
    let want = stem(std::path::Path::new(name));
    if let Ok((text, _)) = ed.read(Which::List)
        && let Ok(list) = TextureList::parse(&ed.list, &text)
        && let Some(p) = list.files.values().find(|p| stem(p) == want)
    {
        return Some(p.clone());
    }
    let here = dir.map_or_else(|| PathBuf::from("."), PathBuf::from);
    // Bounded: one folder's entries, read once.
    std::fs::read_dir(&here)
        .ok()?
        .flatten()
        .map(|e| e.path())
        .find(|p| {
            let ext = p
                .extension()
                .and_then(|e| e.to_str())
                .map(str::to_ascii_lowercase);
            stem(p) == want && PICTURES.iter().any(|(e, _)| Some(*e) == ext.as_deref())
        })
}

/// A PUT's body of `len` bytes: `rest` (read with the head) and the rest
/// from the stream, by `until`. More than `len` in `rest` is refused by the
/// caller's bound (no pipelining here: one request a connection).
fn body(mut stream: &TcpStream, rest: &[u8], len: usize, until: Instant) -> std::io::Result<Vec<u8>> {
    let mut out = rest[..rest.len().min(len)].to_vec();
    let mut buf = [0u8; 16 * 1024];
    // Bounded: each pass reads at least a byte, or ends.
    while out.len() < len {
        let t = until.saturating_duration_since(Instant::now());
        if t.is_zero() {
            return Err(ErrorKind::TimedOut.into());
        }
        stream.set_read_timeout(Some(t))?;
        let want = (len - out.len()).min(buf.len());
        match stream.read(&mut buf[..want]) {
            Ok(0) => return Err(ErrorKind::UnexpectedEof.into()),
            Ok(k) => out.extend_from_slice(&buf[..k]),
            Err(e) if matches!(e.kind(), ErrorKind::WouldBlock | ErrorKind::TimedOut) => {
                return Err(ErrorKind::TimedOut.into());
            }
            Err(e) if e.kind() == ErrorKind::Interrupted => {}
            Err(e) => return Err(e),
        }
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn secrets_compare_whole() {
        assert!(same_secret("ab12", "ab12"));
        assert!(!same_secret("ab12", "ab13"));
        assert!(!same_secret("ab1", "ab12"));
        assert!(!same_secret("", "a"));
    }
}
