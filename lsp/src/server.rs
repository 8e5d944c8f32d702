//! The server loop: initialization, the open documents, debounced re-checking and publishing
//! of diagnostics, and request dispatch with every handler guarded by `catch_unwind`, so a
//! bug in one request is answered as an error and the server keeps serving.
//!
//! Single-threaded on purpose: a check of a large program takes tens of milliseconds and
//! every request needs the newest one, so there is nothing to gain from a thread pool but
//! races. Edits arriving while typing only mark documents stale; they are checked once the
//! user pauses for [`DEFAULT_DEBOUNCE`] (or at once when a request needs them).

use crate::analysis::Analysis;
use crate::features::{self, Refusal};
use crate::reparse::Changed;
use crate::text::{self, LineIndex};
use crossbeam_channel::{RecvTimeoutError, Sender};
use lsp_server::{Connection, ErrorCode, Message, Notification, Request, RequestId, Response};
use lsp_types as lt;
use lsp_types::notification::Notification as _;
use serde::de::DeserializeOwned;
use serde_json::Value;
use std::collections::HashMap;
use std::panic::{catch_unwind, AssertUnwindSafe};
use std::path::PathBuf;
use std::rc::Rc;
use std::time::{Duration, Instant};

/// How long after the last edit a document is re-checked and its diagnostics published.
/// Clients may set it with the initialization option `debounceMs`.
pub const DEFAULT_DEBOUNCE: Duration = Duration::from_millis(50);

/// What the server can do, as announced to the client.
pub fn capabilities() -> lt::ServerCapabilities {
    lt::ServerCapabilities {
        text_document_sync: Some(lt::TextDocumentSyncCapability::Options(
            lt::TextDocumentSyncOptions {
                open_close: Some(true),
                change: Some(lt::TextDocumentSyncKind::INCREMENTAL),
                ..Default::default()
            },
        )),
        hover_provider: Some(lt::HoverProviderCapability::Simple(true)),
        definition_provider: Some(lt::OneOf::Left(true)),
        references_provider: Some(lt::OneOf::Left(true)),
        rename_provider: Some(lt::OneOf::Left(true)),
        completion_provider: Some(lt::CompletionOptions {
            trigger_characters: Some(vec![":".into(), "(".into(), ",".into()]),
            ..Default::default()
        }),
        document_symbol_provider: Some(lt::OneOf::Left(true)),
        document_formatting_provider: Some(lt::OneOf::Left(true)),
        folding_range_provider: Some(lt::FoldingRangeProviderCapability::Simple(true)),
        code_action_provider: Some(lt::CodeActionProviderCapability::Options(
            lt::CodeActionOptions {
                code_action_kinds: Some(vec![lt::CodeActionKind::QUICKFIX]),
                ..Default::default()
            },
        )),
        semantic_tokens_provider: Some(
            lt::SemanticTokensServerCapabilities::SemanticTokensOptions(
                lt::SemanticTokensOptions {
                    legend: lt::SemanticTokensLegend {
                        token_types: features::TOKEN_TYPES.to_vec(),
                        token_modifiers: features::TOKEN_MODIFIERS.to_vec(),
                    },
                    full: Some(lt::SemanticTokensFullOptions::Bool(true)),
                    range: None,
                    ..Default::default()
                },
            ),
        ),
        ..Default::default()
    }
}

