//! `crazy-tools serve`: a folder over HTTP on 127.0.0.1, for the page
//! `site` writes (docs/site.md); `site --serve` runs the same server.
//!
//! Written on std's `TcpListener` rather than an HTTP crate (docs/site.md
//! weighs tiny_http and hyper, with figures) because what matters here is the bounds, each stated
//! and each a constant below. The head is read by [`crazy_tools::http`], a
//! pure function the fuzzer drives; [`conn`] reads and answers one
//! connection, [`files`] finds and sends a file, [`watch`] rebuilds.
//!
//! Two kinds of slot, so that slow clients do not take what fresh ones
//! need: at most [`MAX_HEADS`] connections still sending their head, each
//! given [`HEAD_TIME`] from accept for the whole head (not per read), the
//! oldest closed when one more arrives; and at most [`MAX_CONNECTIONS`]
//! being answered, each within [`ANSWER_TIME`], more get 503. A fresh
//! client's head comes in one packet: it is read within milliseconds
//! however many slow ones wait, since a slow one is closed to make room.

mod conn;
pub mod edit;
mod files;
pub mod watch;

use super::{Result, usage};
use clap::Args;
use std::collections::VecDeque;
use std::io::Write;
use std::net::{Ipv4Addr, Shutdown, TcpListener, TcpStream};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU64, AtomicUsize};
use std::sync::{Arc, Mutex};
use std::time::Duration;

pub use crazy_tools::http::MAX_HEAD;
/// The port served when none is given.
pub const PORT: u16 = 8064;
/// How long a client has to send its whole head, from accept.
pub const HEAD_TIME: Duration = Duration::from_secs(10);
/// The most connections still sending their head; one more closes the
/// oldest of them.
pub const MAX_HEADS: usize = 128;
/// The most connections answered at once (more get 503).
pub const MAX_CONNECTIONS: usize = 32;
/// How long one write of an answer may wait for the client to take bytes.
pub const TIMEOUT: Duration = Duration::from_secs(10);
/// How long a whole answer may take.
pub const ANSWER_TIME: Duration = Duration::from_secs(60);
/// The bytes of a file read and sent at a time: a connection holds no more
/// of a file than this.
pub const CHUNK: usize = 64 * 1024;
/// The stack of each connection's thread: its buffers are on the heap.
pub const STACK: usize = 256 * 1024;

const SERVE_HELP: &str = "\
Serves DIR on 127.0.0.1 only (no other machine can connect): / is
DIR/index.html. Never a path outside DIR, never a dot-file or a file in a
dot-folder (links are followed first, name by name). Nothing in DIR decides
what runs: serve reads files and writes none. To build a site again when
its inputs change, and reload the page, run site with --serve --watch.

Bounds: a request's head is at most 8 KiB (414, 431) and must arrive within
10 s of connecting (408); 128 connections may be sending their head (one
more closes the oldest) and 32 be answered at once (more get 503); files
are sent 64 KiB at a time, so memory stays under about 160 x 72 KiB of
buffers plus the threads' stacks. Range (one bytes range: 206, 416) and
If-Modified-Since (304) are answered.

Examples:
  crazy-tools serve out/site
  crazy-tools serve out/site --port 8080";

/// Arguments of `crazy-tools serve`.
#[derive(Debug, Args)]
#[command(after_long_help = SERVE_HELP)]
pub struct ServeArgs {
    /// The folder to serve
    #[arg(value_name = "dir")]
    pub dir: PathBuf,
    /// The port on 127.0.0.1 (0: any free one; the line printed names it)
    #[arg(long, value_name = "n", default_value_t = PORT)]
    pub port: u16,
    /// Gone: a folder does not say what runs (site --serve --watch does this)
    #[arg(long, hide = true)]
    pub watch: bool,
}

