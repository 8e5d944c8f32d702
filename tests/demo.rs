//! End-to-end: `trp demo`, the README's first command, runs every stage and says so.

use crate::support::trp;

#[test]
fn demo_runs_every_stage_and_is_deterministic() {
    let first = trp(&["demo"]);
    let stdout = String::from_utf8_lossy(&first.stdout);
    assert!(
        first.status.success(),
        "trp demo failed: {}",
        String::from_utf8_lossy(&first.stderr)
    );
    for stage in [
        "== 1. check the paper's programs",
        "checked 5 files: 0 errors, 0 warnings",
        "== 2. tick wander and goto",
        "examples/nav/goto.trp:10  goal in_goal(S).",
        "== 3. record a goto demonstration",
        "teacher in rooms_doors: \"goal\"",
        "== 4. run wander",
        "\"outcome\":\"completed\"",
        "== 5. learn front_zone and wander from demonstrations",
        "front_zone, learned:",
        "wander, learned:",
        "learned wander ",
    ] {
        assert!(stdout.contains(stage), "missing {stage:?} in:\n{stdout}");
    }
    let second = trp(&["demo"]);
    assert_eq!(
        first.stdout, second.stdout,
        "the demo is seeded: same output twice"
    );
}

#[test]
fn demo_out_writes_traces_and_pictures() {
    let dir = tempfile::tempdir().expect("temp dir");
    let out = dir.path().to_str().expect("utf-8 temp path");
    let run = trp(&["demo", "--out", out]);
    assert!(run.status.success());
    for file in [
        "demonstration.raw.jsonl",
        "demonstration.jsonl",
        "demonstration.svg",
        "wander.svg",
    ] {
        let meta = std::fs::metadata(dir.path().join(file)).expect(file);
        assert!(meta.len() > 100, "{file} is nearly empty");
    }
    let svg = std::fs::read_to_string(dir.path().join("wander.svg")).expect("svg");
    assert!(svg.starts_with("<svg") || svg.starts_with("<?xml"));
}
