//! `trp learn` end to end: wander learned from a high-level trace written here (the paper's
//! labels with 5% noise), printed through the canonical printer with the learned docs, passing
//! `trp check`; errors for bad example files and targets name the file, line and field.

use crate::support::{trp, write_wander_trace as write_trace};
use rand::{Rng, SeedableRng};
use std::fmt::Write as _;

/// Runs `trp ARGS`, expecting exit 1 and `expected` in the error message.
fn learn_fails_with(args: &[&str], expected: &str) {
    let run = trp(args);
    assert_eq!(run.status.code(), Some(1));
    let stderr = String::from_utf8_lossy(&run.stderr);
    assert!(stderr.contains(expected), "{stderr}");
}

#[test]
fn learns_wander_from_a_trace_and_the_output_checks() {
    let dir = tempfile::tempdir().unwrap();
    let trace = dir.path().join("wander_demo.jsonl");
    write_trace(&trace, 1_617, 5, true);
    let out = dir.path().join("wander.trp");
    let run = trp(&[
        "learn",
        "examples/nav/wander.trp",
        "--examples",
        trace.to_str().unwrap(),
        "-o",
        out.to_str().unwrap(),
    ]);
    let stderr = String::from_utf8_lossy(&run.stderr);
    assert!(run.status.success(), "{stderr}");
    let text = std::fs::read_to_string(&out).unwrap();
    insta::assert_snapshot!("learned_wander", text);
    insta::assert_snapshot!("learned_wander_summary", stderr);
    let check = trp(&["check", out.to_str().unwrap()]);
    assert!(
        check.status.success(),
        "{}",
        String::from_utf8_lossy(&check.stderr)
    );
    // Learning again from the learned program replaces the learned docs, not adds to them.
    let again = dir.path().join("again.trp");
    let run = trp(&[
        "learn",
        out.to_str().unwrap(),
        "--examples",
        trace.to_str().unwrap(),
        "-o",
        again.to_str().unwrap(),
    ]);
    assert!(run.status.success());
    assert_eq!(std::fs::read_to_string(&again).unwrap(), text);
}

