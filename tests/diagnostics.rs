//! End-to-end tests of `trp check`, `trp explain` and `trp fmt` through the real binary.
//!
//! The corpus: every `tests/diagnostics/*.trp` is a malformed or ill-typed program named after
//! the code it must produce (`e0102_unknown_predicate.trp` must report `E0102`); `warn_*.trp`
//! files have only warnings and must exit 0. Each file's source and rendered diagnostics are
//! one insta snapshot (`tests/diagnostics/snapshots/`), so a reviewer reads input and output in
//! one diff. Regenerate with `INSTA_UPDATE=always cargo test -p trp --test e2e diagnostics`
//! and review the diff.

use crate::support::{root, trp};
use std::path::Path;

/// Control and bidirectional characters made visible, so snapshots are plain text.
fn visible(text: &str) -> String {
    text.chars()
        .map(|c| match c {
            '\n' | '\t' => c.to_string(),
            c if c.is_control()
                || ('\u{202a}'..='\u{202e}').contains(&c)
                || ('\u{2066}'..='\u{2069}').contains(&c) =>
            {
                format!("<U+{:04X}>", c as u32)
            }
            c => c.to_string(),
        })
        .collect()
}

fn corpus() -> Vec<String> {
    let dir = root().join("tests/diagnostics");
    let mut names: Vec<String> = std::fs::read_dir(&dir)
        .expect("tests/diagnostics exists")
        .filter_map(|e| e.ok())
        .map(|e| e.file_name().to_string_lossy().into_owned())
        .filter(|n| n.ends_with(".trp"))
        .collect();
    names.sort();
    names
}

/// `e0102_x.trp` -> `E0102`, `warn_w0005_x.trp` -> `W0005`.
fn expected_code(name: &str) -> String {
    let rest = name.strip_prefix("warn_").unwrap_or(name);
    rest.split('_').next().unwrap_or_default().to_uppercase()
}

#[test]
fn corpus_is_large_and_covers_every_checker_code() {
    let names = corpus();
    assert!(names.len() >= 45, "only {} corpus files", names.len());
    let covered: std::collections::HashSet<String> =
        names.iter().map(|n| expected_code(n)).collect();
    for info in trp_compiler::codes::CODES {
        // A flood of diagnostics cannot live in a small corpus file; tests/hostile.rs has it.
        let elsewhere = [trp_compiler::codes::TOO_MANY_DIAGNOSTICS];
        if !elsewhere.contains(&info.code) {
            assert!(
                covered.contains(info.code),
                "no corpus file for {}",
                info.code
            );
        }
    }
}

#[test]
fn corpus_diagnostics_match_snapshots() {
    for name in corpus() {
        let rel = format!("tests/diagnostics/{name}");
        let out = trp(&["check", "--color", "never", &rel]);
        let stderr = String::from_utf8_lossy(&out.stderr).into_owned();
        let code = out.status.code();
        let warn_only = name.starts_with("warn_");
        assert_eq!(
            code,
            Some(if warn_only { 0 } else { 1 }),
            "{name}: exit {code:?}\n{stderr}"
        );
        assert!(!stderr.contains("panicked"), "{name} panicked:\n{stderr}");
        let expected = expected_code(&name);
        let kind = if warn_only { "warning" } else { "error" };
        assert!(
            stderr.contains(&format!("{kind}[{expected}]")),
            "{name}: no {expected}\n{stderr}"
        );
        assert!(
            names_place(&stderr),
            "{name}: stderr does not name file:line:col\n{stderr}"
        );
        let source = std::fs::read(root().join(&rel)).expect("corpus file");
        let snapshot = format!(
            "----- SOURCE CODE\n{}\n----- DIAGNOSTICS (exit {})\n{}",
            visible(&String::from_utf8_lossy(&source)),
            code.unwrap_or(-1),
            visible(&stderr)
        );
        let stem = name.trim_end_matches(".trp").to_string();
        insta::with_settings!({
            snapshot_path => "diagnostics/snapshots",
            prepend_module_to_snapshot => false,
            omit_expression => true,
        }, {
            insta::assert_snapshot!(stem, snapshot);
        });
    }
}

