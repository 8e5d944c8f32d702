//! Hostile inputs through the real `trp check` binary: each must exit exactly 1 with a clear
//! message, never crash ("panicked", a signal) or hang (a watchdog kills it after a generous
//! timeout and fails the test).

use crate::support::root;
use std::path::Path;
use std::process::{Command, Output, Stdio};
use std::time::Duration;

/// Generous: a debug build on a busy 2-core machine.
const TIMEOUT: Duration = Duration::from_secs(60);

fn check_with_timeout(args: &[&str]) -> Output {
    let child = Command::new(env!("CARGO_BIN_EXE_trp"))
        .arg("check")
        .args(args)
        .current_dir(root())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("spawn trp");
    let id = child.id();
    let (tx, rx) = std::sync::mpsc::channel();
    std::thread::spawn(move || {
        let _ = tx.send(child.wait_with_output());
    });
    match rx.recv_timeout(TIMEOUT) {
        Ok(out) => out.expect("trp ran"),
        Err(_) => {
            // Kill only the child we started, by its id.
            let _ = Command::new("kill").arg("-9").arg(id.to_string()).status();
            panic!("trp check {args:?} did not finish within {TIMEOUT:?}");
        }
    }
}

/// Write `bytes` to a fresh file and check it: exit exactly 1, no panic, and stderr says `what`.
fn assert_rejected(name: &str, bytes: &[u8], what: &str) {
    let dir = tempfile::tempdir().expect("tempdir");
    let path = dir.path().join(name);
    std::fs::write(&path, bytes).expect("write");
    assert_rejected_path(&path, what);
}

fn assert_rejected_path(path: &Path, what: &str) {
    let arg = path.display().to_string();
    let out = check_with_timeout(&[&arg]);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(
        out.status.code(),
        Some(1),
        "{arg}: exit {:?}\n{stderr}",
        out.status
    );
    assert!(!stderr.contains("panicked"), "{arg} panicked:\n{stderr}");
    assert!(
        stderr.contains(what),
        "{arg}: expected {what:?} in\n{stderr}"
    );
    assert!(
        stderr.contains("checked "),
        "{arg}: no summary line\n{stderr}"
    );
}

#[test]
fn one_megabyte_single_line() {
    let mut text = String::from("use nav::{State}; trp w(S: State) -> Action { ");
    while text.len() < 1 << 20 {
        text.push_str("go_fwd :- x(S). ");
    }
    text.push('}');
    assert_rejected("long.trp", text.as_bytes(), "error[E0131]");
    // The summary counts every error, not only the ones shown.
    let dir = tempfile::tempdir().expect("tempdir");
    let path = dir.path().join("long.trp");
    std::fs::write(&path, text.as_bytes()).expect("write");
    let out = check_with_timeout(&[&path.display().to_string()]);
    let stderr = String::from_utf8_lossy(&out.stderr);
    let rules = text.matches("go_fwd").count();
    assert!(
        stderr.contains(&format!("checked 1 file: {rules} errors")),
        "{rules}: {}",
        stderr.lines().last().unwrap_or("")
    );
}

#[test]
fn hundred_thousand_deep_nesting() {
    let depth = 100_000;
    let text = format!(
        "use nav::{{State, rear}};\ntrp w(S: State) -> Action {{\n    stop :- {}rear(S){}.\n    go_fwd.\n}}\n",
        "not (".repeat(depth),
        ")".repeat(depth)
    );
    assert_rejected("deep.trp", text.as_bytes(), "error[E0006]");
}

#[test]
fn an_enum_with_a_hundred_thousand_values_listed_twice() {
    // Duplicate detection and value lookup must not be quadratic in the number of values.
    let values: Vec<String> = (0..100_000).map(|i| format!("v{}", i % 50_000)).collect();
    let text = format!(
        "use nav::{{State}};\nenum Z {{ {} }}\nconcept z(S: State) -> Z {{\n    v49999.\n}}\n",
        values.join(", ")
    );
    assert_rejected("wide.trp", text.as_bytes(), "error[E0106]");
}

