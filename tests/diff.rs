//! `trp diff` end to end: pairs of programs and what the diff says about them (insta
//! snapshots holding both programs and the output, so a review sees input and output in one
//! place), the JSON against its schema, the behavioural diff on states written here, the git
//! driver in a temporary repository, and hostile input (exit 2 with diagnostics).

use crate::support::root;
use std::fmt::Write as _;
use std::path::Path;
use std::process::{Command, Output};

const WANDER: &str = include_str!("../examples/nav/wander.trp");

/// `trp ARGS` run in `dir`, with colour left to its defaults (standard output is a pipe).
fn trp_in(dir: &Path, args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_trp"))
        .args(args)
        .current_dir(dir)
        .env_remove("NO_COLOR")
        .env_remove("CLICOLOR_FORCE")
        .output()
        .expect("run trp")
}

/// Writes the pair, runs `trp diff old.trp new.trp EXTRA...`, and lays out both programs
/// and the result for a snapshot.
fn pair(old: &str, new: &str, extra: &[&str]) -> (String, Option<i32>) {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("old.trp"), old).unwrap();
    std::fs::write(dir.path().join("new.trp"), new).unwrap();
    let mut args = vec!["diff", "old.trp", "new.trp"];
    args.extend(extra);
    let out = trp_in(dir.path(), &args);
    let code = out.status.code();
    let mut s = String::new();
    let _ = write!(
        s,
        "----- OLD\n{old}----- NEW\n{new}----- EXIT {}\n----- STDOUT\n{}",
        code.map_or("signal".to_string(), |c| c.to_string()),
        String::from_utf8_lossy(&out.stdout)
    );
    let stderr = String::from_utf8_lossy(&out.stderr);
    if !stderr.is_empty() {
        let _ = write!(s, "----- STDERR\n{stderr}");
    }
    (s, code)
}

fn replace_once(text: &str, from: &str, to: &str) -> String {
    assert!(text.contains(from), "fixture lost {from:?}");
    text.replacen(from, to, 1)
}

const GO_FWD: &str = "    go_fwd :- front_zone(S) = obstacle_free.\n";
const TURN_RIGHT: &str = "    turn_right :- front_zone(S) = obstacle.\n";

#[test]
fn reordered_rules_say_which_states_the_move_changes() {
    // go_fwd moves below turn_left: turn_left now wins where both apply.
    let new = replace_once(
        &replace_once(WANDER, GO_FWD, ""),
        TURN_RIGHT,
        &format!("{GO_FWD}{TURN_RIGHT}"),
    );
    let (s, code) = pair(WANDER, &new, &[]);
    assert_eq!(code, Some(1));
    assert!(s.contains("moved"), "{s}");
    insta::assert_snapshot!("reordered_rules", s);
}

#[test]
fn a_changed_threshold_shows_both_values_with_the_unit() {
    let new = replace_once(WANDER, "D <= 0.49 m", "D <= 0.52 m");
    let (s, code) = pair(WANDER, &new, &[]);
    assert_eq!(code, Some(1));
    assert!(s.contains("D <= 0.49 m  →  D <= 0.52 m"), "{s}");
    insta::assert_snapshot!("changed_threshold", s);
}

#[test]
fn a_renamed_enum_variant_is_one_rename_with_its_uses() {
    let new = WANDER.replace("obstacle_free", "clear");
    let (s, code) = pair(WANDER, &new, &[]);
    assert_eq!(code, Some(1));
    insta::assert_snapshot!("renamed_variant", s);
}

#[test]
fn a_renamed_trp_is_a_rename_not_a_removal_and_an_addition() {
    let new = WANDER
        .replace("trp wander(", "trp roam(")
        .replace("learn wander", "learn roam")
        .replace("head wander(", "head roam(");
    let (s, code) = pair(WANDER, &new, &[]);
    assert_eq!(code, Some(1));
    assert!(!s.contains("- trp wander"), "{s}");
    insta::assert_snapshot!("renamed_trp", s);
}

#[test]
fn consistently_renamed_variables_are_no_difference() {
    let new = WANDER
        .replace("(S", "(Robot")
        .replace("S)", "Robot)")
        .replace("S,", "Robot,")
        .replace(", D,", ", Dist,")
        .replace("D <=", "Dist <=")
        .replace(", A)", ", Bearing)")
        .replace("A <=", "Bearing <=");
    assert_ne!(new, WANDER);
    let (s, code) = pair(WANDER, &new, &[]);
    assert_eq!(code, Some(0), "{s}");
    insta::assert_snapshot!("renamed_variables", s);
}