/// Does `text` point into the corpus with `--> tests/diagnostics/...trp:LINE:COL`? (An import
/// cycle is reported in the imported module, so any corpus file counts.)
fn names_place(text: &str) -> bool {
    text.lines().any(|line| {
        let Some(rest) = line.trim_start().strip_prefix("--> tests/diagnostics/") else {
            return false;
        };
        let Some(i) = rest.find(".trp:") else {
            return false;
        };
        let mut numbers = rest[i + 5..].split(':');
        let is_number = |s: Option<&str>| {
            s.is_some_and(|s| !s.is_empty() && s.chars().all(|c| c.is_ascii_digit()))
        };
        is_number(numbers.next()) && is_number(numbers.next())
    })
}

#[test]
fn json_format_prints_one_object_per_diagnostic() {
    let out = trp(&[
        "check",
        "--message-format",
        "json",
        "tests/diagnostics/warn_w0005_singleton.trp",
    ]);
    assert_eq!(out.status.code(), Some(0));
    let stdout = String::from_utf8_lossy(&out.stdout);
    let objects: Vec<serde_json::Value> = stdout
        .lines()
        .map(|l| serde_json::from_str(l).expect("each line is JSON"))
        .collect();
    assert_eq!(objects.len(), 2, "{stdout}");
    let first = &objects[0];
    assert_eq!(first["code"], "W0005");
    assert_eq!(first["severity"], "warning");
    assert_eq!(first["file"], "tests/diagnostics/warn_w0005_singleton.trp");
    assert_eq!(first["line"], 4);
    assert_eq!(first["column"], 34);
    assert_eq!(first["end"]["column"], 35);
    assert!(first["help"].as_str().is_some_and(|h| h.contains("`_L`")));
    assert!(first["labels"].is_array() && first["notes"].is_array());
    assert_eq!(first["fix"]["replacement"], "_L");
    assert_eq!(first["fix"]["column"], 34);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(
        stderr.contains("checked 1 file: 0 errors, 2 warnings"),
        "{stderr}"
    );
}

#[test]
fn json_unit_errors_carry_the_literal_to_write() {
    let out = trp(&[
        "check",
        "--message-format",
        "json",
        "tests/diagnostics/e0112_angle_vs_bare_number.trp",
    ]);
    assert_eq!(out.status.code(), Some(1));
    let stdout = String::from_utf8_lossy(&out.stdout);
    let v: serde_json::Value =
        serde_json::from_str(stdout.lines().next().unwrap_or("")).expect("json");
    assert_eq!(v["code"], "E0112");
    assert_eq!(v["help"], "write `-1.51 rad` or `-86.5 deg`");
    assert_eq!(v["fix"]["replacement"], "-1.51 rad");
    assert_eq!(
        (v["fix"]["line"].as_u64(), v["fix"]["column"].as_u64()),
        (Some(4), Some(49))
    );
    assert_eq!(v["fix"]["end_column"], 54);
}

#[test]
fn deny_warnings_fails_on_warnings() {
    let out = trp(&[
        "check",
        "--deny-warnings",
        "tests/diagnostics/warn_w0004_unused_import.trp",
    ]);
    assert_eq!(out.status.code(), Some(1));
}

#[test]
fn summary_counts_files_errors_and_warnings() {
    let out = trp(&[
        "check",
        "tests/diagnostics/e0102_unknown_predicate.trp",
        "tests/diagnostics/warn_w0005_singleton.trp",
    ]);
    assert_eq!(out.status.code(), Some(1));
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(
        stderr.contains("checked 2 files: 1 error, 2 warnings"),
        "{stderr}"
    );
}

