//! trp-lsp: the language server for `.trp` files, run as `trp lsp` (stdio).
//!
//! Built on `lsp-server` (the JSON-RPC connection) and `lsp-types` (the protocol's types).
//! [`server`] holds the loop and the open documents; [`analysis`] checks one document with the
//! compiler and answers the lookups every request needs; [`features`] turns those into the
//! protocol's answers (diagnostics, hover, definition, references, rename, completion,
//! outline, semantic tokens, folding, formatting, code actions); [`text`] converts between
//! byte offsets and the protocol's UTF-16 positions; [`reparse`] re-parses only the item an edit
//! touched.

pub mod analysis;
pub mod docs;
pub mod features;
pub mod learn;
pub mod reparse;
pub mod server;
pub mod text;

pub use analysis::Analysis;
pub use server::{serve, Server, DEFAULT_DEBOUNCE};

/// Serve one client on standard input and output until it shuts down.
pub fn run_stdio() -> anyhow::Result<()> {
    let (connection, io_threads) = lsp_server::Connection::stdio();
    serve(connection)?;
    io_threads.join()?;
    Ok(())
}