#[test]
fn an_added_trp_is_shown_whole() {
    let new = format!(
        "{WANDER}\n/// Wander, but back off when something is behind.\ntrp careful(S: State) -> Action {{\n    stop :- rear(S).\n    wander.\n}}\n"
    );
    let (s, code) = pair(WANDER, &new, &[]);
    assert_eq!(code, Some(1));
    insta::assert_snapshot!("added_trp", s);
}

#[test]
fn a_change_of_layout_and_comments_only_is_no_difference() {
    let new = WANDER
        .replace(
            "enum Zone { obstacle, obstacle_free }",
            "enum Zone {\n  obstacle,   // close\n  obstacle_free\n}",
        )
        .replace(
            "/// Move through the environment without collisions.",
            "// reviewed\n/// Wander about.",
        )
        .replace(":- ", ":-\n            ");
    let (s, code) = pair(WANDER, &new, &[]);
    assert_eq!(code, Some(0), "{s}");
    insta::assert_snapshot!("layout_only", s);
}

/// The paper's wander labels with 5% noise and an obstacle behind now and then (so the bias's
/// `rear` has examples).
fn write_trace(path: &Path, n: usize, seed: u64) {
    crate::support::write_wander_trace(path, n, seed, true);
}

#[test]
fn a_learned_program_against_the_hand_written_one() {
    let dir = tempfile::tempdir().unwrap();
    let trace = dir.path().join("demo.jsonl");
    write_trace(&trace, 1_617, 5);
    let learned = dir.path().join("learned.trp");
    let run = crate::support::trp(&[
        "learn",
        "examples/nav/wander.trp",
        "--examples",
        trace.to_str().unwrap(),
        "-o",
        learned.to_str().unwrap(),
    ]);
    assert!(
        run.status.success(),
        "{}",
        String::from_utf8_lossy(&run.stderr)
    );
    let learned = std::fs::read_to_string(&learned).unwrap();
    let (s, code) = pair(WANDER, &learned, &[]);
    assert_eq!(code, Some(1));
    insta::assert_snapshot!("learned_against_hand_written", s);

    // On the demonstration's own states: how often and where the two decide differently.
    std::fs::write(dir.path().join("old.trp"), WANDER).unwrap();
    std::fs::write(dir.path().join("new.trp"), &learned).unwrap();
    let out = trp_in(
        dir.path(),
        &[
            "diff",
            "old.trp",
            "new.trp",
            "--states",
            "demo.jsonl",
            "--render",
            "pictures",
        ],
    );
    assert_eq!(out.status.code(), Some(1));
    let stdout = String::from_utf8_lossy(&out.stdout);
    insta::assert_snapshot!("learned_against_hand_written_states", stdout);
    for k in 1..=3 {
        let svg =
            std::fs::read_to_string(dir.path().join(format!("pictures/example-{k}.svg"))).unwrap();
        assert!(
            svg.starts_with("<svg") || svg.starts_with("<?xml"),
            "{svg:.80}"
        );
    }
}

/// Counts, by hand, the states of [`write_trace`] on which two thresholds of front_zone
/// disagree, and checks the behavioural diff says the same.
#[test]
fn the_behavioural_diff_counts_what_a_threshold_change_moves() {
    let dir = tempfile::tempdir().unwrap();
    let trace = dir.path().join("states.jsonl");
    write_trace(&trace, 400, 11);
    let text = std::fs::read_to_string(&trace).unwrap();
    // States whose closest landmark lies in (0.49, 0.60]: front_zone flips to obstacle.
    let mut expected = 0;
    for line in text.lines() {
        let v: serde_json::Value = serde_json::from_str(line).unwrap();
        let d = v["state"]["landmarks"][0]["dist"].as_f64().unwrap();
        if d > 0.49 && d <= 0.60 {
            expected += 1;
        }
    }
    assert!(expected > 10, "the trace should cross the band");
    let new = replace_once(WANDER, "D <= 0.49 m", "D <= 0.6 m");
    std::fs::write(dir.path().join("old.trp"), WANDER).unwrap();
    std::fs::write(dir.path().join("new.trp"), new).unwrap();
    let out = trp_in(
        dir.path(),
        &[
            "diff",
            "old.trp",
            "new.trp",
            "--states",
            "states.jsonl",
            "--format",
            "json",
        ],
    );
    assert_eq!(out.status.code(), Some(1));
    let report: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let b = &report["behaviour"];
    assert_eq!(b["states"], 400);
    assert_eq!(b["differ"], expected);
    // Every differing state went from go_fwd (free) to a turn.
    for cell in b["table"].as_array().unwrap() {
        if cell["old"] != cell["new"] {
            assert_eq!(cell["old"], "go_fwd", "{cell}");
        }
    }
    validate(&report);
}

