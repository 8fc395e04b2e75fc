//! The command line: clap definitions, and the code that turns parsed
//! arguments into library calls, files and messages. Only this module (and
//! `main`) prints.

mod args;
mod disk;
mod dither;
mod edit;
mod guard;
mod mapmake;
mod names;
mod pairs;
mod preview;
mod report;
mod scene_args;
mod serve;
mod sheet;
mod site;
mod tables;
mod walk;

use clap::{Parser, Subcommand};
use std::io::IsTerminal;
use std::process::ExitCode;

/// Why a command did not finish: a usage error (exit 2), or a library error
/// (exit 1) with an optional hint naming the option that changes it.
#[derive(Debug)]
pub enum Failure {
    /// The command line asks for something that cannot be done.
    Usage(String),
    /// The work failed.
    Failed(crazy_tools::Error, Option<&'static str>),
}

/// `Result` with [`Failure`].
pub type Result<T = (), E = Failure> = std::result::Result<T, E>;

impl From<crazy_tools::Error> for Failure {
    fn from(e: crazy_tools::Error) -> Self {
        Failure::Failed(e, None)
    }
}

impl std::fmt::Display for Failure {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Failure::Usage(m) => f.write_str(m),
            Failure::Failed(e, None) => write!(f, "{e}"),
            Failure::Failed(e, Some(hint)) => write!(f, "{e}; {hint}"),
        }
    }
}

impl Failure {
    /// The process exit code: 2 for usage, 1 otherwise.
    pub fn exit_code(&self) -> u8 {
        match self {
            Failure::Usage(_) => 2,
            Failure::Failed(..) => 1,
        }
    }
}

/// The output path that means standard output.
pub const STDOUT: &str = "-";

/// Writes a command's outputs ([`crazy_tools::io::write_all`]: all or
/// none). A folder as an output is a usage error. `-` as the one output
/// writes its bytes to standard output; `-` beside other outputs is a usage
/// error, since they could not all be written or none.
pub fn write_outputs(files: &[(std::path::PathBuf, Vec<u8>)]) -> Result<()> {
    let to_stdout = |p: &std::path::Path| p.as_os_str() == STDOUT;
    write_files(files, to_stdout)?;
    // -v names every file written, whatever the command.
    if VERBOSE.load(std::sync::atomic::Ordering::Relaxed) && !files.is_empty() {
        let names: Vec<String> = files.iter().map(|(p, _)| p.display().to_string()).collect();
        eprintln!("crazy-tools: wrote {}", names.join(", "));
    }
    Ok(())
}

/// `-v` was given (for [`write_outputs`], which every command's writes go
/// through).
static VERBOSE: std::sync::atomic::AtomicBool = std::sync::atomic::AtomicBool::new(false);

fn write_files(
    files: &[(std::path::PathBuf, Vec<u8>)],
    to_stdout: impl Fn(&std::path::Path) -> bool,
) -> Result<()> {
    match files {
        [(p, bytes)] if to_stdout(p) => {
            use std::io::Write;
            let mut out = std::io::stdout().lock();
            out.write_all(bytes)
                .and_then(|()| out.flush())
                .map_err(|e| crazy_tools::Error::io("standard output", e).into())
        }
        _ if files.iter().any(|(p, _)| to_stdout(p)) => Err(usage(
            "- (standard output) takes a command's one output; this run writes several: name them as files",
        )),
        // The write checks every output before any is written; one that
        // names a folder came from the command line: a usage error.
        _ => crazy_tools::io::write_all(files).map_err(|e| match e.input_problem() {
            Some(crazy_tools::error::Problem::FolderAsOutput) => usage(e),
            _ => e.into(),
        }),
    }
}

/// The signals the handler takes (ctrlc's `termination` feature: SIGINT,
/// SIGTERM, SIGHUP).
#[cfg(unix)]
fn stopping() -> nix::sys::signal::SigSet {
    use nix::sys::signal::{SigSet, Signal};
    let mut set = SigSet::empty();
    for s in [Signal::SIGINT, Signal::SIGTERM, Signal::SIGHUP] {
        set.add(s);
    }
    set
}

/// Holds SIGINT, SIGTERM and SIGHUP (blocks them on the main thread, the
/// only one) from `main`'s first line: one arriving while the command line
/// is parsed waits, and [`catch_signals`] lets it in to its handler, so from
/// then on a signal is handled (exit 130, nothing left) whenever it comes.
/// Before `main` (the program loaded, its libraries linked, about a
/// millisecond) the default action applies: nothing is open then. One
/// system call: `--version` takes no longer (docs/exit-codes.md has the
/// figures).
pub fn hold_signals() {
    #[cfg(unix)]
    let _ = stopping().thread_block();
}

/// Lets the signals [`hold_signals`] held go by their default action again:
/// for `--version`, `--help` and a refused command line, which end before
/// the handler is installed and have written nothing (a signal that came
/// while they parsed kills them now, as it would have).
pub fn release_signals() {
    #[cfg(unix)]
    let _ = stopping().thread_unblock();
}

