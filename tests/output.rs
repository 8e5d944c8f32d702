//! End-to-end tests of output safety: standard output that fails is an error, never a panic;
//! a broken pipe ends the run quietly; an existing output survives a failing run; an output
//! may not be an input; bad option values are usage errors.

use crate::support::{root, trp};
use std::fs;
use std::path::Path;
use std::process::{Command, Output, Stdio};

const WORLD: &str = "examples/worlds/office.yaml";
const GOOD: &str = "tests/data/perception/good.jsonl";
const PROGRAM: &str = "examples/nav/goto.trp";

fn stderr(out: &Output) -> String {
    String::from_utf8_lossy(&out.stderr).into_owned()
}

fn path(p: &Path) -> &str {
    p.to_str().expect("UTF-8 path")
}

/// Run trp with standard output on `/dev/full` (every write fails with ENOSPC).
fn to_dev_full(args: &[&str]) -> Option<Output> {
    let full = fs::OpenOptions::new().write(true).open("/dev/full").ok()?;
    Some(
        Command::new(env!("CARGO_BIN_EXE_trp"))
            .args(args)
            .current_dir(root())
            .stdin(Stdio::null())
            .stdout(full)
            .output()
            .expect("run trp"),
    )
}

/// A copy of the good raw trace in `dir`.
fn copy_of_good(dir: &Path, name: &str) -> std::path::PathBuf {
    let p = dir.join(name);
    fs::copy(root().join(GOOD), &p).expect("copy");
    p
}

#[test]
fn a_full_standard_output_is_an_error_not_a_panic() {
    let dir = tempfile::tempdir().expect("tempdir");
    let rec = dir.path().join("rec");
    let rec = path(&rec);
    let commands: Vec<Vec<&str>> = vec![
        vec!["explain", "E0001"],
        vec!["demo"],
        vec!["--help"],
        vec!["--version"],
        vec!["render", GOOD, "-o", "-"],
        vec!["abstract", GOOD, "-o", "-"],
        vec!["sim", "--world", WORLD, "--demo", "wander", "--ticks", "5"],
        vec![
            "record",
            "--world",
            WORLD,
            "--demo",
            "wander",
            "--episodes",
            "1",
            "--ticks",
            "5",
            "-o",
            rec,
        ],
    ];
    for args in commands {
        let Some(out) = to_dev_full(&args) else {
            eprintln!("skipping: no /dev/full");
            return;
        };
        let err = stderr(&out);
        assert_eq!(out.status.code(), Some(1), "{args:?}: {err}");
        assert!(!err.contains("panicked"), "{args:?}: {err}");
        assert!(
            err.contains("error: cannot write standard output: "),
            "{args:?}: {err}"
        );
    }
}

/// When the reader of a pipe goes away, trp stops quietly with 141 (128 + SIGPIPE).
#[test]
fn a_broken_pipe_ends_the_run_quietly() {
    let dir = tempfile::tempdir().expect("tempdir");
    let trace = dir.path().join("long.jsonl");
    let out = trp(&[
        "sim",
        "--world",
        WORLD,
        "--demo",
        "wander",
        "--ticks",
        "300",
        "--trace",
        path(&trace),
    ]);
    assert_eq!(out.status.code(), Some(0), "{}", stderr(&out));
    // Every tick's scan is drawn: megabytes of SVG, far more than a pipe holds.
    let mut child = Command::new(env!("CARGO_BIN_EXE_trp"))
        .args(["render", path(&trace), "--every", "1", "-o", "-"])
        .current_dir(root())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("spawn trp");
    drop(child.stdout.take());
    let out = child.wait_with_output().expect("wait");
    assert_eq!(out.status.code(), Some(141), "{}", stderr(&out));
    assert_eq!(stderr(&out), "");
}

#[test]
fn abstract_keeps_an_existing_output_when_the_input_is_bad() {
    let dir = tempfile::tempdir().expect("tempdir");
    let keep = copy_of_good(dir.path(), "keep.jsonl");
    let before = fs::read(&keep).expect("read");
    let bad = dir.path().join("bad.jsonl");
    fs::write(&bad, "{\"t\":\"bad\"}\n").expect("write");
    let out = trp(&["abstract", path(&bad), "-o", path(&keep)]);
    assert_eq!(out.status.code(), Some(1), "{}", stderr(&out));
    assert_eq!(fs::read(&keep).expect("read"), before);
    // No temporary file is left behind.
    assert_eq!(fs::read_dir(dir.path()).expect("ls").count(), 2);
    // A good run replaces it, keeping its permissions.
    let out = trp(&["abstract", GOOD, "-o", path(&keep)]);
    assert_eq!(out.status.code(), Some(0), "{}", stderr(&out));
    assert!(fs::read_to_string(&keep)
        .expect("read")
        .starts_with("{\"t\":"));
    assert_ne!(fs::read(&keep).expect("read"), before);
    assert_eq!(fs::read_dir(dir.path()).expect("ls").count(), 2);
}