fn validate(report: &serde_json::Value) {
    let schema_text =
        std::fs::read_to_string(root().join("book/src/reference/diff.schema.json")).unwrap();
    let schema: serde_json::Value = serde_json::from_str(&schema_text).unwrap();
    let validator = jsonschema::validator_for(&schema).expect("a valid JSON Schema");
    let errors: Vec<String> = validator
        .iter_errors(report)
        .map(|e| format!("{} at {}", e, e.instance_path))
        .collect();
    assert!(errors.is_empty(), "{errors:#?}\n{report:#}");
}

#[test]
fn the_json_output_follows_its_schema_for_every_kind_of_change() {
    // One pair with a move, a threshold, a renamed variant, a new rule, an added TRP, an
    // import, a changed learn entry.
    let new = replace_once(
        &replace_once(WANDER, GO_FWD, ""),
        TURN_RIGHT,
        &format!("{GO_FWD}{TURN_RIGHT}"),
    )
    .replace("obstacle_free", "clear")
    .replace("D <= 0.49 m", "D <= 0.52 m")
    .replace("minpos = 5", "minpos = 8")
    .replace("closest_obst, rear}", "closest_obst, rear, goal_angle}")
    .replace(
        "    turn_right :- front_zone(S) = obstacle.\n",
        "    turn_right :- front_zone(S) = obstacle.\n    stop.\n",
    ) + "\ntrp idle(S: State) -> Action {\n    stop.\n}\n";
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("old.trp"), WANDER).unwrap();
    std::fs::write(dir.path().join("new.trp"), &new).unwrap();
    let out = trp_in(
        dir.path(),
        &["diff", "old.trp", "new.trp", "--format", "json"],
    );
    assert_eq!(
        out.status.code(),
        Some(1),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let report: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    validate(&report);
    let kinds: Vec<String> = report["items"]
        .as_array()
        .unwrap()
        .iter()
        .flat_map(|i| i["changes"].as_array().unwrap().clone())
        .map(|c| c["change"].as_str().unwrap().to_string())
        .collect();
    for k in [
        "rule_moved",
        "rule_changed",
        "variant_renamed",
        "rule_added",
        "import_added",
        "entry_changed",
    ] {
        assert!(kinds.iter().any(|x| x == k), "{k} missing in {kinds:?}");
    }
    insta::assert_snapshot!("every_change_markdown", {
        let out = trp_in(
            dir.path(),
            &["diff", "old.trp", "new.trp", "--format", "markdown"],
        );
        String::from_utf8_lossy(&out.stdout).into_owned()
    });
    // The schema has teeth: an unknown change kind and a rule index 0 are refused.
    let schema: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(root().join("book/src/reference/diff.schema.json")).unwrap(),
    )
    .unwrap();
    let validator = jsonschema::validator_for(&schema).unwrap();
    let mut bad = report.clone();
    bad["items"][0]["changes"][0]["change"] = "rule_teleported".into();
    assert!(!validator.is_valid(&bad));
    let mut bad = report.clone();
    let item = bad["items"]
        .as_array_mut()
        .unwrap()
        .iter_mut()
        .find(|i| i["kind"] == "trp" && i["name"] == "wander")
        .unwrap();
    item["changes"][0]["new"]["index"] = 0.into();
    assert!(!validator.is_valid(&bad));
}

/// `text` without ANSI escape sequences (`ESC [ ... letter`).
fn strip_ansi(text: &str) -> String {
    let mut out = String::new();
    let mut chars = text.chars();
    while let Some(c) = chars.next() {
        if c == '\u{1b}' {
            for d in chars.by_ref() {
                if d.is_ascii_alphabetic() {
                    break;
                }
            }
        } else {
            out.push(c);
        }
    }
    out
}

