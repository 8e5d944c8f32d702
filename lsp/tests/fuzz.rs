//! Fuzzed edit sequences: random insertions and deletions on `examples/nav/*.trp`, sent to
//! the server as incremental `didChange`s with requests in between. No request may fail with
//! an internal error (a caught panic), the server's text must be the edited text, and the
//! diagnostics it publishes at the end must be those of `trp check` (the compiler on the
//! final file from disk). And a server that re-parses only the edited item publishes, after
//! every edit, exactly what one that parses the whole text publishes.

use crossbeam_channel::Receiver;
use lsp_server::{Message, Notification, Request, RequestId};
use lsp_types as lt;
use proptest::prelude::*;
use serde_json::json;
use std::path::{Path, PathBuf};
use std::time::Duration;
use trp_lsp::Server;

/// What gets inserted: pieces of `.trp` and characters that break it.
const PIECES: [&str; 16] = [
    "(",
    ")",
    ".",
    ",",
    ":-",
    " ",
    "\n",
    "S",
    "go_fwd",
    "\u{e9}",
    "{",
    "}",
    "not ",
    "1.5 m",
    "_",
    "= obstacle",
];

#[derive(Debug, Clone)]
enum Op {
    /// Insert a piece at a fraction of the text's length.
    Insert(f64, usize),
    /// Delete up to `.1` chars at a fraction of the text's length.
    Delete(f64, usize),
    /// A request at a fraction of the text's length.
    Ask(f64, usize),
}

fn op() -> impl Strategy<Value = Op> {
    prop_oneof![
        4 => (0.0..1.0f64, 0..PIECES.len()).prop_map(|(at, p)| Op::Insert(at, p)),
        3 => (0.0..1.0f64, 1..12usize).prop_map(|(at, n)| Op::Delete(at, n)),
        2 => (0.0..1.0f64, 0..7usize).prop_map(|(at, r)| Op::Ask(at, r)),
    ]
}

/// The LSP position of char index `ci`, counted here independently of the server's code.
fn position(text: &str, ci: usize) -> lt::Position {
    let (mut line, mut col) = (0u32, 0u32);
    for c in text.chars().take(ci) {
        if c == '\n' {
            line += 1;
            col = 0;
        } else {
            col += c.len_utf16() as u32;
        }
    }
    lt::Position::new(line, col)
}

fn byte_of(text: &str, ci: usize) -> usize {
    text.char_indices().nth(ci).map_or(text.len(), |(b, _)| b)
}

fn examples() -> Vec<PathBuf> {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../examples/nav");
    let mut v: Vec<PathBuf> = std::fs::read_dir(dir)
        .expect("examples/nav")
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|e| e == "trp"))
        .collect();
    v.sort();
    v
}

/// Read what the server sent: check no response is an internal error, and keep the last
/// diagnostics published for `uri`.
fn drain(
    rx: &Receiver<Message>,
    uri: &lt::Url,
    last: &mut Option<Vec<lt::Diagnostic>>,
) -> Result<(), TestCaseError> {
    for m in rx.try_iter() {
        match m {
            Message::Response(r) => {
                if let Some(e) = r.error {
                    prop_assert_ne!(e.code, -32603, "{}", e.message);
                }
            }
            Message::Notification(n) if n.method == "textDocument/publishDiagnostics" => {
                let p: lt::PublishDiagnosticsParams =
                    serde_json::from_value(n.params).expect("params");
                if &p.uri == uri {
                    *last = Some(p.diagnostics);
                }
            }
            _ => {}
        }
    }
    Ok(())
}

/// (code, severity, first line of the message, start position) of each diagnostic.
type Key = (String, u32, String, lt::Position);

