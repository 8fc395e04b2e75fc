//! The `crazy-tools` binary: parse, run, turn the one `Result` into an exit
//! code (0 done, 1 input or I/O failure, 2 usage).

mod alloc;
mod cli;

use std::process::ExitCode;

fn main() -> ExitCode {
    // A signal from here on waits for its handler (installed first thing
    // in `run`), rather than killing the process by its default action.
    cli::hold_signals();
    alloc::configure();
    let args = match cli::parse() {
        Ok(a) => a,
        Err(code) => {
            cli::release_signals();
            return code;
        }
    };
    match cli::run(args) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            // One line, whatever a decoder's message held.
            eprintln!("crazy-tools: {}", crazy_tools::error::one_line(&e.to_string()));
            ExitCode::from(e.exit_code())
        }
    }
}
