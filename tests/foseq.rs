//! End-to-end: `trp learn --sequences` (FOSeq) on a file of goto sequences: the grammar on
//! stdout, the summary on stderr, errors naming file, line and column, and deterministic output.

use crate::support::{root, trp};

fn goto_file() -> String {
    root()
        .join("tests/data/foseq/goto.txt")
        .to_str()
        .expect("utf-8 repository path")
        .to_owned()
}

#[test]
fn learns_the_paper_rules_from_goto_sequences() {
    let file = goto_file();
    let run = trp(&["learn", "--sequences", &file]);
    let stderr = String::from_utf8_lossy(&run.stderr);
    assert!(run.status.success(), "trp learn failed: {stderr}");
    insta::assert_snapshot!(String::from_utf8_lossy(&run.stdout), @r"
    grammar task {
        R1 -> orient(turn_left) wander(go_fwd).
        R2 -> orient(turn_right) wander(go_fwd).
        S ->
            R1 wander(turn_left) wander(go_fwd) R2 R1 R2 wander(turn_right) wander(go_fwd) in_goal(nil).
        S -> wander(turn_right) wander(go_fwd) R1 wander(turn_left) R1 in_goal(nil).
        S -> R2 wander(turn_left) wander(go_fwd) R2 in_goal(nil).
    }
    ");
    let summary = stderr.replace(&file, "goto.txt");
    insta::assert_snapshot!(summary, @r"
    goto.txt: 3 sequences, 28 items, 6 distinct terms
      line 4: 13 items, 2 rule(s), size 13, eval 1.687 of 3
      line 5: 8 items, 1 rule(s), size 8, eval 0.808 of 3
      line 6: 7 items, 1 rule(s), size 7, eval 0.879 of 3
    kept the best 3: line 4, line 6, line 5
    grammar: 2 rule(s), eval 1.687 of 3; covers at least half of 3 of 3 sequences
    written: 2 rule(s) some parse uses (0 unused dropped), 3 start rule(s)
    ");
    let again = trp(&["learn", "--sequences", &file]);
    assert_eq!(run.stdout, again.stdout, "same input, same grammar");
}

#[test]
fn writes_the_grammar_to_a_file() {
    let dir = tempfile::tempdir().expect("temp dir");
    let out = dir.path().join("goto.grammar");
    let out = out.to_str().expect("utf-8 temp path");
    let file = goto_file();
    let run = trp(&["learn", "--sequences", &file, "-o", out, "--keep-best", "1"]);
    assert!(
        run.status.success(),
        "{}",
        String::from_utf8_lossy(&run.stderr)
    );
    assert!(run.stdout.is_empty());
    let text = std::fs::read_to_string(out).expect("grammar written");
    assert!(text.starts_with("grammar task {\n    R1 -> "), "{text}");
    assert!(text.contains("\n    S -> "), "{text}");
    // The block checks against the TRPs it names: examples/nav's orient and wander.
    for f in ["orient.trp", "wander.trp"] {
        std::fs::copy(root().join("examples/nav").join(f), dir.path().join(f)).expect("copy");
    }
    let program = dir.path().join("task.trp");
    std::fs::write(
        &program,
        format!("use orient::orient;\nuse wander::wander;\n\n{text}"),
    )
    .expect("write program");
    let check = trp(&["check", program.to_str().expect("utf-8 temp path")]);
    assert!(
        check.status.success(),
        "{}",
        String::from_utf8_lossy(&check.stderr)
    );
}

#[test]
fn bad_terms_name_line_and_column() {
    let dir = tempfile::tempdir().expect("temp dir");
    let path = dir.path().join("bad.txt");
    std::fs::write(&path, "orient(turn_left) wander(go_fwd\n\n# fine\nok x)y\n").expect("write");
    let path = path.to_str().expect("utf-8 temp path");
    let run = trp(&["learn", "--sequences", path]);
    assert_eq!(run.status.code(), Some(1));
    assert!(run.stdout.is_empty());
    let stderr = String::from_utf8_lossy(&run.stderr).replace(path, "bad.txt");
    insta::assert_snapshot!(stderr, @r"
    error: bad.txt:1:32: term `wander(go_fwd`: missing `)`
    error: bad.txt:4:5: term `x)y`: unexpected `)` after the name
    ");
}

#[test]
fn empty_and_missing_inputs_are_errors() {
    let dir = tempfile::tempdir().expect("temp dir");
    let path = dir.path().join("empty.txt");
    std::fs::write(&path, "# nothing\n\n").expect("write");
    let path = path.to_str().expect("utf-8 temp path");
    let run = trp(&["learn", "--sequences", path]);
    assert_eq!(run.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&run.stderr).contains("no sequences"));
    let run = trp(&["learn", "--sequences", "/nonexistent/seqs.txt"]);
    assert_eq!(run.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&run.stderr).contains("/nonexistent/seqs.txt"));
    let run = trp(&["learn", "--sequences", path, "--min-support", "1"]);
    assert_eq!(run.status.code(), Some(2), "t below 2 is a usage error");
}

/// A goto demonstration recorded in the simulator, abstracted, labelled with the basic TRPs
/// of examples/nav (run by the interpreter) and given to FOSeq.
#[test]
fn goto_demonstrations_become_sequences_and_a_grammar() {
    let dir = tempfile::tempdir().expect("temp dir");
    let raw = dir.path().join("raw");
    let raw_s = raw.to_str().expect("utf-8 temp path");
    let rec = trp(&[
        "record",
        "--world",
        "examples/worlds/rooms_doors.yaml",
        "--demo",
        "goto",
        "--episodes",
        "2",
        "--seed",
        "3",
        "-o",
        raw_s,
    ]);
    assert!(
        rec.status.success(),
        "{}",
        String::from_utf8_lossy(&rec.stderr)
    );
    let mut traces = Vec::new();
    for k in 0..2 {
        let input = raw.join(format!("episode-00{k}.jsonl"));
        let output = raw.join(format!("episode-00{k}.hl.jsonl"));
        let a = trp(&[
            "abstract",
            input.to_str().expect("utf-8"),
            "-o",
            output.to_str().expect("utf-8"),
        ]);
        assert!(a.status.success(), "{}", String::from_utf8_lossy(&a.stderr));
        traces.push(output.to_str().expect("utf-8").to_owned());
    }
    let seq = dir.path().join("goto.seq");
    let seq_s = seq.to_str().expect("utf-8");
    let mut args = vec!["learn", "--traces"];
    args.extend(traces.iter().map(String::as_str));
    args.extend([
        "--from",
        "examples/nav/goto.trp",
        "--use",
        "orient,wander",
        "--goal-of",
        "goto",
        "-o",
        seq_s,
    ]);
    let l = trp(&args);
    let stderr = String::from_utf8_lossy(&l.stderr);
    assert!(l.status.success(), "{stderr}");
    // One summary line per trace, naming how each step was explained.
    assert_eq!(
        stderr
            .lines()
            .filter(|l| l.contains(" steps: orient "))
            .count(),
        2,
        "{stderr}"
    );
    let text = std::fs::read_to_string(&seq).expect("sequences written");
    let lines: Vec<&str> = text.lines().filter(|l| !l.starts_with('#')).collect();
    assert_eq!(lines.len(), 2, "{text}");
    for line in &lines {
        let terms: Vec<&str> = line.split(' ').collect();
        // The teacher reached the goal; runs are collapsed.
        assert_eq!(terms.last(), Some(&"in_goal(nil)"), "{line}");
        assert!(terms.windows(2).all(|w| w[0] != w[1]), "{line}");
        assert!(terms.iter().any(|t| t.starts_with("wander(")), "{line}");
        assert!(terms.iter().any(|t| t.starts_with("orient(")), "{line}");
    }
    let g = trp(&["learn", "--sequences", seq_s]);
    assert!(g.status.success(), "{}", String::from_utf8_lossy(&g.stderr));
    let grammar = String::from_utf8_lossy(&g.stdout);
    assert!(
        grammar.starts_with("grammar task {\n    R1 -> "),
        "{grammar}"
    );
    // Deterministic from recording to grammar.
    let again = trp(&args);
    assert!(again.status.success());
    assert_eq!(std::fs::read_to_string(&seq).expect("rewritten"), text);
}

#[test]
fn traces_mode_names_a_missing_trp() {
    let run = trp(&[
        "learn",
        "--traces",
        "tests/data/perception/high_level.jsonl",
        "--from",
        "examples/nav/goto.trp",
        "--use",
        "orient,sidestep",
        "--goal-of",
        "goto",
    ]);
    assert_eq!(run.status.code(), Some(1));
    let stderr = String::from_utf8_lossy(&run.stderr);
    assert!(stderr.contains("no TRP named `sidestep`"), "{stderr}");
}
