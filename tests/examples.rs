//! End-to-end tests of the paper's example programs (examples/nav/): each compiles through the
//! real pipeline without a diagnostic, answers on hand-made states what the paper's rules
//! imply (with the chain of rules that fired), never panics or loses its rule on arbitrary
//! states, and `trp tick` prints the same decisions from the command line.

use crate::support::{root, trp};
use proptest::prelude::*;
use proptest::test_runner::{Config, RngAlgorithm, TestRng, TestRunner};
use std::cell::RefCell;
use std::path::PathBuf;
use std::sync::Arc;
use trp_compiler::interp::Interpreter;
use trp_compiler::ir::Program;
use trp_runtime::{Action, Controller, Landmark, LandmarkKind, Point, Pose, State};

const EXAMPLES: [&str; 5] = ["wander", "orient", "leave_trap", "follow", "goto"];

fn example_path(name: &str) -> PathBuf {
    root().join("examples/nav").join(format!("{name}.trp"))
}

/// Compile an example, requiring not even a warning.
fn compile(name: &str) -> Program {
    let c = trp_compiler::compile_files(&[example_path(name)]);
    assert!(
        c.diagnostics.is_empty(),
        "{name}.trp has diagnostics:\n{}",
        c.render(false, trp_compiler::MessageFormat::Human)
    );
    c.program.expect("a program without errors lowers")
}

fn interpreter(file: &str, top: &str) -> Interpreter {
    let program = compile(file);
    let id = program.trp_by_name(top).expect("the TRP exists");
    Interpreter::new(Arc::new(program), id).expect("tickable")
}

fn lm(dist: f64, angle: f64) -> Landmark {
    Landmark {
        dist,
        angle,
        attr: 1.0,
        kind: LandmarkKind::Wall,
    }
}

/// A robot at the origin facing +x, with these landmarks and goal.
fn state(landmarks: &[(f64, f64)], goal: Option<(f64, f64)>, rear: bool) -> State {
    State {
        robot: Pose::default(),
        rear,
        goal: goal.map(|(x, y)| Point { x, y }),
        landmarks: landmarks.iter().map(|&(d, a)| lm(d, a)).collect(),
    }
}

/// The same state with every landmark seen to move (what follow follows).
fn moving(mut s: State) -> State {
    for l in &mut s.landmarks {
        l.kind = LandmarkKind::Moving;
    }
    s
}

/// One hand-made situation: the state, the action the paper's rules give, and the chain of
/// (TRP, rule index) that must have fired.
struct Case {
    what: &'static str,
    file: &'static str,
    top: &'static str,
    state: State,
    action: Action,
    chain: &'static [(&'static str, u32)],
}

fn c(
    what: &'static str,
    file: &'static str,
    top: &'static str,
    state: State,
    action: Action,
    chain: &'static [(&'static str, u32)],
) -> Case {
    Case {
        what,
        file,
        top,
        state,
        action,
        chain,
    }
}

