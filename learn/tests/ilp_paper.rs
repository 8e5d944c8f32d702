//! The ordered ILP learner on the paper-shaped wander problem: it recovers the three rules
//! with the bearing threshold within 0.01 rad of the generator's, reaches at least 0.949
//! first-match accuracy on 2,000 fresh states' noisy labels, and learns the same rules from
//! ten times the data.

#[path = "common/paper.rs"]
mod paper;

use trp_learn::ilp::{self, BodyLit, Learned, Value};
use trp_runtime::Action;

fn class(learned: &Learned, i: usize) -> Action {
    match learned.target.classes[learned.rules[i].class as usize] {
        Value::Action(a) => a,
        ref other => panic!("not an action: {other:?}"),
    }
}

/// The threshold of the turn_left rule, after checking the list has the paper's shape.
fn check_shape(learned: &Learned) -> f64 {
    let text = print(learned);
    assert_eq!(learned.rules.len(), 3, "three rules expected:\n{text}");
    assert_eq!(class(learned, 0), Action::GoFwd, "{text}");
    assert_eq!(class(learned, 1), Action::TurnLeft, "{text}");
    assert_eq!(class(learned, 2), Action::TurnRight, "{text}");
    assert!(
        learned.rules[2].body.is_empty(),
        "the default is last:\n{text}"
    );
    assert!(
        text.contains("go_fwd :- front_zone(S) = obstacle_free."),
        "{text}"
    );
    let cuts: Vec<f64> = learned.rules[1]
        .body
        .iter()
        .filter_map(|l| match l {
            BodyLit::Cmp {
                le: true, value, ..
            } => Some(*value),
            _ => None,
        })
        .collect();
    assert_eq!(cuts.len(), 1, "one threshold on the bearing:\n{text}");
    cuts[0]
}

fn print(learned: &Learned) -> String {
    let parsed = trp_grammar::parse(paper::WANDER);
    let mut module = parsed.module;
    let compiled = trp_compiler::compile_source("wander.trp", paper::WANDER);
    let program = compiled.program.expect("compiles");
    assert!(ilp::emit::replace_rules(
        &mut module,
        learned,
        &program,
        vec![]
    ));
    let text = trp_grammar::print(&module);
    let start = text.find("trp wander").expect("the TRP is printed");
    let end = start + text[start..].find("\n}\n").expect("closed") + 3;
    text[start..end].to_string()
}

#[test]
fn recovers_the_three_rules_at_1617_states() {
    let problem = paper::problem(1_617, 1);
    let learned = ilp::learn(&problem).expect("learns");
    let t = check_shape(&learned);
    assert!((t - paper::THRESHOLD).abs() <= 0.01, "threshold {t}");
    let test = paper::states(2_000, 2);
    let states: Vec<_> = test.iter().map(|(s, _)| s.clone()).collect();
    let got = ilp::classify(&problem, &learned, &states).expect("classifies");
    let right = got
        .iter()
        .zip(&test)
        .filter(|(c, (_, a))| learned.target.classes[**c as usize] == Value::Action(*a))
        .count();
    let accuracy = right as f64 / test.len() as f64;
    assert!(accuracy >= 0.949, "test accuracy {accuracy}");
    insta::assert_snapshot!(print(&learned));
}

#[test]
fn same_rules_at_16170_states() {
    let small = ilp::learn(&paper::problem(1_617, 1)).expect("learns");
    let large = ilp::learn(&paper::problem(16_170, 3)).expect("learns");
    let t = check_shape(&large);
    assert!((t - paper::THRESHOLD).abs() <= 0.01, "threshold {t}");
    let shape = |l: &Learned| -> Vec<(u32, usize)> {
        l.rules.iter().map(|r| (r.class, r.body.len())).collect()
    };
    assert_eq!(shape(&small), shape(&large));
}

/// 161,700 states: slow in a debug build, so only in release (`cargo test --release`).
#[test]
#[cfg_attr(debug_assertions, ignore = "161,700 states: run with --release")]
fn same_rules_at_161700_states() {
    let small = ilp::learn(&paper::problem(1_617, 1)).expect("learns");
    let large = ilp::learn(&paper::problem(161_700, 4)).expect("learns");
    let t = check_shape(&large);
    assert!((t - paper::THRESHOLD).abs() <= 0.01, "threshold {t}");
    let shape = |l: &Learned| -> Vec<(u32, usize)> {
        l.rules.iter().map(|r| (r.class, r.body.len())).collect()
    };
    assert_eq!(shape(&small), shape(&large));
}

#[test]
fn the_same_input_gives_the_same_rules() {
    let a = ilp::learn(&paper::problem(1_617, 1)).expect("learns");
    let b = ilp::learn(&paper::problem(1_617, 1)).expect("learns");
    assert_eq!(print(&a), print(&b));
}

#[test]
fn the_users_goal_rule_stays_first_when_the_rules_are_replaced() {
    let source = paper::WANDER
        .replace("closest_obst, rear}", "closest_obst, rear, in_goal}")
        .replace(
            "trp wander(S: State) -> Action {\n",
            "trp wander(S: State) -> Action {\n    goal in_goal(S).\n",
        );
    assert!(source.contains("goal in_goal(S)."), "{source}");
    let compiled = trp_compiler::compile_source("wander.trp", &source);
    let program = compiled.program.expect("compiles");
    let learned = ilp::learn(&paper::problem(1_617, 1)).expect("learns");
    let mut module = trp_grammar::parse(&source).module;
    assert!(ilp::emit::replace_rules(
        &mut module,
        &learned,
        &program,
        vec![]
    ));
    let text = trp_grammar::print(&module);
    let body = &text[text.find("trp wander").expect("printed")..];
    assert!(
        body.starts_with("trp wander(S: State) -> Action {\n    goal in_goal(S).\n"),
        "{body}"
    );
    assert_eq!(body.matches("goal in_goal(S).").count(), 1, "{body}");
    assert!(
        body.contains("go_fwd :- front_zone(S) = obstacle_free."),
        "{body}"
    );
}
