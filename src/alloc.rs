//! The binary's allocator: mimalloc rather than the system's malloc, told
//! to give freed memory back to the kernel after 10 ms.
//!
//! Why mimalloc: the search (`dither -a dbs`) allocates and frees fields of
//! about 300 KB for each term of each picture; glibc returns them to the
//! kernel and takes page faults to get them back (on the demo's 40
//! textures at `--shimmer-weight 1`, one thread: 144,520 minor faults;
//! docs/speed.md has the times).
//!
//! Why 10 ms: mimalloc 3 keeps freed memory for a second before purging
//! it, so pictures decoded whole one after another each add their frame to
//! the process: three 3739x3739 BMPs with `-j 1` peaked at 89,780 KiB,
//! past the 64 MiB every picture is held to (docs/dither.md). At 10 ms
//! (mimalloc 2's delay) they peak at 61,156 KiB, and the demo's 40
//! textures take 10,222-11,231 minor faults instead of 446-899, the same
//! user time (2.15-2.40 s against 2.28-2.51 s, two runs each). mimalloc 2
//! itself would do for pictures, but its thread heaps take `serve` to
//! 79,352 KiB under 160 connections (64 MiB is its bound too).
//!
//! Transparent huge pages for the big commands only: `.cargo/config.toml`
//! builds mimalloc with its `allow_thp` option on (`MI_DEFAULT_ALLOW_THP=1`,
//! mimalloc 3's own default on Linux), so it advises its arenas huge and a
//! search's fields take one fault per 2 MiB, not per 4 KiB (a one-texture
//! process at the wall setting: 792-838 minor faults with them, 8,784
//! without). A process that allocates little pays for them instead: the
//! kernel zeroes a whole 2 MiB page for mimalloc's first few KiB. So
//! [`start`], from the binary's `.init_array`, before anything allocates,
//! turns them off for the whole process (`prctl(PR_SET_THP_DISABLE)`)
//! unless its command line is a big one ([`wants_huge_pages`]). It must be
//! decided there: what mimalloc touched with them off stays in 4 KiB pages
//! (turned on in `main`, that wood took about 860 faults; where the search
//! starts, 1,100-1,330).
//!
//! The system's malloc for `--version` and `--help` ([`prints_only`]):
//! they allocate a few KiB, and mimalloc's first allocation costs an arena,
//! its bitmaps and a fresh page a size class, about 20 page faults.
//!
//! mimalloc's start, also from `.cargo/config.toml`: a first arena of
//! 128 MiB, not 1 GiB (its 80 bitmaps are a few pages, not 42, each a
//! fault), and its options read with `getenv`, not by a case-blind walk of
//! the environment for each of its 47 options (80k instructions a process).
//! docs/speed.md, "Start-up, once more", has the figures.
//!
//! `unsafe` (allowed in this module only, for the bounds above): calls
//! into mimalloc's option table, the two allocators behind one, and the
//! start-up entry, each with its proof.
#![allow(unsafe_code)]

/// mimalloc's option `purge_delay`: its place in `mi_option_e` in
/// mimalloc 3's `mimalloc.h` (the sixteenth entry, from
/// `mi_option_show_errors` = 0). `libmimalloc-sys` names it only for
/// mimalloc 2; the test below checks the number is this option.
const MI_OPTION_PURGE_DELAY: libmimalloc_sys::mi_option_t = 15;

/// How long freed memory is kept before it goes back to the kernel, in ms.
const PURGE_DELAY_MS: std::ffi::c_long = 10;

#[global_allocator]
static ALLOCATOR: Allocator = Allocator;

/// mimalloc, or the system's malloc for a process that only prints
/// (`--version`, `--help`: [`prints_only`]), whichever [`start`] chose
/// before the process first allocated.
struct Allocator;

/// Not chosen yet: the first allocation then chooses mimalloc.
const UNCHOSEN: u8 = 0;
/// mimalloc, for good.
const MIMALLOC: u8 = 1;
/// The system's malloc, for good.
const SYSTEM: u8 = 2;

/// The allocator in use: [`UNCHOSEN`] until [`start`] or the first
/// allocation sets it, then never changed. So every block is freed,
/// grown or shrunk by the allocator that gave it.
static CHOSEN: std::sync::atomic::AtomicU8 = std::sync::atomic::AtomicU8::new(UNCHOSEN);

