//! Protocol tests: recorded sessions (`tests/sessions/*.jsonl`) replayed against the
//! `trp-lsp` binary over stdio, and the transcript of everything it answered snapshotted.
//!
//! A session is one JSON object per line, run in a temporary directory holding copies of
//! `examples/nav/*.trp` (so `use wander::wander;` resolves), with these steps:
//! - `{"file": "a.trp", "text": "..."}` writes a file before the server starts;
//! - `{"open": "a.trp"}` sends `didOpen` with the file's text;
//! - `{"change": "a.trp", "version": 2, "range": [l, c, l, c], "text": "..."}` an incremental
//!   `didChange` (`"range": null` replaces the whole text);
//! - `{"wait": "a.trp"}` reads until the diagnostics of that file are published;
//! - `{"request": "textDocument/hover", "params": {...}}` sends a request and records its
//!   answer; in params, `"$URI(a.trp)"` is the file's URL;
//! - `{"shutdown": true}` sends `shutdown` and `exit` and checks the server exits with 0.
//!
//! Everything received is recorded, URLs shown relative to the directory.

use lsp_server::{Message, Notification, Request, RequestId};
use serde_json::{json, Value};
use std::io::BufReader;
use std::path::{Path, PathBuf};
use std::process::{Child, ChildStdin, Command, Stdio};
use std::sync::mpsc::{self, Receiver};
use std::time::Duration;

struct Client {
    child: Child,
    stdin: Option<ChildStdin>,
    incoming: Receiver<Message>,
    next_id: i32,
    dir_url: String,
    transcript: String,
}

const TIMEOUT: Duration = Duration::from_secs(60);

impl Client {
    fn start(dir: &Path) -> Client {
        let mut child = Command::new(env!("CARGO_BIN_EXE_trp-lsp"))
            .stdin(Stdio::piped())
            .stdout(Stdio::piped())
            .stderr(Stdio::inherit())
            .spawn()
            .expect("start trp-lsp");
        let stdout = child.stdout.take().expect("stdout");
        let (tx, rx) = mpsc::channel();
        std::thread::spawn(move || {
            let mut r = BufReader::new(stdout);
            while let Ok(Some(m)) = Message::read(&mut r) {
                if tx.send(m).is_err() {
                    break;
                }
            }
        });
        let dir_url = lsp_types::Url::from_directory_path(dir)
            .expect("dir url")
            .to_string();
        let mut c = Client {
            stdin: child.stdin.take(),
            child,
            incoming: rx,
            next_id: 0,
            dir_url,
            transcript: String::new(),
        };
        let init = c.request_raw(
            "initialize",
            json!({ "processId": null, "rootUri": c.dir_url, "capabilities": {} }),
        );
        c.record("initialize", &init);
        c.send(Message::Notification(Notification::new(
            "initialized".into(),
            json!({}),
        )));
        c
    }

    fn send(&mut self, m: Message) {
        let stdin = self.stdin.as_mut().expect("stdin open");
        m.write(stdin).expect("write to trp-lsp");
    }

    fn recv(&mut self) -> Message {
        self.incoming
            .recv_timeout(TIMEOUT)
            .expect("trp-lsp answered within the timeout")
    }

    fn url(&self, file: &str) -> String {
        format!("{}{file}", self.dir_url)
    }

    /// Send a request; record notifications that come first; return the response as JSON.
    fn request_raw(&mut self, method: &str, params: Value) -> Value {
        self.next_id += 1;
        let id = RequestId::from(self.next_id);
        self.send(Message::Request(Request::new(
            id.clone(),
            method.into(),
            params,
        )));
        loop {
            match self.recv() {
                Message::Response(r) if r.id == id => {
                    return match r.error {
                        Some(e) => json!({ "error": { "code": e.code, "message": e.message } }),
                        None => json!({ "result": r.result.unwrap_or(Value::Null) }),
                    };
                }
                Message::Notification(n) => {
                    let v = json!({ "method": n.method, "params": n.params });
                    self.record("notification", &v);
                }
                other => panic!("unexpected message {other:?}"),
            }
        }
    }

    fn record(&mut self, what: &str, v: &Value) {
        let text = serde_json::to_string_pretty(v).expect("json");
        let text = text.replace(&self.dir_url, "file:///DIR/");
        self.transcript.push_str(&format!("<- {what}\n{text}\n\n"));
    }