/// Serve one client over `connection` until it shuts down.
pub fn serve(connection: Connection) -> anyhow::Result<()> {
    let (id, params) = connection.initialize_start()?;
    let debounce = params
        .get("initializationOptions")
        .and_then(|o| o.get("debounceMs"))
        .and_then(Value::as_u64)
        .map_or(DEFAULT_DEBOUNCE, Duration::from_millis);
    let result = serde_json::json!({
        "capabilities": capabilities(),
        "serverInfo": { "name": "trp-lsp", "version": env!("CARGO_PKG_VERSION") },
    });
    connection.initialize_finish(id, result)?;
    let mut server = Server::new(connection.sender.clone(), debounce);
    loop {
        let msg = match server.next_due() {
            Some(due) => {
                let wait = due.saturating_duration_since(Instant::now());
                match connection.receiver.recv_timeout(wait) {
                    Ok(m) => Some(m),
                    Err(RecvTimeoutError::Timeout) => None,
                    Err(RecvTimeoutError::Disconnected) => break,
                }
            }
            None => match connection.receiver.recv() {
                Ok(m) => Some(m),
                Err(_) => break,
            },
        };
        match msg {
            None => server.publish_due(),
            Some(Message::Request(req)) => {
                if connection.handle_shutdown(&req)? {
                    return Ok(());
                }
                server.request(req);
            }
            Some(Message::Notification(n)) => {
                if n.method == lt::notification::Exit::METHOD {
                    break;
                }
                server.notification(n);
            }
            Some(Message::Response(_)) => {}
        }
        // Idle: build what the next requests will read (after publishing, not before).
        if connection.receiver.is_empty() {
            server.warm();
        }
    }
    Ok(())
}

struct Doc {
    path: PathBuf,
    text: String,
    version: i32,
    analysis: Option<Rc<Analysis>>,
    /// When to re-check and publish (set by edits, cleared by publishing).
    due: Option<Instant>,
    /// The last clean parse of this document, kept from its stale analysis for the next check
    /// to re-parse only what the edits since then touched (see [`crate::reparse`]).
    reuse: Option<Reuse>,
}

/// A clean parse and the text it is the parse of, and where the document's text differs
/// from that text now (`None`: nowhere).
struct Reuse {
    text: String,
    module: trp_grammar::ast::Module,
    changed: Option<Changed>,
}

impl Reuse {
    /// The parse of `text` (the document's text now), if it can be had without parsing the
    /// whole of it.
    fn parse(self, text: &str) -> Option<trp_grammar::Parsed> {
        match self.changed {
            None => (self.text == text).then_some(trp_grammar::Parsed {
                module: self.module,
                errors: Vec::new(),
            }),
            Some(changed) => crate::reparse::reparse(&self.text, self.module, changed, text),
        }
    }
}

/// The open documents and the outgoing channel.
pub struct Server {
    sender: Sender<Message>,
    docs: HashMap<lt::Url, Doc>,
    debounce: Duration,
    /// Re-parse only what an edit touched (see [`crate::reparse`]); off, every check parses
    /// the whole text (`TRP_LSP_FULL_CHECK=1`, or [`Server::set_incremental`]).
    incremental: bool,
}

/// Make `doc` stale: its clean parse (if it had one, and nothing else still holds the
/// analysis) goes into `doc.reuse`, and the rest of its analysis is freed now, on this
/// thread. Now: an edit starts the debounce, so in an editor the freeing (a few milliseconds
/// for 10,000 rules) happens while the server waits anyway, and the next check reuses the
/// memory. On this thread: a thread of its own to free it, or freeing after the next check,
/// made the next check slower, not faster (BENCHMARKS.md, "Language server").
fn retire(doc: &mut Doc, incremental: bool) {
    let Some(a) = doc.analysis.take() else {
        return;
    };
    // Still held elsewhere (a request's answer being built): whoever holds it last frees it.
    let Ok(mut a) = Rc::try_unwrap(a) else {
        return;
    };
    if incremental {
        doc.reuse = a.take_clean_parse().map(|(text, module)| Reuse {
            text,
            module,
            changed: None,
        });
    }
    drop(a);
}

impl Server {
    pub fn new(sender: Sender<Message>, debounce: Duration) -> Self {
        Server {
            sender,
            docs: HashMap::new(),
            debounce,
            incremental: std::env::var_os("TRP_LSP_FULL_CHECK").is_none_or(|v| v == "0"),
        }
    }

    /// Turn incremental re-parsing on or off (benches and tests compare the two).
    pub fn set_incremental(&mut self, on: bool) {
        self.incremental = on;
    }

