//! `trp check`: load, check and lint `.trp` files; print diagnostics and a summary.
//!
//! Exit code 0 when there are no errors (warnings allowed unless `--deny-warnings`), 1
//! otherwise. Human diagnostics go to stderr; `--message-format json` prints one JSON object
//! per diagnostic per line on stdout, for editors and CI tools. The summary line is on stderr.

use std::io::{IsTerminal, Write};
use std::path::PathBuf;
use std::process::ExitCode;
use trp_compiler::MessageFormat;

#[derive(clap::ValueEnum, Clone, Copy, Debug, PartialEq, Eq)]
pub enum Format {
    Human,
    Json,
}

#[derive(clap::ValueEnum, Clone, Copy, Debug, PartialEq, Eq)]
pub enum Color {
    Auto,
    Always,
    Never,
}

#[derive(clap::Args)]
pub struct Args {
    /// The .trp files to check (modules they `use` are checked too).
    #[arg(required = true)]
    pub files: Vec<PathBuf>,
    /// How to print diagnostics.
    #[arg(long, value_enum, default_value_t = Format::Human)]
    pub message_format: Format,
    /// Fail (exit 1) on warnings too.
    #[arg(long)]
    pub deny_warnings: bool,
    /// Colour the human output (auto: when stderr is a terminal and NO_COLOR is unset).
    #[arg(long, value_enum, default_value_t = Color::Auto)]
    pub color: Color,
}

pub fn run(args: Args) -> anyhow::Result<ExitCode> {
    let compilation = trp_compiler::compile_files(&args.files);
    let color = match args.color {
        Color::Always => true,
        Color::Never => false,
        Color::Auto => std::io::stderr().is_terminal() && std::env::var_os("NO_COLOR").is_none(),
    };
    match args.message_format {
        Format::Human => {
            let text = compilation.render(color, MessageFormat::Human);
            let _ = std::io::stderr().write_all(text.as_bytes());
        }
        Format::Json => {
            let text = compilation.render(false, MessageFormat::Json);
            let mut out = std::io::stdout().lock();
            if let Err(e) = out.write_all(text.as_bytes()).and_then(|()| out.flush()) {
                // The diagnostics are the output: losing them is not a success.
                eprintln!("error: cannot write standard output: {e}");
                return Ok(ExitCode::from(1));
            }
        }
    }
    let errors = compilation.error_count();
    let warnings = compilation.warning_count();
    eprintln!(
        "checked {} file{}: {} error{}, {} warning{}",
        compilation.checked_modules,
        plural(compilation.checked_modules),
        errors,
        plural(errors),
        warnings,
        plural(warnings)
    );
    let failed = errors > 0 || (args.deny_warnings && warnings > 0);
    Ok(if failed {
        ExitCode::from(1)
    } else {
        ExitCode::SUCCESS
    })
}

fn plural(n: usize) -> &'static str {
    if n == 1 {
        ""
    } else {
        "s"
    }
}