    fn substitute(&self, v: &Value) -> Value {
        let s = v.to_string();
        let mut out = String::new();
        let mut rest = s.as_str();
        while let Some(i) = rest.find("$URI(") {
            out.push_str(&rest[..i]);
            let after = &rest[i + 5..];
            let end = after.find(')').expect("closing ) of $URI(");
            out.push_str(&self.url(&after[..end]));
            rest = &after[end + 1..];
        }
        out.push_str(rest);
        serde_json::from_str(&out).expect("substituted json")
    }
}

fn run_session(name: &str) -> String {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let session_path = root.join("tests/sessions").join(format!("{name}.jsonl"));
    let session = std::fs::read_to_string(&session_path).expect("read session");
    let dir = tempfile::tempdir().expect("tempdir");
    for entry in std::fs::read_dir(root.join("../examples/nav")).expect("examples/nav") {
        let p: PathBuf = entry.expect("entry").path();
        if p.extension().is_some_and(|e| e == "trp") {
            std::fs::copy(&p, dir.path().join(p.file_name().expect("name"))).expect("copy");
        }
    }
    let steps: Vec<Value> = session
        .lines()
        .filter(|l| !l.trim().is_empty() && !l.trim_start().starts_with("//"))
        .map(|l| serde_json::from_str(l).unwrap_or_else(|e| panic!("{name}: {e}: {l}")))
        .collect();
    for s in &steps {
        if let (Some(f), Some(t)) = (s["file"].as_str(), s["text"].as_str()) {
            std::fs::write(dir.path().join(f), t).expect("write file");
        }
    }
    let mut c = Client::start(dir.path());
    for step in &steps {
        if step.get("file").is_some() {
            continue;
        }
        c.transcript.push_str(&format!(
            "-> {}\n",
            serde_json::to_string(step).expect("json")
        ));
        if let Some(f) = step["open"].as_str() {
            let text = std::fs::read_to_string(dir.path().join(f)).expect("read");
            let uri = c.url(f);
            c.send(Message::Notification(Notification::new(
                "textDocument/didOpen".into(),
                json!({ "textDocument": { "uri": uri, "languageId": "trp", "version": 1, "text": text } }),
            )));
        } else if let Some(f) = step["change"].as_str() {
            let range = match step["range"].as_array() {
                Some(r) => json!({
                    "start": { "line": r[0], "character": r[1] },
                    "end": { "line": r[2], "character": r[3] },
                }),
                None => Value::Null,
            };
            let mut change = json!({ "text": step["text"] });
            if !range.is_null() {
                change["range"] = range;
            }
            let uri = c.url(f);
            c.send(Message::Notification(Notification::new(
                "textDocument/didChange".into(),
                json!({ "textDocument": { "uri": uri, "version": step["version"] }, "contentChanges": [change] }),
            )));
        } else if let Some(f) = step["wait"].as_str() {
            let uri = c.url(f);
            loop {
                if let Message::Notification(n) = c.recv() {
                    let v = json!({ "method": n.method, "params": n.params });
                    c.record("notification", &v);
                    if n.method == "textDocument/publishDiagnostics" && n.params["uri"] == uri {
                        break;
                    }
                }
            }
        } else if let Some(method) = step["request"].as_str() {
            let params = c.substitute(&step["params"]);
            let answer = c.request_raw(method, params);
            c.record(method, &answer);
        } else if step["shutdown"] == json!(true) {
            let answer = c.request_raw("shutdown", Value::Null);
            c.record("shutdown", &answer);
            c.send(Message::Notification(Notification::new(
                "exit".into(),
                Value::Null,
            )));
            c.stdin = None;
            let status = c.child.wait().expect("wait for trp-lsp");
            assert!(status.success(), "trp-lsp exited with {status}");
            c.transcript.push_str(&format!("exit: {status}\n"));
        } else {
            panic!("{name}: unknown step {step}");
        }
    }
    c.transcript
}

macro_rules! session {
    ($name:ident) => {
        #[test]
        fn $name() {
            insta::assert_snapshot!(stringify!($name), run_session(stringify!($name)));
        }
    };
}

session!(wander);
session!(cross_file);
session!(typing);
session!(learn_typing);