    /// The earliest time a stale document is due.
    pub fn next_due(&self) -> Option<Instant> {
        self.docs.values().filter_map(|d| d.due).min()
    }

    /// Re-check and publish every document whose debounce has run out.
    pub fn publish_due(&mut self) {
        let now = Instant::now();
        let mut due: Vec<lt::Url> = self
            .docs
            .iter()
            .filter(|(_, d)| d.due.is_some_and(|t| t <= now))
            .map(|(u, _)| u.clone())
            .collect();
        // In a fixed order, so a session's transcript is the same on every run.
        due.sort();
        for uri in due {
            self.publish(&uri);
        }
    }

    /// Build the lookup tables of every checked document (see [`Analysis::warm`]).
    pub fn warm(&self) {
        for d in self.docs.values() {
            if let Some(a) = &d.analysis {
                a.warm();
            }
        }
    }

    /// Re-check and publish every stale document now, whatever the debounce (tests, benches).
    pub fn publish_all_pending(&mut self) {
        let mut due: Vec<lt::Url> = self
            .docs
            .iter()
            .filter(|(_, d)| d.due.is_some())
            .map(|(u, _)| u.clone())
            .collect();
        due.sort();
        for uri in due {
            self.publish(&uri);
        }
    }

    fn publish(&mut self, uri: &lt::Url) {
        let result = catch_unwind(AssertUnwindSafe(|| {
            self.analysis(uri).map(|a| {
                (
                    features::diagnostics(&a),
                    self.docs.get(uri).map(|d| d.version),
                )
            })
        }));
        if let Some(doc) = self.docs.get_mut(uri) {
            doc.due = None;
        }
        match result {
            Ok(Some((diagnostics, version))) => {
                let params = lt::PublishDiagnosticsParams {
                    uri: uri.clone(),
                    diagnostics,
                    version,
                };
                self.notify::<lt::notification::PublishDiagnostics>(params);
            }
            Ok(None) => {}
            Err(panic) => self.log_error(&format!(
                "internal error while checking {uri}: {}",
                panic_message(&*panic)
            )),
        }
    }

    fn notify<N: lt::notification::Notification>(&self, params: N::Params) {
        let n = Notification::new(N::METHOD.to_string(), params);
        // A closed channel means the client is gone; the loop ends on its own.
        let _ = self.sender.send(Message::Notification(n));
    }

    fn log_error(&self, message: &str) {
        eprintln!("trp-lsp: {message}");
        self.notify::<lt::notification::LogMessage>(lt::LogMessageParams {
            typ: lt::MessageType::ERROR,
            message: message.to_string(),
        });
    }

    /// The open texts by path: `use`d files are read from here before disk.
    fn open_texts(&self) -> HashMap<PathBuf, String> {
        self.docs
            .values()
            .map(|d| (trp_compiler::load::normalize(&d.path), d.text.clone()))
            .collect()
    }

    /// The document's analysis, made now if an edit made it stale.
    pub fn analysis(&mut self, uri: &lt::Url) -> Option<Rc<Analysis>> {
        if let Some(a) = self.docs.get(uri)?.analysis.clone() {
            return Some(a);
        }
        let open = self.open_texts();
        let incremental = self.incremental;
        let doc = self.docs.get_mut(uri)?;
        let parsed = doc
            .reuse
            .take()
            .filter(|_| incremental)
            .and_then(|r| r.parse(&doc.text));
        let a = Rc::new(match parsed {
            Some(parsed) => Analysis::with_parse(&doc.path, doc.text.clone(), parsed, &open),
            None => Analysis::new(&doc.path, doc.text.clone(), &open),
        });
        doc.analysis = Some(a.clone());
        Some(a)
    }

    /// Every document is stale after an edit of any (one may `use` another).
    fn touch_all(&mut self) {
        let due = Instant::now() + self.debounce;
        for d in self.docs.values_mut() {
            retire(d, self.incremental);
            d.due = Some(due);
        }
    }