/// Whether the process uses the system's malloc (choosing mimalloc if
/// nothing was chosen yet).
#[inline]
fn system() -> bool {
    use std::sync::atomic::Ordering;
    match CHOSEN.load(Ordering::Acquire) {
        SYSTEM => true,
        MIMALLOC => false,
        // Whoever sets it first decides, for everyone after.
        _ => CHOSEN
            .compare_exchange(UNCHOSEN, MIMALLOC, Ordering::AcqRel, Ordering::Acquire)
            .is_err_and(|now| now == SYSTEM),
    }
}

// SAFETY: each method forwards to one of two `GlobalAlloc`s with the same
// arguments, so it keeps that allocator's contract; and it is the same one
// for every call in the process: `system()` reads `CHOSEN`, which is set
// once (by `start`, before `main`, or by the first allocation) and never
// changed after, and every call, the first included, reads it after it is
// set. So a block is always freed or reallocated by the allocator that
// allocated it.
unsafe impl std::alloc::GlobalAlloc for Allocator {
    #[inline]
    unsafe fn alloc(&self, layout: std::alloc::Layout) -> *mut u8 {
        // SAFETY: the caller's contract, passed on.
        unsafe {
            if system() {
                std::alloc::System.alloc(layout)
            } else {
                mimalloc::MiMalloc.alloc(layout)
            }
        }
    }
    #[inline]
    unsafe fn alloc_zeroed(&self, layout: std::alloc::Layout) -> *mut u8 {
        // SAFETY: as above.
        unsafe {
            if system() {
                std::alloc::System.alloc_zeroed(layout)
            } else {
                mimalloc::MiMalloc.alloc_zeroed(layout)
            }
        }
    }
    #[inline]
    unsafe fn dealloc(&self, ptr: *mut u8, layout: std::alloc::Layout) {
        // SAFETY: as above; `ptr` came from the same allocator.
        unsafe {
            if system() {
                std::alloc::System.dealloc(ptr, layout)
            } else {
                mimalloc::MiMalloc.dealloc(ptr, layout)
            }
        }
    }
    #[inline]
    unsafe fn realloc(&self, ptr: *mut u8, layout: std::alloc::Layout, new_size: usize) -> *mut u8 {
        // SAFETY: as above.
        unsafe {
            if system() {
                std::alloc::System.realloc(ptr, layout, new_size)
            } else {
                mimalloc::MiMalloc.realloc(ptr, layout, new_size)
            }
        }
    }
}

/// Sets the purge delay; called first thing in `main`.
pub fn configure() {
    // SAFETY: `mi_option_set` stores a number in mimalloc's option table;
    // it takes any option below `_mi_option_last` (47 in mimalloc 3; 15
    // is below it) and any value, and is safe to call at any time, from any
    // thread (the table's entries are atomics in mimalloc's `options.c`).
    // No memory is read or written through a pointer of ours.
    unsafe { libmimalloc_sys::mi_option_set(MI_OPTION_PURGE_DELAY, PURGE_DELAY_MS) }
}

/// Whether a command line (the arguments after the program's name) makes
/// and frees large fields, so that huge pages pay: `walk` (its frames),
/// `sheet`, `report` and `pairs` (searches, and FLIP's fields), and
/// `dither` with `dbs` among its arguments or `--options-from` (a list's
/// lines may ask for dbs). Read before `main`, without clap: a guess, and
/// a wrong guess costs time only (huge pages or not, every byte of every
/// output is the same).
fn wants_huge_pages<'a>(mut args: impl Iterator<Item = &'a [u8]>) -> bool {
    // The command: the first argument that is not an option (`-v` is global).
    let Some(command) = args.find(|a| !a.starts_with(b"-")) else {
        return false;
    };
    let searches = |a: &[u8]| a.windows(3).any(|w| w == b"dbs") || a.starts_with(b"--options-from");
    match command {
        b"walk" | b"sheet" | b"report" | b"pairs" => true,
        b"dither" => args.any(searches),
        _ => false,
    }
}

/// Whether a command line only prints: none, or `--version`, `-V`,
/// `--help` or `-h` alone. Such a process allocates a few KiB, which the
/// system's malloc gives without mimalloc's arena, its bitmaps and a page
/// a size class.
fn prints_only<'a>(mut args: impl Iterator<Item = &'a [u8]>) -> bool {
    match (args.next(), args.next()) {
        (None, _) => true,
        (Some(a), None) => matches!(a, b"--version" | b"-V" | b"--help" | b"-h"),
        _ => false,
    }
}

