//! `crazy-tools serve`: a folder over HTTP on 127.0.0.1, for the page
//! `site` writes (docs/site.md).
//!
//! Written on std's `TcpListener` rather than an HTTP crate because what
//! matters here is the bounds, each stated: a request's head is at most
//! [`MAX_HEAD`] bytes and must arrive within [`TIMEOUT`]; at most
//! [`MAX_CONNECTIONS`] are answered at once (more get 503); one request a
//! connection; GET and HEAD only; files of at most [`MAX_FILE`] bytes, never
//! outside the folder, never a dot-file. The server runs until it is
//! stopped (Ctrl-C).

use super::site::{Made, SOURCES_FILE, read_made};
use super::{Result, usage};
use clap::Args;
use std::io::{BufRead, BufReader, Read, Write};
use std::net::{Ipv4Addr, TcpListener, TcpStream};
use std::path::{Component, Path, PathBuf};
use std::sync::Arc;
use std::sync::atomic::{AtomicU64, AtomicUsize, Ordering};
use std::time::{Duration, SystemTime};

/// The most bytes of a request's line and headers.
pub const MAX_HEAD: usize = 8 * 1024;
/// How long a client has to send its request, and to take the answer.
pub const TIMEOUT: Duration = Duration::from_secs(10);
/// The most connections answered at once.
pub const MAX_CONNECTIONS: usize = 32;
/// The largest file served.
pub const MAX_FILE: u64 = 64 * 1024 * 1024;
/// How often `--watch` looks at the inputs.
pub const WATCH_EVERY: Duration = Duration::from_millis(400);

