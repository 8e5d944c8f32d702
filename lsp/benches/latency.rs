//! Latency of the language server on the generated 10,000-rule program (the compiler's
//! `check` bench program): diagnostics after an edit (apply the change, re-check, convert and
//! publish), hover and completion on a checked document, each through `Server` as a client's
//! message would go (JSON in, JSON out). The baseline, measured in the same run, is the bare
//! compiler check of the same text (`compile_source`); see BENCHMARKS.md.
//!
//! Run: `cargo bench -p trp-lsp --bench latency -- --warm-up-time 1 --measurement-time 3`

use criterion::{criterion_group, criterion_main, Criterion};
use lsp_server::{Message, Notification, Request, RequestId};
use serde_json::json;
use std::time::Duration;
use trp_lsp::Server;

#[path = "support/edit.rs"]
mod edit;
#[path = "../../compiler/benches/support/program.rs"]
mod program;
use program::program;

fn bench(c: &mut Criterion) {
    let text = program(10_000);
    let dir = std::env::temp_dir();
    let uri = lsp_types::Url::from_file_path(dir.join("trp-lsp-bench.trp")).expect("url");
    let (tx, rx) = crossbeam_channel::unbounded();
    let mut server = Server::new(tx, Duration::ZERO);
    server.notification(Notification::new(
        "textDocument/didOpen".into(),
        json!({ "textDocument": { "uri": uri, "languageId": "trp", "version": 1, "text": text } }),
    ));
    server.publish_all_pending();
    let first: Vec<Message> = rx.try_iter().collect();
    // The program has no errors: the bench measures a real check, not an early error exit.
    let errors = first
        .iter()
        .filter_map(|m| match m {
            Message::Notification(n) if n.method == "textDocument/publishDiagnostics" => {
                n.params["diagnostics"].as_array().cloned()
            }
            _ => None,
        })
        .flatten()
        .filter(|d| d["severity"] == 1)
        .count();
    assert_eq!(errors, 0, "the bench program should check without errors");
    // An edit in the middle of the file: a threshold of the TRP t500, line found by search.
    let (line, col) = edit::edit_place(&text);
    let mut version = 1;
    let mut group = c.benchmark_group("lsp_10k_rules");
    group.sample_size(20);
    group.bench_function("baseline_compile_source", |b| {
        b.iter(|| trp_compiler::compile_source("bench.trp", &text))
    });
    let mut edit = |b: &mut criterion::Bencher, server: &mut Server| {
        b.iter(|| {
            version += 1;
            // Alternate one digit, so every iteration is a real change of the text.
            let digit = if version % 2 == 0 { "9" } else { "1" };
            server.notification(Notification::new(
                "textDocument/didChange".into(),
                json!({
                    "textDocument": { "uri": uri, "version": version },
                    "contentChanges": [{
                        "range": { "start": { "line": line, "character": col }, "end": { "line": line, "character": col + 1 } },
                        "text": digit,
                    }],
                }),
            ));
            server.publish_all_pending();
            let published = rx.try_iter().count();
            assert_eq!(published, 1);
        })
    };
    group.bench_function("diagnostics_after_edit", |b| edit(b, &mut server));
    // The same edits with every check parsing the whole text: what the re-parse saves.
    server.set_incremental(false);
    group.bench_function("diagnostics_after_edit_whole_parse", |b| {
        edit(b, &mut server)
    });
    server.set_incremental(true);
    // Hover a built-in and complete in a condition, on the checked document.
    let cond = text
        .lines()
        .nth(line)
        .and_then(|l| l.find("closest_obst"))
        .expect("call");
    let mut id = 0;
    let mut ask = |method: &str, params: serde_json::Value| {
        id += 1;
        server.request(Request::new(RequestId::from(id), method.into(), params));
        match rx.try_recv() {
            Ok(Message::Response(r)) => assert!(r.error.is_none(), "{:?}", r.error),
            other => panic!("no response: {other:?}"),
        }
    };
    let at = json!({ "textDocument": { "uri": uri }, "position": { "line": line, "character": cond + 2 } });
    group.bench_function("hover", |b| {
        b.iter(|| ask("textDocument/hover", at.clone()))
    });
    group.bench_function("completion", |b| {
        b.iter(|| ask("textDocument/completion", at.clone()))
    });
    // Nothing typed yet after `:- `: every predicate, concept and TRP in scope (1,000 TRPs).
    let open = text
        .lines()
        .nth(line)
        .and_then(|l| l.find(":- "))
        .expect(":-")
        + 3;
    let at_open =
        json!({ "textDocument": { "uri": uri }, "position": { "line": line, "character": open } });
    group.bench_function("completion_nothing_typed", |b| {
        b.iter(|| ask("textDocument/completion", at_open.clone()))
    });
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