/// Turns transparent huge pages off for the process unless its command
/// line searches; glibc runs it before `main`, before anything in the
/// process has allocated through mimalloc (Rust's runtime first does so
/// in `std::rt::init`, from `main`; mimalloc's own constructor touches no
/// arena).
#[cfg(all(target_os = "linux", target_env = "gnu"))]
extern "C" fn start(
    argc: std::ffi::c_int,
    argv: *const *const std::ffi::c_char,
    _env: *const *const std::ffi::c_char,
) {
    let n = usize::try_from(argc).unwrap_or(0);
    let args = (1..n).map(|i| {
        // SAFETY: glibc calls `.init_array` entries with the `argc` and
        // `argv` it gives `main`: `argv[0..argc]` are pointers to
        // NUL-terminated strings that live (unchanged, as nothing has run
        // yet that changes them) for the whole process; `i < argc`. Rust's
        // standard library reads them the same way, from its own
        // `.init_array` entry on glibc (`std::sys::args`).
        unsafe { std::ffi::CStr::from_ptr(*argv.add(i)) }.to_bytes()
    });
    if prints_only(args.clone()) {
        use std::sync::atomic::Ordering;
        // Fails only if something allocated already: mimalloc, then.
        let _ = CHOSEN.compare_exchange(UNCHOSEN, SYSTEM, Ordering::AcqRel, Ordering::Acquire);
    }
    if !wants_huge_pages(args) {
        // A kernel without the call (before 3.15) keeps huge pages: the
        // process is then as it was before this was written.
        let _ = nix::sys::prctl::set_thp_disable(true);
    }
}

/// [`start`] in the binary's `.init_array`.
#[cfg(all(target_os = "linux", target_env = "gnu"))]
// SAFETY: `.init_array` holds pointers to functions that glibc calls, in
// turn, before `main`, each as `fn(c_int, *const *const c_char, *const
// *const c_char)` in the C calling convention, which is `start`'s
// signature. The entry is one pointer, the section's element, to a
// function that exists for the whole process, and `start` makes one system
// call and allocates nothing.
#[unsafe(link_section = ".init_array")]
#[used]
static START: extern "C" fn(std::ffi::c_int, *const *const std::ffi::c_char, *const *const std::ffi::c_char) =
    start;

#[cfg(test)]
mod tests {
    use super::*;

    /// mimalloc's option `allow_thp`: its place in `mi_option_e` in
    /// mimalloc 3's `mimalloc.h` (the 44th entry).
    const MI_OPTION_ALLOW_THP: libmimalloc_sys::mi_option_t = 43;

    /// mimalloc's option `arena_reserve`, in KiB (the 24th entry).
    const MI_OPTION_ARENA_RESERVE: libmimalloc_sys::mi_option_t = 23;

    /// mimalloc is built to advise its arenas huge (`.cargo/config.toml`):
    /// option 43 reads 1. Whether the kernel then uses huge pages is the
    /// process's setting, [`start`]'s.
    #[test]
    fn mimalloc_advises_its_arenas_huge() {
        if std::env::var_os("MIMALLOC_ALLOW_THP").is_some() {
            return;
        }
        // SAFETY: as in `configure`: `mi_option_get` reads a number from
        // the option table, for any option below `_mi_option_last` (47;
        // 43 is below it).
        let thp = unsafe { libmimalloc_sys::mi_option_get(MI_OPTION_ALLOW_THP) };
        assert_eq!(
            thp, 1,
            "mimalloc was built without huge pages (see .cargo/config.toml)"
        );
    }

    /// mimalloc is built to reserve 128 MiB arenas (`.cargo/config.toml`):
    /// option 23 reads 131072 (KiB; its default is 1 GiB, and no option's
    /// default is 131072).
    #[test]
    fn mimalloc_reserves_128_mib_arenas() {
        if std::env::var_os("MIMALLOC_ARENA_RESERVE").is_some() {
            return;
        }
        // SAFETY: as above (23 is below 47).
        let kib = unsafe { libmimalloc_sys::mi_option_get(MI_OPTION_ARENA_RESERVE) };
        assert_eq!(kib, 128 * 1024, "see .cargo/config.toml");
    }

