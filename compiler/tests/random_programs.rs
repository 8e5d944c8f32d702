//! Property test: syntactically valid programs with arbitrary meaning (random names, arities,
//! types, modes, units, nesting) go through the whole checker without panicking; a program
//! comes out exactly when there is no error, and when it does, the interpreter runs it without
//! finding malformed IR. Random bytes and token soups (never_panics.rs) mostly stop at the
//! parser; these reach name resolution, typing, modes and lints (clean programs, and so
//! lowering, are the subject of lowering_props.rs).

#[path = "support/typed.rs"]
mod typed;

use proptest::prelude::*;
use std::sync::Arc;
use trp_compiler::interp::{Fault, Interpreter};
use trp_compiler::{compile_source, MessageFormat};
use trp_runtime::{Controller, Landmark, LandmarkKind, State};

const PREDS: &[&str] = &[
    "closest_obst",
    "landmark",
    "dist",
    "angle",
    "attr",
    "kind",
    "goal_dist",
    "goal_angle",
    "in_goal",
    "in_goal_within",
    "rear",
    "p",
    "q",
    "c",
    "t",
    "u",
    "unknown",
];
const VARS: &[&str] = &["S", "L", "D", "A", "X", "_", "_Y"];
const SYMBOLS: &[&str] = &[
    "obstacle",
    "obstacle_free",
    "go_fwd",
    "stop",
    "nil",
    "true",
    "corner",
    "wall",
    "zz",
];
const TYPES: &[&str] = &[
    "State", "Landmark", "Meters", "Radians", "Real", "Bool", "Zone", "Nope",
];
const ACTIONS: &[&str] = &["go_fwd", "turn_left", "stop", "nil", "t", "u", "c", "zz"];

fn term(depth: u32) -> BoxedStrategy<String> {
    let leaf = prop_oneof![
        prop::sample::select(VARS).prop_map(str::to_string),
        prop::sample::select(SYMBOLS).prop_map(str::to_string),
        (
            -4.0f64..4.0,
            prop::sample::select(&["", " m", " rad", " deg"][..])
        )
            .prop_map(|(v, u)| format!("{v:.2}{u}")),
    ];
    if depth == 0 {
        return leaf.boxed();
    }
    prop_oneof![
        3 => leaf,
        1 => (prop::sample::select(PREDS), prop::collection::vec(term(depth - 1), 0..4))
            .prop_map(|(n, args)| format!("{n}({})", args.join(", "))),
    ]
    .boxed()
}

fn literal(depth: u32) -> BoxedStrategy<String> {
    let call = (
        prop::sample::select(PREDS),
        prop::collection::vec(term(1), 0..5),
    )
        .prop_map(|(n, args)| format!("{n}({})", args.join(", ")));
    let cmp = (
        term(1),
        prop::sample::select(&["<", "<=", ">", ">=", "=", "!="][..]),
        term(1),
    )
        .prop_map(|(l, op, r)| format!("{l} {op} {r}"));
    if depth == 0 {
        return prop_oneof![call, cmp].boxed();
    }
    prop_oneof![
        2 => call,
        2 => cmp,
        1 => prop::collection::vec(literal(depth - 1), 1..3).prop_map(|b| format!("not ({})", b.join(", "))),
    ]
    .boxed()
}

fn body() -> impl Strategy<Value = String> {
    prop::collection::vec(literal(1), 0..4).prop_map(|b| {
        if b.is_empty() {
            String::new()
        } else {
            format!(" :- {}", b.join(", "))
        }
    })
}

fn params() -> impl Strategy<Value = String> {
    prop::collection::vec(
        (
            prop::sample::select(&["", "+", "-", "#"][..]),
            prop::sample::select(VARS),
            prop::sample::select(TYPES),
        ),
        0..3,
    )
    .prop_map(|ps| {
        ps.iter()
            .filter(|(_, v, _)| !v.starts_with('_'))
            .map(|(m, v, t)| format!("{m}{v}: {t}"))
            .collect::<Vec<_>>()
            .join(", ")
    })
}