#[test]
fn an_output_that_is_a_hard_link_to_the_input_is_refused() {
    let dir = tempfile::tempdir().expect("tempdir");
    let orig = copy_of_good(dir.path(), "orig.jsonl");
    let link = dir.path().join("link.jsonl");
    fs::hard_link(&orig, &link).expect("hard link");
    let before = fs::read(&orig).expect("read");
    let out = trp(&["abstract", path(&orig), "-o", path(&link)]);
    assert_eq!(out.status.code(), Some(1), "{}", stderr(&out));
    assert!(stderr(&out).contains("is the input"), "{}", stderr(&out));
    assert_eq!(fs::read(&orig).expect("read"), before);
}

#[test]
fn render_cannot_write_over_its_trace() {
    let dir = tempfile::tempdir().expect("tempdir");
    let r = copy_of_good(dir.path(), "r.jsonl");
    let before = fs::read(&r).expect("read");
    let out = trp(&["render", path(&r), "-o", path(&r)]);
    assert_eq!(out.status.code(), Some(1), "{}", stderr(&out));
    assert!(stderr(&out).contains("is the input"), "{}", stderr(&out));
    assert_eq!(fs::read(&r).expect("read"), before);
    // A failing render leaves an existing SVG alone.
    let svg = dir.path().join("old.svg");
    fs::write(&svg, "<svg/>").expect("write");
    let out = trp(&["render", path(&r), "--tick", "100000", "-o", path(&svg)]);
    assert_eq!(out.status.code(), Some(1), "{}", stderr(&out));
    assert_eq!(fs::read_to_string(&svg).expect("read"), "<svg/>");
}

#[test]
fn sim_touches_its_trace_only_once_the_program_is_good() {
    let dir = tempfile::tempdir().expect("tempdir");
    let trace = copy_of_good(dir.path(), "s.jsonl");
    let before = fs::read(&trace).expect("read");
    let bad = dir.path().join("bad.trp");
    fs::write(&bad, "trp goto(S: State) -> Action { bogus. }\n").expect("write");
    for (program, name) in [(path(&bad), "goto"), (PROGRAM, "nosuch")] {
        let out = trp(&[
            "sim",
            "--world",
            WORLD,
            "--program",
            program,
            "--trp",
            name,
            "--trace",
            path(&trace),
        ]);
        assert_eq!(out.status.code(), Some(1), "{}", stderr(&out));
        assert_eq!(fs::read(&trace).expect("read"), before, "{program} {name}");
    }
    assert_eq!(fs::read_dir(dir.path()).expect("ls").count(), 2);
}

#[test]
fn sim_and_teleop_cannot_write_over_the_world() {
    let dir = tempfile::tempdir().expect("tempdir");
    let world = dir.path().join("w.yaml");
    fs::copy(root().join(WORLD), &world).expect("copy");
    let before = fs::read(&world).expect("read");
    let out = trp(&[
        "sim",
        "--world",
        path(&world),
        "--demo",
        "wander",
        "--ticks",
        "3",
        "--trace",
        path(&world),
    ]);
    assert_eq!(out.status.code(), Some(1), "{}", stderr(&out));
    assert!(stderr(&out).contains("--trace"), "{}", stderr(&out));
    assert!(stderr(&out).contains("is the input"), "{}", stderr(&out));
    let out = trp(&["teleop", "--world", path(&world), "-o", path(&world)]);
    assert_eq!(out.status.code(), Some(1), "{}", stderr(&out));
    assert!(stderr(&out).contains("is the input"), "{}", stderr(&out));
    assert_eq!(fs::read(&world).expect("read"), before);
}

#[test]
fn teleop_without_a_terminal_leaves_its_output_alone() {
    let dir = tempfile::tempdir().expect("tempdir");
    let t = copy_of_good(dir.path(), "t.jsonl");
    let before = fs::read(&t).expect("read");
    // trp() pipes standard output, so there is no terminal to draw on.
    let out = trp(&["teleop", "--world", WORLD, "-o", path(&t)]);
    assert_eq!(out.status.code(), Some(1), "{}", stderr(&out));
    assert!(
        stderr(&out).contains("trp teleop needs an interactive terminal"),
        "{}",
        stderr(&out)
    );
    assert_eq!(fs::read(&t).expect("read"), before);
    assert_eq!(fs::read_dir(dir.path()).expect("ls").count(), 1);
}

#[test]
fn write_errors_name_the_file() {
    if !Path::new("/dev/full").exists() {
        eprintln!("skipping: no /dev/full");
        return;
    }
    for args in [
        vec![
            "sim",
            "--world",
            WORLD,
            "--demo",
            "wander",
            "--ticks",
            "5",
            "--trace",
            "/dev/full",
        ],
        vec!["abstract", GOOD, "-o", "/dev/full"],
        vec!["render", GOOD, "-o", "/dev/full"],
    ] {
        let out = trp(&args);
        assert_eq!(out.status.code(), Some(1), "{args:?}");
        assert!(
            stderr(&out).contains("cannot write /dev/full: "),
            "{args:?}: {}",
            stderr(&out)
        );
    }
}

