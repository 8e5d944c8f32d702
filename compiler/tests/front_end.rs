//! The front end through its public API, on in-memory files: checking results, lowering to the
//! IR (names to indices, degrees to radians, generators, memo slots), the `nav` declarations
//! against the runtime's table, and the interpreter running what lowering produced.

use std::path::PathBuf;
use std::sync::Arc;
use trp_compiler::interp::Interpreter;
use trp_compiler::ir::{ActionTarget, MemoCall, Op, Operand, RuleKind, Value};
use trp_compiler::{compile_paths_with, compile_source, Compilation, MemoryLoader, MessageFormat};
use trp_runtime::nav::Builtin;
use trp_runtime::{Action, Controller, Landmark, LandmarkKind, State};

const WANDER: &str = r#"use nav::{State, closest_obst};

enum Zone { obstacle, obstacle_free }

concept front_zone(S: State) -> Zone {
    obstacle :- closest_obst(S, _, D, _), D <= 0.49 m.
    obstacle_free.
}

trp wander(S: State) -> Action {
    go_fwd :- front_zone(S) = obstacle_free.
    turn_left :- front_zone(S) = obstacle, closest_obst(S, _, _, A), A <= -86.5 deg.
    turn_right.
}
"#;

fn codes(c: &Compilation) -> Vec<&'static str> {
    c.diagnostics.iter().map(|d| d.code).collect()
}

/// Compile a program that must have no diagnostics; its IR must pass the IR's own check.
fn clean(name: &str, text: &str) -> Compilation {
    let c = compile_source(name, text);
    assert!(
        c.diagnostics.is_empty(),
        "{}",
        c.render(false, MessageFormat::Human)
    );
    if let Some(p) = &c.program {
        assert_eq!(p.validate(), Ok(()), "lowered IR breaks the contract");
    }
    c
}

#[test]
fn the_papers_wander_checks_and_lowers() {
    let c = clean("wander.trp", WANDER);
    let p = c.program.expect("program without errors");
    assert_eq!(p.trps.len(), 1);
    assert_eq!(p.concepts.len(), 1);
    assert_eq!(p.enums[0].variants, ["obstacle", "obstacle_free"]);
    let wander = &p.trps[0];
    assert_eq!(wander.source.text, "trp wander(S: State) -> Action");
    assert_eq!(wander.rules[1].source.line, 12);
    // `-86.5 deg` became radians.
    let has_radians = wander.rules[1].cond.ops.iter().any(|op| {
        matches!(op, Op::Compare { rhs: Operand::Const(Value::Num(v)), .. } if (*v - (-86.5f64).to_radians()).abs() < 1e-12)
    });
    assert!(has_radians, "{:#?}", wander.rules[1].cond);
    // closest_obst(S, ...) is asked by the concept and a TRP rule: one memo slot.
    let closest: Vec<_> = p
        .memo_slots
        .iter()
        .filter(|s| {
            matches!(
                s.call,
                MemoCall::Builtin {
                    builtin: Builtin::ClosestObst,
                    ..
                }
            )
        })
        .collect();
    assert_eq!(closest.len(), 1, "{:#?}", p.memo_slots);
}

#[test]
fn the_interpreter_runs_the_lowered_program() {
    let c = clean("wander.trp", WANDER);
    let program = Arc::new(c.program.expect("program"));
    let top = program.trp_by_name("wander").expect("wander");
    let mut interp = Interpreter::new(program, top).expect("interpreter");
    let landmark = |dist: f64, angle: f64| Landmark {
        dist,
        angle,
        attr: 1.0,
        kind: LandmarkKind::Wall,
    };
    let free = State {
        landmarks: vec![landmark(3.0, 0.0)],
        ..State::default()
    };
    assert_eq!(interp.tick(&free).action, Action::GoFwd);
    let blocked_right = State {
        landmarks: vec![landmark(0.3, -1.6)],
        ..State::default()
    };
    assert_eq!(interp.tick(&blocked_right).action, Action::TurnLeft);
    let blocked_ahead = State {
        landmarks: vec![landmark(0.3, 0.0)],
        ..State::default()
    };
    let d = interp.tick(&blocked_ahead);
    assert_eq!(d.action, Action::TurnRight);
    assert_eq!(d.chain.last().map(|f| f.rule), Some(2));
}

#[test]
fn modules_load_through_the_loader_relative_to_the_importer() {
    let loader = MemoryLoader::new()
        .with("robot/main.trp", "use nav::{State};\nuse lib::zones::{near};\n\ntrp main(S: State) -> Action {\n    stop :- near(S).\n    go_fwd.\n}\n")
        .with("robot/lib/zones.trp", "use nav::{State, goal_dist};\n\npred near(+S: State) {\n    near(S) :- goal_dist(S) <= 1 m.\n}\n");
    let c = compile_paths_with(&[PathBuf::from("robot/main.trp")], &loader);
    assert!(
        c.diagnostics.is_empty(),
        "{}",
        c.render(false, MessageFormat::Human)
    );
    assert_eq!(c.checked_modules, 2);
    let p = c.program.expect("program");
    assert_eq!(p.preds.len(), 1);
    assert!(matches!(
        p.trps[0].rules[0].cond.ops[0],
        Op::CallPred { .. }
    ));
}