    /// The command lines that search keep huge pages; the others, and
    /// `--version` and `--help` first of all, do not.
    #[test]
    fn only_the_searching_command_lines_want_huge_pages() {
        let wants = |line: &str| wants_huge_pages(line.split_whitespace().map(str::as_bytes));
        for line in [
            "dither -a dbs wood.png -o w.bitmap",
            "dither wood.png -adbs -o w.bitmap",
            "dither --algorithm=dbs --shimmer-weight 1 wood.png -o w.bitmap",
            "-v dither -a dbs wood.png -o w.bitmap",
            "dither --options-from maps/arena1.textures -o out/",
            "dither --options-from=maps/arena1.textures -o out/",
            "sheet maps/arena1.textures -o s.png",
            "walk --map a.map --textures maps/arena1.textures -o w.gif",
            "report assets/photos",
            "pairs list.textures --method x",
        ] {
            assert!(wants(line), "{line}");
        }
        for line in [
            "",
            "--version",
            "-V",
            "--help",
            "-h",
            "help dither",
            "dither --help",
            "dither -a floyd-steinberg wood.png -o w.bitmap",
            "dither wood.png -o w.bitmap",
            "mapmake maps/arena1.txt -o a.map",
            "preview --map a.map -o p.png",
            "disk maps/arena1.textures --map a.map -o a.d81",
            "serve site",
            "preview -a dbs",
        ] {
            assert!(!wants(line), "{line}");
        }
    }

    /// [`start`] ran before `main` in this process too (the tests' own
    /// binary, its arguments the test harness's): huge pages are off when
    /// its command line does not search. (When it does they are left as
    /// the parent process had them, which may be off.)
    #[test]
    #[cfg(all(target_os = "linux", target_env = "gnu"))]
    fn huge_pages_are_off_before_main_unless_the_command_line_searches() {
        use std::os::unix::ffi::OsStrExt;
        let args: Vec<std::ffi::OsString> = std::env::args_os().skip(1).collect();
        if wants_huge_pages(args.iter().map(|a| a.as_bytes())) {
            return;
        }
        let Ok(off) = nix::sys::prctl::get_thp_disable() else {
            return; // a kernel without the call: nothing was changed
        };
        assert!(off, "start() did not run before main");
    }

    /// Only a command line that prints and nothing else takes the
    /// system's malloc.
    #[test]
    fn only_printing_command_lines_take_the_systems_malloc() {
        let prints = |line: &str| prints_only(line.split_whitespace().map(str::as_bytes));
        for line in ["", "--version", "-V", "--help", "-h"] {
            assert!(prints(line), "{line}");
        }
        for line in [
            "--version --help",
            "-v",
            "help",
            "dither --help",
            "serve site",
            "dither wood.png -o w.bitmap",
        ] {
            assert!(!prints(line), "{line}");
        }
    }

    /// [`start`] chose the allocator before this process's first
    /// allocation, from its command line (the test harness's).
    #[test]
    #[cfg(all(target_os = "linux", target_env = "gnu"))]
    fn the_allocator_was_chosen_from_the_command_line() {
        use std::os::unix::ffi::OsStrExt;
        let args: Vec<std::ffi::OsString> = std::env::args_os().skip(1).collect();
        let want = if prints_only(args.iter().map(|a| a.as_bytes())) {
            SYSTEM
        } else {
            MIMALLOC
        };
        assert_eq!(CHOSEN.load(std::sync::atomic::Ordering::Acquire), want);
        let v = vec![1u8; 100_000];
        assert_eq!(v.iter().map(|&b| u32::from(b)).sum::<u32>(), 100_000);
    }

    /// The five commands [`wants_huge_pages`] names are the binary's.
    #[test]
    fn the_searching_commands_are_commands() {
        use clap::CommandFactory;
        let cli = crate::cli::Cli::command();
        for name in ["dither", "walk", "sheet", "report", "pairs"] {
            assert!(cli.find_subcommand(name).is_some(), "{name}");
        }
    }

    /// Option 15 is the purge delay: mimalloc 3's default for it is 1000
    /// (ms), no other option's, and after [`configure`] it is 10.
    #[test]
    fn option_15_is_the_purge_delay() {
        // SAFETY: as in `configure`: `mi_option_get` reads a number from
        // the option table, for any option below `_mi_option_last`.
        let before = unsafe { libmimalloc_sys::mi_option_get(MI_OPTION_PURGE_DELAY) };
        if std::env::var_os("MIMALLOC_PURGE_DELAY").is_none() {
            assert_eq!(
                before, 1000,
                "not the purge delay, or mimalloc changed its default"
            );
        }
        configure();
        // SAFETY: as above.
        let after = unsafe { libmimalloc_sys::mi_option_get(MI_OPTION_PURGE_DELAY) };
        assert_eq!(after, PURGE_DELAY_MS);
    }
}