/// From the moment a parsed command starts, Ctrl-C or a kill removes the
/// temporary files of unfinished writes and stops with 130. Finished
/// outputs are complete (each was renamed into place whole); the rest were
/// never there. `run` installs it before any work, then lets in a signal
/// held since `main` began ([`hold_signals`]); `--version`, `--help` and a
/// refused command line end in `parse` and never start its thread.
fn catch_signals() {
    static ONCE: std::sync::Once = std::sync::Once::new();
    ONCE.call_once(|| {
        let _ = ctrlc::set_handler(|| {
            let _held = crazy_tools::io::remove_staged();
            for dir in ours().iter() {
                let _ = std::fs::remove_dir_all(dir);
            }
            std::process::exit(130);
        });
    });
    release_signals();
}

/// Folders this process made for itself (`edit`'s page) and removes when
/// it is stopped by a signal, when destructors do not run.
static OURS: std::sync::Mutex<Vec<std::path::PathBuf>> = std::sync::Mutex::new(Vec::new());

fn ours() -> std::sync::MutexGuard<'static, Vec<std::path::PathBuf>> {
    OURS.lock().unwrap_or_else(|e| e.into_inner())
}

/// `dir` is removed if a signal stops the process.
pub fn remove_on_signal(dir: &std::path::Path) {
    ours().push(dir.to_path_buf());
}

/// A usage error.
pub fn usage(msg: impl std::fmt::Display) -> Failure {
    Failure::Usage(msg.to_string())
}

/// Adds the hint `hint_of` gives for a library error's problem: the option
/// that changes the outcome, which the library does not know about.
pub fn hint<T>(
    r: std::result::Result<T, crazy_tools::Error>,
    hint_of: impl Fn(&crazy_tools::error::Problem) -> Option<&'static str>,
) -> Result<T> {
    r.map_err(|e| {
        let h = e.input_problem().and_then(&hint_of);
        Failure::Failed(e, h)
    })
}

const AFTER_HELP: &str = "\
Exit status: 0 done, 1 an input or I/O step failed, 2 usage error.
Silent on success; -v reports what was written. Outputs are written to a
temporary file and renamed, so a failed run leaves no partial file.";

/// The most worker threads `-j` takes: far more than a batch can use on
/// any machine this runs on (every thread has a stack; sixteen thousand of
/// them took a minute of processor time to start for one picture).
pub const MAX_JOBS: u16 = 256;

/// Asset pipeline for Crazy, the C64 + SuperCPU raycaster.
#[derive(Debug, Parser)]
#[command(name = "crazy-tools", version, about, after_help = AFTER_HELP)]
pub struct Cli {
    /// Report what is done, on stderr
    #[arg(short, long, global = true)]
    pub verbose: bool,
    #[command(subcommand)]
    pub command: Command,
}

/// The subcommands.
#[derive(Debug, Subcommand)]
pub enum Command {
    /// Pictures to 80x160 multicolor textures (.bitmap, load $8000)
    Dither(dither::DitherArgs),
    /// Text map + symbol table to the map ($c000) and key ($5000) files
    Mapmake(mapmake::MapmakeArgs),
    /// A frame as the seed's engine computes it: raycaster + emulated blaster
    #[command(long_about = preview::PREVIEW_ABOUT)]
    Preview(Box<preview::PreviewArgs>),
    /// Speed against error: dithering and the engine, measured
    Report(Box<report::ReportArgs>),
    /// A walkthrough as Crazy's main loop plays it: animated GIF or APNG
    Walk(Box<walk::WalkArgs>),
    /// Every texture of a list beside its source, labelled, with its error
    Sheet(sheet::SheetArgs),
    /// A disk image (1541 .d64, 1581 .d81) of the map, key and textures Crazy loads, and the Slang that loads them
    Disk(Box<disk::DiskArgs>),
    /// The world as a web page: the engine in WebAssembly, walked with the keys
    Site(Box<site::SiteArgs>),
    /// Serve a folder (a site) on 127.0.0.1 (site --serve --watch rebuilds it on a change)
    Serve(serve::ServeArgs),
    /// Paint the map and drop pictures on it in the page, walk it at once, save it (127.0.0.1)
    Edit(Box<edit::EditArgs>),
    /// Blind pairs for viewers: two methods' textures beside the picture, unnamed, shuffled
    Pairs(Box<pairs::PairsArgs>),
    /// Count the viewers' answers to blind pairs by the key pairs wrote
    Tally(pairs::TallyArgs),
}

impl Command {
    /// `-j`, on the commands that take it.
    fn jobs(&self) -> Option<u16> {
        match self {
            Command::Dither(a) => a.jobs.jobs,
            Command::Mapmake(a) => a.jobs.jobs,
            Command::Preview(a) => a.jobs.jobs,
            Command::Report(a) => a.jobs.jobs,
            Command::Walk(a) => a.jobs.jobs,
            Command::Sheet(a) => a.jobs.jobs,
            Command::Disk(a) => a.jobs.jobs,
            Command::Site(a) => a.jobs.jobs,
            Command::Pairs(a) => a.jobs.jobs,
            Command::Edit(a) => a.jobs.jobs,
            Command::Serve(_) | Command::Tally(_) => None,
        }
    }
}