fn check_keys(path: &Path) -> Vec<Key> {
    let c = trp_compiler::compile_files(&[path.to_path_buf()]);
    let file = c
        .semantics
        .loaded
        .modules
        .iter()
        .find(|m| m.kind == trp_compiler::load::ModuleKind::Root)
        .map(|m| m.file);
    c.diagnostics
        .iter()
        .filter(|d| d.primary.as_ref().map(|l| l.file) == file)
        .map(|d| {
            let l = d.primary.as_ref().expect("primary");
            let (line, col) = c.files.line_col(l.file, l.span.start as usize);
            // SourceFiles counts columns in chars; the pieces are all in the BMP, so chars
            // and UTF-16 units agree.
            (
                d.code.to_string(),
                if d.is_error() { 1 } else { 2 },
                d.message.clone(),
                lt::Position::new(line as u32 - 1, col as u32 - 1),
            )
        })
        .collect()
}

fn run(example: usize, ops: &[Op]) -> Result<(), TestCaseError> {
    let files = examples();
    let source = &files[example % files.len()];
    let dir = tempfile::tempdir().expect("tempdir");
    for f in &files {
        std::fs::copy(f, dir.path().join(f.file_name().expect("name"))).expect("copy");
    }
    let path = dir.path().join(source.file_name().expect("name"));
    let uri = lt::Url::from_file_path(&path).expect("url");
    let mut text = std::fs::read_to_string(&path).expect("read");
    let (tx, rx) = crossbeam_channel::unbounded();
    let mut server = Server::new(tx, Duration::ZERO);
    server.notification(Notification::new(
        "textDocument/didOpen".into(),
        json!({ "textDocument": { "uri": uri, "languageId": "trp", "version": 0, "text": text } }),
    ));
    let mut id = 0;
    let mut published: Option<Vec<lt::Diagnostic>> = None;
    for (version, op) in ops.iter().enumerate() {
        let chars = text.chars().count();
        let at = |f: f64| ((f * chars as f64) as usize).min(chars);
        let (start, end, insert) = match op {
            Op::Insert(f, p) => (at(*f), at(*f), PIECES[*p]),
            Op::Delete(f, n) => (at(*f), (at(*f) + n).min(chars), ""),
            Op::Ask(f, r) => {
                id += 1;
                let pos = position(&text, at(*f));
                let td = json!({ "uri": uri });
                let (method, params) = match r {
                    0 => (
                        "textDocument/hover",
                        json!({ "textDocument": td, "position": pos }),
                    ),
                    1 => (
                        "textDocument/completion",
                        json!({ "textDocument": td, "position": pos }),
                    ),
                    2 => (
                        "textDocument/definition",
                        json!({ "textDocument": td, "position": pos }),
                    ),
                    3 => ("textDocument/documentSymbol", json!({ "textDocument": td })),
                    4 => (
                        "textDocument/semanticTokens/full",
                        json!({ "textDocument": td }),
                    ),
                    5 => ("textDocument/foldingRange", json!({ "textDocument": td })),
                    _ => (
                        "textDocument/formatting",
                        json!({ "textDocument": td, "options": { "tabSize": 4, "insertSpaces": true } }),
                    ),
                };
                server.request(Request::new(RequestId::from(id), method.into(), params));
                drain(&rx, &uri, &mut published)?;
                continue;
            }
        };
        let range = lt::Range::new(position(&text, start), position(&text, end));
        let (bs, be) = (byte_of(&text, start), byte_of(&text, end));
        text.replace_range(bs..be, insert);
        server.notification(Notification::new(
            "textDocument/didChange".into(),
            json!({
                "textDocument": { "uri": uri, "version": version as i32 + 1 },
                "contentChanges": [{ "range": range, "text": insert }],
            }),
        ));
    }
    prop_assert_eq!(server.text(&uri), Some(text.as_str()));
    server.publish_all_pending();
    drain(&rx, &uri, &mut published)?;
    let got: Vec<Key> = published
        .unwrap_or_default()
        .into_iter()
        .map(|d| {
            let code = match d.code {
                Some(lt::NumberOrString::String(s)) => s,
                other => format!("{other:?}"),
            };
            let sev = if d.severity == Some(lt::DiagnosticSeverity::ERROR) {
                1
            } else {
                2
            };
            let first = d.message.lines().next().unwrap_or("").to_string();
            (code, sev, first, d.range.start)
        })
        .collect();
    std::fs::write(&path, &text).expect("write final text");
    let want: Vec<Key> = check_keys(&path)
        .into_iter()
        .map(|(c, s, m, p)| (c, s, m.lines().next().unwrap_or("").to_string(), p))
        .collect();
    prop_assert_eq!(got, want, "final text:\n{}", text);
    Ok(())
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 48, ..ProptestConfig::default() })]

    #[test]
    fn edits_never_crash_and_end_as_trp_check(example in 0..5usize, ops in prop::collection::vec(op(), 1..30)) {
        run(example, &ops)?;
    }
}