/// `trp ARGS` in `dir` on a pseudo-terminal, with or without `NO_COLOR`: what a user sees.
fn on_a_terminal(dir: &Path, args: &[&str], no_color: bool) -> String {
    use portable_pty::{native_pty_system, CommandBuilder, PtySize};
    use std::io::Read as _;
    let pair = native_pty_system()
        .openpty(PtySize {
            rows: 60,
            cols: 200,
            pixel_width: 0,
            pixel_height: 0,
        })
        .expect("a pty");
    let mut cmd = CommandBuilder::new(env!("CARGO_BIN_EXE_trp"));
    cmd.args(args);
    cmd.cwd(dir);
    cmd.env_remove("CLICOLOR_FORCE");
    cmd.env_remove("CLICOLOR");
    cmd.env("TERM", "xterm-256color");
    if no_color {
        cmd.env("NO_COLOR", "1");
    } else {
        cmd.env_remove("NO_COLOR");
    }
    let mut child = pair.slave.spawn_command(cmd).expect("spawn on the pty");
    drop(pair.slave);
    let mut reader = pair.master.try_clone_reader().expect("pty reader");
    let mut out = Vec::new();
    // The read ends with EIO once the child has gone and closed its side; what was read is
    // kept.
    let _ = reader.read_to_end(&mut out);
    child.wait().expect("wait");
    String::from_utf8_lossy(&out).replace("\r\n", "\n")
}

#[test]
fn colour_on_a_terminal_none_when_piped_or_with_no_color() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("old.trp"), WANDER).unwrap();
    std::fs::write(
        dir.path().join("new.trp"),
        WANDER.replace("0.49 m", "0.5 m"),
    )
    .unwrap();
    let args = ["diff", "old.trp", "new.trp"];
    let piped = String::from_utf8(trp_in(dir.path(), &args).stdout).unwrap();
    assert!(!piped.contains('\u{1b}'), "no escapes when piped:\n{piped}");
    let tty = on_a_terminal(dir.path(), &args, false);
    assert!(tty.contains("\u{1b}["), "escapes on a terminal:\n{tty}");
    // The colour is all the difference.
    assert_eq!(strip_ansi(&tty), piped);
    let no_color = on_a_terminal(dir.path(), &args, true);
    assert!(!no_color.contains('\u{1b}'), "NO_COLOR:\n{no_color}");
    assert_eq!(no_color, piped);
    let forced = String::from_utf8(
        trp_in(
            dir.path(),
            &["diff", "old.trp", "new.trp", "--color", "always"],
        )
        .stdout,
    )
    .unwrap();
    assert_eq!(
        forced, tty,
        "--color always when piped is what a terminal gets"
    );
}

fn git(dir: &Path, args: &[&str]) -> Output {
    let out = Command::new("git")
        .args(args)
        .current_dir(dir)
        .env("GIT_CONFIG_NOSYSTEM", "1")
        .env("HOME", dir)
        .env("GIT_AUTHOR_NAME", "t")
        .env("GIT_AUTHOR_EMAIL", "t@example.invalid")
        .env("GIT_COMMITTER_NAME", "t")
        .env("GIT_COMMITTER_EMAIL", "t@example.invalid")
        .output()
        .expect("run git");
    assert!(
        out.status.success(),
        "git {args:?}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    out
}

#[test]
fn git_diff_and_log_show_the_structural_diff_through_the_driver() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    git(d, &["init", "-q", "-b", "main"]);
    // As the book says to set it up.
    let command = format!("{} diff", env!("CARGO_BIN_EXE_trp"));
    git(d, &["config", "diff.trp.command", &command]);
    std::fs::write(d.join(".gitattributes"), "*.trp diff=trp\n").unwrap();
    std::fs::write(d.join("wander.trp"), WANDER).unwrap();
    git(d, &["add", "."]);
    git(d, &["commit", "-q", "-m", "wander"]);
    std::fs::write(d.join("wander.trp"), WANDER.replace("0.49 m", "0.52 m")).unwrap();
    let out = git(d, &["diff"]);
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(
        text.contains("a/wander.trp → b/wander.trp: 1 item differs"),
        "{text}"
    );
    assert!(text.contains("D <= 0.49 m  →  D <= 0.52 m"), "{text}");
    git(d, &["commit", "-q", "-am", "wider front zone"]);
    // A layout-only commit: the driver says there is no structural difference.
    std::fs::write(
        d.join("wander.trp"),
        WANDER.replace("0.49 m", "0.52 m").replace(":- ", ":-  "),
    )
    .unwrap();
    git(d, &["commit", "-q", "-am", "relaid"]);
    // A file added in history (git passes /dev/null as the old side).
    std::fs::write(
        d.join("idle.trp"),
        "trp idle(S: State) -> Action {\n    stop.\n}\n",
    )
    .unwrap();
    git(d, &["add", "idle.trp"]);
    git(d, &["commit", "-q", "-m", "idle"]);
    let log = git(d, &["log", "-p", "--ext-diff", "--format=commit %s"]);
    let log = String::from_utf8_lossy(&log.stdout);
    insta::assert_snapshot!("git_log", log);
    // A side that does not check: its diagnostics, then the text diff; git goes on.
    std::fs::write(
        d.join("idle.trp"),
        "trp idle(S: State) -> Action {\n    stop :- 1.\n}\n",
    )
    .unwrap();
    let out = git(d, &["diff"]);
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(text.contains("a side does not check"), "{text}");
    assert!(text.contains("+    stop :- 1."), "{text}");
    assert!(String::from_utf8_lossy(&out.stderr).contains("error["));
}

