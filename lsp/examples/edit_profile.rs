//! Profile driver for the edit path of the latency bench: opens the generated 10,000-rule
//! program in a `Server`, then makes the bench's one-digit edit `EDITS` times (default 3),
//! each followed by the re-check and the published diagnostics, inside `edit_once`, so that
//! callgrind can count just that:
//!
//! ```text
//! cargo build --release -p trp-lsp --example edit_profile
//! valgrind --tool=callgrind --collect-atstart=no --toggle-collect='*edit_once*' \
//!     target/release/examples/edit_profile
//! callgrind_annotate --inclusive=yes callgrind.out.<pid> | head -60
//! ```
//!
//! `TRP_LSP_FULL_CHECK=1` in the environment turns the server's incremental reparse off, for
//! the from-scratch figures of the same run.

#[path = "../benches/support/edit.rs"]
mod edit;
#[path = "../../compiler/benches/support/program.rs"]
mod program;

use lsp_server::Notification;
use serde_json::json;
use std::time::Duration;
use trp_lsp::Server;

#[inline(never)]
fn edit_once(
    server: &mut Server,
    rx: &crossbeam_channel::Receiver<lsp_server::Message>,
    n: Notification,
) -> usize {
    server.notification(n);
    server.publish_all_pending();
    rx.try_iter().count()
}

fn main() {
    let edits: usize = std::env::var("EDITS")
        .ok()
        .and_then(|e| e.parse().ok())
        .unwrap_or(3);
    let text = program::program(10_000);
    let uri = lsp_types::Url::from_file_path(std::env::temp_dir().join("trp-lsp-profile.trp"))
        .expect("a file url");
    let (tx, rx) = crossbeam_channel::unbounded();
    let mut server = Server::new(tx, Duration::ZERO);
    server.notification(Notification::new(
        "textDocument/didOpen".into(),
        json!({ "textDocument": { "uri": uri, "languageId": "trp", "version": 1, "text": text } }),
    ));
    server.publish_all_pending();
    let _ = rx.try_iter().count();
    let (line, col) = edit::edit_place(&text);
    for version in 2..2 + edits as i32 {
        let digit = if version % 2 == 0 { "9" } else { "1" };
        let n = Notification::new(
            "textDocument/didChange".into(),
            json!({
                "textDocument": { "uri": uri, "version": version },
                "contentChanges": [{
                    "range": { "start": { "line": line, "character": col }, "end": { "line": line, "character": col + 1 } },
                    "text": digit,
                }],
            }),
        );
        let published = edit_once(&mut server, &rx, n);
        assert_eq!(published, 1, "one publishDiagnostics per edit");
    }
}