fn cases() -> Vec<Case> {
    let free = || state(&[(3.0, 0.1), (4.0, -0.8)], None, false);
    use Action::*;
    vec![
        // wander (Sec. V): obstacle within 0.49 m; turn left when it is to the right.
        c(
            "wall close on the right",
            "wander",
            "wander",
            state(&[(0.3, -1.6), (2.0, 0.0)], None, false),
            TurnLeft,
            &[("wander", 1)],
        ),
        c(
            "wall close slightly left",
            "wander",
            "wander",
            state(&[(0.3, 0.2)], None, false),
            TurnRight,
            &[("wander", 2)],
        ),
        c(
            "nothing near",
            "wander",
            "wander",
            free(),
            GoFwd,
            &[("wander", 0)],
        ),
        c(
            "no landmarks at all",
            "wander",
            "wander",
            state(&[], None, false),
            GoFwd,
            &[("wander", 0)],
        ),
        c(
            "obstacle at exactly 0.49 m",
            "wander",
            "wander",
            state(&[(0.49, 1.0)], None, false),
            TurnRight,
            &[("wander", 2)],
        ),
        c(
            "obstacle just beyond 0.49 m",
            "wander",
            "wander",
            state(&[(0.5, -1.6)], None, false),
            GoFwd,
            &[("wander", 0)],
        ),
        // orient: goal when facing it; turn towards it in a safe orientation zone (front zone free,
        // nothing within 1.5 m on the goal's side); wander otherwise.
        c(
            "facing the goal",
            "orient",
            "orient",
            state(&[(3.0, 0.0)], Some((5.0, 0.2)), false),
            Nil,
            &[("orient", 0)],
        ),
        c(
            "goal to the left, free",
            "orient",
            "orient",
            state(&[(3.0, 0.0)], Some((0.0, 5.0)), false),
            TurnLeft,
            &[("orient", 1)],
        ),
        c(
            "goal to the right, free",
            "orient",
            "orient",
            state(&[(3.0, 0.0)], Some((1.0, -5.0)), false),
            TurnRight,
            &[("orient", 2)],
        ),
        c(
            "goal to the left, a wall on that side within 1.5 m",
            "orient",
            "orient",
            state(&[(1.0, 0.8)], Some((0.0, 5.0)), false),
            GoFwd,
            &[("orient", 3), ("wander", 0)],
        ),
        c(
            "goal behind, blocked",
            "orient",
            "orient",
            state(&[(0.3, 0.1)], Some((-5.0, 1.0)), false),
            TurnRight,
            &[("orient", 3), ("wander", 2)],
        ),
        c(
            "no goal",
            "orient",
            "orient",
            free(),
            GoFwd,
            &[("orient", 3), ("wander", 0)],
        ),
        // leave_trap: square up with the dead end's wall, back out when cramped, turn to the
        // side with more space, then leave once the nearest obstacle is beside or behind.
        c(
            "cramped, the end wall off to the left: square up",
            "leave_trap",
            "leave_trap",
            state(&[(0.3, 0.3)], None, false),
            TurnLeft,
            &[("leave_trap", 1)],
        ),
        c(
            "cramped, the end wall off to the right: square up",
            "leave_trap",
            "leave_trap",
            state(&[(0.3, -0.3)], None, false),
            TurnRight,
            &[("leave_trap", 2)],
        ),
        c(
            "cramped, square with the end wall",
            "leave_trap",
            "leave_trap",
            state(&[(0.3, 0.0), (0.35, 1.5)], None, false),
            GoBackward,
            &[("leave_trap", 3)],
        ),
        c(
            "cramped, blocked behind, obstacle right",
            "leave_trap",
            "leave_trap",
            state(&[(0.3, -0.8)], None, true),
            TurnLeft,
            &[("leave_trap", 6)],
        ),
        c(
            "room to turn, obstacle left",
            "leave_trap",
            "leave_trap",
            state(&[(0.7, 0.7)], None, false),
            TurnRight,
            &[("leave_trap", 7)],
        ),
        c(
            "turned until the obstacle is beside: leave",
            "leave_trap",
            "leave_trap",
            state(&[(0.7, 1.5)], None, false),
            GoFwd,
            &[("leave_trap", 4)],
        ),
        c(
            "turned until the obstacle is behind on the right: leave",
            "leave_trap",
            "leave_trap",
            state(&[(0.7, -2.0)], None, false),
            GoFwd,
            &[("leave_trap", 5)],
        ),
        c(
            "out of the trap",
            "leave_trap",
            "leave_trap",
            state(&[(1.5, 0.0)], None, false),
            Nil,
            &[("leave_trap", 0)],
        ),
        // follow: keep the nearest moving object ahead, about 1 m away.
        c(
            "leader far ahead",
            "follow",
            "follow",
            moving(state(&[(2.0, 0.05)], None, false)),
            GoFwd,
            &[("follow", 2)],
        ),
        c(
            "leader too close",
            "follow",
            "follow",
            moving(state(&[(0.6, 0.0)], None, false)),
            Stop,
            &[("follow", 3)],
        ),
        c(
            "leader off to the left",
            "follow",
            "follow",
            moving(state(&[(2.0, 0.6), (5.0, 0.0)], None, false)),
            TurnLeft,
            &[("follow", 0)],
        ),
        c(
            "leader off to the right",
            "follow",
            "follow",
            moving(state(&[(2.0, -0.6)], None, false)),
            TurnRight,
            &[("follow", 1)],
        ),
        c(
            "nothing to follow",
            "follow",
            "follow",
            state(&[], None, false),
            Stop,
            &[("follow", 3)],
        ),
        c(
            "only a wall ahead: nothing to follow",
            "follow",
            "follow",
            state(&[(2.0, 0.05)], None, false),
            Stop,
            &[("follow", 3)],
        ),
        // goto (Sec. VI): goal; wander when oriented; orient in free space; wander otherwise.
        c(
            "in the goal",
            "goto",
            "goto",
            state(&[(0.3, 0.0)], Some((0.3, 0.2)), false),
            Nil,
            &[("goto", 0)],
        ),
        c(
            "facing away from the goal, free space",
            "goto",
            "goto",
            state(&[(3.0, 0.0)], Some((-5.0, 1.0)), false),
            TurnLeft,
            &[("goto", 2), ("orient", 1)],
        ),
        c(
            "goal to the right, free space",
            "goto",
            "goto",
            state(&[(3.0, 0.0)], Some((0.0, -5.0)), false),
            TurnRight,
            &[("goto", 2), ("orient", 2)],
        ),
        c(
            "facing the goal, free space",
            "goto",
            "goto",
            state(&[(3.0, 0.0)], Some((5.0, 0.0)), false),
            GoFwd,
            &[("goto", 1), ("wander", 0)],
        ),
        c(
            "facing the goal, obstacle on the right",
            "goto",
            "goto",
            state(&[(0.3, -1.6)], Some((5.0, 0.0)), false),
            TurnLeft,
            &[("goto", 1), ("wander", 1)],
        ),
        c(
            "goal behind, obstacle ahead",
            "goto",
            "goto",
            state(&[(0.3, 0.1)], Some((-5.0, 0.0)), false),
            TurnRight,
            &[("goto", 3), ("wander", 2)],
        ),
    ]
}

