//! `trp explain CODE`: the long explanation of a diagnostic code, with an example and the fix.

use std::process::ExitCode;

#[derive(clap::Args)]
pub struct Args {
    /// A diagnostic code, e.g. E0102 or W0005.
    pub code: String,
}

pub fn run(args: Args) -> anyhow::Result<ExitCode> {
    match trp_compiler::codes::lookup(&args.code) {
        Some(info) => {
            crate::output::print(format_args!(
                "{}: {}\n\n{}\n",
                info.code,
                info.title,
                info.explanation.trim_end()
            ))?;
            Ok(ExitCode::SUCCESS)
        }
        None => {
            eprintln!(
                "error: unknown diagnostic code `{}`; the codes are:",
                args.code
            );
            for info in trp_compiler::codes::all() {
                eprintln!("  {}  {}", info.code, info.title);
            }
            Ok(ExitCode::from(1))
        }
    }
}
