//! `crazy-tools site` and `serve`: the folder written, its errors, the
//! server's bounds; and the page in headless Chromium (Debian's `chromium`,
//! which `.ci/run` installs; skipped, visibly, where it is absent), driven
//! over the DevTools protocol: its frames equal `preview`'s and `walk`'s
//! pixel for pixel, keys move it as `walk` moves, a bad fragment says so.

use crate::util::{Scratch, gnu_make, make_ok, readme_makefile, root};
use base64::Engine as _;
use serde_json::{Value, json};
use std::io::{BufRead, BufReader, Read, Write};
use std::net::TcpStream;
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

/// The page's engine the binary holds: the committed build of `web/`
/// (`.ci/run` checks it is web/ as built now).
fn engine() -> Vec<u8> {
    std::fs::read(root().join("src/cli/crazy.wasm")).unwrap()
}

/// `crazy-tools site` of the demo (its text map, table and list) into
/// `s/site`, with `extra` arguments (`--wasm FILE` among them, or the
/// binary's own engine).
fn demo_site(s: &Scratch, extra: &[&str]) -> crate::util::Run {
    let r = root();
    let (map, sym, list) = (
        r.join("maps/arena1.txt"),
        r.join("maps/arena1.sym"),
        r.join("maps/arena1.textures"),
    );
    let mut args = vec![
        "site",
        list.to_str().unwrap(),
        "--map",
        map.to_str().unwrap(),
        "-s",
        sym.to_str().unwrap(),
        "-o",
        "site",
    ];
    args.extend(extra);
    s.run(&args)
}

#[test]
fn site_writes_the_page_the_engine_and_the_c64_files() {
    let s = Scratch::new("site-files");
    demo_site(&s, &["--pos", "2.5,3.5"]).ok();
    for f in ["index.html", "crazy.js", "crazy.wasm", "world/world.txt"] {
        assert!(s.path("site").join(f).is_file(), "{f}\n{}", s.listing());
    }
    // Nothing in the folder says what ran (serve once re-ran what
    // `.crazy-site` named).
    assert!(!s.path("site/.crazy-site").exists(), "{}", s.listing());
    assert!(s.read("site/crazy.wasm") == engine(), "not the committed engine");
    let world = String::from_utf8(s.read("site/world/world.txt")).unwrap();
    let w = crazy_tools::site::world::World::parse(Path::new("world.txt"), &world).unwrap();
    assert_eq!(w.start.x.raw(), 640);
    assert_eq!(w.map.1.w, 64);
    assert_eq!(w.textures.len(), 40);
    assert_eq!(w.animations.len(), 1);
    // The files are the C64's: the map and key as mapmake writes them, each
    // texture 6,402 bytes at $8000.
    let m = s.run(&[
        "mapmake",
        root().join("maps/arena1.txt").to_str().unwrap(),
        "--symbols",
        root().join("maps/arena1.sym").to_str().unwrap(),
        "-o",
        "arena1.map",
    ]);
    m.ok();
    assert_eq!(s.read("site/world/arena1.map"), s.read("arena1.map"));
    assert_eq!(s.read("site/world/arena1.key"), s.read("arena1.key"));
    for name in w.textures.values() {
        let b = s.read(&format!("site/world/{name}"));
        assert_eq!((b.len(), b[0], b[1]), (6402, 0x00, 0x80), "{name}");
    }
    // Same inputs, same bytes.
    let first: Vec<Vec<u8>> = w
        .files()
        .iter()
        .map(|f| s.read(&format!("site/world/{f}")))
        .collect();
    demo_site(&s, &["--pos", "2.5,3.5"]).ok();
    let again: Vec<Vec<u8>> = w
        .files()
        .iter()
        .map(|f| s.read(&format!("site/world/{f}")))
        .collect();
    assert!(first == again, "a second site wrote other bytes");
}

#[test]
fn site_errors_name_the_cause_and_write_nothing() {
    let s = Scratch::new("site-errors");
    s.write("not.wasm", b"\x7fELF\x02\x01\x01\x00 not a module");
    demo_site(&s, &["--wasm", "not.wasm"]).fails(1, &["not.wasm:byte 0: not a WebAssembly module"]);
    // A --wasm file that is not there is a missing input, not a usage error.
    demo_site(&s, &["--wasm", "missing.wasm"]).fails(1, &["missing.wasm: no such file"]);
    demo_site(&s, &["--pos", "0.5,0.5"]).fails(1, &["inside a wall"]);
    s.write("file", b"x");
    let r = root();
    s.run(&[
        "site",
        r.join("maps/arena1.textures").to_str().unwrap(),
        "--map",
        r.join("maps/arena1.txt").to_str().unwrap(),
        "-s",
        r.join("maps/arena1.sym").to_str().unwrap(),
        "-o",
        "file",
    ])
    .fails(2, &["-o file is a file"]);
    s.write("bad.textures", b"1 nowhere.png\n");
    s.run(&[
        "site",
        "bad.textures",
        "--map",
        r.join("maps/arena1.txt").to_str().unwrap(),
        "-s",
        r.join("maps/arena1.sym").to_str().unwrap(),
        "-o",
        "out",
    ])
    .fails(1, &["nowhere.png"]);
    assert!(
        !s.path("site").exists() && !s.path("out").exists(),
        "{}",
        s.listing()
    );
}

