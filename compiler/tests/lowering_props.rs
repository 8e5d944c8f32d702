//! Property test of lowering against the IR's contract: random well-formed programs (built
//! from mode-correct literals) check without errors, and the interpreter runs what lowering
//! produced on random states without ever finding malformed IR (a register read before it is
//! written, a wrong arity, a bad index): the checker's guarantees survive lowering.

#[path = "support/typed.rs"]
mod typed;

use proptest::prelude::*;
use std::sync::Arc;
use trp_compiler::interp::{Fault, Interpreter};
use trp_compiler::{compile_source, MessageFormat};
use trp_runtime::{Controller, Landmark, LandmarkKind, Point, Pose, State};

/// Literals that are mode-correct on their own (each binds what it reads).
const LITERALS: &[&str] = &[
    "closest_obst(S, _, D, A), D <= {d} m",
    "closest_obst(S, L, _, _), attr(L) > {d} m",
    "closest_obst(S, _, _, A), A > {a} rad",
    "closest_obst(S, _, _, A), A < {g} deg",
    "landmark(S, L), kind(L) = corner, dist(L) < {d} m",
    "landmark(S, L), angle(L) >= {a} rad",
    "front_zone(S) = obstacle",
    "front_zone(S) = obstacle_free",
    "not in_goal(S)",
    "in_goal_within(S, {d} m)",
    "goal_dist(S) > {d} m",
    "goal_angle(S) < {a} rad",
    "rear(S)",
    "not (closest_obst(S, _, D, _), D < {d} m)",
    "near(S, L), kind(L) != wall",
    "clearance(S) > {d} m",
    "helper(S) = go_fwd",
    "closest_obst(S, _, goal_dist(S), _)",
    "closest_obst(S, L, _, _), landmark(S, L)",
    "closest_obst(S, _, {d} m, _)",
];

const ACTIONS: &[&str] = &[
    "go_fwd",
    "go_backward",
    "turn_left",
    "turn_right",
    "stop",
    "helper",
];

const PRELUDE: &str = "use nav::{State, Landmark, Meters, closest_obst, landmark, dist, angle, attr, kind, goal_dist, goal_angle, in_goal, in_goal_within, rear};

enum Zone { obstacle, obstacle_free }

concept front_zone(S: State) -> Zone {
    obstacle :- closest_obst(S, _, D, _), D <= 0.49 m.
    obstacle_free.
}

pred near(+S: State, -L: Landmark) {
    near(S, L) :- landmark(S, L), dist(L) <= 1 m.
    near(S, L) :- closest_obst(S, L, _, _).
}

pred clearance(+S: State) -> Meters {
    clearance(S) = D :- closest_obst(S, _, D, _).
}

trp helper(S: State) -> Action {
    turn_left :- rear(S).
    go_fwd.
}
";

fn literal() -> impl Strategy<Value = String> {
    (
        prop::sample::select(LITERALS),
        0.1f64..3.0,
        -3.0f64..3.0,
        -170.0f64..170.0,
    )
        .prop_map(|(lit, d, a, g)| {
            lit.replace("{d}", &format!("{d:.2}"))
                .replace("{a}", &format!("{a:.2}"))
                .replace("{g}", &format!("{g:.1}"))
        })
}

fn rule() -> impl Strategy<Value = String> {
    (
        prop::sample::select(ACTIONS),
        prop::collection::vec(literal(), 0..3),
    )
        .prop_map(|(a, lits)| {
            // Each literal binds its own variables; number them per literal so two literals never
            // share one (the only capitals in LITERALS are the variables S, D, A and L).
            let body: Vec<String> = lits
                .iter()
                .enumerate()
                .map(|(i, l)| {
                    l.replace('D', &format!("D{i}"))
                        .replace('A', &format!("A{i}"))
                        .replace('L', &format!("L{i}"))
                })
                .collect();
            if body.is_empty() {
                format!("    {a}.\n")
            } else {
                format!("    {a} :- {}.\n", body.join(", "))
            }
        })
}

fn state() -> impl Strategy<Value = State> {
    let landmark =
        (0.0f64..8.0, -3.1f64..3.1, 0.0f64..4.0, 0usize..4).prop_map(|(dist, angle, attr, k)| {
            Landmark {
                dist,
                angle,
                attr,
                kind: LandmarkKind::ALL[k],
            }
        });
    (
        prop::collection::vec(landmark, 0..6),
        any::<bool>(),
        prop::option::of((-10.0f64..10.0, -10.0f64..10.0)),
    )
        .prop_map(|(landmarks, rear, goal)| State {
            robot: Pose::default(),
            rear,
            goal: goal.map(|(x, y)| Point { x, y }),
            landmarks,
        })
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(200))]

    #[test]
    fn lowered_random_programs_respect_the_ir_contract(
        rules in prop::collection::vec(rule(), 1..6),
        states in prop::collection::vec(state(), 1..5),
    ) {
        let body: String = rules.concat();
        let text = format!("{PRELUDE}\ntrp top(S: State) -> Action {{\n    goal in_goal(S).\n{body}    stop.\n}}\n");
        let c = compile_source("random.trp", &text);
        prop_assert!(!c.has_errors(), "{}\n{}", text, c.render(false, MessageFormat::Human));
        let program = c.program.expect("program without errors");
        // The IR's own contract check: indices, frames, arities, read-before-write.
        let valid = program.validate();
        prop_assert!(valid.is_ok(), "{:?}\n{}", valid, text);
        typed::assert_every_register_typed(&program, &text);
        let program = Arc::new(program);
        let top = program.trp_by_name("top").expect("top");
        let mut interp = Interpreter::new(program, top).expect("interpreter");
        for s in &states {
            let _ = interp.tick(s);
            prop_assert!(interp.fault() != Some(Fault::MalformedIr), "{}", text);
        }
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(1000))]

    /// The check of the issue: every register of 1,000 random checked programs has a type.
    #[test]
    fn every_register_of_1000_random_checked_programs_is_typed(
        rules in prop::collection::vec(rule(), 1..6),
    ) {
        let body: String = rules.concat();
        let text = format!("{PRELUDE}\ntrp top(S: State) -> Action {{\n    goal in_goal(S).\n{body}    stop.\n}}\n");
        let c = compile_source("random.trp", &text);
        prop_assert!(!c.has_errors(), "{}\n{}", text, c.render(false, MessageFormat::Human));
        let program = c.program.expect("program without errors");
        prop_assert!(typed::assert_every_register_typed(&program, &text) > 0);
    }
}
