//! `trp-lsp`: the language server as a binary of its own (what the protocol tests drive);
//! `trp lsp` runs the same server.

fn main() -> std::process::ExitCode {
    match trp_lsp::run_stdio() {
        Ok(()) => std::process::ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("trp-lsp: {e}");
            std::process::ExitCode::from(1)
        }
    }
}
