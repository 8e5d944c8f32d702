//! `trp lsp`: the language server (crate `trp-lsp`) on standard input and output, for editors;
//! see the book's "Editors" chapter for the set-up of each.

use std::process::ExitCode;

#[derive(clap::Args)]
pub struct Args {
    /// Accepted for editors that pass it (VS Code's client does); stdio is the only transport.
    #[arg(long)]
    pub stdio: bool,
}

pub fn run(_args: Args) -> anyhow::Result<ExitCode> {
    trp_lsp::run_stdio()?;
    Ok(ExitCode::SUCCESS)
}