#[test]
fn hostile_input_is_exit_2_with_diagnostics_never_a_panic() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    std::fs::write(d.join("ok.trp"), WANDER).unwrap();
    std::fs::write(
        d.join("syntax.trp"),
        "trp wander(S: State) -> Action {\n    go_fwd :- .\n",
    )
    .unwrap();
    std::fs::write(
        d.join("types.trp"),
        WANDER.replace("A <= -1.51 rad", "A <= -1.51"),
    )
    .unwrap();
    std::fs::write(d.join("binary.trp"), [0u8, 159, 146, 150, 0, 255]).unwrap();
    std::fs::write(
        d.join("deep.trp"),
        format!(
            "trp t(S: State) -> Action {{\n    go_fwd :- {}p(S){}.\n}}\n",
            "not (".repeat(5000),
            ")".repeat(5000)
        ),
    )
    .unwrap();
    std::fs::write(d.join("bad_states.jsonl"), "{\"t\":0,\"state\":{\"robot\":{\"x\":0,\"y\":0,\"theta\":0},\"rear\":false,\"goal\":null,\"landmarks\":[]},\"action\":\"go_fwd\"}\n{\"t\":0.1,\"state\":{\"robot\":{\"x\":0,\"y\":0,\"theta\":0},\"rear\":\"yes\",\"goal\":null,\"landmarks\":[]},\"action\":\"go_fwd\"}\n").unwrap();
    std::fs::create_dir(d.join("dir.trp")).unwrap();
    let cases: &[(&[&str], &str)] = &[
        (&["diff", "ok.trp", "syntax.trp"], "syntax.trp:"),
        (&["diff", "syntax.trp", "ok.trp"], "syntax.trp:"),
        (&["diff", "ok.trp", "types.trp"], "error[E0112]"),
        (&["diff", "binary.trp", "ok.trp"], "binary.trp"),
        (&["diff", "ok.trp", "deep.trp"], "deep.trp"),
        (&["diff", "ok.trp", "missing.trp"], "missing.trp"),
        (&["diff", "ok.trp", "dir.trp"], "dir.trp"),
        (
            &["diff", "ok.trp", "ok.trp", "--states", "bad_states.jsonl"],
            "bad_states.jsonl:2: field 'state.rear'",
        ),
        (
            &["diff", "ok.trp", "ok.trp", "--states", "nowhere.jsonl"],
            "nowhere.jsonl",
        ),
        (
            &["diff", "ok.trp", "ok.trp", "--states", "ok.trp"],
            "ok.trp:1",
        ),
        (
            &[
                "diff",
                "ok.trp",
                "ok.trp",
                "--states",
                "bad_states.jsonl",
                "--trp",
                "nothing",
            ],
            "no TRP named `nothing`",
        ),
        (&["diff", "ok.trp", "ok.trp", "ok.trp"], "not 3 paths"),
    ];
    for (args, needle) in cases {
        let out = trp_in(d, args);
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{args:?}: {stderr}");
        assert!(
            stderr.contains(needle),
            "{args:?}: want {needle:?} in\n{stderr}"
        );
        assert!(!stderr.contains("panicked"), "{args:?}: {stderr}");
    }
}