#[test]
fn record_and_sim_write_complete_traces_and_no_temporary_files() {
    let dir = tempfile::tempdir().expect("tempdir");
    let rec = dir.path().join("rec");
    let out = trp(&[
        "record",
        "--world",
        WORLD,
        "--demo",
        "wander",
        "--episodes",
        "2",
        "--ticks",
        "5",
        "-o",
        path(&rec),
    ]);
    assert_eq!(out.status.code(), Some(0), "{}", stderr(&out));
    let mut names: Vec<String> = fs::read_dir(&rec)
        .expect("ls")
        .map(|e| e.expect("entry").file_name().to_string_lossy().into_owned())
        .collect();
    names.sort();
    assert_eq!(names, ["episode-000.jsonl", "episode-001.jsonl"]);
    let trace = fs::read_to_string(rec.join("episode-000.jsonl")).expect("read");
    assert!(trace.lines().count() >= 5, "{trace}");
}

/// Bad numbers are usage errors (exit 2) that name the option.
#[test]
fn bad_option_values_are_usage_errors() {
    for (option, value) in [
        ("--v-threshold", "nan"),
        ("--v-threshold", "inf"),
        ("--w-threshold-deg", "NaN"),
        ("--window", "-1"),
        ("--window", "inf"),
        ("--rear-distance", "-inf"),
        ("--flaser-range-max", "nan"),
        ("--flaser-range-max", "0"),
        ("--flaser-range-max", "0.02"),
    ] {
        let out = trp(&["abstract", GOOD, "-o", "-", option, value]);
        assert_eq!(
            out.status.code(),
            Some(2),
            "{option} {value}: {}",
            stderr(&out)
        );
        assert!(
            stderr(&out).contains(&format!("{option} must be a finite number")),
            "{}",
            stderr(&out)
        );
    }
    let out = trp(&[
        "abstract",
        "tests/data/perception/good.log",
        "-o",
        "-",
        "--flaser-range-max",
        "30",
    ]);
    assert_eq!(out.status.code(), Some(0), "{}", stderr(&out));
}

#[test]
fn standard_input_is_not_an_input_file() {
    for args in [
        vec!["abstract", "-", "-o", "-"],
        vec!["render", "-", "-o", "-"],
    ] {
        let out = trp(&args);
        assert_eq!(out.status.code(), Some(2), "{args:?}");
        assert!(
            stderr(&out).contains("reading standard input is not supported"),
            "{}",
            stderr(&out)
        );
    }
}

/// `trp fmt` on one name of a hard-linked file changes the text every name sees.
#[cfg(unix)]
#[test]
fn fmt_keeps_hard_links() {
    let dir = tempfile::tempdir().expect("tempdir");
    let h1 = dir.path().join("h1.trp");
    let h2 = dir.path().join("h2.trp");
    fs::write(&h1, "trp a(S: State) -> Action {   stop. }\n").expect("write");
    fs::hard_link(&h1, &h2).expect("hard link");
    let out = trp(&["fmt", path(&h2)]);
    assert_eq!(out.status.code(), Some(0), "{}", stderr(&out));
    let text = fs::read_to_string(&h1).expect("read");
    assert_eq!(text, fs::read_to_string(&h2).expect("read"));
    assert!(text.contains("\n    stop.\n"), "{text}");
    assert_eq!(fs::read_dir(dir.path()).expect("ls").count(), 2);
}

/// tick over many states into a pipe whose reader is gone: quiet, 141.
#[test]
fn tick_into_a_broken_pipe_ends_quietly() {
    let dir = tempfile::tempdir().expect("tempdir");
    let states = dir.path().join("states.jsonl");
    let state = r#"{"robot":{"x":1.0,"y":2.0,"theta":0.0},"rear":false,"goal":{"x":5.0,"y":5.0},"landmarks":[]}"#;
    fs::write(&states, format!("{state}\n").repeat(5000)).expect("write");
    let mut child = Command::new(env!("CARGO_BIN_EXE_trp"))
        .args(["tick", PROGRAM, "--trp", "goto", "--states", path(&states)])
        .current_dir(root())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("spawn trp");
    drop(child.stdout.take());
    let out = child.wait_with_output().expect("wait");
    assert_eq!(out.status.code(), Some(141), "{}", stderr(&out));
    assert_eq!(stderr(&out), "");
}

#[test]
fn a_closed_standard_error_is_not_a_panic() {
    // std's eprintln! panics (exit 101) when stderr is a closed pipe; the CLI's messages must
    // be dropped instead and the exit code must still say what happened.
    let dir = tempfile::tempdir().expect("temp dir");
    let bad = dir.path().join("bad.jsonl");
    fs::write(&bad, "{\"t\":0}\n").expect("write input");
    let out = dir.path().join("out.jsonl");
    let mut child = Command::new(env!("CARGO_BIN_EXE_trp"))
        .args(["abstract", path(&bad), "-o", path(&out)])
        .current_dir(root())
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .expect("run trp");
    drop(child.stderr.take()); // the reader goes away before trp writes its error
    let status = child.wait().expect("wait for trp");
    assert_eq!(
        status.code(),
        Some(1),
        "bad input with a closed stderr: {status:?}"
    );
}
