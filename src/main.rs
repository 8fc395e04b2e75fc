//! The `crazy-tools` binary: parse, run, turn the one `Result` into an exit
//! code (0 done, 1 input or I/O failure, 2 usage).

mod cli;

use std::process::ExitCode;

/// mimalloc rather than the system's malloc: the search (`dither -a dbs`)
/// allocates and frees fields of about 300 KB for each term of each
/// picture; glibc returns them to the kernel and takes page faults to get
/// them back (on the demo's 40 textures at `--shimmer-weight 1`, one
/// thread: 144,520 minor faults; docs/speed.md has the times).
#[global_allocator]
static ALLOCATOR: mimalloc::MiMalloc = mimalloc::MiMalloc;

fn main() -> ExitCode {
    let args = match cli::parse() {
        Ok(a) => a,
        Err(code) => return code,
    };
    match cli::run(args) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("crazy-tools: {e}");
            ExitCode::from(e.exit_code())
        }
    }
}