/// What `crazy-tools --version` prints: clap's version line (a test holds
/// the two to the same bytes).
const VERSION_LINE: &str = concat!("crazy-tools ", env!("CARGO_PKG_VERSION"), "\n");

/// Parses the command line. Help and version go to stdout with exit 0; a
/// usage error is one line on stderr and exit 2.
pub fn parse() -> std::result::Result<Cli, ExitCode> {
    // `--version` alone is answered without building clap's tree of every
    // command and option (a third of the process's instructions).
    let mut args = std::env::args_os().skip(1);
    if let (Some(a), None) = (args.next(), args.next())
        && (a == "--version" || a == "-V")
    {
        use std::io::Write;
        let _ = std::io::stdout().write_all(VERSION_LINE.as_bytes());
        return Err(ExitCode::SUCCESS);
    }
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
                ErrorKind::ValueValidation => {
                    eprintln!("crazy-tools: {}", invalid_value(&e));
                    Err(ExitCode::from(2))
                }
                _ => {
                    eprintln!("crazy-tools: {}{}", one_line(&e.to_string()), did_you_mean(&e));
                    Err(ExitCode::from(2))
                }
            }
        }
    }
}

/// clap's suggestion for a slip ("prevew", "--algoritm"), kept in the one
/// line: `; did you mean 'preview'?`.
fn did_you_mean(e: &clap::Error) -> String {
    use clap::error::{ContextKind, ContextValue};
    let like = [ContextKind::SuggestedSubcommand, ContextKind::SuggestedArg]
        .into_iter()
        .find_map(|k| match e.get(k) {
            Some(ContextValue::String(s)) => Some(s.clone()),
            // clap lists its guesses from the least likely to the most.
            Some(ContextValue::Strings(v)) => v.last().cloned(),
            _ => None,
        });
    like.map(|s| format!("; did you mean '{s}'?")).unwrap_or_default()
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

/// A value our parsers refused, as `--option value: why`.
fn invalid_value(e: &clap::Error) -> String {
    use clap::error::{ContextKind, ContextValue};
    let get = |k| match e.get(k) {
        Some(ContextValue::String(s)) => Some(s.clone()),
        _ => None,
    };
    let why = std::error::Error::source(e).map(|s| s.to_string());
    match (get(ContextKind::InvalidArg), get(ContextKind::InvalidValue), why) {
        (Some(arg), Some(value), Some(why)) => {
            // "--theta <t>" -> "--theta"
            let flag = arg.split(' ').next().unwrap_or(&arg);
            format!("{flag} {value}: {why}")
        }
        _ => one_line(&e.to_string()),
    }
}

/// Runs the parsed command.
pub fn run(cli: Cli) -> Result<()> {
    catch_signals();
    if let Some(n) = cli.command.jobs() {
        // Only fails when the pool was already built, which cannot happen here.
        let _ = rayon::ThreadPoolBuilder::new()
            .num_threads(usize::from(n))
            .build_global();
    }
    VERBOSE.store(cli.verbose, std::sync::atomic::Ordering::Relaxed);
    let ctx = Ctx {
        verbose: cli.verbose,
        progress: std::io::stderr().is_terminal(),
    };
    match cli.command {
        Command::Dither(a) => dither::run(a, &ctx),
        Command::Mapmake(a) => mapmake::run(a, &ctx),
        Command::Preview(a) => preview::run(*a, &ctx),
        Command::Report(a) => report::run(*a, &ctx),
        Command::Walk(a) => walk::run(*a, &ctx),
        Command::Sheet(a) => sheet::run(a, &ctx),
        Command::Disk(a) => disk::run(*a, &ctx),
        Command::Site(a) => site::run(*a, &ctx),
        Command::Serve(a) => serve::run(a),
        Command::Edit(a) => edit::run(*a),
        Command::Pairs(a) => pairs::run(*a, &ctx),
        Command::Tally(a) => pairs::tally(a),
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
    /// A progress bar of `len` steps drawn with `template` (indicatif's),
    /// when stderr is a terminal.
    pub fn bar(&self, len: u64, template: &str) -> Option<indicatif::ProgressBar> {
        self.progress.then(|| {
            let b = indicatif::ProgressBar::new(len);
            b.set_style(
                indicatif::ProgressStyle::with_template(template)
                    .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()),
            );
            b
        })
    }

    /// Prints a `-v` line.
    pub fn note(&self, msg: impl std::fmt::Display) {
        if self.verbose {
            eprintln!("crazy-tools: {msg}");
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use clap::CommandFactory;

    /// The answer to `--version` alone is clap's own version line.
    #[test]
    fn the_version_line_is_claps() {
        assert_eq!(Cli::command().render_version(), VERSION_LINE);
    }
}
