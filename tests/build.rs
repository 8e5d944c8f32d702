//! `trp build`: one standalone controller is built (the one cargo build of this test), then
//! fed a recorded raw trace and FR079's CARMEN log on stdin; line for line, its actions and
//! rule chains are those of `trp tick` on the states `trp abstract` makes of the same input.

use crate::support::{real_data, trp};
use std::io::{Read, Write};
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};

/// (action, chain of (TRP, rule), no_rule) of each output line.
type Decided = Vec<(String, Vec<(String, u64)>, bool)>;

fn decided(jsonl: &str) -> Decided {
    jsonl
        .lines()
        .map(|l| {
            let v: serde_json::Value = serde_json::from_str(l).expect("a JSON line");
            let chain = v["chain"]
                .as_array()
                .expect("a chain")
                .iter()
                .map(|f| {
                    (
                        f["trp"].as_str().expect("trp").to_string(),
                        f["rule"].as_u64().expect("rule"),
                    )
                })
                .collect();
            (
                v["action"].as_str().expect("action").to_string(),
                chain,
                v["no_rule"].as_bool().expect("no_rule"),
            )
        })
        .collect()
}

fn ok(out: &std::process::Output, what: &str) -> String {
    assert!(
        out.status.success(),
        "{what}: {}\n{}",
        out.status,
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8(out.stdout.clone()).expect("UTF-8")
}

/// Run the controller on `input`, with `args`.
fn control(bin: &Path, args: &[&str], input: &[u8]) -> String {
    let mut child = Command::new(bin)
        .args(args)
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("run the controller");
    let mut stdin = child.stdin.take().expect("stdin");
    let input = input.to_vec();
    let writer = std::thread::spawn(move || stdin.write_all(&input));
    let out = child.wait_with_output().expect("controller output");
    writer.join().expect("writer").expect("write stdin");
    ok(&out, "the controller")
}

/// `trp tick` on the abstraction of `input` (a raw trace or CARMEN log).
fn ticked(input: &Path, extra: &[&str], dir: &Path) -> Decided {
    let hl = dir.join("hl.jsonl");
    let mut args = vec![
        "abstract",
        input.to_str().expect("path"),
        "-o",
        hl.to_str().expect("path"),
    ];
    args.extend(extra);
    ok(&trp(&args), "trp abstract");
    let out = trp(&[
        "tick",
        "examples/nav/goto.trp",
        "--trp",
        "goto",
        "--states",
        hl.to_str().expect("path"),
    ]);
    decided(&ok(&out, "trp tick"))
}

#[test]
fn a_built_controller_decides_as_trp_tick_on_a_trace_and_on_fr079() {
    let tmp = tempfile::tempdir().expect("tempdir");
    // Kept between runs (under target/tmp), so a second run rebuilds only the controller.
    let target = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("trp-build");
    let bin = tmp.path().join("goto-controller");
    let out = trp(&[
        "build",
        "examples/nav/goto.trp",
        "--trp",
        "goto",
        "-o",
        bin.to_str().expect("path"),
        "--target-dir",
        target.to_str().expect("path"),
    ]);
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "trp build: {}\n{err}", out.status);
    assert!(err.contains("built "), "{err}");

    // A recorded raw trace: a goto episode in the office world.
    let raw = tmp.path().join("raw.jsonl");
    let sim = trp(&[
        "sim",
        "--world",
        "examples/worlds/office.yaml",
        "--program",
        "examples/nav/goto.trp",
        "--trp",
        "goto",
        "--seed",
        "3",
        "--ticks",
        "300",
        "--trace",
        raw.to_str().expect("path"),
    ]);
    // 3: the episode ended without reaching the goal, which is fine for a trace.
    assert!(
        matches!(sim.status.code(), Some(0 | 3)),
        "trp sim: {}\n{}",
        sim.status,
        String::from_utf8_lossy(&sim.stderr)
    );
    let text = std::fs::read(&raw).expect("the trace");
    let expected = ticked(&raw, &[], tmp.path());
    let got = decided(&control(&bin, &["--explain"], &text));
    let records = String::from_utf8_lossy(&text).lines().count();
    assert!(records > 100, "{records} records");
    assert_eq!(got.len(), records);
    assert_eq!(got, expected);
    // Without --explain the lines carry no chain, the same actions.
    let plain = control(&bin, &[], &text);
    assert!(!plain.contains("\"chain\""));
    assert_eq!(plain.lines().count(), records);

    // FR079 (real data): the first 6000 lines of the CARMEN log, with a goal 5 m ahead.
    let Some(data) = real_data() else { return };
    let mut log = String::new();
    flate2::read::GzDecoder::new(
        std::fs::File::open(data.join("logs/freiburg-079-corrected.log.gz")).expect("FR079"),
    )
    .read_to_string(&mut log)
    .expect("gunzip");
    let head: String = log.lines().take(6000).flat_map(|l| [l, "\n"]).collect();
    let carmen = tmp.path().join("fr079.log");
    std::fs::write(&carmen, &head).expect("write");
    let expected = ticked(&carmen, &["--goal", "5,0"], tmp.path());
    let got = decided(&control(
        &bin,
        &["--explain", "--goal", "5,0"],
        head.as_bytes(),
    ));
    assert!(got.len() > 1000, "{} scans", got.len());
    assert_eq!(got, expected);
}

/// The book's drawing of goto (book/src/reference/goto.svg) is what `trp compile --emit svg`
/// draws now. After a change to the layout or to examples/nav, regenerate it with
/// `trp compile examples/nav/goto.trp --emit svg --trp goto -o book/src/reference/goto.svg`.
#[test]
fn the_books_drawing_of_goto_is_current() {
    let out = trp(&[
        "compile",
        "examples/nav/goto.trp",
        "--emit",
        "svg",
        "--trp",
        "goto",
    ]);
    let svg = ok(&out, "trp compile --emit svg");
    assert!(svg.starts_with("<svg ") && svg.ends_with("</svg>\n"));
    let book = std::fs::read_to_string(crate::support::root().join("book/src/reference/goto.svg"))
        .expect("the book's goto.svg");
    assert!(
        svg == book,
        "book/src/reference/goto.svg is stale: regenerate it (see this test's comment)"
    );
}