    pub fn notification(&mut self, n: Notification) {
        let method = n.method.clone();
        let result = catch_unwind(AssertUnwindSafe(|| self.notification_inner(n)));
        match result {
            Ok(Ok(())) => {}
            Ok(Err(e)) => self.log_error(&format!("{method}: {e}")),
            Err(panic) => self.log_error(&format!(
                "internal error in {method}: {}",
                panic_message(&*panic)
            )),
        }
    }

    fn notification_inner(&mut self, n: Notification) -> Result<(), String> {
        use lt::notification::*;
        match n.method.as_str() {
            DidOpenTextDocument::METHOD => {
                let p: lt::DidOpenTextDocumentParams = params(n.params)?;
                let path = doc_path(&p.text_document.uri);
                self.docs.insert(
                    p.text_document.uri,
                    Doc {
                        path,
                        text: p.text_document.text,
                        version: p.text_document.version,
                        analysis: None,
                        due: None,
                        reuse: None,
                    },
                );
                self.touch_all();
            }
            DidChangeTextDocument::METHOD => {
                let p: lt::DidChangeTextDocumentParams = params(n.params)?;
                let Some(doc) = self.docs.get_mut(&p.text_document.uri) else {
                    return Err(format!("{} is not open", p.text_document.uri));
                };
                retire(doc, self.incremental);
                for change in &p.content_changes {
                    let edit = text::apply_change(&mut doc.text, change);
                    doc.reuse = doc.reuse.take().and_then(|mut r| {
                        // A whole-text replacement leaves nothing to reuse.
                        let (start, end, len) = edit?;
                        r.changed = Some(match r.changed {
                            None => Changed::edit(start, end, len),
                            Some(c) => c.then(start, end, len),
                        });
                        Some(r)
                    });
                }
                doc.version = p.text_document.version;
                self.touch_all();
            }
            DidCloseTextDocument::METHOD => {
                let p: lt::DidCloseTextDocumentParams = params(n.params)?;
                self.docs.remove(&p.text_document.uri);
                // Its diagnostics go with it.
                self.notify::<PublishDiagnostics>(lt::PublishDiagnosticsParams {
                    uri: p.text_document.uri,
                    diagnostics: Vec::new(),
                    version: None,
                });
                self.touch_all();
            }
            _ => {} // `$/cancelRequest`, `initialized`, saves...: nothing to do.
        }
        Ok(())
    }

    pub fn request(&mut self, req: Request) {
        let id = req.id.clone();
        let method = req.method.clone();
        let result = catch_unwind(AssertUnwindSafe(|| self.request_inner(req)));
        let response = match result {
            Ok(Ok(value)) => Response::new_ok(id, value),
            Ok(Err(Failure::BadParams(e))) => {
                Response::new_err(id, ErrorCode::InvalidParams as i32, e)
            }
            Ok(Err(Failure::Refused(Refusal(e)))) => {
                Response::new_err(id, ErrorCode::RequestFailed as i32, e)
            }
            Ok(Err(Failure::Unknown)) => Response::new_err(
                id,
                ErrorCode::MethodNotFound as i32,
                format!("trp-lsp does not implement {method}"),
            ),
            Err(panic) => {
                let message = format!("internal error in {method}: {}", panic_message(&*panic));
                eprintln!("trp-lsp: {message}");
                Response::new_err(id, ErrorCode::InternalError as i32, message)
            }
        };
        let _ = self.sender.send(Message::Response(response));
    }

    /// Publish what a request's check found first, so the client's diagnostics never lag
    /// behind the answers it gets.
    fn fresh(&mut self, uri: &lt::Url) -> Result<Rc<Analysis>, Failure> {
        let pending = self.docs.get(uri).is_some_and(|d| d.due.is_some());
        let a = self
            .analysis(uri)
            .ok_or_else(|| Failure::Refused(Refusal(format!("{uri} is not open"))))?;
        if pending {
            self.publish(uri);
        }
        Ok(a)
    }

