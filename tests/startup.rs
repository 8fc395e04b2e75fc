//! What every process pays before its work (issue 36): the binary loads
//! no C++ runtime of its own (the FLIP judge's libstdc++ is linked in
//! statically, `.cargo/config.toml`). Speed itself is the process bench's
//! (`cargo bench --bench process`).

use std::process::Command;

/// The dynamic loader's list of what the binary loads (what `ldd` prints:
/// with `LD_TRACE_LOADED_OBJECTS` set, glibc's loader lists the objects
/// and runs nothing) has no libstdc++.
#[test]
#[cfg(all(target_os = "linux", target_env = "gnu"))]
fn the_binary_loads_no_libstdcxx() {
    let out = Command::new(env!("CARGO_BIN_EXE_crazy-tools"))
        .env("LD_TRACE_LOADED_OBJECTS", "1")
        .output()
        .expect("run crazy-tools");
    let listed = String::from_utf8_lossy(&out.stdout);
    assert!(listed.contains("libc.so"), "not the loader's list: {listed}");
    assert!(
        !listed.contains("libstdc++"),
        "the binary loads libstdc++:\n{listed}"
    );
}

/// The kernel's word on a process's transparent huge pages: the
/// `THP_enabled` line of /proc/PID/status (Linux 5.0 and later), or None.
#[cfg(target_os = "linux")]
fn huge_pages_of(pid: u32) -> Option<bool> {
    let status = std::fs::read_to_string(format!("/proc/{pid}/status")).ok()?;
    let line = status.lines().find(|l| l.starts_with("THP_enabled:"))?;
    Some(line.split_whitespace().nth(1)? == "1")
}

/// `crazy-tools dither ARGS pic.png -o x.bitmap`, the picture a FIFO: the
/// process's huge pages, read while it has the FIFO open and waits for the
/// picture (so past its start), then the run finished.
#[cfg(target_os = "linux")]
fn huge_pages_while_dithering(s: &crate::util::Scratch, args: &[&str]) -> Option<bool> {
    use std::sync::mpsc;
    use std::time::Duration;
    let fifo = s.path("pic.png");
    let _ = std::fs::remove_file(&fifo);
    let made = Command::new("mkfifo").arg(&fifo).status();
    if !made.is_ok_and(|st| st.success()) {
        return None;
    }
    let picture = std::fs::read(crate::util::root().join("assets/letterK.png")).unwrap();
    let (opened, is_open) = mpsc::channel();
    let (go, wait) = mpsc::channel::<()>();
    let writer = {
        let fifo = fifo.clone();
        std::thread::spawn(move || {
            use std::io::Write;
            // Blocks until the reader (crazy-tools, or the test below if
            // it never came) opens the other end.
            let mut f = std::fs::OpenOptions::new().write(true).open(&fifo).unwrap();
            let _ = opened.send(());
            if wait.recv().is_ok() {
                let _ = f.write_all(&picture);
            }
        })
    };
    let cache = std::path::Path::new(env!("CARGO_TARGET_TMPDIR")).join("tables");
    let mut child = Command::new(&s.bin)
        .arg("dither")
        .args(args)
        .args(["pic.png", "-o", "x.bitmap"])
        .env("CRAZY_TOOLS_CACHE", cache)
        .current_dir(&s.dir)
        .stdout(std::process::Stdio::null())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .expect("run crazy-tools");
    let seen = match is_open.recv_timeout(Duration::from_secs(120)) {
        Ok(()) => huge_pages_of(child.id()),
        Err(_) => {
            let _ = child.kill();
            // Let the writer's open return.
            let _ = std::fs::File::open(&fifo);
            panic!("crazy-tools dither {args:?} never opened the picture");
        }
    };
    let _ = go.send(());
    writer.join().unwrap();
    let out = child.wait_with_output().unwrap();
    assert!(
        out.status.success(),
        "crazy-tools dither {args:?}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    seen
}

/// Transparent huge pages are the search's only (src/alloc.rs): a `dither
/// -a dbs` process has them, one dithering by Floyd–Steinberg does not
/// (the kernel zeroes no 2 MiB page for what it allocates). Skipped,
/// visibly, where the kernel does not say, or where this test's own
/// process runs without them (the setting is inherited, and the binary
/// only ever turns them off).
#[test]
#[cfg(all(target_os = "linux", target_env = "gnu"))]
fn huge_pages_are_on_for_the_search_only() {
    let Some(here) = huge_pages_of(std::process::id()) else {
        eprintln!("SKIPPED: no THP_enabled in /proc/self/status");
        return;
    };
    let s = crate::util::Scratch::new("startup-huge-pages");
    let Some(plain) = huge_pages_while_dithering(&s, &["-a", "floyd-steinberg"]) else {
        eprintln!("SKIPPED: mkfifo is not available");
        return;
    };
    assert!(!plain, "a Floyd–Steinberg process has huge pages");
    if !here {
        eprintln!("SKIPPED (the search's half): this test runs without huge pages");
        return;
    }
    let search = huge_pages_while_dithering(&s, &["-a", "dbs"]);
    assert_eq!(search, Some(true), "a dbs process runs without huge pages");
}