#[test]
fn every_example_compiles_without_diagnostics() {
    for name in EXAMPLES {
        let program = compile(name);
        assert!(
            program.trp_by_name(name).is_some(),
            "{name}.trp defines `{name}`"
        );
    }
}

#[test]
fn examples_decide_as_the_paper_rules_imply() {
    for case in cases() {
        let mut interp = interpreter(case.file, case.top);
        let d = interp.tick(&case.state);
        let chain: Vec<(&str, u32)> = d
            .chain
            .iter()
            .map(|f| (interp.trp_name(f.trp), f.rule))
            .collect();
        assert_eq!(
            (d.action, chain.as_slice(), d.no_rule),
            (case.action, case.chain, false),
            "{}: {}",
            case.file,
            case.what
        );
    }
}

#[test]
fn fired_rules_carry_their_source() {
    let mut interp = interpreter("wander", "wander");
    let d = interp.tick(&state(&[(0.3, -1.6)], None, false));
    let firing = d.chain.first().expect("a rule fired");
    let (trp, rule) = interp
        .program()
        .fired(*firing)
        .expect("the firing names a rule");
    assert_eq!(trp.name, "wander");
    assert!(
        rule.source.file.ends_with("wander.trp"),
        "{}",
        rule.source.file
    );
    assert_eq!(
        rule.source.text,
        "turn_left :- front_zone(S) = obstacle, closest_obst(S, _, _, A), A <= -1.51 rad."
    );
    let text = std::fs::read_to_string(example_path("wander")).expect("read wander.trp");
    let line = text
        .lines()
        .nth(rule.source.line as usize - 1)
        .unwrap_or_default();
    assert!(
        line.trim_start().starts_with("turn_left :-"),
        "line {}: {line}",
        rule.source.line
    );
}

#[test]
fn examples_are_canonically_formatted() {
    for name in EXAMPLES {
        let path = example_path(name);
        let out = trp(&["fmt", "--check", path.to_str().expect("utf-8 path")]);
        assert!(
            out.status.success(),
            "{name}.trp is not in canonical layout:\n{}{}",
            String::from_utf8_lossy(&out.stdout),
            String::from_utf8_lossy(&out.stderr)
        );
    }
}