fn trp_item(name: &'static str) -> impl Strategy<Value = String> {
    (
        params(),
        any::<bool>(),
        prop::collection::vec((prop::sample::select(ACTIONS), body()), 0..4),
    )
        .prop_map(move |(ps, goal, rules)| {
            let mut s = format!("trp {name}({ps}) -> Action {{\n");
            if goal {
                s.push_str("    goal in_goal(S).\n");
            }
            for (a, b) in rules {
                s.push_str(&format!("    {a}{b}.\n"));
            }
            s.push_str("}\n");
            s
        })
}

fn program() -> impl Strategy<Value = String> {
    (
        trp_item("t"),
        trp_item("u"),
        params(),
        prop::collection::vec((prop::sample::select(SYMBOLS), body()), 0..3),
        params(),
        prop::sample::select(TYPES),
        prop::collection::vec((prop::collection::vec(term(0), 0..3), body()), 0..3),
    )
        .prop_map(|(t, u, cps, crules, pps, pty, clauses)| {
            let mut s = String::from(
                "use nav::{State, Landmark, Meters, Radians, closest_obst, landmark, dist, angle, attr, kind, goal_dist, goal_angle, in_goal, in_goal_within, rear};\n\
                 enum Zone { obstacle, obstacle_free }\n",
            );
            s.push_str(&format!("concept c({cps}) -> Zone {{\n"));
            for (v, b) in crules {
                s.push_str(&format!("    {v}{b}.\n"));
            }
            s.push_str("}\n");
            s.push_str(&format!("pred p({pps}) -> {pty} {{\n"));
            for (args, b) in clauses {
                s.push_str(&format!("    p({}) = X{b}.\n", args.join(", ")));
            }
            s.push_str("}\n");
            s.push_str("pred q(+S: State, -L: Landmark) {\n    q(S, L) :- landmark(S, L).\n}\n");
            s.push_str(&t);
            s.push_str(&u);
            s
        })
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(400))]

    #[test]
    fn random_valid_syntax_checks_without_panics(text in program()) {
        let c = compile_source("random.trp", &text);
        let _ = c.render(false, MessageFormat::Human);
        let _ = c.render(false, MessageFormat::Json);
        prop_assert_eq!(c.program.is_some(), !c.has_errors());
        if let Some(program) = c.program {
            let valid = program.validate();
            prop_assert!(valid.is_ok(), "{:?}\n{}", valid, text);
            typed::assert_every_register_typed(&program, &text);
            let program = Arc::new(program);
            for name in ["t", "u"] {
                let Some(top) = program.trp_by_name(name) else { continue };
                // A TRP with non-State parameters cannot be a top TRP; that is not a fault.
                let Ok(mut interp) = Interpreter::new(program.clone(), top) else { continue };
                let state = State {
                    landmarks: vec![Landmark { dist: 0.4, angle: 0.2, attr: 1.0, kind: LandmarkKind::Corner }],
                    ..State::default()
                };
                let _ = interp.tick(&state);
                prop_assert!(interp.fault() != Some(Fault::MalformedIr), "{}", text);
            }
        }
    }
}

#[test]
fn the_generator_reaches_the_checker() {
    // Guard against a generator that only ever produces syntax errors: a fixed sample must
    // contain programs that parse and are then judged by the checker.
    use proptest::strategy::ValueTree;
    use proptest::test_runner::{Config, RngAlgorithm, TestRng, TestRunner};
    let mut runner = TestRunner::new_with_rng(
        Config::default(),
        TestRng::from_seed(RngAlgorithm::ChaCha, &[7; 32]),
    );
    let mut parsed = 0;
    let mut judged = 0;
    for _ in 0..200 {
        let text = program().new_tree(&mut runner).expect("tree").current();
        let c = compile_source("g.trp", &text);
        if !c.diagnostics.iter().any(|d| d.code < "E0100") {
            parsed += 1;
        }
        if c.diagnostics.iter().any(|d| d.code >= "E0100") {
            judged += 1;
        }
    }
    assert!(
        parsed > 150,
        "only {parsed} of 200 generated programs parse"
    );
    assert!(
        judged > 150,
        "only {judged} of 200 generated programs reach the checker's own codes"
    );
}
