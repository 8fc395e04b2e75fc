//! `site --serve --watch`: the inputs of a build looked at every
//! [`WATCH_EVERY`], and the build run again when one changes. What runs and
//! what it writes come from the user's own command line, never from the
//! folder served.

use std::path::PathBuf;
use std::sync::atomic::{AtomicU64, Ordering};
use std::time::{Duration, SystemTime};

/// How often the inputs are looked at.
pub const WATCH_EVERY: Duration = Duration::from_millis(400);
/// How far a file's change time may lag the clock read just before: the
/// kernel stamps files from a clock that ticks (every 1 to 10 ms), so a
/// change made after the clock was read can be stamped up to a tick before.
const STAMP_LAG: Duration = Duration::from_millis(20);

/// A file's change time and length (none: missing).
pub type Stamp = Option<(SystemTime, u64)>;

/// The inputs' stamps.
pub fn stamps(inputs: &[PathBuf]) -> Vec<Stamp> {
    inputs
        .iter()
        .map(|p| {
            let md = std::fs::metadata(p).ok()?;
            Some((md.modified().ok()?, md.len()))
        })
        .collect()
}

/// What the watch starts from after a build that began at `began` and read
/// `inputs`: their stamps now, or, when one changed since the build began
/// (the folder is stale already), none, so that the first look builds again.
pub fn first_stamps(inputs: &[PathBuf], began: SystemTime) -> Vec<Stamp> {
    let now = stamps(inputs);
    let since = began.checked_sub(STAMP_LAG).unwrap_or(began);
    if now.iter().flatten().any(|&(t, _)| t >= since) {
        Vec::new()
    } else {
        now
    }
}

/// Looks at `inputs` every [`WATCH_EVERY`], from `seen`; on a change runs
/// `build` (which returns the files it read, or its one-line error) and on
/// success takes the next number in `number`. Runs until the process ends.
pub fn watch(
    mut inputs: Vec<PathBuf>,
    mut seen: Vec<Stamp>,
    number: &AtomicU64,
    mut build: impl FnMut() -> Result<Vec<PathBuf>, String>,
) {
    loop {
        std::thread::sleep(WATCH_EVERY);
        if stamps(&inputs) == seen {
            continue;
        }
        // A file still being written settles first.
        std::thread::sleep(WATCH_EVERY);
        // What this build reads: a change from here on, even during the
        // build or just after it, is the next build's.
        let read = stamps(&inputs);
        match build() {
            Ok(now) => {
                let n = number.fetch_add(1, Ordering::SeqCst) + 1;
                eprintln!("crazy-tools: rebuilt (build {n})");
                // The build may read other files (a picture added to the
                // list): those start from how they are now.
                let known: Vec<_> = inputs.iter().cloned().zip(read).collect();
                seen = now
                    .iter()
                    .zip(stamps(&now))
                    .map(|(p, s)| known.iter().find(|(q, _)| q == p).map_or(s, |(_, was)| *was))
                    .collect();
                inputs = now;
            }
            Err(e) => {
                eprintln!("crazy-tools: {e}");
                seen = read;
            }
        }
    }
}