/// Any state perception could produce, and some it should not: NaN and infinite distances and
/// angles, empty landmark lists, no goal, a goal on the robot.
fn arbitrary_state() -> impl Strategy<Value = State> {
    let number = prop_oneof![
        4 => -10.0..10.0f64,
        1 => Just(f64::NAN),
        1 => Just(f64::INFINITY),
        1 => Just(f64::NEG_INFINITY),
        1 => Just(0.0),
    ];
    let kind = prop_oneof![
        Just(LandmarkKind::Left),
        Just(LandmarkKind::Right),
        Just(LandmarkKind::Corner),
        Just(LandmarkKind::Wall),
    ];
    let landmark = (number.clone(), number.clone(), number.clone(), kind).prop_map(
        |(dist, angle, attr, kind)| Landmark {
            dist,
            angle,
            attr,
            kind,
        },
    );
    let goal = prop_oneof![
        Just(None),
        (number.clone(), number.clone()).prop_map(|(x, y)| Some(Point { x, y })),
        Just(Some(Point { x: 0.0, y: 0.0 })),
    ];
    (
        (number.clone(), number.clone(), number),
        any::<bool>(),
        goal,
        prop::collection::vec(landmark, 0..12),
    )
        .prop_map(|((x, y, theta), rear, goal, landmarks)| State {
            robot: Pose { x, y, theta },
            rear,
            goal,
            landmarks,
        })
}

#[test]
fn examples_never_panic_and_always_have_a_rule() {
    // Seeded ChaCha: the same states on every machine and every run.
    let config = Config {
        cases: 400,
        failure_persistence: None,
        ..Config::default()
    };
    let rng = TestRng::from_seed(RngAlgorithm::ChaCha, &[7; 32]);
    let mut runner = TestRunner::new_with_rng(config, rng);
    // The runner wants `Fn`; ticking needs `&mut`, hence the RefCell.
    let interps: RefCell<Vec<Interpreter>> =
        RefCell::new(EXAMPLES.iter().map(|n| interpreter(n, n)).collect());
    runner
        .run(&arbitrary_state(), |s| {
            for interp in interps.borrow_mut().iter_mut() {
                let d = interp.tick(&s);
                // Every example ends in a rule that always applies (or, for wander, a concept
                // that always has a value), so no state leaves it without a rule.
                prop_assert!(!d.no_rule, "{}: no rule", interp.trp_name(interp.top().0));
                prop_assert_eq!(interp.fault(), None);
                prop_assert!(!d.chain.is_empty());
            }
            Ok(())
        })
        .expect("no state breaks an example");
}

fn write_temp(contents: &str) -> tempfile::NamedTempFile {
    use std::io::Write;
    let mut f = tempfile::NamedTempFile::new().expect("temp file");
    f.write_all(contents.as_bytes()).expect("write temp file");
    f
}

fn json_lines(stdout: &[u8]) -> Vec<serde_json::Value> {
    String::from_utf8_lossy(stdout)
        .lines()
        .map(|l| serde_json::from_str(l).expect("each output line is JSON"))
        .collect()
}

#[test]
fn trp_tick_prints_decisions_and_agreement_for_a_trace() {
    let states = [
        (state(&[(0.3, -1.6)], None, false), "turn_left"),
        (state(&[(0.3, 0.2)], None, false), "turn_right"),
        (state(&[(3.0, 0.0)], None, false), "go_fwd"),
        (state(&[], None, false), "turn_left"), // recorded differently: disagrees
    ];
    let mut jsonl = String::new();
    for (i, (s, action)) in states.iter().enumerate() {
        let record = serde_json::json!({"t": i as f64 * 0.1, "state": s, "action": action});
        jsonl.push_str(&format!("{record}\n"));
    }
    // A bare state too, and a blank line, which is skipped.
    jsonl.push('\n');
    jsonl.push_str(&format!(
        "{}\n",
        serde_json::to_string(&states[0].0).expect("json")
    ));
    let file = write_temp(&jsonl);
    let wander = example_path("wander");
    let out = trp(&[
        "tick",
        wander.to_str().expect("utf-8"),
        "--trp",
        "wander",
        "--states",
        file.path().to_str().expect("utf-8"),
    ]);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "{stderr}");
    let lines = json_lines(&out.stdout);
    let actions: Vec<&str> = lines
        .iter()
        .map(|l| l["action"].as_str().unwrap_or("?"))
        .collect();
    assert_eq!(
        actions,
        ["turn_left", "turn_right", "go_fwd", "go_fwd", "turn_left"]
    );
    let agrees: Vec<Option<bool>> = lines.iter().map(|l| l["agrees"].as_bool()).collect();
    assert_eq!(
        agrees,
        [Some(true), Some(true), Some(true), Some(false), None]
    );
    let first = &lines[0];
    assert_eq!(first["index"], 0);
    assert_eq!(first["no_rule"], false);
    assert_eq!(first["chain"][0]["trp"], "wander");
    assert_eq!(first["chain"][0]["rule"], 1);
    assert!(first["chain"][0]["text"]
        .as_str()
        .unwrap_or("")
        .starts_with("turn_left :- "));
    assert!(first["chain"][0]["line"].as_u64().unwrap_or(0) > 0);
    assert!(stderr.contains("agreement: 3/4 (75.0%)"), "{stderr}");
    assert!(
        stderr.contains("recorded turn_left        2:  50.0% agree (decided instead: go_fwd 1)"),
        "{stderr}"
    );
}