/// Runs `crazy-tools serve` (until stopped).
pub fn run(a: ServeArgs) -> Result<()> {
    if a.watch {
        return Err(usage(
            "serve --watch is gone (a served folder must not say what runs): build, serve and watch \
             with `crazy-tools site LIST --map … -o DIR --serve --watch`",
        ));
    }
    let root = root_of(&a.dir)?;
    let listener = listen(&a.dir, a.port)?;
    serve(listener, root, Arc::new(AtomicU64::new(0)), None);
    Ok(())
}

/// `dir`, made canonical: what every path served must lie in.
pub fn root_of(dir: &Path) -> Result<PathBuf> {
    if !dir.is_dir() {
        return Err(usage(format!("{} is not a folder", dir.display())));
    }
    Ok(dir.canonicalize().map_err(|e| crazy_tools::Error::io(dir, e))?)
}

/// Listens on 127.0.0.1:`port` and prints the one line a server prints:
/// where to point the browser.
pub fn listen(dir: &Path, port: u16) -> Result<TcpListener> {
    let (listener, port) = bind(port)?;
    println!("serving {} at http://127.0.0.1:{port}/", dir.display());
    let _ = std::io::stdout().flush();
    Ok(listener)
}

/// Listens on 127.0.0.1:`port` (0: any free one); the port taken.
pub fn bind(port: u16) -> Result<(TcpListener, u16)> {
    let listener = TcpListener::bind((Ipv4Addr::LOCALHOST, port))
        .map_err(|e| crazy_tools::Error::input(format!("127.0.0.1:{port}"), format!("cannot listen: {e}")))?;
    let port = listener
        .local_addr()
        .map_err(|e| crazy_tools::Error::io("the socket", e))?
        .port();
    Ok((listener, port))
}

/// What every connection's thread shares.
struct Shared {
    /// The folder, canonical.
    root: PathBuf,
    /// 0: not watching (`/_watch` is 404); else the build's number, from 1.
    build: Arc<AtomicU64>,
    /// The editor's files and token (`crazy-tools edit`); none: `/_edit/`
    /// is a path like any other, and PUT is 405.
    edit: Option<edit::Edit>,
    /// The connections still sending their head, oldest first, by number.
    heads: Mutex<VecDeque<(u64, TcpStream)>>,
    /// How many are being answered.
    answering: AtomicUsize,
}

impl Shared {
    /// Connection `id` no longer holds a head slot.
    fn leave_heads(&self, id: u64) {
        let mut heads = self.heads.lock().unwrap_or_else(|p| p.into_inner());
        heads.retain(|(i, _)| *i != id);
    }
}

/// Answers connections on `listener` until the process is stopped; `build`
/// is the number `/_watch` answers (0: not watching); with `edit`, the
/// editor's requests too.
pub fn serve(listener: TcpListener, root: PathBuf, build: Arc<AtomicU64>, edit: Option<edit::Edit>) {
    let shared = Arc::new(Shared {
        root,
        build,
        edit,
        heads: Mutex::new(VecDeque::new()),
        answering: AtomicUsize::new(0),
    });
    let mut next = 0u64;
    for stream in listener.incoming() {
        let Ok(stream) = stream else {
            // Out of file descriptors, say: the next accept may work once
            // connections end; not a busy loop meanwhile.
            std::thread::sleep(Duration::from_millis(10));
            continue;
        };
        next += 1;
        let id = next;
        let Ok(handle) = stream.try_clone() else { continue };
        {
            let mut heads = shared.heads.lock().unwrap_or_else(|p| p.into_inner());
            if heads.len() >= MAX_HEADS
                && let Some((_, oldest)) = heads.pop_front()
            {
                // Its thread's read ends at once and it closes.
                let _ = oldest.shutdown(Shutdown::Both);
            }
            heads.push_back((id, handle));
        }
        let sh = Arc::clone(&shared);
        let spawned = std::thread::Builder::new()
            .stack_size(STACK)
            .spawn(move || conn::handle(stream, id, &sh));
        if spawned.is_err() {
            shared.leave_heads(id);
        }
    }
}