const SERVE_HELP: &str = "\
Serves DIR on 127.0.0.1 only (no other machine can connect): / is
DIR/index.html. With --watch, DIR must be a folder `crazy-tools site` wrote:
when the map, the key or symbol table, the texture list or a picture
changes, site runs again as it ran then, and the page reloads itself (it
asks /_watch for the build's number). A folder whose inputs changed after
site wrote it is built again at once. A failed build is reported here and
the page keeps the last good one.

Examples:
  crazy-tools serve out/site
  crazy-tools serve out/site --port 8080 --watch";

/// Arguments of `crazy-tools serve`.
#[derive(Debug, Args)]
#[command(after_help = SERVE_HELP)]
pub struct ServeArgs {
    /// The folder to serve
    #[arg(value_name = "dir")]
    pub dir: PathBuf,
    /// The port on 127.0.0.1 (0: any free one; the line printed names it)
    #[arg(long, value_name = "n", default_value_t = 8064)]
    pub port: u16,
    /// Build the folder again when a file `site` read changes, and reload the page
    #[arg(long)]
    pub watch: bool,
}

/// Runs `crazy-tools serve` (until stopped).
pub fn run(a: ServeArgs) -> Result<()> {
    if !a.dir.is_dir() {
        return Err(usage(format!("{} is not a folder", a.dir.display())));
    }
    let root = a
        .dir
        .canonicalize()
        .map_err(|e| crazy_tools::Error::io(&a.dir, e))?;
    let made = if a.watch { Some(read_made(&a.dir)?) } else { None };
    // What the watch compares against, taken before the port is announced:
    // a change made once a client can know the server is up is a change.
    let seen = made.as_ref().map(|m| first_stamps(m, &a.dir));
    let listener = TcpListener::bind((Ipv4Addr::LOCALHOST, a.port)).map_err(|e| {
        crazy_tools::Error::input(format!("127.0.0.1:{}", a.port), format!("cannot listen: {e}"))
    })?;
    let port = listener
        .local_addr()
        .map_err(|e| crazy_tools::Error::io("the socket", e))?
        .port();
    // The one line a server prints: where to point the browser.
    println!("serving {} at http://127.0.0.1:{port}/", a.dir.display());
    let _ = std::io::stdout().flush();
    // 0: not watching; else the build's number, from 1.
    let build = Arc::new(AtomicU64::new(u64::from(made.is_some())));
    if let (Some(m), Some(seen)) = (made, seen) {
        let (b, dir) = (Arc::clone(&build), a.dir.clone());
        std::thread::spawn(move || watch(m, seen, &dir, &b));
    }
    let busy = Arc::new(AtomicUsize::new(0));
    for stream in listener.incoming() {
        let Ok(stream) = stream else { continue };
        if busy.fetch_add(1, Ordering::SeqCst) >= MAX_CONNECTIONS {
            busy.fetch_sub(1, Ordering::SeqCst);
            let _ = answer(&stream, 503, "text/plain", b"busy", false);
            continue;
        }
        let (root, busy, build) = (root.clone(), Arc::clone(&busy), Arc::clone(&build));
        std::thread::spawn(move || {
            let _ = handle(stream, &root, build.load(Ordering::SeqCst));
            busy.fetch_sub(1, Ordering::SeqCst);
        });
    }
    Ok(())
}

/// The inputs' change times and lengths (a missing file: none).
fn stamps(m: &Made) -> Vec<Option<(SystemTime, u64)>> {
    m.inputs
        .iter()
        .map(|p| {
            let md = std::fs::metadata(m.cwd.join(p)).ok()?;
            Some((md.modified().ok()?, md.len()))
        })
        .collect()
}

/// The stamps the watch starts from: the inputs' as they are now, or, when
/// one changed after `site` wrote the folder (it is stale already), none,
/// so that the first look rebuilds it.
fn first_stamps(m: &Made, dir: &Path) -> Vec<Option<(SystemTime, u64)>> {
    let now = stamps(m);
    let made = std::fs::metadata(dir.join(SOURCES_FILE)).and_then(|md| md.modified());
    let stale = made.is_ok_and(|made| now.iter().flatten().any(|&(t, _)| t > made));
    if stale { Vec::new() } else { now }
}

/// Looks at the inputs every [`WATCH_EVERY`], from `seen`; on a change runs
/// `site` as it ran before, and on success takes the next build number.
fn watch(mut m: Made, mut seen: Vec<Option<(SystemTime, u64)>>, dir: &Path, build: &AtomicU64) {
    let exe = std::env::current_exe();
    loop {
        std::thread::sleep(WATCH_EVERY);
        let now = stamps(&m);
        if now == seen {
            continue;
        }
        // A file still being written settles first.
        std::thread::sleep(WATCH_EVERY);
        // What this build reads: a change from here on, even during the
        // build or just after it, is the next build's.
        let read = stamps(&m);
        let Ok(exe) = &exe else { return };
        let out = std::process::Command::new(exe)
            .args(&m.args)
            .current_dir(&m.cwd)
            .stdin(std::process::Stdio::null())
            .output();
        match out {
            Ok(o) if o.status.success() => {
                let n = build.fetch_add(1, Ordering::SeqCst) + 1;
                eprintln!("crazy-tools: rebuilt (build {n})");
            }
            Ok(o) => eprint!("{}", String::from_utf8_lossy(&o.stderr)),
            Err(e) => eprintln!("crazy-tools: cannot run {}: {e}", exe.display()),
        }
        // The build may name other files (a picture added to the list):
        // those start from how they are now.
        let again = read_made(dir).ok();
        let known: Vec<_> = m.inputs.iter().cloned().zip(read).collect();
        if let Some(again) = again {
            m = again;
        }
        seen = m
            .inputs
            .iter()
            .zip(stamps(&m))
            .map(|(p, now)| known.iter().find(|(q, _)| q == p).map_or(now, |(_, was)| *was))
            .collect();
    }
}

/// One connection: one request, one answer.
fn handle(stream: TcpStream, root: &Path, build: u64) -> std::io::Result<()> {
    stream.set_read_timeout(Some(TIMEOUT))?;
    stream.set_write_timeout(Some(TIMEOUT))?;
    let mut reader = BufReader::new((&stream).take(MAX_HEAD as u64));
    let mut line = String::new();
    reader.read_line(&mut line)?;
    // The headers, up to the blank line (within the head's bound).
    loop {
        let mut h = String::new();
        if reader.read_line(&mut h)? == 0 || h == "\r\n" || h == "\n" {
            break;
        }
    }
    let mut parts = line.split_ascii_whitespace();
    let (method, target) = (parts.next().unwrap_or(""), parts.next().unwrap_or(""));
    let head = method == "HEAD";
    if method != "GET" && !head {
        return answer(&stream, 405, "text/plain", b"GET or HEAD only", head);
    }
    let path = target.split(['?', '#']).next().unwrap_or("");
    if path == "/_watch" {
        return if build > 0 {
            answer(&stream, 200, "text/plain", build.to_string().as_bytes(), head)
        } else {
            answer(&stream, 404, "text/plain", b"not watching", head)
        };
    }
    match file_of(root, path) {
        Some(f) => match read_bounded(&f) {
            Some(bytes) => answer(&stream, 200, content_type(&f), &bytes, head),
            None => answer(&stream, 404, "text/plain", b"not found", head),
        },
        None => answer(&stream, 404, "text/plain", b"not found", head),
    }
}

/// The file a request's path names under `root`: `%XX` decoded, no `..`,
/// no dot-file, a folder's `index.html`.
fn file_of(root: &Path, target: &str) -> Option<PathBuf> {
    let decoded = percent_decode(target.strip_prefix('/')?)?;
    let rel = Path::new(&decoded);
    let mut p = root.to_path_buf();
    for c in rel.components() {
        match c {
            Component::Normal(s) if !s.to_string_lossy().starts_with('.') => p.push(s),
            Component::CurDir => {}
            _ => return None,
        }
    }
    if p.is_dir() {
        p.push("index.html");
    }
    // A link out of the folder is not followed.
    let real = p.canonicalize().ok()?;
    (real.starts_with(root) && real.is_file()).then_some(real)
}

fn percent_decode(s: &str) -> Option<String> {
    let b = s.as_bytes();
    let mut out = Vec::with_capacity(b.len());
    let mut i = 0;
    while i < b.len() {
        if b[i] == b'%' {
            let hex = std::str::from_utf8(b.get(i + 1..i + 3)?).ok()?;
            out.push(u8::from_str_radix(hex, 16).ok()?);
            i += 3;
        } else {
            out.push(b[i]);
            i += 1;
        }
    }
    let s = String::from_utf8(out).ok()?;
    (!s.contains(['\0', '\\'])).then_some(s)
}

fn read_bounded(p: &Path) -> Option<Vec<u8>> {
    let f = std::fs::File::open(p).ok()?;
    if f.metadata().ok()?.len() > MAX_FILE {
        return None;
    }
    let mut bytes = Vec::new();
    f.take(MAX_FILE).read_to_end(&mut bytes).ok()?;
    Some(bytes)
}

fn content_type(p: &Path) -> &'static str {
    match p.extension().and_then(|e| e.to_str()).unwrap_or("") {
        "html" => "text/html; charset=utf-8",
        "js" => "text/javascript; charset=utf-8",
        "wasm" => "application/wasm",
        "txt" | "md" => "text/plain; charset=utf-8",
        "png" => "image/png",
        "gif" => "image/gif",
        "css" => "text/css; charset=utf-8",
        _ => "application/octet-stream",
    }
}