#[test]
fn explain_prints_the_long_explanation() {
    let out = trp(&["explain", "E0112"]);
    assert_eq!(out.status.code(), Some(0));
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(stdout.starts_with("E0112: unit mismatch"), "{stdout}");
    assert!(stdout.contains("A <= -1.51 rad"), "{stdout}");
    let lower = trp(&["explain", "w0001"]);
    assert_eq!(lower.status.code(), Some(0));
    let syntax = trp(&["explain", "E0001"]);
    assert_eq!(syntax.status.code(), Some(0));
}

#[test]
fn explain_of_an_unknown_code_lists_the_codes() {
    let out = trp(&["explain", "E9999"]);
    assert_eq!(out.status.code(), Some(1));
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(
        stderr.contains("unknown diagnostic code `E9999`"),
        "{stderr}"
    );
    assert!(
        stderr.contains("E0102") && stderr.contains("W0005"),
        "{stderr}"
    );
}

const UNFORMATTED: &str = "use nav::{State};\ntrp w(S: State) -> Action {\n  go_fwd.\n}\n";

fn temp_file(dir: &Path, name: &str, text: &[u8]) -> String {
    let path = dir.join(name);
    std::fs::write(&path, text).expect("write temp file");
    path.display().to_string()
}

#[test]
fn fmt_check_prints_a_diff_and_leaves_the_file() {
    let dir = tempfile::tempdir().expect("tempdir");
    let path = temp_file(dir.path(), "w.trp", UNFORMATTED.as_bytes());
    let out = trp(&["fmt", "--check", &path]);
    assert_eq!(out.status.code(), Some(1));
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(
        stdout.contains("-  go_fwd.") && stdout.contains("+    go_fwd."),
        "{stdout}"
    );
    assert_eq!(std::fs::read_to_string(&path).expect("read"), UNFORMATTED);
}

#[test]
fn fmt_rewrites_then_check_passes_and_is_idempotent() {
    let dir = tempfile::tempdir().expect("tempdir");
    let path = temp_file(dir.path(), "w.trp", UNFORMATTED.as_bytes());
    assert_eq!(trp(&["fmt", &path]).status.code(), Some(0));
    let once = std::fs::read_to_string(&path).expect("read");
    assert!(once.contains("\n    go_fwd.\n"), "{once}");
    assert_eq!(trp(&["fmt", "--check", &path]).status.code(), Some(0));
    assert_eq!(trp(&["fmt", &path]).status.code(), Some(0));
    assert_eq!(std::fs::read_to_string(&path).expect("read"), once);
    // No temporary file is left behind.
    let leftovers: Vec<_> = std::fs::read_dir(dir.path()).expect("dir").collect();
    assert_eq!(leftovers.len(), 1);
}

#[cfg(unix)]
#[test]
fn fmt_through_a_symlink_rewrites_the_target_and_keeps_the_link() {
    let dir = tempfile::tempdir().expect("tempdir");
    let target = temp_file(dir.path(), "real.trp", UNFORMATTED.as_bytes());
    let link = dir.path().join("link.trp");
    std::os::unix::fs::symlink(&target, &link).expect("symlink");
    assert_eq!(
        trp(&["fmt", &link.display().to_string()]).status.code(),
        Some(0)
    );
    assert!(std::fs::symlink_metadata(&link)
        .expect("link")
        .file_type()
        .is_symlink());
    assert!(std::fs::read_to_string(&target)
        .expect("read")
        .contains("\n    go_fwd.\n"));
}

#[test]
fn fmt_leaves_a_file_with_syntax_errors_untouched() {
    let dir = tempfile::tempdir().expect("tempdir");
    let broken = b"trp w(S: State) -> Action {\n  go_fwd\n";
    let path = temp_file(dir.path(), "broken.trp", broken);
    let out = trp(&["fmt", &path]);
    assert_eq!(out.status.code(), Some(1));
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(
        stderr.contains("error[E0001]") && stderr.contains("unchanged"),
        "{stderr}"
    );
    assert_eq!(std::fs::read(&path).expect("read"), broken);
}