#[test]
fn a_missing_import_is_reported_at_the_use() {
    let c = compile_source("main.trp", "use zones::{near};\nuse nav::{State};\n\ntrp main(S: State) -> Action {\n    stop :- near(S).\n    go_fwd.\n}\n");
    // One error at the `use`; the use of `near` does not cascade.
    assert_eq!(codes(&c), ["E0100"]);
    assert!(c.program.is_none());
}

#[test]
fn generators_outputs_into_bound_variables_and_goals_lower_as_documented() {
    let c = clean(
        "g.trp",
        "use nav::{State, Landmark, landmark, kind, dist, closest_obst, in_goal};\n\n\
         trp g(S: State) -> Action {\n    goal in_goal(S).\n    \
         turn_left :- closest_obst(S, L, _, _), landmark(S, L), kind(L) = corner.\n    \
         turn_right :- landmark(S, M), dist(M) < 1 m.\n    go_fwd.\n}\n",
    );
    let p = c.program.expect("program");
    let rules = &p.trps[0].rules;
    assert_eq!(rules[0].kind, RuleKind::Goal);
    let ops = &rules[1].cond.ops;
    assert!(
        ops.iter().any(|o| matches!(o, Op::ForEachLandmark { .. })),
        "{ops:#?}"
    );
    // `landmark(S, L)` with L already bound: a fresh register, then L = it.
    assert!(
        ops.iter().any(|o| matches!(
            o,
            Op::Compare {
                op: trp_compiler::ir::CmpOp::Eq,
                lhs: Operand::Reg(_),
                rhs: Operand::Reg(_)
            }
        )),
        "{ops:#?}"
    );
    assert!(
        ops.iter().any(|o| matches!(
            o,
            Op::Compare {
                rhs: Operand::Const(Value::Kind(LandmarkKind::Corner)),
                ..
            }
        )),
        "{ops:#?}"
    );
    assert!(matches!(
        rules[3].kind,
        RuleKind::Action(ActionTarget::Primitive(Action::GoFwd))
    ));
}

#[test]
fn a_trp_without_arguments_is_called_with_the_callers_parameters() {
    let c = clean(
        "h.trp",
        "use nav::{State, rear};\n\ntrp low(S: State) -> Action {\n    stop :- rear(S).\n    go_fwd.\n}\n\ntrp high(S: State) -> Action {\n    low :- low(S) = go_fwd.\n    turn_left.\n}\n",
    );
    let p = c.program.expect("program");
    let high = &p.trps[p.trp_by_name("high").expect("high").0 as usize];
    match &high.rules[0].kind {
        RuleKind::Action(ActionTarget::Trp { args, .. }) => {
            assert_eq!(args, &[Operand::Reg(trp_compiler::ir::Reg(0))])
        }
        other => panic!("{other:?}"),
    }
}

#[test]
fn nav_declares_exactly_the_runtime_builtins() {
    let declared: Vec<String> = trp_compiler::load::NAV_SOURCE
        .lines()
        .filter(|l| l.starts_with("extern pred"))
        .map(str::to_string)
        .collect();
    let runtime: Vec<String> = Builtin::ALL
        .iter()
        .map(|b| trp_compiler::nav_decls::declaration_line(*b).expect("builds"))
        .collect();
    assert_eq!(declared, runtime);
}

#[test]
fn errors_in_one_item_do_not_cascade_into_others() {
    // A syntax error in `broken` does not produce name errors for its body, and `ok` is
    // still checked (its unknown predicate is reported).
    let c = compile_source(
        "x.trp",
        "use nav::{State};\n\ntrp broken(S: State) -> Action {\n    go_fwd :- zzz(S) ==== 1.\n}\n\ntrp ok(S: State) -> Action {\n    go_fwd :- clsest(S).\n    stop.\n}\n",
    );
    let cs = codes(&c);
    assert!(cs.contains(&"E0001"), "{cs:?}");
    assert!(cs.contains(&"E0102"), "{cs:?}");
    assert!(
        !c.render(false, MessageFormat::Human).contains("`zzz`"),
        "{}",
        c.render(false, MessageFormat::Human)
    );
}