#[test]
fn a_bad_example_record_names_file_line_and_field() {
    let dir = tempfile::tempdir().unwrap();
    let trace = dir.path().join("bad.jsonl");
    write_trace(&trace, 3, 1, true);
    let mut text = std::fs::read_to_string(&trace).unwrap();
    text.push_str(r#"{"t":1,"state":{"robot":{"x":0,"y":0,"theta":0},"rear":false,"goal":null,"landmarks":[]},"action":"fly"}"#);
    text.push('\n');
    std::fs::write(&trace, text).unwrap();
    learn_fails_with(
        &[
            "learn",
            "examples/nav/wander.trp",
            "--examples",
            trace.to_str().unwrap(),
        ],
        "bad.jsonl:4: field 'action'",
    );
}

#[test]
fn a_goal_answer_is_not_a_demonstrated_action() {
    let dir = tempfile::tempdir().unwrap();
    let trace = dir.path().join("nil.jsonl");
    std::fs::write(
        &trace,
        "{\"t\":0,\"state\":{\"robot\":{\"x\":0,\"y\":0,\"theta\":0},\"rear\":false,\"goal\":null,\"landmarks\":[]},\"action\":\"nil\"}\n",
    )
    .unwrap();
    learn_fails_with(
        &[
            "learn",
            "examples/nav/wander.trp",
            "--examples",
            trace.to_str().unwrap(),
        ],
        "nil.jsonl:1: field 'action': action `nil` is not one `wander` may answer",
    );
}

#[test]
fn an_unknown_target_lists_the_blocks() {
    let dir = tempfile::tempdir().unwrap();
    let trace = dir.path().join("t.jsonl");
    write_trace(&trace, 3, 1, true);
    learn_fails_with(
        &[
            "learn",
            "examples/nav/wander.trp",
            "--target",
            "orient",
            "--examples",
            trace.to_str().unwrap(),
        ],
        "examples/nav/wander.trp has no `learn orient` block (it has `wander`)",
    );
}

#[test]
fn a_mode_that_never_holds_names_its_entry() {
    let dir = tempfile::tempdir().unwrap();
    let trace = dir.path().join("t.jsonl");
    // `rear` is false in every state written here.
    write_trace(&trace, 200, 1, false);
    learn_fails_with(
        &[
            "learn",
            "examples/nav/wander.trp",
            "--examples",
            trace.to_str().unwrap(),
        ],
        "examples/nav/wander.trp:28: body `rear` holds in no example",
    );
}

#[test]
fn learns_a_concept_from_labelled_snapshots() {
    let dir = tempfile::tempdir().unwrap();
    let program = dir.path().join("zone.trp");
    std::fs::write(
        &program,
        "use nav::{State, Landmark, Meters, Radians, closest_obst};\n\n\
         enum Zone { obstacle, obstacle_free }\n\n\
         // Kept as it is: only the rules are learned.\n\
         /// What is in front of the robot.\n\
         concept front_zone(S: State) -> Zone {\n    obstacle_free.\n}\n\n\
         learn front_zone {\n    head front_zone(+State) -> #Zone;\n    \
         body closest_obst(+State, -Landmark, -Meters, -Radians);\n    compare Meters;\n    \
         set noise = 0.05, minpos = 5;\n}\n",
    )
    .unwrap();
    let snaps = dir.path().join("snaps.jsonl");
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(11);
    let mut out = String::new();
    for _ in 0..1_000 {
        let d: f64 = (rng.gen_range(0.1..1.5f64) * 1e4).round() / 1e4;
        let mut near = d <= 0.49;
        if rng.gen_bool(0.03) {
            near = !near;
        }
        let label = if near { "obstacle" } else { "obstacle_free" };
        writeln!(
            out,
            r#"{{"state":{{"robot":{{"x":0.0,"y":0.0,"theta":0.0}},"rear":false,"goal":null,"landmarks":[{{"dist":{d},"angle":0.1,"attr":1.0,"kind":"wall"}}]}},"label":"{label}"}}"#
        )
        .unwrap();
    }
    std::fs::write(&snaps, out).unwrap();
    let run = trp(&[
        "learn",
        program.to_str().unwrap(),
        "--examples",
        snaps.to_str().unwrap(),
    ]);
    let stderr = String::from_utf8_lossy(&run.stderr);
    assert!(run.status.success(), "{stderr}");
    insta::assert_snapshot!("learned_front_zone", String::from_utf8_lossy(&run.stdout));
}

/// Real data: wander learned from the first 70% of the FR079 log's scans (abstracted with
/// `trp abstract`'s defaults) and ticked over the last 30%; the learned rules and the
/// agreement table `trp tick` prints are the figures the book reports. Fails under CI=true
/// without the data.
#[test]
fn wander_from_the_first_70_percent_of_fr079_ticked_on_the_rest() {
    let Some(data) = crate::support::real_data() else {
        return;
    };
    let log = data.join("logs/freiburg-079-corrected.log.gz");
    let dir = tempfile::tempdir().unwrap();
    let all = dir.path().join("fr079.jsonl");
    let run = trp(&[
        "abstract",
        log.to_str().unwrap(),
        "-o",
        all.to_str().unwrap(),
    ]);
    assert!(
        run.status.success(),
        "{}",
        String::from_utf8_lossy(&run.stderr)
    );
    let text = std::fs::read_to_string(&all).unwrap();
    let lines: Vec<&str> = text.lines().collect();
    let cut = lines.len() * 70 / 100;
    let (train_path, test_path) = (
        dir.path().join("fr079-train.jsonl"),
        dir.path().join("fr079-test.jsonl"),
    );
    std::fs::write(&train_path, lines[..cut].join("\n") + "\n").unwrap();
    std::fs::write(&test_path, lines[cut..].join("\n") + "\n").unwrap();
    let out = dir.path().join("wander.trp");
    let run = trp(&[
        "learn",
        "examples/learned/bias/wander_fr079.trp",
        "--examples",
        train_path.to_str().unwrap(),
        "-o",
        out.to_str().unwrap(),
    ]);
    assert!(
        run.status.success(),
        "{}",
        String::from_utf8_lossy(&run.stderr)
    );
    let learned = std::fs::read_to_string(&out).unwrap();
    let start = learned.find("trp wander").unwrap();
    let end = start + learned[start..].find("\n}\n").unwrap() + 3;
    let tick = |program: &str| -> String {
        let run = trp(&[
            "tick",
            "--trp",
            "wander",
            "--states",
            test_path.to_str().unwrap(),
            program,
        ]);
        assert!(
            run.status.success(),
            "{}",
            String::from_utf8_lossy(&run.stderr)
        );
        String::from_utf8_lossy(&run.stderr).into_owned()
    };
    let report = format!(
        "training {} scans, test {} scans\n\n{}\nlearned, on the test scans:\n{}\nhand-written examples/nav/wander.trp, on the test scans:\n{}",
        cut,
        lines.len() - cut,
        &learned[start..end],
        tick(out.to_str().unwrap()),
        tick("examples/nav/wander.trp"),
    );
    insta::assert_snapshot!("fr079_wander_agreement", report);
}