#[test]
fn fmt_of_a_missing_file_fails_clearly() {
    let dir = tempfile::tempdir().expect("tempdir");
    let path = dir.path().join("nope.trp").display().to_string();
    let out = trp(&["fmt", &path]);
    assert_eq!(out.status.code(), Some(1));
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(
        stderr.contains("cannot read") && !stderr.contains("panicked"),
        "{stderr}"
    );
}

#[test]
fn fmt_dash_reads_stdin_and_writes_stdout() {
    use std::io::Write;
    let mut child = std::process::Command::new(env!("CARGO_BIN_EXE_trp"))
        .args(["fmt", "-"])
        .stdin(std::process::Stdio::piped())
        .stdout(std::process::Stdio::piped())
        .spawn()
        .expect("spawn trp");
    child
        .stdin
        .take()
        .expect("stdin")
        .write_all(UNFORMATTED.as_bytes())
        .expect("write stdin");
    let out = child.wait_with_output().expect("wait");
    assert_eq!(out.status.code(), Some(0));
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(stdout.contains("\n    go_fwd.\n"), "{stdout}");
}

#[test]
fn fmt_check_of_a_huge_diff_is_fast_and_summarised() {
    // 40 000 one-line predicates that each become four lines: the unbounded diff was quadratic
    // (over 30 s in a release build).
    let mut src = String::from("use nav::State;\npred p0(X: State) { p0(_). }\n");
    for i in 1..40_000 {
        src.push_str(&format!(
            "pred p{i}(X: State) {{ p{i}(X) :- p{}(X). }}\n",
            i - 1
        ));
    }
    let dir = tempfile::tempdir().expect("tempdir");
    let path = temp_file(dir.path(), "chain.trp", src.as_bytes());
    let start = std::time::Instant::now();
    let out = trp(&["fmt", "--check", &path]);
    let took = start.elapsed();
    assert_eq!(out.status.code(), Some(1));
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(
        stdout.contains("lines differ"),
        "{}",
        &stdout[..stdout.len().min(500)]
    );
    assert!(stdout.len() < 10_000, "{} bytes of diff", stdout.len());
    assert!(took < std::time::Duration::from_secs(60), "took {took:?}");
    // A small change still shows as a diff.
    let small = temp_file(dir.path(), "small.trp", UNFORMATTED.as_bytes());
    let out = trp(&["fmt", "--check", &small]);
    assert!(String::from_utf8_lossy(&out.stdout).contains("+    go_fwd."));
}

/// Run trp with stdin from `input` and stdout on /dev/full.
fn to_dev_full(args: &[&str], input: &[u8]) -> Option<std::process::Output> {
    use std::io::Write;
    let full = std::fs::File::create("/dev/full").ok()?;
    let mut child = std::process::Command::new(env!("CARGO_BIN_EXE_trp"))
        .args(args)
        .current_dir(root())
        .stdin(std::process::Stdio::piped())
        .stdout(full)
        .stderr(std::process::Stdio::piped())
        .spawn()
        .expect("spawn trp");
    // `check` does not read stdin and may be gone before this write.
    let _ = child.stdin.take().expect("stdin").write_all(input);
    Some(child.wait_with_output().expect("wait"))
}

#[test]
fn fmt_and_check_fail_when_stdout_cannot_be_written() {
    let runs: [(&[&str], &[u8]); 3] = [
        (&["fmt", "-"], UNFORMATTED.as_bytes()),
        (&["fmt", "--check", "-"], UNFORMATTED.as_bytes()),
        (
            &[
                "check",
                "--message-format",
                "json",
                "tests/diagnostics/e0102_unknown_predicate.trp",
            ],
            b"",
        ),
    ];
    for (args, input) in runs {
        let Some(out) = to_dev_full(args, input) else {
            return;
        };
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(1), "{args:?}: {stderr}");
        assert!(stderr.contains("cannot write standard output"), "{stderr}");
        assert!(!stderr.contains("panicked"), "{stderr}");
    }
}
