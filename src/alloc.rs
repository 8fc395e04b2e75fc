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
//! With transparent huge pages: `.cargo/config.toml` builds mimalloc with
//! its `allow_thp` option on (`MI_DEFAULT_ALLOW_THP=1`, mimalloc 3's own
//! default on Linux; mimalloc reads it when it starts, before `main`, so it
//! cannot be set here). A search's first fields then take one fault per
//! 2 MiB, not per 4 KiB: on this machine a one-texture process at the wall
//! setting spent 31 ms in the kernel without them and 15 ms with, while
//! `--version` costs about a fifth of a minimal clap program's start more
//! (docs/speed.md, "The tables on disk").
//!
//! `unsafe` (allowed in this module only, for the bound above): one call
//! into mimalloc's option table, whose proof is at the call.
#![allow(unsafe_code)]

/// mimalloc's option `purge_delay`: its place in `mi_option_e` in
/// mimalloc 3's `mimalloc.h` (the sixteenth entry, from
/// `mi_option_show_errors` = 0). `libmimalloc-sys` names it only for
/// mimalloc 2; the test below checks the number is this option.
const MI_OPTION_PURGE_DELAY: libmimalloc_sys::mi_option_t = 15;

/// How long freed memory is kept before it goes back to the kernel, in ms.
const PURGE_DELAY_MS: std::ffi::c_long = 10;

#[global_allocator]
static ALLOCATOR: mimalloc::MiMalloc = mimalloc::MiMalloc;

/// Sets the purge delay; called first thing in `main`.
pub fn configure() {
    // SAFETY: `mi_option_set` stores a number in mimalloc's option table;
    // it takes any option below `_mi_option_last` (47 in mimalloc 3; 15
    // is below it) and any value, and is safe to call at any time, from any
    // thread (the table's entries are atomics in mimalloc's `options.c`).
    // No memory is read or written through a pointer of ours.
    unsafe { libmimalloc_sys::mi_option_set(MI_OPTION_PURGE_DELAY, PURGE_DELAY_MS) }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// mimalloc's option `allow_thp`: its place in `mi_option_e` in
    /// mimalloc 3's `mimalloc.h` (the 44th entry).
    const MI_OPTION_ALLOW_THP: libmimalloc_sys::mi_option_t = 43;

    /// mimalloc is built with transparent huge pages allowed
    /// (`.cargo/config.toml`): option 43 reads 1.
    #[test]
    fn mimalloc_is_built_with_transparent_huge_pages() {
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
