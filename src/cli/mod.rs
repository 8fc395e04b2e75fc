//! The command line: clap definitions, and the code that turns parsed
//! arguments into library calls, files and messages. Only this module (and
//! `main`) prints.

mod dither;
mod mapmake;
mod preview;
mod report;

use clap::{Parser, Subcommand};
use crazy_tools::Result;
use std::io::IsTerminal;
use std::process::ExitCode;

const AFTER_HELP: &str = "\
Exit status: 0 done, 1 an input or I/O step failed, 2 usage error.
Silent on success; -v reports what was written. Outputs are written to a
temporary file and renamed, so a failed run leaves no partial file.";

/// Asset pipeline for Crazy, the C64 + SuperCPU raycaster.
#[derive(Debug, Parser)]
#[command(name = "crazy-tools", version, about, after_help = AFTER_HELP)]
pub struct Cli {
    /// Report what is done, on stderr
    #[arg(short, long, global = true)]
    pub verbose: bool,
    /// Worker threads for batches (default: one per core)
    #[arg(short = 'j', long, global = true, value_name = "n")]
    pub jobs: Option<usize>,
    #[command(subcommand)]
    pub command: Command,
}

/// The subcommands.
#[derive(Debug, Subcommand)]
pub enum Command {
    /// PNG pictures to 80x160 multicolor textures (.bitmap, load $8000)
    Dither(dither::DitherArgs),
    /// Text map + symbol table to the map ($c000) and key ($5000) files
    Mapmake(mapmake::MapmakeArgs),
    /// A frame as Crazy draws it: raycaster + emulated blaster
    Preview(Box<preview::PreviewArgs>),
    /// Speed against error: dithering and the engine, measured
    Report(Box<report::ReportArgs>),
}

/// Parses the command line. Help and version go to stdout with exit 0; a
/// usage error is one line on stderr and exit 2.
pub fn parse() -> std::result::Result<Cli, ExitCode> {
    match Cli::try_parse() {
        Ok(c) => Ok(c),
        Err(e) => {
            use clap::error::ErrorKind;
            match e.kind() {
                ErrorKind::DisplayHelp
                | ErrorKind::DisplayVersion
                | ErrorKind::DisplayHelpOnMissingArgumentOrSubcommand => {
                    let _ = e.print();
                    Err(ExitCode::from(if e.use_stderr() { 2 } else { 0 }))
                }
                _ => {
                    eprintln!("crazy-tools: {}", one_line(&e.to_string()));
                    Err(ExitCode::from(2))
                }
            }
        }
    }
}

/// clap's message up to its first blank line, on one line, without the
/// `error: ` prefix and the usage block.
fn one_line(msg: &str) -> String {
    let head: Vec<&str> = msg
        .lines()
        .take_while(|l| !l.trim().is_empty())
        .map(str::trim)
        .collect();
    head.join(" ").trim_start_matches("error: ").to_string()
}

/// Runs the parsed command.
pub fn run(cli: Cli) -> Result<()> {
    if let Some(n) = cli.jobs {
        // Only fails when the pool was already built, which cannot happen here.
        let _ = rayon::ThreadPoolBuilder::new()
            .num_threads(n.max(1))
            .build_global();
    }
    let ctx = Ctx {
        verbose: cli.verbose,
        progress: std::io::stderr().is_terminal(),
    };
    match cli.command {
        Command::Dither(a) => dither::run(a, &ctx),
        Command::Mapmake(a) => mapmake::run(a, &ctx),
        Command::Preview(a) => preview::run(*a, &ctx),
        Command::Report(a) => report::run(*a, &ctx),
    }
}

/// What every command needs to know about how it is being run.
pub struct Ctx {
    /// `-v` was given.
    pub verbose: bool,
    /// stderr is a terminal: progress bars may be drawn.
    pub progress: bool,
}

impl Ctx {
    /// Prints a `-v` line.
    pub fn note(&self, msg: impl std::fmt::Display) {
        if self.verbose {
            eprintln!("crazy-tools: {msg}");
        }
    }
}