#[test]
fn trp_tick_reads_one_state_from_stdin() {
    use std::io::Write;
    use std::process::{Command, Stdio};
    let goto = example_path("goto");
    let mut child = Command::new(env!("CARGO_BIN_EXE_trp"))
        .args([
            "tick",
            goto.to_str().expect("utf-8"),
            "--trp",
            "goto",
            "--state",
            "-",
        ])
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("run trp");
    let s = state(&[(3.0, 0.0)], Some((-5.0, 1.0)), false);
    let json = serde_json::to_string_pretty(&s).expect("json");
    child
        .stdin
        .take()
        .expect("stdin")
        .write_all(json.as_bytes())
        .expect("write");
    let out = child.wait_with_output().expect("wait");
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let lines = json_lines(&out.stdout);
    assert_eq!(lines.len(), 1);
    assert_eq!(lines[0]["action"], "turn_left");
    let chain: Vec<(&str, u64)> = lines[0]["chain"]
        .as_array()
        .map(|c| {
            c.iter()
                .map(|f| {
                    (
                        f["trp"].as_str().unwrap_or("?"),
                        f["rule"].as_u64().unwrap_or(99),
                    )
                })
                .collect()
        })
        .unwrap_or_default();
    assert_eq!(chain, [("goto", 2), ("orient", 1)]);
}

#[test]
fn trp_tick_names_the_line_and_field_of_a_bad_state() {
    let good = serde_json::to_string(&state(&[(1.0, 0.0)], None, false)).expect("json");
    let bad = r#"{"robot":{"x":0,"y":0,"theta":0},"rear":false,"goal":null,"landmarks":[{"dist":"far","angle":0,"attr":0,"kind":"wall"}]}"#;
    let file = write_temp(&format!("{good}\n{bad}\n"));
    let wander = example_path("wander");
    let path = file.path().to_str().expect("utf-8");
    let out = trp(&[
        "tick",
        wander.to_str().expect("utf-8"),
        "--trp",
        "wander",
        "--states",
        path,
    ]);
    assert_eq!(out.status.code(), Some(1));
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(stderr.contains(&format!("{path}:2:")), "{stderr}");
    assert!(stderr.contains("landmarks[0].dist"), "{stderr}");
    // The good line before it was still decided.
    assert_eq!(json_lines(&out.stdout).len(), 1);
}

#[test]
fn trp_tick_rejects_an_unknown_trp_and_a_broken_program() {
    let wander = example_path("wander");
    let file = write_temp("{}\n");
    let path = file.path().to_str().expect("utf-8");
    let out = trp(&[
        "tick",
        wander.to_str().expect("utf-8"),
        "--trp",
        "wandr",
        "--states",
        path,
    ]);
    assert_eq!(out.status.code(), Some(1));
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(
        stderr.contains("no TRP named `wandr`") && stderr.contains("wander"),
        "{stderr}"
    );

    let broken = tempfile::Builder::new()
        .suffix(".trp")
        .tempfile()
        .expect("temp");
    std::fs::write(
        broken.path(),
        "trp t(S: State) -> Action { go_fwd :- nonsense(S). }\n",
    )
    .expect("write");
    let out = trp(&[
        "tick",
        broken.path().to_str().expect("utf-8"),
        "--trp",
        "t",
        "--states",
        path,
    ]);
    assert_eq!(out.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&out.stderr).contains("nonsense"));
    assert!(out.stdout.is_empty());
}

#[test]
fn the_checker_declares_exactly_the_runtime_builtins() {
    // One table, two views: the embedded nav.trp the checker reads and the runtime's Builtin.
    let nav = trp_compiler::load::NAV_SOURCE;
    let declared: Vec<&str> = nav
        .lines()
        .map(str::trim)
        .filter(|l| l.starts_with("extern pred "))
        .collect();
    let table: Vec<String> = trp_runtime::nav::Builtin::ALL
        .iter()
        .map(|b| trp_compiler::nav_decls::declaration_line(*b).expect("builds"))
        .collect();
    assert_eq!(declared, table);
}