#[test]
fn warnings_do_not_block_the_program() {
    let c = compile_source(
        "w.trp",
        "use nav::{State, closest_obst};\n\ntrp w(S: State) -> Action {\n    turn_left :- closest_obst(S, L, _, A), A > 0 rad.\n    go_fwd.\n}\n",
    );
    assert_eq!(codes(&c), ["W0005"]);
    assert!(c.program.is_some());
}

#[test]
fn json_and_human_renderings_agree_on_places() {
    let c = compile_source(
        "j.trp",
        "use nav::{State};\ntrp j(S: State) -> Action {\n    go_fwd :- clsest_obst(S).\n}\n",
    );
    let human = c.render(false, MessageFormat::Human);
    let json = c.render(false, MessageFormat::Json);
    let v: serde_json::Value =
        serde_json::from_str(json.lines().next().expect("a line")).expect("json");
    let place = format!(
        "{}:{}:{}",
        v["file"].as_str().expect("file"),
        v["line"],
        v["column"]
    );
    assert!(human.contains(&place), "{place} not in\n{human}");
}

#[test]
fn enum_valued_conditions_that_cover_every_value_need_no_default_rule() {
    let c = compile_source(
        "cover.trp",
        "use nav::{State, closest_obst};\n\nenum Zone { obstacle, obstacle_free }\n\n\
         concept front_zone(S: State) -> Zone {\n    obstacle :- closest_obst(S, _, D, _), D <= 0.49 m.\n    obstacle_free.\n}\n\n\
         trp wander(S: State) -> Action {\n    go_fwd :- front_zone(S) = obstacle_free.\n    turn_left :- front_zone(S) = obstacle.\n}\n",
    );
    assert!(
        c.diagnostics.is_empty(),
        "{}",
        c.render(false, MessageFormat::Human)
    );
    // Drop one value and the TRP may find no rule.
    let c = compile_source(
        "partial.trp",
        "use nav::{State};\n\nenum Zone { obstacle, obstacle_free }\n\n\
         concept front_zone(S: State) -> Zone {\n    obstacle_free.\n}\n\n\
         trp wander(S: State) -> Action {\n    go_fwd :- front_zone(S) = obstacle_free.\n}\n",
    );
    assert_eq!(codes(&c), ["W0002"]);
}

#[test]
fn lowered_wander_matches_the_golden_ir() {
    let c = clean("wander.trp", WANDER);
    insta::assert_debug_snapshot!("wander_ir", c.program.expect("program"));
}

#[test]
fn sources_name_the_header_and_rule_without_doc_comments() {
    let c = clean(
        "doc.trp",
        "use nav::{State};\n\n/// Wander.\n/// More.\ntrp wander(S: State) -> Action {\n    /// Always.\n    go_fwd.\n}\n",
    );
    let p = c.program.expect("program");
    assert_eq!(p.trps[0].source.text, "trp wander(S: State) -> Action");
    assert_eq!(p.trps[0].source.line, 5);
    assert_eq!(p.trps[0].rules[0].source.text, "go_fwd.");
    assert_eq!(p.trps[0].rules[0].source.line, 7);
}

#[test]
fn a_nav_glob_used_only_for_types_is_used() {
    let c = compile_source(
        "g.trp",
        "use nav::*;\n\ntrp idle(S: State) -> Action {\n    stop.\n}\n",
    );
    assert!(
        c.diagnostics.is_empty(),
        "{}",
        c.render(false, MessageFormat::Human)
    );
    let c = compile_source(
        "u.trp",
        "use nav::*;\n\nenum Zone { a, b }\n\nconcept z(Z: Zone) -> Zone {\n    a.\n}\n",
    );
    assert_eq!(codes(&c), ["W0004"]);
}

#[test]
fn constants_and_calls_in_output_positions_are_tests() {
    let c = clean(
        "out.trp",
        "use nav::{State, closest_obst, goal_dist};\n\ntrp w(S: State) -> Action {\n    stop :- closest_obst(S, _, 1 m, _).\n    turn_left :- closest_obst(S, _, goal_dist(S), _).\n    go_fwd.\n}\n",
    );
    let program = Arc::new(c.program.expect("program"));
    let mut interp = Interpreter::new(program, trp_compiler::ir::TrpId(0)).expect("interpreter");
    let at = |dist: f64, goal: Option<trp_runtime::Point>| State {
        landmarks: vec![Landmark {
            dist,
            angle: 0.0,
            attr: 0.0,
            kind: LandmarkKind::Corner,
        }],
        goal,
        ..State::default()
    };
    assert_eq!(interp.tick(&at(1.0, None)).action, Action::Stop);
    assert_eq!(interp.tick(&at(2.0, None)).action, Action::GoFwd);
    let goal = Some(trp_runtime::Point { x: 2.0, y: 0.0 });
    assert_eq!(interp.tick(&at(2.0, goal)).action, Action::TurnLeft);
    assert_eq!(interp.fault(), None);
}