/// The program alone, copied into a folder of its own with nothing beside
/// it (what `cargo install` leaves), run from another folder: `site` needs
/// no module beside it, no `--wasm`, no toolchain target, and writes the
/// engine it holds.
#[test]
fn the_installed_program_alone_writes_the_page_with_its_own_engine() {
    let s = Scratch::new("site-installed");
    let bin = s.path("bin/crazy-tools");
    std::fs::create_dir_all(bin.parent().unwrap()).unwrap();
    std::fs::copy(env!("CARGO_BIN_EXE_crazy-tools"), &bin).unwrap();
    std::fs::create_dir_all(s.path("mine")).unwrap();
    let r = root();
    let out = Command::new(&bin)
        .args(["site", r.join("maps/arena1.textures").to_str().unwrap(), "--map"])
        .args([r.join("maps/arena1.txt"), "-s".into(), r.join("maps/arena1.sym")])
        .args(["-o", "site"])
        .current_dir(s.path("mine"))
        .output()
        .unwrap();
    assert!(
        out.status.success() && out.stderr.is_empty(),
        "exit {:?}: {}",
        out.status.code(),
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(
        s.read("mine/site/crazy.wasm") == engine(),
        "not the committed engine"
    );
    for f in ["index.html", "crazy.js", "world/world.txt", "world/arena1.map"] {
        assert!(s.path("mine/site").join(f).is_file(), "{f}\n{}", s.listing());
    }
}

/// The committed engine builds to the same bytes in any clone on any
/// machine (with the same rustc): the only paths in it are the
/// workspace's, relative (`src/...`), and the toolchain's own
/// (`/rustc/<commit>/...`, `/rust/deps/...`); none of a registry crate
/// (`$CARGO_HOME/registry/src/...`), of the clone or of its target folder.
#[test]
fn the_committed_engine_names_no_path_of_the_machine_that_built_it() {
    // The editor's dither module holds the picture decoders' panic
    // locations: under the registry, which make writes as /cargo.
    for (name, file, allowed) in [
        ("crazy.wasm", "src/site/player.rs", &[][..]),
        (
            "dither.wasm",
            "src/dither/dbs/search.rs",
            &["/cargo/registry/src/"][..],
        ),
    ] {
        let wasm = std::fs::read(root().join("src/cli").join(name)).unwrap();
        let is_path = |b: u8| b.is_ascii_alphanumeric() || b"_./-+".contains(&b);
        let mut paths = Vec::new();
        for i in 0..wasm.len().saturating_sub(3) {
            if &wasm[i..i + 3] == b".rs" && !wasm.get(i + 3).is_some_and(|&b| is_path(b)) {
                let start = (0..i).rev().find(|&j| !is_path(wasm[j])).map_or(0, |j| j + 1);
                paths.push(String::from_utf8_lossy(&wasm[start..i + 3]).into_owned());
            }
        }
        // The library's panics name their files: the check sees something.
        assert!(paths.iter().any(|p| p == file), "{name}: {paths:?}");
        let machine: Vec<&String> = paths
            .iter()
            .filter(|p| {
                p.starts_with('/')
                    && !p.starts_with("/rustc/")
                    && !p.starts_with("/rust/deps/")
                    && !allowed.iter().any(|a| p.starts_with(a))
            })
            .collect();
        assert!(
            machine.is_empty(),
            "absolute paths in src/cli/{name}: {machine:?}"
        );
        let text = String::from_utf8_lossy(&wasm).replace("/cargo/registry/src/", "/cargo/");
        let root = root().display().to_string();
        for leak in [
            root.as_str(),
            "/.cargo/",
            "registry/src",
            "/home/",
            "/root/",
            "/tmp/",
            "/target/",
        ] {
            assert!(!text.contains(leak), "src/cli/{name} names {leak:?}");
        }
    }
}

/// A running `crazy-tools serve` (or `site --serve`), stopped when dropped.
struct Server {
    child: Child,
    url: String,
}

impl Server {
    fn start(dir: &Path, extra: &[&str]) -> Server {
        let mut args = vec!["serve".into(), dir.to_string_lossy().into_owned()];
        args.extend(extra.iter().map(|a| a.to_string()));
        Server::run(&std::env::current_dir().unwrap(), &args)
    }

    /// `crazy-tools ARGS --port 0` in `cwd`, once it has said where it listens.
    fn run(cwd: &Path, args: &[String]) -> Server {
        // `edit` makes the page's folder in the temporary folder: the
        // scratch one's, since a killed server cannot remove it.
        let tmp = cwd.join("tmp");
        std::fs::create_dir_all(&tmp).unwrap();
        let mut child = Command::new(env!("CARGO_BIN_EXE_crazy-tools"))
            .args(args)
            .args(["--port", "0"])
            .env("TMPDIR", &tmp)
            .current_dir(cwd)
            .stdout(Stdio::piped())
            .stderr(Stdio::null())
            .spawn()
            .expect("run crazy-tools serve");
        let mut line = String::new();
        BufReader::new(child.stdout.take().unwrap())
            .read_line(&mut line)
            .unwrap();
        let url = line
            .split_whitespace()
            .last()
            .unwrap_or_else(|| panic!("serve printed {line:?}"))
            .to_string();
        Server { child, url }
    }

    fn port(&self) -> u16 {
        let after = self.url.strip_prefix("http://127.0.0.1:").unwrap();
        after.split('/').next().unwrap().parse().unwrap()
    }

    /// The server's peak resident memory so far, in KiB (Linux's
    /// /proc/PID/status VmHWM).
    fn peak_kib(&self) -> u64 {
        let status = std::fs::read_to_string(format!("/proc/{}/status", self.child.id())).unwrap();
        status
            .lines()
            .find_map(|l| l.strip_prefix("VmHWM:"))
            .and_then(|v| v.trim().trim_end_matches("kB").trim().parse().ok())
            .unwrap()
    }
}

impl Drop for Server {
    fn drop(&mut self) {
        let _ = self.child.kill();
        let _ = self.child.wait();
    }
}

/// An answer: the status code, the head's text and the body; and whether
/// the connection ended cleanly (not reset).
struct Answer {
    code: u16,
    head: String,
    body: Vec<u8>,
    clean: bool,
}

/// A raw request to 127.0.0.1:`port`.
fn ask(port: u16, raw: &[u8]) -> Answer {
    let mut c = TcpStream::connect(("127.0.0.1", port)).unwrap();
    c.set_read_timeout(Some(Duration::from_secs(30))).unwrap();
    let _ = c.write_all(raw);
    let mut answer = Vec::new();
    let clean = c.read_to_end(&mut answer).is_ok();
    let split = answer.windows(4).position(|w| w == b"\r\n\r\n");
    let head = String::from_utf8_lossy(&answer[..split.unwrap_or(answer.len())]).into_owned();
    let code = head
        .split_whitespace()
        .nth(1)
        .and_then(|c| c.parse().ok())
        .unwrap_or(0);
    let body = split.map_or(Vec::new(), |i| answer[i + 4..].to_vec());
    Answer {
        code,
        head,
        body,
        clean,
    }
}

/// A raw request: the status code and the body.
fn request(port: u16, raw: &[u8]) -> (u16, Vec<u8>) {
    let a = ask(port, raw);
    (a.code, a.body)
}

fn get(port: u16, path: &str) -> (u16, Vec<u8>) {
    request(
        port,
        format!("GET {path} HTTP/1.1\r\nHost: 127.0.0.1\r\nConnection: close\r\n\r\n").as_bytes(),
    )
}

#[test]
fn serve_answers_inside_the_folder_only() {
    use std::os::unix::fs::symlink;
    let s = Scratch::new("serve");
    s.write("site/index.html", b"<p>hi</p>");
    s.write("site/world/a.bitmap", b"\x00\x80");
    s.write("site/.crazy-site", b"secret");
    s.write("site/.hidden", b"secret");
    s.write("site/.git/config", b"secret");
    s.write("outside.txt", b"outside");
    // Links to dot-names, and through a dot-folder: each is found only
    // after the link is followed.
    symlink(".hidden", s.path("site/visible.txt")).unwrap();
    symlink(".crazy-site", s.path("site/sources.txt")).unwrap();
    symlink(".git", s.path("site/g")).unwrap();
    symlink("../.git/config", s.path("site/world/config")).unwrap();
    symlink("world", s.path("site/w")).unwrap();
    let srv = Server::start(&s.path("site"), &[]);
    let p = srv.port();
    assert_eq!(get(p, "/"), (200, b"<p>hi</p>".to_vec()));
    assert_eq!(get(p, "/world/a.bitmap").1, b"\x00\x80");
    assert_eq!(get(p, "/w/a.bitmap").1, b"\x00\x80");
    for bad in [
        "/.crazy-site",
        "/.hidden",
        "/visible.txt",
        "/sources.txt",
        "/g/config",
        "/g",
        "/world/config",
        "/../outside.txt",
        "/%2e%2e/outside.txt",
        "/nope",
        "/_watch",
    ] {
        assert_eq!(get(p, bad).0, 404, "{bad}");
    }
    assert_eq!(request(p, b"POST / HTTP/1.1\r\n\r\n").0, 405);
    let (code, body) = request(p, b"HEAD / HTTP/1.1\r\n\r\n");
    assert_eq!((code, body.len()), (200, 0));
    s.run(&["serve", "nowhere"])
        .fails(2, &["nowhere is not a folder"]);
}

/// A link swapped in while a request is answered (by someone who can write
/// in the folder) never sends a file from outside it: what was opened is
/// checked again by the kernel's name for it (a tester saw 47 of 2,300
/// answers leak before).
#[cfg(target_os = "linux")]
#[test]
fn serve_sends_nothing_from_outside_through_a_swapped_link() {
    let s = Scratch::new("serve-race");
    s.write("site/index.html", b"<p>hi</p>");
    s.write("site/inside.txt", b"inside");
    s.write("outside/secret.txt", b"SECRET");
    let srv = Server::start(&s.path("site"), &[]);
    let p = srv.port();
    let site = s.path("site");
    let stop = std::sync::Arc::new(std::sync::atomic::AtomicBool::new(false));
    let swapper = {
        let (site, stop) = (site.clone(), std::sync::Arc::clone(&stop));
        std::thread::spawn(move || {
            let race = site.join("race.txt");
            let tmp = site.join("race.tmp");
            while !stop.load(std::sync::atomic::Ordering::Relaxed) {
                let _ = std::fs::remove_file(&tmp);
                let _ = std::fs::hard_link(site.join("inside.txt"), &tmp);
                let _ = std::fs::rename(&tmp, &race);
                let _ = std::os::unix::fs::symlink("../outside/secret.txt", &tmp);
                let _ = std::fs::rename(&tmp, &race);
            }
        })
    };
    let (mut leaks, mut answers) = (0, 0);
    let until = std::time::Instant::now() + Duration::from_secs(3);
    while std::time::Instant::now() < until {
        let (code, body) = get(p, "/race.txt");
        answers += 1;
        if code == 200 && body.windows(6).any(|w| w == b"SECRET") {
            leaks += 1;
        }
    }
    stop.store(true, std::sync::atomic::Ordering::Relaxed);
    swapper.join().unwrap();
    assert_eq!(leaks, 0, "{leaks} of {answers} answers sent the outside file");
    assert!(answers > 50, "only {answers} answers");
}

#[test]
fn serve_refuses_odd_requests_with_their_status_and_closes_cleanly() {
    let s = Scratch::new("serve-odd");
    s.write("site/index.html", b"<p>hi</p>");
    let srv = Server::start(&s.path("site"), &[]);
    let p = srv.port();
    // A request line past 8 KiB is refused, never acted on cut short.
    let mut line = b"GET /".to_vec();
    line.extend(std::iter::repeat_n(b'a', 20_000));
    line.extend(b" HTTP/1.1\r\n\r\n");
    let a = ask(p, &line);
    assert_eq!((a.code, a.clean), (414, true), "{}", a.head);
    // A head past 8 KiB: 431, and the rest read so that the close is clean.
    let mut head = b"GET / HTTP/1.1\r\n".to_vec();
    while head.len() < 20_000 {
        head.extend(b"X-Filler: aaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaa\r\n");
    }
    head.extend(b"\r\n");
    let a = ask(p, &head);
    assert_eq!((a.code, a.clean), (431, true), "{}", a.head);
    for (raw, code) in [
        (&b"GET /\xff\xfe HTTP/1.1\r\n\r\n"[..], 400),
        (b"GET / HTTP/1.1\r\nX-Name: \xff\xfe\r\n\r\n", 400),
        (b"GET / HTTP/1.1\r\nno colon here\r\n\r\n", 400),
        (b"GET / HTTP/2.0\r\n\r\n", 505),
    ] {
        assert_eq!(request(p, raw).0, code, "{}", String::from_utf8_lossy(raw));
    }
    // HTTP/0.9 sends its line and waits (no empty line): answered at once.
    let t = Instant::now();
    let mut c = TcpStream::connect(("127.0.0.1", p)).unwrap();
    c.set_read_timeout(Some(Duration::from_secs(30))).unwrap();
    c.write_all(b"GET /\r\n").unwrap();
    let mut answer = String::new();
    let _ = c.read_to_string(&mut answer);
    assert!(answer.starts_with("HTTP/1.1 400 "), "{answer:?}");
    assert!(t.elapsed() < Duration::from_secs(5), "{:?}", t.elapsed());
    // Still serving.
    assert_eq!(get(p, "/").0, 200);
}

#[test]
fn serve_answers_ranges_and_if_modified_since() {
    let s = Scratch::new("serve-range");
    let bytes: Vec<u8> = (0..100_000u32).map(|i| (i * 7 % 251) as u8).collect();
    s.write("site/big.bin", &bytes);
    let srv = Server::start(&s.path("site"), &[]);
    let p = srv.port();
    let with = |h: &str| ask(p, format!("GET /big.bin HTTP/1.1\r\n{h}\r\n\r\n").as_bytes());
    let whole = ask(p, b"GET /big.bin HTTP/1.1\r\n\r\n");
    assert_eq!(whole.code, 200);
    assert!(whole.body == bytes, "the whole file, streamed");
    assert!(whole.head.contains("Accept-Ranges: bytes"), "{}", whole.head);
    let a = with("Range: bytes=10-19");
    assert_eq!((a.code, &a.body[..]), (206, &bytes[10..20]));
    assert!(a.head.contains("Content-Range: bytes 10-19/100000"), "{}", a.head);
    let a = with("Range: bytes=-5");
    assert_eq!((a.code, &a.body[..]), (206, &bytes[99_995..]));
    let a = with("Range: bytes=65530-65545");
    assert_eq!(
        (a.code, &a.body[..]),
        (206, &bytes[65_530..65_546]),
        "across a chunk's end"
    );
    let a = with("Range: bytes=100000-");
    assert_eq!(a.code, 416);
    assert!(a.head.contains("Content-Range: bytes */100000"), "{}", a.head);
    // Several ranges: the whole file (a server may answer 200).
    assert_eq!(with("Range: bytes=0-1,5-6").code, 200);
    let modified = whole
        .head
        .lines()
        .find_map(|l| l.strip_prefix("Last-Modified: "))
        .unwrap()
        .to_string();
    let a = with(&format!("If-Modified-Since: {modified}"));
    assert_eq!((a.code, a.body.len()), (304, 0), "{}", a.head);
    assert_eq!(with("If-Modified-Since: Thu, 01 Jan 1970 00:00:00 GMT").code, 200);
    // If-Range: the part only while the file is the one the client had.
    let a = with(&format!("Range: bytes=0-3\r\nIf-Range: {modified}"));
    assert_eq!(a.code, 206);
    assert_eq!(
        with("Range: bytes=0-3\r\nIf-Range: Thu, 01 Jan 1970 00:00:00 GMT").code,
        200
    );
}

#[test]
fn serve_answers_a_fresh_client_while_slow_ones_send_their_heads() {
    let s = Scratch::new("serve-slow");
    s.write("site/index.html", b"<p>hi</p>");
    let srv = Server::start(&s.path("site"), &[]);
    let p = srv.port();
    let begun = Instant::now();
    // More slow clients than there are head slots (128) and answer slots
    // (32), each with part of a head.
    let slow: Vec<TcpStream> = (0..200)
        .map(|_| {
            let mut c = TcpStream::connect(("127.0.0.1", p)).unwrap();
            c.write_all(b"GET / HTTP/1.1\r\nHost: x\r\n").unwrap();
            c
        })
        .collect();
    // One more that keeps sending, a byte a second: its head is bounded
    // from the connect, not by the pause between bytes.
    let mut trickle = TcpStream::connect(("127.0.0.1", p)).unwrap();
    trickle.write_all(b"GET / HTTP/1.1\r\nX: ").unwrap();
    std::thread::sleep(Duration::from_millis(300));
    for _ in 0..5 {
        let t = Instant::now();
        let (code, body) = get(p, "/");
        assert_eq!((code, &body[..]), (200, &b"<p>hi</p>"[..]));
        assert!(
            t.elapsed() < Duration::from_secs(2),
            "a fresh request took {:?}",
            t.elapsed()
        );
    }
    // The oldest slow ones were closed to make room, at once.
    let mut first = &slow[0];
    first.set_read_timeout(Some(Duration::from_secs(5))).unwrap();
    let mut buf = [0u8; 64];
    assert!(matches!(first.read(&mut buf), Ok(0) | Err(_)));
    let trickled = Instant::now();
    trickle
        .set_read_timeout(Some(Duration::from_millis(100)))
        .unwrap();
    let mut answer = Vec::new();
    // Bounded: 20 s at most, a byte a second.
    while begun.elapsed() < Duration::from_secs(20) {
        if trickle.write_all(b"a").is_err() {
            break;
        }
        match trickle.read(&mut buf) {
            Ok(0) => break,
            Ok(k) => answer.extend(&buf[..k]),
            Err(_) => std::thread::sleep(Duration::from_millis(900)),
        }
    }
    let answer = String::from_utf8_lossy(&answer);
    assert!(
        answer.starts_with("HTTP/1.1 408 "),
        "{answer:?} after {:?}",
        trickled.elapsed()
    );
    assert!(begun.elapsed() < Duration::from_secs(14), "{:?}", begun.elapsed());
    assert_eq!(get(p, "/").0, 200);
}

#[test]
fn serve_streams_files_memory_stays_bounded() {
    let s = Scratch::new("serve-memory");
    s.write("site/index.html", b"<p>hi</p>");
    // 60 MB, sparse: no disk to speak of, but read as 60 MB.
    let big = std::fs::File::create(s.path("site/big.bin")).unwrap();
    big.set_len(60_000_000).unwrap();
    let srv = Server::start(&s.path("site"), &[]);
    let p = srv.port();
    // 32 clients ask for it and do not read (the answer slots full), and
    // 128 more are sending heads.
    let stuck: Vec<TcpStream> = (0..32)
        .map(|_| {
            let mut c = TcpStream::connect(("127.0.0.1", p)).unwrap();
            c.write_all(b"GET /big.bin HTTP/1.1\r\n\r\n").unwrap();
            c
        })
        .collect();
    let heads: Vec<TcpStream> = (0..128)
        .map(|_| {
            let mut c = TcpStream::connect(("127.0.0.1", p)).unwrap();
            c.write_all(b"GET /big.bin HTTP/1.1\r\n").unwrap();
            c
        })
        .collect();
    std::thread::sleep(Duration::from_secs(2));
    let kib = srv.peak_kib();
    if std::env::var_os("PRINT_SERVE").is_some() {
        eprintln!("serve's peak resident memory: {kib} KiB");
    }
    // docs/site.md: under 64 MiB (the whole file read by each would be
    // 32 x 60 MB).
    assert!(kib < 64 * 1024, "serve's peak resident memory {kib} KiB");
    drop((stuck, heads));
}

#[test]
fn serve_watch_is_gone_and_a_sent_folder_runs_nothing() {
    let s = Scratch::new("serve-sent");
    for f in ["arena1.txt", "arena1.sym"] {
        std::fs::copy(root().join("maps").join(f), s.path(f)).unwrap();
    }
    std::fs::create_dir(s.path("elsewhere")).unwrap();
    // A folder someone sent: its .crazy-site names another command, another
    // output and another folder to run in, as the old serve --watch ran.
    let (txt, sym, victim) = (s.path("arena1.txt"), s.path("arena1.sym"), s.path("victim.map"));
    let crafted = format!(
        "cwd {}\narg mapmake\narg {}\narg -s\narg {}\narg -o\narg {}\ninput {}\n",
        s.path("elsewhere").display(),
        txt.display(),
        sym.display(),
        victim.display(),
        txt.display()
    );
    s.write("sent/index.html", b"<p>hi</p>");
    s.write("sent/.crazy-site", crafted.as_bytes());
    let before = s.listing();
    s.run(&["serve", "sent", "--watch"])
        .fails(2, &["serve --watch is gone", "--serve --watch"]);
    let srv = Server::start(&s.path("sent"), &[]);
    assert_eq!(get(srv.port(), "/").0, 200);
    assert_eq!(get(srv.port(), "/_watch").0, 404);
    // The input the file names changes; the watch looked every 0.4 s.
    std::thread::sleep(Duration::from_millis(1100));
    s.write("arena1.txt", &std::fs::read(&txt).unwrap());
    std::thread::sleep(Duration::from_millis(2000));
    drop(srv);
    assert_eq!(s.listing(), before, "something was written");
    assert!(!victim.exists());
}

#[test]
fn site_serve_watch_builds_from_its_own_command_line_and_rebuilds() {
    let s = Scratch::new("serve-watch");
    for f in ["arena1.txt", "arena1.sym", "arena1.textures"] {
        std::fs::copy(root().join("maps").join(f), s.path(f)).unwrap();
    }
    // The list's pictures are ../assets/: the copy's list names them where
    // they are.
    let list = std::fs::read_to_string(s.path("arena1.textures")).unwrap();
    let assets = root().join("assets");
    s.write(
        "arena1.textures",
        list.replace("../assets", assets.to_str().unwrap()).as_bytes(),
    );
    // The folder holds a crafted .crazy-site from an old site: it is data
    // nobody reads, and what it names never runs.
    let victim = s.path("victim.map");
    s.write(
        "site/.crazy-site",
        format!(
            "cwd /\narg mapmake\narg {0}\narg -s\narg {1}\narg -o\narg {2}\ninput {0}\n",
            s.path("arena1.txt").display(),
            s.path("arena1.sym").display(),
            victim.display()
        )
        .as_bytes(),
    );
    let args: Vec<String> = [
        "site",
        "arena1.textures",
        "--map",
        "arena1.txt",
        "-s",
        "arena1.sym",
        "-o",
        "site",
        "--serve",
        "--watch",
    ]
    .iter()
    .map(|a| a.to_string())
    .collect();
    let animate = |from: &str, to: &str| {
        let list = std::fs::read_to_string(s.path("arena1.textures")).unwrap();
        assert!(list.contains(from), "{list}");
        s.write("arena1.textures", list.replace(from, to).as_bytes());
    };
    // Bounded: the watch looks every 0.4 s; a rebuild takes seconds (more
    // while the other tests run).
    // The build's number goes up once its files are written: a world.txt
    // with the new text can be read a moment before it does.
    let wait_for = |port: u16, text: &str, after: u64, why: &str| -> u64 {
        let until = Instant::now() + Duration::from_secs(300);
        loop {
            let world = std::fs::read_to_string(s.path("site/world/world.txt")).unwrap_or_default();
            let n = String::from_utf8_lossy(&get(port, "/_watch").1)
                .parse()
                .unwrap_or(0);
            if world.contains(text) && n > after {
                return n;
            }
            assert!(Instant::now() < until, "no rebuild {why}");
            std::thread::sleep(Duration::from_millis(200));
        }
    };
    let srv = Server::run(&s.dir, &args);
    let first = wait_for(srv.port(), "animate 127=16,17,18/12", 0, "at the start");
    assert_eq!(get(srv.port(), "/").0, 200);
    // Changed as soon as the server answers: never missed (the watch's
    // stamps are read before the address is printed).
    animate("animate 127=16,17,18/12", "animate 127=16,17/6");
    let second = wait_for(srv.port(), "animate 127=16,17/6", first, "after the list changed");
    assert!(second > first);
    animate("animate 127=16,17/6", "animate 127=17,18/5");
    let third = wait_for(
        srv.port(),
        "animate 127=17,18/5",
        second,
        "after the list changed again",
    );
    assert!(third > second);
    // The old folder's file named another command: it never ran.
    s.write("arena1.txt", &std::fs::read(s.path("arena1.txt")).unwrap());
    std::thread::sleep(Duration::from_millis(1500));
    assert!(!victim.exists(), "{}", s.listing());
    // --port and --watch are --serve's.
    let mut plain = args.clone();
    plain.retain(|a| a != "--serve");
    let strs: Vec<&str> = plain.iter().map(String::as_str).collect();
    s.run(&strs).fails(2, &["--serve"]);
}

/// The page's player, run natively on the files `site` wrote: its frames
/// are preview's and walk's (the browser test checks the same through the
/// WebAssembly and the canvas; this one needs neither).
#[test]
fn the_player_draws_what_preview_and_walk_draw() {
    use crazy_tools::site::{fragment, player::Player, world::World};
    let s = Scratch::new("site-player");
    // Only the first eight bytes of a module are checked.
    s.write("magic.wasm", b"\0asm\x01\0\0\0");
    demo_site(&s, &["--pos", "2.5,3.5", "--wasm", "magic.wasm"]).ok();
    let text = String::from_utf8(s.read("site/world/world.txt")).unwrap();
    let world = World::parse(Path::new("world.txt"), &text).unwrap();
    let files = world
        .files()
        .iter()
        .map(|f| (f.to_string(), s.read(&format!("site/world/{f}"))))
        .collect();
    let mut player = Player::open(&world, &files).unwrap();
    let scene = scene_args(&s);
    // The seed's cap, given: the page draws with it, and a default cap
    // would add the warning for columns that run out.
    let run = |args: &[&str]| {
        let mut a: Vec<&str> = args.to_vec();
        a.extend(scene.iter().map(String::as_str));
        a.extend(["--max-steps", "16"]);
        s.run(&a).ok();
    };
    let mut frame = |fragment: &str| -> image::RgbImage {
        player.show(&fragment::parse(fragment).unwrap()).unwrap();
        let mut rgba = Vec::new();
        player.render_rgba(&mut rgba);
        let (w, h) = player.size();
        image::RgbImage::from_fn(w as u32, h as u32, |x, y| {
            let i = 4 * (y as usize * w + x as usize);
            image::Rgb([rgba[i], rgba[i + 1], rgba[i + 2]])
        })
    };
    for (pos, theta, engine) in [
        ("2.5,3.5", "16", "fixed"),
        ("3.5,16.5", "0", "robust"),
        ("9.5,11.5", "40", "exact"),
    ] {
        let f = frame(&format!("pos={pos}&theta={theta}&scale=2&engine={engine}"));
        run(&[
            "preview", "--pos", pos, "--theta", theta, "--engine", engine, "--scale", "2", "-o", "p.png",
        ]);
        same_pixels(
            &format!("player {pos} {theta} {engine}"),
            &f,
            &png(&s.path("p.png")),
        );
    }
    let keys = "F8 L10 F30 R6 F12 W7";
    let f = frame(&format!("keys={keys}&scale=1&engine=fixed&map"));
    run(&[
        "walk",
        "--script",
        &format!("{keys} W"),
        "--pos",
        "2.5,3.5",
        "--minimap",
        "--frames-dir",
        "frames",
    ]);
    let mut frames: Vec<PathBuf> = crate::util::walk(&s.path("frames"));
    frames.sort();
    same_pixels("player #keys with the map", &f, &png(frames.last().unwrap()));
}

// ---- the page in Chromium ----

/// Headless Chromium with a DevTools connection to its one page; killed
/// when dropped.
struct Browser {
    child: Child,
    ws: tungstenite::WebSocket<TcpStream>,
    next: u64,
    _profile: PathBuf,
}

impl Browser {
    /// `None`, said visibly, where Chromium is not installed.
    fn start(s: &Scratch) -> Option<Browser> {
        let exe = ["chromium", "chromium-browser", "google-chrome"]
            .into_iter()
            .find(|c| {
                Command::new(c)
                    .arg("--version")
                    .output()
                    .is_ok_and(|o| o.status.success())
            });
        let Some(exe) = exe else {
            eprintln!("SKIPPED: the page's browser tests need Chromium (apt-get install chromium)");
            return None;
        };
        let profile = s.path("chromium-profile");
        let child = Command::new(exe)
            .args([
                "--headless=new",
                "--force-color-profile=srgb",
                "--no-sandbox",
                "--disable-gpu",
                "--no-first-run",
                "--disable-background-networking",
                "--disable-component-update",
                "--disable-sync",
                "--disable-quic",
                "--hide-scrollbars",
                "--remote-debugging-port=0",
                "--window-size=1400,1000",
            ])
            .arg(format!("--user-data-dir={}", profile.display()))
            .arg("about:blank")
            .stdout(Stdio::null())
            .stderr(Stdio::null())
            .spawn()
            .expect("run chromium");
        // Chromium writes its port here once it listens (bounded wait).
        let port_file = profile.join("DevToolsActivePort");
        let until = Instant::now() + Duration::from_secs(60);
        let port: u16 = loop {
            if let Some(p) = std::fs::read_to_string(&port_file)
                .ok()
                .and_then(|t| t.lines().next().and_then(|l| l.parse().ok()))
            {
                break p;
            }
            assert!(Instant::now() < until, "Chromium did not start");
            std::thread::sleep(Duration::from_millis(100));
        };
        let list = http_get(port, "/json/list");
        let targets: Value = serde_json::from_str(&list).unwrap();
        let page = targets
            .as_array()
            .unwrap()
            .iter()
            .find(|t| t["type"] == "page")
            .expect("a page target");
        let url = page["webSocketDebuggerUrl"].as_str().unwrap().to_string();
        let stream = TcpStream::connect(("127.0.0.1", port)).unwrap();
        stream.set_read_timeout(Some(Duration::from_secs(60))).unwrap();
        let (ws, _) = tungstenite::client(url.as_str(), stream).expect("DevTools connection");
        let mut b = Browser {
            child,
            ws,
            next: 1,
            _profile: profile,
        };
        b.call("Page.enable", json!({}));
        b.call(
            "Emulation.setDeviceMetricsOverride",
            json!({"width": 1400, "height": 1000, "deviceScaleFactor": 1, "mobile": false}),
        );
        Some(b)
    }

    /// One DevTools call; its result (events meanwhile are dropped).
    fn call(&mut self, method: &str, params: Value) -> Value {
        let id = self.next;
        self.next += 1;
        let msg = json!({"id": id, "method": method, "params": params});
        self.ws.send(tungstenite::Message::text(msg.to_string())).unwrap();
        loop {
            let m = self.ws.read().expect("DevTools answer");
            let Ok(t) = m.to_text() else { continue };
            let v: Value = serde_json::from_str(t).unwrap();
            if v["id"] == id {
                assert!(v.get("error").is_none(), "{method}: {v}");
                return v["result"].clone();
            }
        }
    }

    /// Evaluates `js` in the page, awaiting a promise; its value.
    fn eval(&mut self, js: &str) -> Value {
        let r = self.call(
            "Runtime.evaluate",
            json!({"expression": js, "awaitPromise": true, "returnByValue": true}),
        );
        assert!(r.get("exceptionDetails").is_none(), "{js}: {r}");
        r["result"]["value"].clone()
    }

    /// Opens `url` and waits for the world to load (bounded).
    fn open(&mut self, url: &str) {
        // From a blank page, so a URL that differs only in its fragment
        // loads anew rather than changing the fragment.
        self.call("Page.navigate", json!({"url": "about:blank"}));
        self.call("Page.navigate", json!({"url": url}));
        let v = self.eval(
            "new Promise((ok) => { const t0 = Date.now(); const t = () => { \
               if (window.crazy) crazy.ready.then(() => ok('ready'), (e) => ok('failed: ' + e.message)); \
               else if (Date.now() - t0 > 30000) ok('no page'); else setTimeout(t, 20); }; t(); })",
        );
        assert_eq!(v, "ready", "{url}");
    }

    /// Waits two animation frames, so what was asked for is on the screen.
    fn settle(&mut self) {
        self.eval("new Promise((ok) => requestAnimationFrame(() => requestAnimationFrame(() => ok(1))))");
    }

    /// A screenshot of the page's top-left `w` x `h` pixels.
    fn shot(&mut self, w: u32, h: u32) -> image::RgbImage {
        let r = self.call(
            "Page.captureScreenshot",
            json!({"format": "png", "clip": {"x": 0, "y": 0, "width": w, "height": h, "scale": 1}}),
        );
        let png = base64::engine::general_purpose::STANDARD
            .decode(r["data"].as_str().unwrap())
            .unwrap();
        image::load_from_memory(&png).unwrap().to_rgb8()
    }

    fn key(&mut self, kind: &str, key: &str, code: u32) {
        self.call(
            "Input.dispatchKeyEvent",
            json!({"type": kind, "key": key, "code": key, "windowsVirtualKeyCode": code}),
        );
    }
}

impl Drop for Browser {
    fn drop(&mut self) {
        let _ = self.child.kill();
        let _ = self.child.wait();
    }
}

fn http_get(port: u16, path: &str) -> String {
    String::from_utf8(get(port, path).1).unwrap()
}

fn png(path: &Path) -> image::RgbImage {
    image::open(path)
        .unwrap_or_else(|e| panic!("{}: {e}", path.display()))
        .to_rgb8()
}

fn same_pixels(what: &str, page: &image::RgbImage, tool: &image::RgbImage) {
    assert_eq!(page.dimensions(), tool.dimensions(), "{what}");
    let differ = page.pixels().zip(tool.pixels()).filter(|(a, b)| a != b).count();
    if differ > 0 {
        let dir = root().join("target/site-actual");
        let _ = std::fs::create_dir_all(&dir);
        let name = what.replace(|c: char| !c.is_ascii_alphanumeric(), "_");
        let _ = page.save(dir.join(format!("{name}-page.png")));
        let _ = tool.save(dir.join(format!("{name}-tool.png")));
        panic!("{what}: {differ} pixels differ (target/site-actual/{name}-*.png)");
    }
}

/// The demo's scene arguments for preview and walk, reading the textures
/// the site wrote (`--built site/world`: the bytes the page loads).
fn scene_args(s: &Scratch) -> Vec<String> {
    let r = root();
    [
        "--map",
        r.join("maps/arena1.txt").to_str().unwrap(),
        "--symbols",
        r.join("maps/arena1.sym").to_str().unwrap(),
        "--textures",
        r.join("maps/arena1.textures").to_str().unwrap(),
        "--built",
        s.path("site/world").to_str().unwrap(),
    ]
    .map(String::from)
    .to_vec()
}

#[test]
fn the_page_draws_what_preview_and_walk_draw_and_moves_as_walk_moves() {
    let s = Scratch::new("site-browser");
    let Some(mut b) = Browser::start(&s) else { return };
    demo_site(&s, &["--pos", "2.5,3.5"]).ok();
    let srv = Server::start(&s.path("site"), &[]);
    let scene = scene_args(&s);
    // The seed's cap, given: the page draws with it, and a default cap
    // would add the warning for columns that run out.
    let run = |args: &[&str]| {
        let mut a: Vec<&str> = args.to_vec();
        a.extend(scene.iter().map(String::as_str));
        a.extend(["--max-steps", "16"]);
        s.run(&a).ok();
    };

    // At the seed's start some columns run out of the seed's 16 steps: the
    // status line says how many, and the cap that reaches, as preview does.
    b.open(&format!("{}#pos=2.5,3.5&theta=16&scale=2", srv.url));
    b.settle();
    let said = b.eval("document.getElementById('status').textContent");
    let mut a = vec!["preview", "--pos", "2.5,3.5", "--theta", "16", "-o", "p.png"];
    a.extend(scene.iter().map(String::as_str));
    let warned = s.run(&a).stderr();
    let (short, reach) = (
        warned.split(" of 160").next().unwrap(),
        warned.split("--max-steps ").nth(1).unwrap(),
    );
    let short = short.rsplit(' ').next().unwrap();
    let reach = reach.split(' ').next().unwrap();
    assert!(
        said.as_str().unwrap().contains(&format!(
            "{short} of 160 columns ran out of steps (the seed's cap, 16; {reach} reaches the far walls)"
        )),
        "the page says {said}; preview says {warned}"
    );

    // Opened with a fragment: the frame preview draws at that pose.
    b.open(&format!("{}#pos=9.5,11.5&theta=40&scale=2&bare", srv.url));
    b.settle();
    run(&[
        "preview", "--pos", "9.5,11.5", "--theta", "40", "--scale", "2", "-o", "p.png",
    ]);
    same_pixels(
        "opened at 9.5,11.5 theta 40",
        &b.shot(640, 400),
        &png(&s.path("p.png")),
    );

    // Several poses, every engine (the clock stood: Animate's frame 0 is the
    // key as loaded, what preview shows).
    use crazy_tools::named::Named;
    let poses = [
        ("2.5,3.5", "16"),
        ("3.5,16.5", "0"),
        ("20.5,16.5", "52"),
        ("13.5,30.5", "20"),
    ];
    for engine in crazy_tools::raycast::Engine::all() {
        let e = engine.name();
        for (pos, theta) in poses {
            let m = b.eval(&format!(
                "crazy.show('#pos={pos}&theta={theta}&scale=2&engine={e}&bare&still')"
            ));
            assert_eq!(m, "", "{pos} {theta} {e}");
            b.settle();
            run(&[
                "preview", "--pos", pos, "--theta", theta, "--engine", e, "--scale", "2", "-o", "p.png",
            ]);
            same_pixels(
                &format!("{pos} theta {theta} {e}"),
                &b.shot(640, 400),
                &png(&s.path("p.png")),
            );
        }
    }

    // #keys: the pose after the script, as walk's last frame of the script
    // and one more frame shows it (the animated pillar in view).
    let keys = "F8 L10 F30 R6 F12 W7";
    b.open(&format!(
        "{}#keys={}&scale=2&bare&still",
        srv.url,
        keys.replace(' ', "%20")
    ));
    b.settle();
    run(&[
        "walk",
        "--script",
        &format!("{keys} W"),
        "--pos",
        "2.5,3.5",
        "--scale",
        "2",
        "--frames-dir",
        "frames",
    ]);
    let mut frames: Vec<PathBuf> = crate::util::walk(&s.path("frames"));
    frames.sort();
    same_pixels("#keys", &b.shot(640, 400), &png(frames.last().unwrap()));

    // Keys pressed: the page's inputs, played by walk, reach the same pose
    // and the same frame.
    b.open(&format!("{}#scale=2&bare", srv.url));
    for (key, code, ms) in [
        ("ArrowUp", 38, 700),
        ("ArrowLeft", 37, 300),
        ("w", 87, 400),
        ("d", 68, 200),
    ] {
        b.key("keyDown", key, code);
        std::thread::sleep(Duration::from_millis(ms));
        b.key("keyUp", key, code);
    }
    b.eval("crazy.pause()");
    b.settle();
    let log = b.eval("crazy.keys()").as_str().unwrap().to_string();
    let status = b.eval("crazy.status()");
    assert!(
        log.contains('F') && log.contains('L') && log.contains('R'),
        "{log}"
    );
    run(&[
        "walk",
        "--script",
        &format!("{log} W"),
        "--pos",
        "2.5,3.5",
        "--scale",
        "2",
        "--frames-dir",
        "keys",
        "--poses",
        "keys.path",
    ]);
    let path = String::from_utf8(s.read("keys.path")).unwrap();
    let last = path.lines().last().unwrap().to_string();
    let pose = crazy_tools::walk::parse_path(Path::new("keys.path"), &path)
        .unwrap()
        .last()
        .unwrap()
        .pose;
    assert_eq!(
        (pose.x.raw(), pose.y.raw(), u64::from(pose.theta)),
        (
            status["x"].as_i64().unwrap() as i32,
            status["y"].as_i64().unwrap() as i32,
            status["theta"].as_u64().unwrap()
        ),
        "walk's last pose {last} is not the page's {status}"
    );
    let mut frames: Vec<PathBuf> = crate::util::walk(&s.path("keys"));
    frames.sort();
    same_pixels("keys pressed", &b.shot(640, 400), &png(frames.last().unwrap()));

    // M shows the map from above beside the frame (walk --minimap's: 200
    // rows at scale 2 is 400 pixels, 6 a square of the 64x64 map); E takes
    // the next engine.
    b.key("keyDown", "m", 77);
    b.key("keyUp", "m", 77);
    b.key("keyDown", "e", 69);
    b.key("keyUp", "e", 69);
    b.settle();
    let canvas = b.eval(
        "(() => { const c = document.getElementById('screen'); return [c.width, c.height, crazy.status().engine]; })()",
    );
    assert_eq!(canvas, json!([640 + 64 * 6, 400, "fixed16"]));

    // A bad fragment: one line on the page, and the frame still drawn.
    b.open(&format!("{}#theta=99&scale=2", srv.url));
    let msg = b.eval("document.getElementById('message').textContent");
    assert_eq!(
        msg,
        "#theta=99&scale=2: 'theta=99': theta is not a whole number 0..63"
    );
    let shot = b.shot(640, 400);
    assert!(
        shot.pixels()
            .any(|p| p.0 != [0, 0, 0] && p.0 != [0x1b, 0x1b, 0x1b]),
        "blank canvas"
    );

    // The frame rate at scale 3, as requestAnimationFrame paces it.
    let bench = b.eval("crazy.bench(150, '#scale=3&still')");
    if std::env::var_os("PRINT_SITE").is_some() {
        let size = engine().len();
        eprintln!("site: {bench} (crazy.wasm {size} bytes)");
    }
    assert!(bench["fps"].as_f64().unwrap() > 0.0, "{bench}");
}

/// A 16x16 room for the editor: its text map, a symbol table and a texture
/// list with comments and blank lines, and the two textures dithered
/// beforehand (so the page and preview read the same bytes).
fn room(s: &Scratch) {
    let mut map = String::new();
    for y in 0..16 {
        let line: String = (0..16)
            .map(|x| {
                if x == 0 || y == 0 || x == 15 || y == 15 {
                    '1'
                } else if (x, y) == (8, 4) {
                    '2'
                } else if (x, y) == (12, 3) {
                    'r'
                } else {
                    ' '
                }
            })
            .collect();
        map += &line;
        map.push('\n');
    }
    s.write("room/room.txt", map.as_bytes());
    s.write(
        "room/room.sym",
        b"# the room's symbols\n\n1 1 1 1   # grey brick: the border\n2 2 2 2   # blue stone\nr 3 1 2   # each side its own\n",
    );
    s.write(
        "room/room.textures",
        b"# the room's textures\n\n1 greybrick.bitmap\n2 bluestone.bitmap   # a wall\n",
    );
    for p in ["greybrick", "bluestone"] {
        s.run(&[
            "dither",
            root().join(format!("assets/{p}.png")).to_str().unwrap(),
            "-o",
            &format!("room/{p}.bitmap"),
        ])
        .ok();
    }
}

fn edit_args() -> Vec<String> {
    [
        "edit",
        "room/room.textures",
        "--map",
        "room/room.txt",
        "-s",
        "room/room.sym",
        "--pos",
        "4.5,2.5",
    ]
    .map(String::from)
    .to_vec()
}

fn token_of(url: &str) -> String {
    url.split("token=").nth(1).unwrap().to_string()
}

/// A PUT of `body` to `path` with the given extra header lines.
fn put(port: u16, path: &str, headers: &str, body: &[u8]) -> Answer {
    let mut raw = format!(
        "PUT {path} HTTP/1.1\r\nHost: 127.0.0.1\r\nContent-Length: {}\r\n{headers}\r\n",
        body.len()
    )
    .into_bytes();
    raw.extend_from_slice(body);
    ask(port, &raw)
}

/// A save's body (`site::edit::save_parts`): NAME BASE LENGTH, then the text.
fn save_body(parts: &[(&str, &str, &[u8])]) -> Vec<u8> {
    let mut out = Vec::new();
    for (name, base, text) in parts {
        out.extend_from_slice(format!("{name} {base} {}\n", text.len()).as_bytes());
        out.extend_from_slice(text);
    }
    out
}

#[test]
fn edit_saves_only_with_its_token_only_its_files_and_nothing_else() {
    let s = Scratch::new("edit-bounds");
    room(&s);
    let srv = Server::run(&s.path(""), &edit_args());
    assert!(srv.url.contains("/?token="), "{}", srv.url);
    let token = token_of(&srv.url);
    assert_eq!(token.len(), 32, "{token}");
    let p = srv.port();
    let before = s.listing();
    let (map, list) = (s.read("room/room.txt"), s.read("room/room.textures"));
    let auth = format!("X-Crazy-Token: {token}\r\n");
    // Reading needs the token too; with it, the file and its version.
    assert_eq!(get(p, "/_edit/map").0, 403);
    let a = ask(
        p,
        format!("GET /_edit/map HTTP/1.1\r\nHost: x\r\n{auth}\r\n").as_bytes(),
    );
    assert_eq!((a.code, a.body.as_slice()), (200, map.as_slice()), "{}", a.head);
    let version = a
        .head
        .lines()
        .find_map(|l| l.strip_prefix("X-Crazy-Version: "))
        .unwrap()
        .to_string();
    assert_eq!(version, crazy_tools::site::edit::version(&map));
    let list_version = crazy_tools::site::edit::version(&list);
    let mut edited = map.clone();
    edited[17 * 3 + 5] = b'2';
    let save = save_body(&[("map", &version, &edited)]);
    let wrong = "X-Crazy-Token: 00000000000000000000000000000000\r\n".to_string();
    let big = save_body(&[("map", &version, &vec![b' '; 256 * 1024 + 1])]);
    let huge = vec![b' '; 3 * 256 * 1024 + 193];
    let mut open = map.clone();
    open[3] = b' ';
    let more_list = [&list[..], b"3 greybrick.bitmap\n"].concat();
    for (what, path, headers, body, code) in [
        ("no token", "/_edit/save", String::new(), save.clone(), 403),
        ("a wrong token", "/_edit/save", wrong, save.clone(), 403),
        (
            "another path",
            "/_edit/other.txt",
            auth.clone(),
            save.clone(),
            404,
        ),
        (
            "a path with ..",
            "/_edit/../room/room.txt",
            auth.clone(),
            save.clone(),
            404,
        ),
        (
            "a path with %2e%2e",
            "/_edit/%2e%2e/room.txt",
            auth.clone(),
            save.clone(),
            404,
        ),
        (
            "a file of the page",
            "/index.html",
            auth.clone(),
            save.clone(),
            405,
        ),
        ("one file alone", "/_edit/map", auth.clone(), edited.clone(), 405),
        ("over the bound", "/_edit/save", auth.clone(), huge, 413),
        ("a file over the bound", "/_edit/save", auth.clone(), big, 400),
        (
            "not a save's parts",
            "/_edit/save",
            auth.clone(),
            edited.clone(),
            400,
        ),
        (
            "a part cut short",
            "/_edit/save",
            auth.clone(),
            save[..save.len() - 1].to_vec(),
            400,
        ),
        (
            "an old base",
            "/_edit/save",
            auth.clone(),
            save_body(&[("map", "0-0", &edited)]),
            409,
        ),
        // Refused whole: a good list with a map changed on disk meanwhile,
        // or with a map whose border is open, writes not even the list.
        (
            "a good list, an old map",
            "/_edit/save",
            auth.clone(),
            save_body(&[("list", &list_version, &more_list), ("map", "0-0", &edited)]),
            409,
        ),
        (
            "a good list, an open border",
            "/_edit/save",
            auth.clone(),
            save_body(&[("list", &list_version, &more_list), ("map", &version, &open)]),
            422,
        ),
    ] {
        let a = put(p, path, &headers, &body);
        assert_eq!(a.code, code, "{what}: {}", String::from_utf8_lossy(&a.body));
        assert_eq!(s.read("room/room.txt"), map, "{what}: the map was written");
        assert_eq!(s.read("room/room.textures"), list, "{what}: the list was written");
        assert_eq!(s.listing(), before, "{what}: a file was written");
    }
    // An open border is refused (mapmake's rule), naming the square.
    let a = put(p, "/_edit/save", &auth, &save_body(&[("map", &version, &open)]));
    assert_eq!(a.code, 422, "{}", String::from_utf8_lossy(&a.body));
    assert!(
        String::from_utf8_lossy(&a.body).contains("border"),
        "{}",
        String::from_utf8_lossy(&a.body)
    );
    assert_eq!(s.read("room/room.txt"), map);
    // A good save: written, only its line changed, every version named.
    let a = put(p, "/_edit/save", &auth, &save);
    assert_eq!(a.code, 200, "{}", String::from_utf8_lossy(&a.body));
    assert_eq!(s.read("room/room.txt"), edited);
    assert_eq!(s.listing(), before, "a save left another file");
    let versions = a
        .head
        .lines()
        .find_map(|l| l.strip_prefix("X-Crazy-Versions: "))
        .unwrap()
        .to_string();
    let sym = s.read("room/room.sym");
    let v = crazy_tools::site::edit::version;
    assert_eq!(
        versions,
        format!("list={} symbols={} map={}", v(&list), v(&sym), v(&edited))
    );
    // The old version is now stale.
    assert_eq!(put(p, "/_edit/save", &auth, &save).code, 409);
    assert_eq!(s.read("room/room.txt"), edited);
    // A new symbol and a map that uses it are saved together (each
    // checked with the other, not with the file on disk).
    let new_sym = [&sym[..], b"n 9 2 1\n"].concat();
    let mut with_n = edited.clone();
    with_n[17 * 2 + 2] = b'n';
    let a = put(
        p,
        "/_edit/save",
        &auth,
        &save_body(&[("symbols", &v(&sym), &new_sym), ("map", &v(&edited), &with_n)]),
    );
    assert_eq!(a.code, 200, "{}", String::from_utf8_lossy(&a.body));
    assert_eq!(
        (s.read("room/room.sym"), s.read("room/room.txt")),
        (new_sym, with_n)
    );
    assert_eq!(s.listing(), before, "a save left another file");
}

#[test]
fn edit_removes_its_pages_folder_when_stopped() {
    let s = Scratch::new("edit-stop");
    room(&s);
    let srv = Server::run(&s.path(""), &edit_args());
    let made = || std::fs::read_dir(s.path("tmp")).unwrap().count();
    assert_eq!(made(), 1, "{}", s.listing());
    let (code, page) = get(srv.port(), "/");
    assert!(code == 200 && page.starts_with(b"<!doctype html>"), "{code}");
    let killed = Command::new("kill")
        .args(["-TERM", &srv.child.id().to_string()])
        .status()
        .unwrap();
    assert!(killed.success());
    let until = Instant::now() + Duration::from_secs(10);
    while made() > 0 {
        assert!(
            Instant::now() < until,
            "the page's folder is left: {}",
            s.listing()
        );
        std::thread::sleep(Duration::from_millis(50));
    }
}

#[test]
fn edit_keeps_crlf_and_the_lines_it_did_not_change() {
    let s = Scratch::new("edit-lines");
    room(&s);
    let crlf = String::from_utf8(s.read("room/room.txt"))
        .unwrap()
        .replace('\n', "\r\n");
    s.write("room/room.txt", crlf.as_bytes());
    let srv = Server::run(&s.path(""), &edit_args());
    let token = token_of(&srv.url);
    let version = crazy_tools::site::edit::version(crlf.as_bytes());
    // The page sends LF lines; the file keeps its CR LF.
    let mut lf = crlf.replace("\r\n", "\n").into_bytes();
    lf[17 * 2 + 3] = b'r';
    let a = put(
        srv.port(),
        "/_edit/save",
        &format!("X-Crazy-Token: {token}\r\n"),
        &save_body(&[("map", &version, &lf)]),
    );
    assert_eq!(a.code, 200, "{}", String::from_utf8_lossy(&a.body));
    let mut want = crlf.into_bytes();
    want[18 * 2 + 3] = b'r';
    assert_eq!(
        String::from_utf8(s.read("room/room.txt")).unwrap(),
        String::from_utf8(want).unwrap()
    );
}

#[test]
fn edit_refuses_an_open_border_at_start_unless_allowed() {
    let s = Scratch::new("edit-open");
    room(&s);
    let mut map = s.read("room/room.txt");
    map[5] = b' ';
    s.write("room/room.txt", &map);
    let mut a = edit_args();
    a.extend(["--port", "0"].map(String::from));
    s.run(&a.iter().map(String::as_str).collect::<Vec<_>>())
        .fails(1, &["room/room.txt", "border"]);
}

#[test]
fn the_editor_paints_saves_undoes_and_sees_a_change_on_disk() {
    let s = Scratch::new("edit-browser");
    let Some(mut b) = Browser::start(&s) else { return };
    room(&s);
    let srv = Server::run(&s.path(""), &edit_args());
    let original = s.read("room/room.txt");
    let (sym, list) = (s.read("room/room.sym"), s.read("room/room.textures"));
    let mapmake = |s: &Scratch, text: &str, out: &str| {
        s.run(&["mapmake", text, "-s", "room/room.sym", "-o", out]).ok();
        s.read(out)
    };
    let first = mapmake(&s, "room/room.txt", "first.map");
    b.open(&format!("{}#pos=4.5,2.5&theta=16&scale=2&bare&still", srv.url));
    assert_eq!(
        b.eval("crazy.edit.mapFile()"),
        json!(first),
        "the page's map is not mapmake's"
    );
    // Paint square (4, 6), in front of the player, with '2' by the mouse:
    // the map from above is beside the 640-pixel frame, 25 pixels a square
    // (400 rows / 16), its top line the text's first.
    b.eval("crazy.edit.choose('2')");
    let (x, y) = (640 + 4 * 25 + 12, (15 - 6) * 25 + 12);
    for kind in ["mousePressed", "mouseReleased"] {
        b.call(
            "Input.dispatchMouseEvent",
            json!({"type": kind, "x": x, "y": y, "button": "left", "clickCount": 1}),
        );
    }
    b.settle();
    let text = b.eval("crazy.edit.text()").as_str().unwrap().to_string();
    let mut want = String::from_utf8(original.clone()).unwrap().into_bytes();
    want[(15 - 6) * 17 + 4] = b'2';
    assert_eq!(text, String::from_utf8(want).unwrap());
    s.write("edited.txt", text.as_bytes());
    s.run(&[
        "preview",
        "--map",
        "edited.txt",
        "-s",
        "room/room.sym",
        "--textures",
        "room/room.textures",
        "--pos",
        "4.5,2.5",
        "--theta",
        "16",
        "--scale",
        "2",
        "--max-steps",
        "16",
        "-o",
        "p.png",
    ])
    .ok();
    same_pixels("painted", &b.shot(640, 400), &png(&s.path("p.png")));
    let edited = mapmake(&s, "edited.txt", "edited.map");
    assert_eq!(b.eval("crazy.edit.mapFile()"), json!(edited));
    // Saved: the text map is the edit, mapmake of it the page's map; the
    // table and the list, comments and all, are as they were.
    assert_eq!(b.eval("crazy.edit.save()"), 200);
    assert_eq!(s.read("room/room.txt"), text.as_bytes());
    assert_eq!(mapmake(&s, "room/room.txt", "saved.map"), edited);
    assert_eq!(
        (s.read("room/room.sym"), s.read("room/room.textures")),
        (sym, list)
    );
    // Undo gives the bytes before the paint back; redo the paint.
    b.eval("crazy.edit.undo()");
    assert_eq!(b.eval("crazy.edit.mapFile()"), json!(first));
    b.eval("crazy.edit.redo()");
    assert_eq!(b.eval("crazy.edit.mapFile()"), json!(edited));
    // Painting at scale 3, a square each animation frame: the frame drawn
    // again every time, and the map as it was after.
    let bench = b.eval("crazy.edit.paintBench(120, '#scale=3&still', 6, 6)");
    if std::env::var_os("PRINT_SITE").is_some() {
        eprintln!("painting: {bench}");
    }
    assert!(bench["fps"].as_f64().unwrap() > 0.0, "{bench}");
    assert_eq!(b.eval("crazy.edit.mapFile()"), json!(edited));
    b.open(&format!("{}#pos=4.5,2.5&theta=16&scale=2&bare&still", srv.url));
    // Right-click picks the symbol up.
    b.eval("crazy.edit.choose(' ')");
    b.call(
        "Input.dispatchMouseEvent",
        json!({"type": "mousePressed", "x": 640 + 12, "y": 12, "button": "right", "clickCount": 1}),
    );
    b.call(
        "Input.dispatchMouseEvent",
        json!({"type": "mouseReleased", "x": 640 + 12, "y": 12, "button": "right", "clickCount": 1}),
    );
    assert_eq!(b.eval("crazy.edit.brush()"), "1");
    // The player dragged from its place on the map from above to square
    // (10, 5): the pose under the mouse, and the frame preview draws there.
    let (from, to) = ((640 + 112, 16 * 25 - 62), (640 + 262, 16 * 25 - 138));
    for (kind, (x, y)) in [("mousePressed", from), ("mouseMoved", to), ("mouseReleased", to)] {
        b.call(
            "Input.dispatchMouseEvent",
            json!({"type": kind, "x": x, "y": y, "button": "left", "buttons": 1, "clickCount": 1}),
        );
    }
    b.settle();
    let st = b.eval("crazy.status()");
    let raw = |v: f64| (v * 256.0).round() as i64;
    let (x, y) = (raw(262.0 / 25.0), raw(16.0 - 262.0 / 25.0));
    assert_eq!((st["x"].as_i64(), st["y"].as_i64()), (Some(x), Some(y)), "{st}");
    let pos = format!("{},{}", x as f64 / 256.0, y as f64 / 256.0);
    s.run(&[
        "preview",
        "--map",
        "edited.txt",
        "-s",
        "room/room.sym",
        "--textures",
        "room/room.textures",
        "--pos",
        &pos,
        "--theta",
        "16",
        "--scale",
        "2",
        "--max-steps",
        "16",
        "-o",
        "moved.png",
    ])
    .ok();
    same_pixels("moved", &b.shot(640, 400), &png(&s.path("moved.png")));
    // A change on disk since the page loaded the file: the save is
    // refused, the file kept, and the page offers to reload.
    let mut theirs = s.read("room/room.txt");
    theirs[17 + 1] = b'2';
    s.write("room/room.txt", &theirs);
    b.eval("crazy.edit.undo()");
    assert_eq!(b.eval("crazy.edit.save()"), 409);
    assert_eq!(s.read("room/room.txt"), theirs);
    let said = b.eval("document.getElementById('message').textContent");
    assert!(said.as_str().unwrap().contains("changed on disk"), "{said}");
    assert_eq!(b.eval("document.getElementById('reload').hidden"), false);
    b.eval("crazy.edit.reload()");
    assert_eq!(b.eval("crazy.edit.text()"), String::from_utf8(theirs).unwrap());
}

#[test]
fn edit_writes_a_new_picture_beside_the_list_and_never_over_one() {
    let s = Scratch::new("edit-picture");
    room(&s);
    let png = std::fs::read(root().join("assets/frowny.png")).unwrap();
    let jpeg = crate::util::jpeg_bytes(&image::open(root().join("assets/frowny.png")).unwrap().to_rgb8());
    s.write("room/old.png", b"not to be replaced");
    let srv = Server::run(&s.path(""), &edit_args());
    let p = srv.port();
    let auth = format!("X-Crazy-Token: {}\r\n", token_of(&srv.url));
    let before = s.listing();
    for (what, path, headers, body, code) in [
        ("no token", "/_edit/picture/new.png", String::new(), &png[..], 403),
        (
            "a path with ..",
            "/_edit/picture/../new.png",
            auth.clone(),
            &png,
            400,
        ),
        (
            "a path with %2e%2e",
            "/_edit/picture/%2e%2e%2fnew.png",
            auth.clone(),
            &png,
            400,
        ),
        ("a dot-name", "/_edit/picture/.new.png", auth.clone(), &png, 400),
        (
            "not a picture's name",
            "/_edit/picture/new.txt",
            auth.clone(),
            &png,
            400,
        ),
        (
            "not the picture it says",
            "/_edit/picture/new.gif",
            auth.clone(),
            &png,
            415,
        ),
        (
            "not a picture",
            "/_edit/picture/new.png",
            auth.clone(),
            b"GIF89a but no",
            415,
        ),
        ("a file there", "/_edit/picture/old.png", auth.clone(), &png, 409),
        // A texture's files are named by its picture's stem: a listed
        // picture's stem, or a picture's beside the list, is taken too.
        (
            "a listed picture's stem",
            "/_edit/picture/greybrick.png",
            auth.clone(),
            &png,
            409,
        ),
        (
            "a stem beside the list",
            "/_edit/picture/old.jpg",
            auth.clone(),
            &jpeg,
            409,
        ),
    ] {
        let a = put(p, path, &headers, body);
        assert_eq!(a.code, code, "{what}: {}", String::from_utf8_lossy(&a.body));
        assert_eq!(s.listing(), before, "{what}: a file was written");
    }
    assert_eq!(s.read("room/old.png"), b"not to be replaced");
    // Over the bound: refused on its Content-Length, before the body.
    let a = ask(
        p,
        format!(
            "PUT /_edit/picture/big.png HTTP/1.1\r\nHost: x\r\n{auth}Content-Length: 16777217\r\n\r\nPNG"
        )
        .as_bytes(),
    );
    assert_eq!(a.code, 413, "{}", String::from_utf8_lossy(&a.body));
    assert_eq!(s.listing(), before);
    // A new one: beside the list, its bytes as sent, nothing else.
    let a = put(p, "/_edit/picture/new.png", &auth, &png);
    assert_eq!(a.code, 201, "{}", String::from_utf8_lossy(&a.body));
    assert_eq!(s.read("room/new.png"), png);
    assert_eq!(put(p, "/_edit/picture/new.png", &auth, &png).code, 409);
}

#[test]
fn the_editor_shows_an_open_border_and_saves_it_when_allowed() {
    let s = Scratch::new("edit-open-browser");
    let Some(mut b) = Browser::start(&s) else { return };
    room(&s);
    let mut map = s.read("room/room.txt");
    map[5] = b' ';
    s.write("room/room.txt", &map);
    let mut args = edit_args();
    args.push("--allow-open-border".into());
    let srv = Server::run(&s.path(""), &args);
    b.open(&format!("{}#pos=4.5,2.5&theta=16&scale=2&still", srv.url));
    let said = b.eval("document.getElementById('message').textContent");
    assert!(
        said.as_str().unwrap().starts_with("the border is open at 5 15"),
        "{said}"
    );
    assert_eq!(b.eval("crazy.edit.save()"), 200);
    assert_eq!(s.read("room/room.txt"), map);
}

/// Drops the file `path` at (`x`, `y`) of the page as a user drags it in
/// from outside (DevTools' drag events), and waits for the page's drop to
/// end: what `crazy.edit.dropped()` gives ({n, ms}, or null when refused).
fn drop_file(b: &mut Browser, path: &Path, (x, y): (f64, f64)) -> Value {
    let data = json!({"items": [], "files": [path.to_str().unwrap()], "dragOperationsMask": 1});
    let before = b.eval("crazy.edit.drops()");
    for kind in ["dragEnter", "dragOver", "drop"] {
        b.call(
            "Input.dispatchDragEvent",
            json!({"type": kind, "x": x, "y": y, "data": data}),
        );
    }
    // The drop's handler has run once the count moves (bounded wait).
    let moved = b.eval(&format!(
        "new Promise((ok) => {{ const t0 = Date.now(); const t = () => {{ \
           if (crazy.edit.drops() > {before}) ok(true); else if (Date.now() - t0 > 30000) ok(false); \
           else setTimeout(t, 10); }}; t(); }})"
    ));
    assert_eq!(moved, true, "the page saw no drop of {}", path.display());
    b.eval("crazy.edit.dropped()")
}

/// The centre of the page's element `selector`, in CSS pixels.
fn centre(b: &mut Browser, selector: &str) -> (f64, f64) {
    let r = b.eval(&format!(
        "(() => {{ const e = document.querySelector({selector:?}); e.scrollIntoView({{block: 'nearest'}}); \
           const r = e.getBoundingClientRect(); return [r.left + r.width / 2, r.top + r.height / 2]; }})()"
    ));
    (r[0].as_f64().unwrap(), r[1].as_f64().unwrap())
}

#[test]
fn a_picture_dropped_in_the_editor_is_dithered_as_dither_does_and_saved_beside_the_list() {
    let s = Scratch::new("edit-drop");
    let Some(mut b) = Browser::start(&s) else { return };
    room(&s);
    // The demo's wall setting as the list's default.
    let list = "# the room's textures\n\n1 greybrick.bitmap\n2 bluestone.bitmap   # a wall\ndefault -a dbs --shimmer-weight 1\n";
    s.write("room/room.textures", list.as_bytes());
    let sym = String::from_utf8(s.read("room/room.sym")).unwrap();
    let frowny = std::fs::read(root().join("assets/frowny.png")).unwrap();
    s.write("drop/frowny.png", &frowny);
    s.write(
        "drop/smiley.jpg",
        &crate::util::jpeg_bytes(&image::open(root().join("assets/smiley.png")).unwrap().to_rgb8()),
    );
    s.write("drop/notes.png", b"these are notes, not a picture\n");
    image::open(root().join("assets/smiley.png"))
        .unwrap()
        .to_rgb8()
        .save(s.path("drop/photo.tif"))
        .unwrap();
    let big = std::fs::File::create(s.path("drop/big.png")).unwrap();
    big.set_len(16 * 1024 * 1024 + 1).unwrap();
    let srv = Server::run(&s.path(""), &edit_args());
    b.open(&format!("{}#pos=4.5,2.5&theta=16&scale=2&still", srv.url));
    let dither = |s: &Scratch, file: &str, options: &[&str], out: &str| -> Vec<u8> {
        let mut args = vec!["dither", file, "-o", out];
        args.extend(options);
        s.run(&args).ok();
        s.read(out)
    };
    let texture = |b: &mut Browser, n: &Value| -> Vec<u8> {
        serde_json::from_value(b.eval(&format!("crazy.edit.textureFile({n})"))).unwrap()
    };
    let said = |b: &mut Browser| -> String {
        b.eval("document.getElementById('message').textContent")
            .as_str()
            .unwrap()
            .to_string()
    };
    let symbols = |b: &mut Browser| b.eval("crazy.edit.symbols()");
    // Onto the x side of symbol 'r' (value 3): texture 3, the lowest free
    // number, dithered with the list's default as `dither` does the file.
    let before_drop = symbols(&mut b);
    let at = centre(&mut b, "#palette button[data-ch='r'] canvas[data-side='x']");
    let d = drop_file(&mut b, &s.path("drop/frowny.png"), at);
    assert_eq!(d["n"], 3, "{d}: {}", said(&mut b));
    eprintln!(
        "dithered frowny.png (-a dbs --shimmer-weight 1) in the page in {:.0} ms",
        d["ms"].as_f64().unwrap()
    );
    let want = dither(
        &s,
        "drop/frowny.png",
        &["-a", "dbs", "--shimmer-weight", "1"],
        "frowny.bitmap",
    );
    assert!(
        texture(&mut b, &d["n"]) == want,
        "the page's texture is not dither's"
    );
    let r = symbols(&mut b)
        .as_array()
        .unwrap()
        .iter()
        .find(|s| s["ch"] == "r")
        .cloned()
        .unwrap();
    assert_eq!((r["x"].clone(), r["y"].clone()), (json!(3), json!(2)), "{r}");
    // A drop is one step of undo: the table and the frame before it, and
    // redo gives it back; the palette shows each.
    let dropped = (symbols(&mut b), b.eval("crazy.edit.mapFile()"));
    let r_x = |b: &mut Browser| {
        b.eval("document.querySelector(\"#palette button[data-ch='r']\").title")
            .as_str()
            .unwrap()
            .to_string()
    };
    b.eval("crazy.edit.undo()");
    assert_eq!(symbols(&mut b), before_drop, "undo of a drop");
    assert!(r_x(&mut b).contains("x side texture 1,"), "{}", r_x(&mut b));
    b.eval("crazy.edit.redo()");
    assert_eq!(
        (symbols(&mut b), b.eval("crazy.edit.mapFile()")),
        dropped,
        "redo of a drop"
    );
    assert!(r_x(&mut b).contains("x side texture 3,"), "{}", r_x(&mut b));
    // Not a picture, a TIFF (the command line's, not the page's), and over
    // the bound: one message each, nothing changed.
    let before = (symbols(&mut b), b.eval("crazy.edit.list()"));
    for (file, says) in [
        ("drop/notes.png", "notes.png: "),
        (
            "drop/photo.tif",
            "photo.tif: a TIFF picture: TIFF is read by `crazy-tools dither`, not in the page; save it as",
        ),
        ("drop/big.png", "more than the editor takes (16 MiB)"),
    ] {
        let at = centre(&mut b, "#palette button[data-ch='2']");
        let d = drop_file(&mut b, &s.path(file), at);
        assert_eq!(d, Value::Null, "{file}");
        let m = said(&mut b);
        assert!(m.contains(says) && m.ends_with("nothing changed"), "{file}: {m}");
        assert_eq!((symbols(&mut b), b.eval("crazy.edit.list()")), before, "{file}");
    }
    // Onto the wall in the middle of the frame (the border ahead, '1',
    // value 1, its y side), with options of its own: texture 4.
    b.eval("document.getElementById('options').value = '-a floyd-steinberg'");
    let at = frame_point(&mut b, 320.0, 160.0);
    let d = drop_file(&mut b, &s.path("drop/smiley.jpg"), at);
    assert_eq!(d["n"], 4, "{d}: {}", said(&mut b));
    let jpeg = dither(&s, "drop/smiley.jpg", &["-a", "floyd-steinberg"], "smiley.bitmap");
    assert!(
        texture(&mut b, &d["n"]) == jpeg,
        "the page's JPEG texture is not dither's"
    );
    // Saved: each picture beside the list, one line each, the table's
    // lines of the two values changed and nothing else.
    assert_eq!(b.eval("crazy.edit.save()"), 200, "{}", said(&mut b));
    assert_eq!(s.read("room/frowny.png"), frowny);
    assert_eq!(s.read("room/smiley.jpg"), s.read("drop/smiley.jpg"));
    assert_eq!(
        String::from_utf8(s.read("room/room.textures")).unwrap(),
        format!("{list}3 frowny.png\n4 smiley.jpg -a floyd-steinberg\n")
    );
    let saved_sym = String::from_utf8(s.read("room/room.sym")).unwrap();
    let wall = b.eval("crazy.edit.symbols()");
    let one = wall
        .as_array()
        .unwrap()
        .iter()
        .find(|s| s["ch"] == "1")
        .unwrap()
        .clone();
    let sides = (one["x"].as_u64().unwrap(), one["y"].as_u64().unwrap());
    assert!(sides == (1, 4) || sides == (4, 1), "{one}");
    assert_eq!(
        saved_sym,
        sym.replace("1 1 1 1 ", &format!("1 1 {} {} ", sides.0, sides.1))
            .replace("r 3 1 2", "r 3 3 2")
    );
    // The list's lines rebuild the same bytes (dither --options-from, as
    // make runs it), and preview of the saved world is the page's frame.
    for (file, page) in [("room/frowny.png", &want), ("room/smiley.jpg", &jpeg)] {
        s.run(&[
            "dither",
            "--options-from",
            "room/room.textures",
            file,
            "-o",
            "rebuilt.bitmap",
        ])
        .ok();
        assert_eq!(&s.read("rebuilt.bitmap"), page, "{file}");
    }
    b.eval("document.body.classList.add('bare')");
    b.settle();
    s.run(&[
        "preview",
        "--map",
        "room/room.txt",
        "-s",
        "room/room.sym",
        "--textures",
        "room/room.textures",
        "--pos",
        "4.5,2.5",
        "--theta",
        "16",
        "--scale",
        "2",
        "--max-steps",
        "16",
        "-o",
        "dropped.png",
    ])
    .ok();
    same_pixels("dropped", &b.shot(640, 400), &png(&s.path("dropped.png")));
    b.eval("document.body.classList.remove('bare')");
    // The same name dropped again is saved under another, the first kept.
    b.eval("document.getElementById('options').value = ''");
    let at = centre(&mut b, "#palette button[data-ch='2'] span");
    let d = drop_file(&mut b, &s.path("drop/frowny.png"), at);
    assert_eq!(d["n"], 5, "{d}: {}", said(&mut b));
    assert_eq!(b.eval("crazy.edit.save()"), 200, "{}", said(&mut b));
    assert_eq!(s.read("room/frowny.png"), frowny);
    assert_eq!(s.read("room/frowny-2.png"), frowny);
    let now = String::from_utf8(s.read("room/room.textures")).unwrap();
    assert!(
        now.ends_with("4 smiley.jpg -a floyd-steinberg\n5 frowny-2.png\n"),
        "{now}"
    );
    // A camera's photo, 4000x3000 (a JPEG past the 22 MiB decoded whole,
    // so decoded by scale), with the wall setting: dither's bytes too.
    let photo = crate::util::read_jpeg(&root().join("assets/photos/bythewater.jpg"));
    let camera = image::imageops::resize(&photo, 4000, 3000, image::imageops::FilterType::Triangle);
    s.write("drop/camera.jpg", &crate::util::jpeg_bytes(&camera));
    let at = centre(&mut b, "#palette button[data-ch='r'] canvas[data-side='y']");
    let d = drop_file(&mut b, &s.path("drop/camera.jpg"), at);
    assert_eq!(d["n"], 6, "{d}: {}", said(&mut b));
    eprintln!(
        "dithered a 4000x3000 JPEG ({} bytes; -a dbs --shimmer-weight 1) in the page in {:.0} ms",
        std::fs::metadata(s.path("drop/camera.jpg")).unwrap().len(),
        d["ms"].as_f64().unwrap()
    );
    let want = dither(
        &s,
        "drop/camera.jpg",
        &["-a", "dbs", "--shimmer-weight", "1"],
        "camera.bitmap",
    );
    assert!(
        texture(&mut b, &d["n"]) == want,
        "the page's photo is not dither's"
    );
    // The methods panel: the photo by each method, each with the blurred
    // ΔE00 the library gives it; a click on one makes it the texture, and
    // its options the list line's.
    let methods = b.eval("crazy.edit.compare()");
    let methods = methods.as_array().unwrap();
    let names: Vec<&str> = methods.iter().map(|m| m["options"].as_str().unwrap()).collect();
    assert_eq!(names.len(), crazy_tools::site::edit::PANEL.len(), "{names:?}");
    assert_eq!(names[0], "-a dbs --shimmer-weight 1");
    eprintln!(
        "the panel dithered the photo again by {} methods in the page: {}",
        names.len(),
        methods
            .iter()
            .map(|m| format!(
                "{} {:.0} ms",
                m["options"].as_str().unwrap(),
                m["ms"].as_f64().unwrap()
            ))
            .collect::<Vec<_>>()
            .join(", ")
    );
    let pens: Vec<u32> = serde_json::from_value(b.eval("crazy.edit.pens()")).unwrap();
    let pens: [[u8; 3]; 4] = std::array::from_fn(|i| {
        let [_, r, g, bl] = pens[i].to_be_bytes();
        [r, g, bl]
    });
    let source = crazy_tools::dither::source::read_picture(
        &s.path("drop/camera.jpg"),
        crazy_tools::dither::source::Fit::Stretch,
        crazy_tools::dither::source::Alpha::Over(pens[0]),
    )
    .unwrap();
    for (m, options) in methods.iter().zip(&names) {
        let tokens: Vec<&str> = options.split_whitespace().collect();
        let file = dither(&s, "drop/camera.jpg", &tokens, "method.bitmap");
        let t =
            crazy_tools::c64::bitmap::Texture::from_file_bytes(Path::new("method.bitmap"), &file).unwrap();
        let e = crazy_tools::site::edit::blurred_error(&source, &t, &pens);
        let page = m["error"].as_f64().unwrap();
        assert!(
            (page - e).abs() < 1e-9,
            "{options}: the page's ΔE00 {page}, the library's {e}"
        );
    }
    let at = centre(&mut b, "#methods button[data-options='-a atkinson']");
    for kind in ["mousePressed", "mouseReleased"] {
        b.call(
            "Input.dispatchMouseEvent",
            json!({"type": kind, "x": at.0, "y": at.1, "button": "left", "clickCount": 1}),
        );
    }
    let atkinson = dither(&s, "drop/camera.jpg", &["-a", "atkinson"], "atkinson.bitmap");
    assert!(
        texture(&mut b, &d["n"]) == atkinson,
        "the panel's pick is not dither's"
    );
    assert_eq!(b.eval("crazy.edit.save()"), 200, "{}", said(&mut b));
    let now = String::from_utf8(s.read("room/room.textures")).unwrap();
    assert!(
        now.ends_with("5 frowny-2.png\n6 camera.jpg -a atkinson\n"),
        "{now}"
    );
    // A drop undone is not saved: no picture written, the list and the
    // table as they were.
    // (The room's folder only: the browser's profile beside it changes.)
    let room = || {
        let mut names: Vec<_> = std::fs::read_dir(s.path("room"))
            .unwrap()
            .map(|e| e.unwrap().file_name())
            .collect();
        names.sort();
        names
    };
    let (listing, table) = (room(), s.read("room/room.sym"));
    let at = centre(&mut b, "#palette button[data-ch='2'] span");
    let d = drop_file(&mut b, &s.path("drop/frowny.png"), at);
    assert_eq!(d["n"], 7, "{d}: {}", said(&mut b));
    b.eval("crazy.edit.undo()");
    assert_eq!(b.eval("crazy.edit.save()"), 200, "{}", said(&mut b));
    assert_eq!(room(), listing);
    assert_eq!(
        (s.read("room/room.textures"), s.read("room/room.sym")),
        (now.into_bytes(), table)
    );
}

/// The page's point of the frame's pixel (`x`, `y`), in CSS pixels.
fn frame_point(b: &mut Browser, x: f64, y: f64) -> (f64, f64) {
    let r = b.eval("(() => { const r = document.getElementById('screen').getBoundingClientRect(); return [r.left, r.top]; })()");
    (r[0].as_f64().unwrap() + x, r[1].as_f64().unwrap() + y)
}

/// A world made from an empty folder with only the editor: `edit --new
/// 16x16`, a picture dropped on each side of the walls, saved; the
/// README's Makefile then builds it, and the page `make` built shows the
/// frame the editor showed, pixel for pixel (and `preview` does too).
#[test]
fn a_world_made_in_the_editor_from_an_empty_folder_builds_with_make_into_the_frames_it_showed() {
    let s = Scratch::outside("edit-new");
    if !gnu_make() {
        return;
    }
    let Some(mut b) = Browser::start(&s) else { return };
    for (from, to) in [
        ("assets/frowny.png", "frowny.png"),
        ("assets/smiley.png", "smiley.png"),
    ] {
        s.write(
            &format!("pictures/{to}"),
            &std::fs::read(root().join(from)).unwrap(),
        );
    }
    std::fs::create_dir_all(s.path("world/maps")).unwrap();
    let files = ["maps/world.textures", "maps/world.txt", "maps/world.sym"];
    let args: Vec<String> = [
        "edit", files[0], "--map", files[1], "-s", files[2], "--new", "16x16",
    ]
    .map(String::from)
    .to_vec();
    let srv = Server::run(&s.path("world"), &args);
    for f in files {
        assert!(s.path(&format!("world/{f}")).is_file(), "--new wrote no {f}");
    }
    // The pose, here and in preview's arguments below.
    let pose = "#pos=8,5&theta=18&scale=2&still";
    b.open(&format!("{}{pose}", srv.url));
    let said = |b: &mut Browser| -> String {
        b.eval("document.getElementById('message').textContent")
            .as_str()
            .unwrap()
            .to_string()
    };
    // Two pillars painted by the mouse on the map from above (beside the
    // 640-pixel frame, 25 pixels a square, its top line y = 15).
    b.eval("crazy.edit.choose('W')");
    for (x, y) in [(6, 11), (10, 11)] {
        let at = frame_point(
            &mut b,
            640.0 + x as f64 * 25.0 + 12.0,
            (15 - y) as f64 * 25.0 + 12.0,
        );
        for kind in ["mousePressed", "mouseReleased"] {
            b.call(
                "Input.dispatchMouseEvent",
                json!({"type": kind, "x": at.0, "y": at.1, "button": "left", "clickCount": 1}),
            );
        }
    }
    let painted = b.eval("crazy.edit.text()").as_str().unwrap().to_string();
    let lines: Vec<&str> = painted.lines().collect();
    assert_eq!((&lines[4][6..7], &lines[4][10..11]), ("W", "W"), "{painted}");
    // A picture on each side of W: its textures 1 and 2, the table as it
    // was (it named them already).
    for (side, picture, n) in [("x", "frowny.png", 1), ("y", "smiley.png", 2)] {
        let at = centre(
            &mut b,
            &format!("#palette button[data-ch='W'] canvas[data-side='{side}']"),
        );
        let d = drop_file(&mut b, &s.path(&format!("pictures/{picture}")), at);
        assert_eq!(d["n"], n, "{picture}: {d}: {}", said(&mut b));
    }
    // The README's screenshot, when asked for (UPDATE_SCREENSHOT=1): the
    // editor as this test leaves it, frame, map and palette.
    if std::env::var_os("UPDATE_SCREENSHOT").is_some() {
        let r = b.eval("[document.documentElement.scrollWidth, document.getElementById('palette').getBoundingClientRect().bottom]");
        let (w, h) = (r[0].as_f64().unwrap().min(1080.0), r[1].as_f64().unwrap() + 8.0);
        b.shot(w as u32, h as u32)
            .save(root().join("docs/editor.png"))
            .unwrap();
    }
    // Undoing the second drop (it filled number 2, which the table named
    // already) takes its texture out of the page; redo puts it back.
    let smiley = b.eval("crazy.edit.textureFile(2)");
    assert_ne!(smiley, Value::Null);
    b.eval("crazy.edit.undo()");
    assert_eq!(
        b.eval("crazy.edit.textureFile(2)"),
        Value::Null,
        "undo of a drop that filled a number"
    );
    b.eval("crazy.edit.redo()");
    assert_eq!(b.eval("crazy.edit.textureFile(2)"), smiley, "redo of it");
    let table = s.read("world/maps/world.sym");
    assert_eq!(b.eval("crazy.edit.save()"), 200, "{}", said(&mut b));
    assert_eq!(s.read("world/maps/world.sym"), table, "the table changed");
    let list = String::from_utf8(s.read("world/maps/world.textures")).unwrap();
    assert!(list.ends_with("\n1 frowny.png\n2 smiley.png\n"), "{list}");
    assert_eq!(
        String::from_utf8(s.read("world/maps/world.txt")).unwrap(),
        painted
    );
    for p in ["frowny.png", "smiley.png"] {
        assert_eq!(
            s.read(&format!("world/maps/{p}")),
            s.read(&format!("pictures/{p}"))
        );
    }
    b.eval("document.body.classList.add('bare')");
    b.settle();
    let shown = b.shot(640, 400);
    // The README's Makefile, as written, with the binary on PATH.
    std::fs::write(s.path("world/Makefile"), readme_makefile()).unwrap();
    make_ok(
        &s.path("world"),
        &s.installed_path(),
        &["out/site/index.html", "out/world.map"],
    );
    let site = Server::run(&s.path("world"), &["serve".into(), "out/site".into()]);
    b.open(&format!("{}/{pose}&bare", site.url.trim_end_matches('/')));
    same_pixels("the site make built", &b.shot(640, 400), &shown);
    let world = s.path("world");
    let run = Command::new(&s.bin)
        .args(["preview", "--map", "out/world.map", "--textures", files[0]])
        .args([
            "--pos",
            "8,5",
            "--theta",
            "18",
            "--scale",
            "2",
            "--max-steps",
            "16",
            "-o",
            "p.png",
        ])
        .current_dir(&world)
        .output()
        .unwrap();
    assert!(run.status.success(), "{}", String::from_utf8_lossy(&run.stderr));
    same_pixels("preview of what make built", &png(&world.join("p.png")), &shown);
    // A file the page did not send keeps the version it read: changed on
    // disk meanwhile, a later save that sends it is refused, not laid over.
    b.open(&format!("{}{pose}", srv.url));
    let theirs = [&table[..], b"# their note\n"].concat();
    s.write("world/maps/world.sym", &theirs);
    b.eval("crazy.edit.choose('W')");
    let at = frame_point(&mut b, 640.0 + 3.0 * 25.0 + 12.0, (15 - 3) as f64 * 25.0 + 12.0);
    for kind in ["mousePressed", "mouseReleased"] {
        b.call(
            "Input.dispatchMouseEvent",
            json!({"type": kind, "x": at.0, "y": at.1, "button": "left", "clickCount": 1}),
        );
    }
    assert_eq!(b.eval("crazy.edit.save()"), 200, "{}", said(&mut b));
    let at = centre(&mut b, "#palette button[data-ch='W'] span");
    let d = drop_file(&mut b, &s.path("pictures/frowny.png"), at);
    assert_eq!(d["n"], 3, "{d}: {}", said(&mut b));
    assert_eq!(b.eval("crazy.edit.save()"), 409, "{}", said(&mut b));
    assert_eq!(s.read("world/maps/world.sym"), theirs);
    // One save at a time: a second while the first is on its way is refused.
    let two = b.eval("Promise.all([crazy.edit.save(), crazy.edit.save()])");
    assert_eq!(two[1], 429, "{two}");
}

#[test]
fn edit_new_writes_over_nothing_and_says_how_to_start() {
    let s = Scratch::new("edit-new-refused");
    let args = |extra: &[&str]| {
        let mut a = vec![
            "edit",
            "w.textures",
            "--map",
            "w.txt",
            "-s",
            "w.sym",
            "--port",
            "0",
        ];
        a.extend_from_slice(extra);
        a.into_iter().map(String::from).collect::<Vec<_>>()
    };
    let run = |a: Vec<String>| s.run(&a.iter().map(String::as_str).collect::<Vec<_>>());
    // No files and no --new: the line says how to start one.
    run(args(&[])).fails(1, &["w.txt: no such file", "--new WxH starts a new world"]);
    // One of the three there: refused, and neither other file is made.
    s.write("w.sym", b"mine\n");
    let before = s.listing();
    run(args(&["--new", "16x16"])).fails(1, &["w.sym: a file is there already"]);
    assert_eq!(s.listing(), before);
    assert_eq!(s.read("w.sym"), b"mine\n");
    // A size the map cannot have is a usage error.
    std::fs::remove_file(s.path("w.sym")).unwrap();
    run(args(&["--new", "2x16"])).fails(2, &["--new", "3..128"]);
    assert!(s.listing().ends_with(": []"), "{}", s.listing());
}
