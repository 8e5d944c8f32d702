//! `trp`: the command line of the trp toolkit.
//!
//! Each subcommand lives in its own module under `cmd/` with an `Args` struct (clap derive) and
//! a `run` function returning the process exit code. Exit codes: 0 success, 1 the input had
//! errors (diagnostics, bad records), 2 the command line itself was wrong (clap), 141 the
//! reader of standard output went away (a broken pipe, as for a Unix tool killed by SIGPIPE;
//! nothing is printed). Output goes through `output`, so a failed write is an error, never a
//! panic.

use clap::{Parser, Subcommand};
use std::process::ExitCode;

/// Messages to standard error that never panic. std's `eprintln!` panics when stderr is a
/// closed pipe (`trp abstract ... 2>&1 | head -1`); a message nobody can read is dropped
/// instead. Defined before the modules so it shadows std's macro in every command.
macro_rules! eprintln {
    ($($arg:tt)*) => {{
        use std::io::Write as _;
        let _ = writeln!(std::io::stderr(), $($arg)*);
    }};
}

/// As [`eprintln!`], without the newline.
macro_rules! eprint {
    ($($arg:tt)*) => {{
        use std::io::Write as _;
        let _ = write!(std::io::stderr(), $($arg)*);
    }};
}

mod cmd;
mod output;

#[derive(Parser)]
#[command(
    name = "trp",
    version,
    about = "Teleo-reactive programs for mobile robots: check and run .trp programs, abstract robot logs, simulate",
    propagate_version = true
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Check .trp files and report diagnostics (exit 1 on errors).
    Check(cmd::check::Args),
    /// Format .trp files in the canonical layout.
    Fmt(cmd::fmt::Args),
    /// Run the language server for editors (LSP over standard input and output).
    Lsp(cmd::lsp::Args),
    /// Compile a program to a Rust controller, its IR, or a drawing of its hierarchy.
    Compile(cmd::compile::Args),
    /// Build a standalone native controller: scans on stdin, one JSON decision per scan out.
    Build(cmd::build::Args),
    /// Explain a diagnostic code, e.g. `trp explain E0101`.
    Explain(cmd::explain::Args),
    /// Tick a TRP over states and print each decision and the rules that fired.
    Tick(cmd::tick::Args),
    /// Turn a raw trace, a CARMEN log or a ROS bag into a high-level trace (states and action labels).
    Abstract(cmd::abstract_::Args),
    /// Show what a ROS bag holds: topics, types, counts, duration, laser geometry.
    Info(cmd::info::Args),
    /// Draw one tick or a whole trace as SVG.
    Render(cmd::render::Args),
    /// Record demonstrations in the simulator.
    Record(cmd::record::Args),
    /// Run a TRP in the simulator.
    Sim(cmd::sim::Args),
    /// Drive the simulated robot from the keyboard and record a raw trace.
    Teleop(cmd::teleop::Args),
    /// Evaluate a TRP or a teacher over many runs of a task (the paper's protocol).
    Eval(cmd::eval::Args),
    /// Run the main pipeline on the embedded defaults.
    Demo(cmd::demo::Args),
    /// Learn from demonstrations: the TRP or concept of a program's `learn` block from examples
    /// (`trp learn P.trp --examples FILE...`), or a FOSeq grammar (`--sequences FILE`).
    Learn(cmd::learn::Args),
    /// What changed between two programs: structure, and behaviour on recorded states
    /// (exit 0 same, 1 different, 2 error).
    Diff(cmd::diff::Args),
}

fn main() -> ExitCode {
    let cli = match Cli::try_parse() {
        Ok(cli) => cli,
        Err(err) => return clap_exit(&err),
    };
    let result = match cli.command {
        Command::Check(args) => cmd::check::run(args),
        Command::Fmt(args) => cmd::fmt::run(args),
        Command::Lsp(args) => cmd::lsp::run(args),
        Command::Explain(args) => cmd::explain::run(args),
        Command::Tick(args) => cmd::tick::run(args),
        Command::Compile(args) => cmd::compile::run(args),
        Command::Build(args) => cmd::build::run(args),
        Command::Abstract(args) => cmd::abstract_::run(args),
        Command::Info(args) => cmd::info::run(args),
        Command::Render(args) => cmd::render::run(args),
        Command::Record(args) => cmd::record::run(args),
        Command::Sim(args) => cmd::sim::run(args),
        Command::Teleop(args) => cmd::teleop::run(args),
        Command::Demo(args) => cmd::demo::run(args),
        Command::Eval(args) => cmd::eval::run(args),
        Command::Learn(args) => cmd::learn::run(args),
        Command::Diff(args) => cmd::diff::run(args),
    };
    match result {
        Ok(code) => code,
        Err(err) if output::is_stdout_broken_pipe(&err) => ExitCode::from(output::BROKEN_PIPE_EXIT),
        Err(err) => {
            eprintln!("error: {err:#}");
            ExitCode::from(1)
        }
    }
}

/// Print clap's message (help and version on stdout, usage errors on stderr) and give its exit
/// code (0 or 2); help that cannot be written is an error like any other output.
fn clap_exit(err: &clap::Error) -> ExitCode {
    let code = u8::try_from(err.exit_code()).unwrap_or(2);
    match err.print() {
        Ok(()) => ExitCode::from(code),
        // Nowhere left to report a failed write to stderr.
        Err(_) if err.use_stderr() => ExitCode::from(code),
        Err(e) if e.kind() == std::io::ErrorKind::BrokenPipe => {
            ExitCode::from(output::BROKEN_PIPE_EXIT)
        }
        Err(e) => {
            eprintln!("error: {}", output::StdoutError(e));
            ExitCode::from(1)
        }
    }
}