fn answer(mut stream: &TcpStream, code: u16, kind: &str, body: &[u8], head: bool) -> std::io::Result<()> {
    let reason = match code {
        200 => "OK",
        404 => "Not Found",
        405 => "Method Not Allowed",
        _ => "Service Unavailable",
    };
    write!(
        stream,
        "HTTP/1.1 {code} {reason}\r\nContent-Type: {kind}\r\nContent-Length: {}\r\nCache-Control: no-cache\r\nConnection: close\r\n\r\n",
        body.len()
    )?;
    if !head {
        stream.write_all(body)?;
    }
    stream.flush()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn paths_stay_in_the_folder() {
        let d = tempfile::tempdir().unwrap();
        let root = d.path().canonicalize().unwrap();
        std::fs::write(root.join("index.html"), "x").unwrap();
        std::fs::write(root.join(".crazy-site"), "x").unwrap();
        std::fs::create_dir(root.join("world")).unwrap();
        std::fs::write(root.join("world/a b.txt"), "x").unwrap();
        assert_eq!(file_of(&root, "/"), Some(root.join("index.html")));
        assert_eq!(
            file_of(&root, "/world/a%20b.txt"),
            Some(root.join("world/a b.txt"))
        );
        for bad in [
            "/../etc/passwd",
            "/.crazy-site",
            "/world/../../x",
            "/%2e%2e/x",
            "/%zz",
            "x",
            "/nope",
        ] {
            assert_eq!(file_of(&root, bad), None, "{bad}");
        }
    }
}
