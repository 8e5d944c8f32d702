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
    R1 -> orient(turn_left) wander(go_fwd)
    R2 -> orient(turn_right) wander(go_fwd)
    S -> R1 wander(turn_left) wander(go_fwd) R2 R1 R2 wander(turn_right) wander(go_fwd) in_goal(nil)
    ");
    let summary = stderr.replace(&file, "goto.txt");
    insta::assert_snapshot!(summary, @r"
    goto.txt: 3 sequences, 28 items, 6 distinct terms
      line 4: 13 items, 2 rule(s), size 13, eval 1.687 of 3
      line 5: 8 items, 1 rule(s), size 8, eval 0.808 of 3
      line 6: 7 items, 1 rule(s), size 7, eval 0.879 of 3
    kept the best 3: line 4, line 6, line 5
    grammar: 2 rule(s), eval 1.687 of 3; covers at least half of 3 of 3 sequences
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
    assert!(run.status.success(), "{}", String::from_utf8_lossy(&run.stderr));
    assert!(run.stdout.is_empty());
    let text = std::fs::read_to_string(out).expect("grammar written");
    assert!(text.starts_with("R1 -> "), "{text}");
    assert!(text.lines().last().is_some_and(|l| l.starts_with("S -> ")), "{text}");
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