    fn at(
        &mut self,
        pos: &lt::TextDocumentPositionParams,
    ) -> Result<(Rc<Analysis>, usize), Failure> {
        let a = self.fresh(&pos.text_document.uri)?;
        let offset = a.index.offset(&a.text, pos.position);
        Ok((a, offset))
    }

    fn request_inner(&mut self, req: Request) -> Result<Value, Failure> {
        use lt::request::*;
        let json = |v: serde_json::Result<Value>| v.map_err(|e| Failure::BadParams(e.to_string()));
        match req.method.as_str() {
            HoverRequest::METHOD => {
                let p: lt::HoverParams = params(req.params)?;
                let (a, o) = self.at(&p.text_document_position_params)?;
                json(serde_json::to_value(features::hover(&a, o)))
            }
            GotoDefinition::METHOD => {
                let p: lt::GotoDefinitionParams = params(req.params)?;
                let (a, o) = self.at(&p.text_document_position_params)?;
                let loc = features::definition(&a, o).map(lt::GotoDefinitionResponse::Scalar);
                json(serde_json::to_value(loc))
            }
            References::METHOD => {
                let p: lt::ReferenceParams = params(req.params)?;
                let (a, o) = self.at(&p.text_document_position)?;
                json(serde_json::to_value(features::references(
                    &a,
                    o,
                    p.context.include_declaration,
                )))
            }
            Rename::METHOD => {
                let p: lt::RenameParams = params(req.params)?;
                let (a, o) = self.at(&p.text_document_position)?;
                let edit = features::rename(&a, o, &p.new_name).map_err(Failure::Refused)?;
                json(serde_json::to_value(edit))
            }
            Completion::METHOD => {
                let p: lt::CompletionParams = params(req.params)?;
                let (a, o) = self.at(&p.text_document_position)?;
                json(serde_json::to_value(lt::CompletionResponse::Array(
                    features::completion(&a, o),
                )))
            }
            DocumentSymbolRequest::METHOD => {
                let p: lt::DocumentSymbolParams = params(req.params)?;
                let a = self.fresh(&p.text_document.uri)?;
                json(serde_json::to_value(lt::DocumentSymbolResponse::Nested(
                    features::document_symbols(&a),
                )))
            }
            Formatting::METHOD => {
                let p: lt::DocumentFormattingParams = params(req.params)?;
                let a = self.fresh(&p.text_document.uri)?;
                let edits = features::formatting(&a).map_err(Failure::Refused)?;
                json(serde_json::to_value(edits))
            }
            SemanticTokensFullRequest::METHOD => {
                let p: lt::SemanticTokensParams = params(req.params)?;
                let a = self.fresh(&p.text_document.uri)?;
                json(serde_json::to_value(lt::SemanticTokens {
                    result_id: None,
                    data: features::semantic_tokens(&a),
                }))
            }
            FoldingRangeRequest::METHOD => {
                let p: lt::FoldingRangeParams = params(req.params)?;
                let a = self.fresh(&p.text_document.uri)?;
                json(serde_json::to_value(features::folding(&a)))
            }
            CodeActionRequest::METHOD => {
                let p: lt::CodeActionParams = params(req.params)?;
                let a = self.fresh(&p.text_document.uri)?;
                let actions: Vec<lt::CodeActionOrCommand> =
                    features::code_actions(&a, &p.text_document.uri, p.range)
                        .into_iter()
                        .map(lt::CodeActionOrCommand::CodeAction)
                        .collect();
                json(serde_json::to_value(actions))
            }
            _ => Err(Failure::Unknown),
        }
    }

    /// The text of an open document (tests).
    pub fn text(&self, uri: &lt::Url) -> Option<&str> {
        self.docs.get(uri).map(|d| d.text.as_str())
    }

    /// The line index of an open document's text (tests, benches).
    pub fn line_index(&self, uri: &lt::Url) -> Option<LineIndex> {
        self.docs.get(uri).map(|d| LineIndex::new(&d.text))
    }
}

