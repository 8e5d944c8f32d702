//! The structural diff on small pairs: what is and is not a difference.

use super::*;

fn run(old: &str, new: &str) -> Diff {
    let (a, b) = (trp_grammar::parse(old), trp_grammar::parse(new));
    assert!(a.errors.is_empty() && b.errors.is_empty());
    diff(
        Side {
            module: &a.module,
            text: old,
        },
        Side {
            module: &b.module,
            text: new,
        },
    )
}

const WANDER: &str = "use nav::{State, closest_obst};\n\
enum Zone { obstacle, obstacle_free }\n\
concept front_zone(S: State) -> Zone {\n    obstacle :- closest_obst(S, _, D, _), D <= 0.49 m.\n    obstacle_free.\n}\n\
trp wander(S: State) -> Action {\n    go_fwd :- front_zone(S) = obstacle_free.\n    turn_left :- front_zone(S) = obstacle, closest_obst(S, _, _, A), A <= -1.51 rad.\n    turn_right.\n}\n";

#[test]
fn the_same_program_relaid_recommented_and_renamed_is_no_difference() {
    let old = WANDER.replace("-1.51 rad", "-1.5707963267948966 rad");
    let relaid = old
        .replace("(S", "(X")
        .replace(", D", ", Dist")
        .replace("D <=", "Dist <=")
        .replace("A)", "Angle)")
        .replace("A <=", "Angle <=")
        .replace("\n    ", "\n  // a comment\n        ")
        .replace("-1.5707963267948966 rad", "-90 deg");
    let d = run(&old, &relaid);
    assert!(d.is_empty(), "{d:#?}");
}

#[test]
fn a_parameter_is_not_a_local_variable() {
    let old = "trp t(S: State, T: State) -> Action {\n    go_fwd :- p(S, X).\n}\n";
    let new = "trp t(S: State, T: State) -> Action {\n    go_fwd :- p(X, S).\n}\n";
    assert!(!run(old, new).is_empty());
}

#[test]
fn a_threshold_change_names_both_values_and_the_unit() {
    let d = run(WANDER, &WANDER.replace("0.49 m", "0.52 m"));
    assert_eq!(d.items.len(), 1);
    let Change::RuleChanged { details, old, new } = &d.items[0].changes[0] else {
        panic!("{d:#?}")
    };
    assert_eq!((old.index, new.index), (1, 1));
    assert_eq!(
        details[0],
        Detail::Threshold {
            old: "D <= 0.49 m".into(),
            new: "D <= 0.52 m".into(),
            old_value: 0.49,
            new_value: 0.52,
            old_unit: Some("m".into()),
            new_unit: Some("m".into()),
            old_quantity: "0.49 m".into(),
            new_quantity: "0.52 m".into(),
        }
    );
}

#[test]
fn a_swap_is_one_move_that_overtakes_the_other_rule() {
    let swapped = WANDER.replace(
        "    go_fwd :- front_zone(S) = obstacle_free.\n    turn_left :- front_zone(S) = obstacle, closest_obst(S, _, _, A), A <= -1.51 rad.\n",
        "    turn_left :- front_zone(S) = obstacle, closest_obst(S, _, _, A), A <= -1.51 rad.\n    go_fwd :- front_zone(S) = obstacle_free.\n",
    );
    let d = run(WANDER, &swapped);
    let changes = &d.items[0].changes;
    assert_eq!(changes.len(), 1, "{changes:#?}");
    let Change::RuleMoved {
        overtaken,
        can_change_decisions,
        ..
    } = &changes[0]
    else {
        panic!("{changes:#?}")
    };
    assert_eq!(overtaken.len(), 1);
    assert!(*can_change_decisions);
}

#[test]
fn a_renamed_trp_and_its_references_are_one_rename() {
    let two = format!("{WANDER}trp top(S: State) -> Action {{\n    wander.\n}}\n");
    let renamed = two
        .replace("trp wander", "trp roam")
        .replace("    wander.", "    roam.");
    let d = run(&two, &renamed);
    assert_eq!(d.items.len(), 1, "{d:#?}");
    assert_eq!(d.items[0].status, Status::Renamed);
    assert_eq!(d.items[0].old_name.as_deref(), Some("wander"));
    assert_eq!(d.new_name("wander"), "roam");
}

#[test]
fn a_renamed_variant_carries_over_to_its_uses() {
    let d = run(WANDER, &WANDER.replace("obstacle_free", "clear"));
    assert_eq!(d.items.len(), 1, "{d:#?}");
    assert_eq!(
        d.items[0].changes,
        vec![Change::VariantRenamed {
            old: "obstacle_free".into(),
            new: "clear".into()
        }]
    );
}

#[test]
fn an_added_literal_keeps_the_variables_by_name() {
    let more = WANDER
        .replace("A <= -1.51 rad.", "A <= -1.51 rad, D2 <= 1 m.")
        .replace("closest_obst(S, _, _, A)", "closest_obst(S, _, D2, A)");
    let d = run(WANDER, &more);
    let Change::RuleChanged { details, .. } = &d.items[0].changes[0] else {
        panic!("{d:#?}")
    };
    assert_eq!(
        details,
        &vec![
            Detail::LiteralChanged {
                old: "closest_obst(S, _, _, A)".into(),
                new: "closest_obst(S, _, D2, A)".into()
            },
            Detail::LiteralAdded {
                text: "D2 <= 1 m".into()
            },
        ]
    );
}