#[test]
fn rules_with_twenty_thousand_literals_and_a_hundred_thousand_parameters() {
    // The shadowed-rule lint and parameter checks must not be quadratic in literals or
    // parameters. The program is valid apart from one unknown predicate at the end.
    let lits: Vec<String> = (0..20_000)
        .map(|i| format!("goal_dist(S) > {i} m"))
        .collect();
    let params: Vec<String> = (0..100_000).map(|i| format!("P{i}: State")).collect();
    let text = format!(
        "use nav::{{State, goal_dist}};\ntrp w(S: State) -> Action {{\n    stop :- {0}.\n    go_fwd :- {0}.\n    go_fwd.\n}}\ntrp v({1}) -> Action {{\n    stop :- nope(P0).\n}}\n",
        lits.join(", "),
        params.join(", ")
    );
    assert_rejected("long_rules.trp", text.as_bytes(), "error[E0102]");
}

#[test]
fn thousands_of_definitions_with_thousands_of_unknown_names() {
    // "Did you mean" scans every visible name; it must not run for every one of thousands
    // of errors that are never shown.
    let mut text = String::from("use nav::{State};\n");
    for i in 0..3000 {
        text.push_str(&format!(
            "trp t{i}(S: State) -> Action {{\n    go_fwd :- unknown{i}(S).\n    stop.\n}}\n"
        ));
    }
    assert_rejected("many_unknown.trp", text.as_bytes(), "error[E0102]");
}

#[test]
fn nul_bytes() {
    assert_rejected(
        "nul.trp",
        b"use nav::{State};\x00\x00\ntrp w(S: State) -> Action { go_fwd. }\n",
        "error[E0003]",
    );
}

#[test]
fn invalid_utf8() {
    assert_rejected(
        "latin1.trp",
        b"// caf\xe9\ntrp w(S: State) -> Action { go_fwd. }\n",
        "error[E0007]",
    );
}

#[test]
fn trojan_source_bidi_characters() {
    let text =
        "use nav::{State};\ntrp w(S: State) -> Action {\n    go_fwd. // \u{202E} } \u{2066}\n}\n";
    assert_rejected("bidi.trp", text.as_bytes(), "error[E0004]");
}

#[test]
fn empty_file() {
    // An empty module is valid but defines nothing to run; `trp check` says so.
    let dir = tempfile::tempdir().expect("tempdir");
    let path = dir.path().join("empty.trp");
    std::fs::write(&path, b"").expect("write");
    let arg = path.display().to_string();
    let out = check_with_timeout(&[&arg]);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{stderr}");
    assert!(!stderr.contains("panicked"), "{stderr}");
    assert!(stderr.contains("empty"), "{stderr}");
}

#[test]
fn a_directory_instead_of_a_file() {
    let dir = tempfile::tempdir().expect("tempdir");
    assert_rejected_path(dir.path(), "error[E0101]");
}

#[test]
fn a_device_that_never_ends() {
    let zero = Path::new("/dev/zero");
    if zero.exists() {
        assert_rejected_path(zero, "not a regular file");
    }
}

#[test]
fn a_missing_file() {
    let dir = tempfile::tempdir().expect("tempdir");
    assert_rejected_path(&dir.path().join("nope.trp"), "error[E0100]");
}

#[test]
fn random_garbage_files() {
    use rand::{Rng, SeedableRng};
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(42);
    for i in 0..8 {
        let len = rng.gen_range(1..4096);
        let bytes: Vec<u8> = (0..len).map(|_| rng.gen()).collect();
        let dir = tempfile::tempdir().expect("tempdir");
        let path = dir.path().join(format!("garbage{i}.trp"));
        std::fs::write(&path, &bytes).expect("write");
        let arg = path.display().to_string();
        let out = check_with_timeout(&[&arg]);
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(1), "{stderr}");
        assert!(!stderr.contains("panicked"), "{stderr}");
    }
}

#[test]
fn diagnostics_never_echo_terminal_controls() {
    let dir = tempfile::tempdir().expect("tempdir");
    // An ESC sequence in the code and in the file name, a bidi control in a comment.
    let path = dir.path().join("a\u{1b}[2Jb.trp");
    std::fs::write(
        &path,
        "trp a(S: State) -> Action { \u{1b}[31m stop. } // \u{202e} x\n",
    )
    .expect("write");
    let out = check_with_timeout(&[&path.display().to_string()]);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{stderr}");
    assert!(!stderr.contains('\u{1b}'), "{stderr:?}");
    assert!(!stderr.contains('\u{202e}'), "{stderr:?}");
    assert!(stderr.contains("a\\u{1b}[2Jb.trp:1:29"), "{stderr}");
    assert!(stderr.contains("{ ?[31m stop. }"), "{stderr}");
}