/// Why a request got no result.
enum Failure {
    BadParams(String),
    Refused(Refusal),
    Unknown,
}

impl From<String> for Failure {
    fn from(e: String) -> Self {
        Failure::BadParams(e)
    }
}

fn params<P: DeserializeOwned>(v: Value) -> Result<P, String> {
    serde_json::from_value(v).map_err(|e| format!("invalid parameters: {e}"))
}

/// The path a document is checked under: its file path, or for a URL that is not a file
/// (an unsaved buffer) its path component, so `use` still resolves somewhere sensible.
fn doc_path(uri: &lt::Url) -> PathBuf {
    uri.to_file_path()
        .unwrap_or_else(|()| PathBuf::from(uri.path()))
}

fn panic_message(panic: &(dyn std::any::Any + Send)) -> String {
    panic
        .downcast_ref::<&str>()
        .map(|s| s.to_string())
        .or_else(|| panic.downcast_ref::<String>().cloned())
        .unwrap_or_else(|| "a panic without a message".to_string())
}

/// Used by tests: request ids are answered in order.
pub fn request_id(n: i32) -> RequestId {
    RequestId::from(n)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A panicking handler is answered as an internal error and the server keeps serving.
    #[test]
    fn a_panic_in_a_request_is_an_error_response() {
        let (tx, rx) = crossbeam_channel::unbounded();
        let mut server = Server::new(tx, Duration::ZERO);
        let uri = lt::Url::parse("file:///tmp/p.trp").unwrap();
        server.notification(Notification::new(
            "textDocument/didOpen".into(),
            lt::DidOpenTextDocumentParams {
                text_document: lt::TextDocumentItem {
                    uri: uri.clone(),
                    language_id: "trp".into(),
                    version: 1,
                    text: "trp w(S: State) -> Action { go_fwd. }\n".into(),
                },
            },
        ));
        // Poison the analysis with a bogus module index: any lookup on it panics.
        let mut a = Analysis::new(
            std::path::Path::new("/tmp/p.trp"),
            "trp w(S: State) -> Action { go_fwd. }\n".into(),
            &HashMap::new(),
        );
        a.module = 99;
        if let Some(d) = server.docs.get_mut(&uri) {
            d.analysis = Some(Rc::new(a));
            d.due = None;
        }
        server.request(Request::new(
            request_id(1),
            "textDocument/documentSymbol".into(),
            lt::DocumentSymbolParams {
                text_document: lt::TextDocumentIdentifier { uri: uri.clone() },
                work_done_progress_params: Default::default(),
                partial_result_params: Default::default(),
            },
        ));
        let Ok(Message::Response(r)) = rx.recv() else {
            panic!("no response")
        };
        let err = r.error.expect("an error response");
        assert_eq!(err.code, ErrorCode::InternalError as i32);
        assert!(err
            .message
            .contains("internal error in textDocument/documentSymbol"));
        // The next edit makes a fresh analysis, and requests are answered again.
        server.notification(Notification::new(
            "textDocument/didChange".into(),
            lt::DidChangeTextDocumentParams {
                text_document: lt::VersionedTextDocumentIdentifier {
                    uri: uri.clone(),
                    version: 2,
                },
                content_changes: vec![lt::TextDocumentContentChangeEvent {
                    range: None,
                    range_length: None,
                    text: "trp w(S: State) -> Action { stop. }\n".into(),
                }],
            },
        ));
        server.request(Request::new(
            request_id(2),
            "textDocument/documentSymbol".into(),
            lt::DocumentSymbolParams {
                text_document: lt::TextDocumentIdentifier { uri },
                work_done_progress_params: Default::default(),
                partial_result_params: Default::default(),
            },
        ));
        let response = rx
            .iter()
            .find_map(|m| match m {
                Message::Response(r) => Some(r),
                _ => None,
            })
            .expect("a response");
        assert!(response.error.is_none(), "{:?}", response.error);
    }
}