#[test]
fn trp_tick_output_format() {
    let states = [
        state(&[(3.0, 0.0)], Some((0.2, 0.1)), false),
        state(&[(0.3, 0.1)], Some((-5.0, 0.0)), false),
    ];
    let jsonl: String = states
        .iter()
        .map(|s| format!("{}\n", serde_json::to_string(s).expect("json")))
        .collect();
    let file = write_temp(&jsonl);
    let out = trp(&[
        "tick",
        "examples/nav/goto.trp",
        "--trp",
        "goto",
        "--states",
        file.path().to_str().expect("utf-8"),
    ]);
    assert!(out.status.success());
    insta::assert_snapshot!(String::from_utf8_lossy(&out.stdout), @r#"
    {"index":0,"action":"nil","chain":[{"trp":"goto","rule":0,"file":"examples/nav/goto.trp","line":10,"text":"goal in_goal(S)."}],"no_rule":false}
    {"index":1,"action":"turn_right","chain":[{"trp":"goto","rule":3,"file":"examples/nav/goto.trp","line":15,"text":"wander."},{"trp":"wander","rule":2,"file":"examples/nav/wander.trp","line":21,"text":"turn_right :- front_zone(S) = obstacle."}],"no_rule":false}
    "#);
}

#[test]
#[cfg_attr(
    trp_no_real_data,
    ignore = "real data missing: set TRP_REAL_DATA to the data folder (see the book, Testing)"
)]
fn paper_wander_on_a_real_laser_log() {
    let Some(data) = crate::support::real_data() else {
        return;
    };
    let log = data.join("logs/freiburg-079-corrected.log.gz");
    let dir = tempfile::tempdir().expect("temp dir");
    let trace = dir.path().join("fr079.jsonl");
    let trace = trace.to_str().expect("utf-8");
    let out = trp(&["abstract", log.to_str().expect("utf-8"), "-o", trace]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let wander = example_path("wander");
    let out = trp(&[
        "tick",
        wander.to_str().expect("utf-8"),
        "--trp",
        "wander",
        "--states",
        trace,
    ]);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "{stderr}");
    let lines = json_lines(&out.stdout);
    // Every scan of the log is decided, by a rule, with the recorded action beside it.
    assert_eq!(lines.len(), 4791);
    assert!(lines
        .iter()
        .all(|l| l["no_rule"] == false && l["agrees"].is_boolean()));
    let agreed = lines.iter().filter(|l| l["agrees"] == true).count();
    assert!(
        stderr.contains(&format!("agreement: {agreed}/4791 (")),
        "{stderr}"
    );
}

#[test]
fn lowered_examples_meet_the_ir_contract() {
    for name in EXAMPLES {
        let program = compile(name);
        if let Err(errors) = program.validate() {
            let text: Vec<String> = errors.iter().map(ToString::to_string).collect();
            panic!("{name}.trp lowers to invalid IR:\n{}", text.join("\n"));
        }
    }
}