/// Every `publishDiagnostics` for `uri` in what the server sent, in order.
fn published_for(rx: &Receiver<Message>, uri: &lt::Url) -> Vec<serde_json::Value> {
    rx.try_iter()
        .filter_map(|m| match m {
            Message::Notification(n)
                if n.method == "textDocument/publishDiagnostics"
                    && n.params["uri"] == json!(uri) =>
            {
                Some(n.params)
            }
            _ => None,
        })
        .collect()
}

/// The same edits sent to a server that re-parses only the edited item and to one that
/// parses the whole text every time: after every edit both publish the same diagnostics,
/// every field of every one (ranges, messages, related information).
fn incremental_equals_from_scratch(example: usize, ops: &[Op]) -> Result<(), TestCaseError> {
    let files = examples();
    let source = &files[example % files.len()];
    let dir = tempfile::tempdir().expect("tempdir");
    for f in &files {
        std::fs::copy(f, dir.path().join(f.file_name().expect("name"))).expect("copy");
    }
    let path = dir.path().join(source.file_name().expect("name"));
    let uri = lt::Url::from_file_path(&path).expect("url");
    let mut text = std::fs::read_to_string(&path).expect("read");
    let opened: Vec<(Server, Receiver<Message>, Vec<serde_json::Value>)> = [true, false]
        .into_iter()
        .map(|incremental| {
            let (tx, rx) = crossbeam_channel::unbounded();
            let mut s = Server::new(tx, Duration::ZERO);
            s.set_incremental(incremental);
            s.notification(Notification::new(
                "textDocument/didOpen".into(),
                json!({ "textDocument": { "uri": uri, "languageId": "trp", "version": 0, "text": text } }),
            ));
            s.publish_all_pending();
            // The diagnostics of the opened text, compared with the rest below.
            let opened = published_for(&rx, &uri);
            (s, rx, opened)
        })
        .collect();
    prop_assert_eq!(&opened[0].2, &opened[1].2);
    let mut servers: Vec<(Server, Receiver<Message>)> =
        opened.into_iter().map(|(s, rx, _)| (s, rx)).collect();
    for (version, op) in ops.iter().enumerate() {
        let chars = text.chars().count();
        let at = |f: f64| ((f * chars as f64) as usize).min(chars);
        let (start, end, insert) = match op {
            Op::Insert(f, p) => (at(*f), at(*f), PIECES[*p]),
            Op::Delete(f, n) => (at(*f), (at(*f) + n).min(chars), ""),
            Op::Ask(..) => continue,
        };
        let range = lt::Range::new(position(&text, start), position(&text, end));
        let (bs, be) = (byte_of(&text, start), byte_of(&text, end));
        text.replace_range(bs..be, insert);
        let mut got = Vec::new();
        for (server, rx) in &mut servers {
            server.notification(Notification::new(
                "textDocument/didChange".into(),
                json!({
                    "textDocument": { "uri": uri, "version": version as i32 + 1 },
                    "contentChanges": [{ "range": range, "text": insert }],
                }),
            ));
            server.publish_all_pending();
            got.push(published_for(rx, &uri));
        }
        prop_assert_eq!(got[0].len(), 1);
        prop_assert_eq!(&got[0], &got[1], "text:\n{}", text);
    }
    Ok(())
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 24, ..ProptestConfig::default() })]

    #[test]
    fn incremental_diagnostics_equal_from_scratch(example in 0..5usize, ops in prop::collection::vec(op(), 1..20)) {
        incremental_equals_from_scratch(example, &ops)?;
    }
}