#[test]
fn wander_lowers_to_the_expected_ir() {
    // The whole decision IR of the paper's wander, memoised: closest_obst(S) and front_zone(S)
    // are each one shared slot.
    let listing = compile("wander").to_string();
    let listing = listing.replace(&root().display().to_string(), "<root>");
    insta::assert_snapshot!(listing, @r#"
    enum 0 Zone { obstacle, obstacle_free }
    memo 0 = front_zone(state)
    memo 1 = closest_obst(state)
    concept 0 front_zone(S: State) -> Zone, 4 regs  (<root>/examples/nav/wander.trp:11)
      rule 0 => Zone::obstacle  (line 12)
        memo 1 -> r1, r2, r3
        r2 <= 0.49
      rule 1 => Zone::obstacle_free  (line 13)
    trp 0 wander(S: State), 5 regs  (<root>/examples/nav/wander.trp:17)
      rule 0 go_fwd  (line 18)
        memo 0 -> r1
        r1 = Zone::obstacle_free
      rule 1 turn_left  (line 20)
        memo 0 -> r1
        r1 = Zone::obstacle
        memo 1 -> r2, r3, r4
        r4 <= -1.51
      rule 2 turn_right  (line 21)
        memo 0 -> r1
        r1 = Zone::obstacle
    "#);
}

#[test]
fn trp_tick_ir_lists_the_decision_ir() {
    let out = trp(&["tick", "examples/nav/goto.trp", "--trp", "goto", "--ir"]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let listing = String::from_utf8_lossy(&out.stdout);
    // goto's conditions read orient's and wander's outputs, each computed once per tick.
    for line in [
        "memo 1 = trp orient(state)",
        "memo 2 = trp wander(state)",
        "  rule 1 wander(r0)  (line 12)",
        "  rule 2 orient(r0)  (line 14)",
        "    r1 = go_fwd",
    ] {
        assert!(
            listing.lines().any(|l| l == line),
            "missing {line:?} in:\n{listing}"
        );
    }
}

/// `trp tick PROGRAM --trp TRP --state FILE` on a file holding `contents`.
fn tick_state_file(program: &str, top: &str, contents: &[u8]) -> std::process::Output {
    let dir = tempfile::tempdir().expect("tempdir");
    let path = dir.path().join("state.json");
    std::fs::write(&path, contents).expect("write");
    trp(&[
        "tick",
        program,
        "--trp",
        top,
        "--state",
        path.to_str().expect("utf-8"),
    ])
}

#[test]
fn trp_tick_state_file_errors_are_clear() {
    let wander = example_path("wander");
    let wander = wander.to_str().expect("utf-8");
    let good = serde_json::to_string(&state(&[(1.0, 0.0)], None, false)).expect("json");
    // A UTF-8 byte order mark is dropped.
    let mut bom = b"\xEF\xBB\xBF".to_vec();
    bom.extend_from_slice(good.as_bytes());
    let out = tick_state_file(wander, "wander", &bom);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let cases: [(&[u8], &str); 4] = [
        (b"", "is empty: expected a JSON state"),
        (b"  \n", "is empty: expected a JSON state"),
        (
            br#"{"robot":{"x":NaN,"y":0,"theta":0},"rear":false,"goal":null,"landmarks":[]}"#,
            "field 'robot.x': expected a number, found \"NaN\": JSON has no NaN or infinity",
        ),
        (
            br#"{"robot":{"x":0,"y":0,"theta":0},"raer":true,"goal":null,"landmarks":[]}"#,
            "unknown field `raer`",
        ),
    ];
    for (contents, what) in cases {
        let out = tick_state_file(wander, "wander", contents);
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(1), "{stderr}");
        assert!(stderr.contains(what), "expected {what:?} in {stderr}");
        assert!(stderr.contains("state.json"), "{stderr}");
    }
}

#[test]
fn trp_tick_refuses_devices_and_pipes_without_blocking() {
    let wander = example_path("wander");
    let wander = wander.to_str().expect("utf-8");
    let dir = tempfile::tempdir().expect("tempdir");
    let fifo = dir.path().join("fifo");
    let made = std::process::Command::new("mkfifo")
        .arg(&fifo)
        .status()
        .is_ok_and(|s| s.success());
    let mut inputs = vec!["/dev/zero".to_string()];
    if made {
        inputs.push(fifo.display().to_string());
    }
    for input in &inputs {
        for flag in ["--state", "--states"] {
            let out = trp(&["tick", wander, "--trp", "wander", flag, input]);
            let stderr = String::from_utf8_lossy(&out.stderr);
            assert_eq!(out.status.code(), Some(1), "{flag} {input}: {stderr}");
            assert!(stderr.contains("not a regular file"), "{stderr}");
        }
    }
}

#[test]
fn trp_tick_does_not_say_skipped_when_it_stops_at_an_overlong_line() {
    let wander = example_path("wander");
    let dir = tempfile::tempdir().expect("tempdir");
    let path = dir.path().join("long.jsonl");
    let mut line = vec![b' '; trp_learn::input::DEFAULT_MAX_LINE + 10];
    line.push(b'\n');
    std::fs::write(&path, &line).expect("write");
    let out = trp(&[
        "tick",
        wander.to_str().expect("utf-8"),
        "--trp",
        "wander",
        "--states",
        path.to_str().expect("utf-8"),
    ]);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{stderr}");
    assert!(stderr.contains("longer than the limit"), "{stderr}");
    assert!(!stderr.contains("skipped"), "{stderr}");
    assert!(stderr.contains("stops"), "{stderr}");
}

#[test]
fn trp_tick_exits_1_when_a_tick_faults() {
    // Four nested generators over 40 landmarks: 2.56 million combinations, past the step limit.
    let program = write_temp(
        "use nav::{State, landmark, dist};\n\
         trp all(S: State) -> Action {\n    \
         stop :- landmark(S, A), landmark(S, B), landmark(S, C), landmark(S, D), dist(A) < 0 m.\n    \
         go_fwd.\n}\n",
    );
    let landmarks: Vec<(f64, f64)> = (0..40).map(|i| (1.0 + f64::from(i) * 0.1, 0.0)).collect();
    let s = serde_json::to_string(&state(&landmarks, None, false)).expect("json");
    let states = write_temp(&format!("{s}\n{s}\n"));
    let out = trp(&[
        "tick",
        program.path().to_str().expect("utf-8"),
        "--trp",
        "all",
        "--states",
        states.path().to_str().expect("utf-8"),
    ]);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{stderr}");
    // The decisions are still printed, each with its fault...
    let lines = json_lines(&out.stdout);
    assert_eq!(lines.len(), 2);
    assert!(lines[0]["fault"]
        .as_str()
        .is_some_and(|f| f.contains("more than 1000000 steps")));
    // ...and the run says so.
    assert!(
        stderr.contains("2 of 2 ticks faulted") && stderr.contains("steps in one tick"),
        "{stderr}"
    );
}

#[test]
fn a_program_nested_past_the_interpreter_limit_is_rejected_before_ticking() {
    let mut src = String::from("use nav::State;\n");
    for i in 0..300 {
        src.push_str(&format!(
            "pred p{i}(X: State) {{ p{i}(X) :- p{}(X). }}\n",
            i + 1
        ));
    }
    src.push_str("pred p300(X: State) { p300(_). }\n");
    src.push_str("trp a(S: State) -> Action { stop :- p0(S). go_fwd. }\n");
    let program = write_temp(&src);
    let s = serde_json::to_string(&state(&[(1.0, 0.0)], None, false)).expect("json");
    let out = tick_state_file(program.path().to_str().expect("utf-8"), "a", s.as_bytes());
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{stderr}");
    assert!(stderr.contains("error[E0133]"), "{stderr}");
    assert!(out.stdout.is_empty());
}

#[test]
fn a_missing_program_is_reported_without_naming_another_command() {
    let s = serde_json::to_string(&state(&[(1.0, 0.0)], None, false)).expect("json");
    let out = tick_state_file("no/such/program.trp", "a", s.as_bytes());
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{stderr}");
    assert!(
        stderr.contains("cannot read `no/such/program.trp`"),
        "{stderr}"
    );
    assert!(!stderr.contains("trp check"), "{stderr}");
    let out = trp(&[
        "sim",
        "--world",
        "examples/worlds/office.yaml",
        "--program",
        "no/such/program.trp",
        "--trp",
        "a",
    ]);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{stderr}");
    assert!(!stderr.contains("trp check"), "{stderr}");
}

#[test]
fn trp_tick_reports_a_failed_write_to_stdout() {
    let Ok(full) = std::fs::File::create("/dev/full") else {
        return;
    };
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_trp"))
        .args(["tick", "examples/nav/goto.trp", "--trp", "goto", "--ir"])
        .current_dir(root())
        .stdout(full)
        .output()
        .expect("run trp");
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{stderr}");
    assert!(stderr.contains("cannot write standard output"), "{stderr}");
    assert!(!stderr.contains("panicked"), "{stderr}");
}

#[test]
fn trp_sim_exits_1_when_a_tick_faults() {
    // Eight nested generators: past the step limit with the landmarks the office shows.
    let program = write_temp(
        "use nav::{State, landmark, dist};\n\
         trp all(S: State) -> Action {\n    \
         stop :- landmark(S, A), landmark(S, B), landmark(S, C), landmark(S, D), \
         landmark(S, E), landmark(S, F), landmark(S, G), landmark(S, H), dist(A) < 0 m.\n    \
         go_fwd.\n}\n",
    );
    let out = trp(&[
        "sim",
        "--world",
        "examples/worlds/office.yaml",
        "--program",
        program.path().to_str().expect("utf-8"),
        "--trp",
        "all",
        "--ticks",
        "3",
    ]);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{stderr}");
    assert!(
        stderr.contains("faulted") && stderr.contains("steps in one tick"),
        "{stderr}"
    );
}
