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

mod properties {
    use super::*;
    use proptest::prelude::*;

    /// The TRP of [`WANDER`] with its rules in the order `perm` (indices into the three).
    fn permuted(perm: &[usize]) -> String {
        let rules = [
            "    go_fwd :- front_zone(S) = obstacle_free.\n",
            "    turn_left :- front_zone(S) = obstacle, closest_obst(S, _, _, A), A <= -1.51 rad.\n",
            "    turn_right.\n",
        ];
        let body: String = perm.iter().map(|&i| rules[i]).collect();
        let start = WANDER.find("trp wander").unwrap();
        format!(
            "{}trp wander(S: State) -> Action {{\n{body}}}\n",
            &WANDER[..start]
        )
    }

    /// Length of a longest common subsequence, the textbook way, to check the moves against.
    fn lcs(a: &[usize], b: &[usize]) -> usize {
        let mut t = vec![vec![0; b.len() + 1]; a.len() + 1];
        for i in 0..a.len() {
            for j in 0..b.len() {
                t[i + 1][j + 1] = if a[i] == b[j] {
                    t[i][j] + 1
                } else {
                    t[i][j + 1].max(t[i + 1][j])
                };
            }
        }
        t[a.len()][b.len()]
    }

    proptest! {
        /// Any consistent renaming of the variables (fresh names, distinct) is no difference.
        #[test]
        fn renaming_variables_consistently_is_no_difference(
            names in proptest::collection::hash_set("[A-Z][a-z0-9]{0,4}", 3),
        ) {
            let names: Vec<String> = names.into_iter().collect();
            prop_assume!(names.iter().all(|n| !["S", "D", "A"].contains(&n.as_str())));
            let renamed = WANDER
                .replace("(S", &format!("({}", names[0]))
                .replace("S)", &format!("{})", names[0]))
                .replace("S,", &format!("{},", names[0]))
                .replace(", D,", &format!(", {},", names[1]))
                .replace("D <=", &format!("{} <=", names[1]))
                .replace(", A)", &format!(", {})", names[2]))
                .replace("A <=", &format!("{} <=", names[2]));
            let d = run(WANDER, &renamed);
            prop_assert!(d.is_empty(), "{:#?}", d);
        }

        /// A permutation of the rules is only moves, as many as the rules outside a longest
        /// common subsequence of the two orders.
        #[test]
        fn a_permutation_is_only_moves(perm in Just(vec![0usize, 1, 2]).prop_shuffle()) {
            let d = run(&permuted(&[0, 1, 2]), &permuted(&perm));
            let moves = d
                .items
                .iter()
                .flat_map(|i| &i.changes)
                .filter(|c| matches!(c, Change::RuleMoved { .. }))
                .count();
            let others = d.items.iter().flat_map(|i| &i.changes).count() - moves;
            prop_assert_eq!(others, 0, "{:#?}", d);
            prop_assert_eq!(moves, 3 - lcs(&[0, 1, 2], &perm));
        }

        /// A new threshold is one threshold change carrying both values.
        #[test]
        fn a_new_threshold_is_one_threshold_change(cm in 1u32..300) {
            let v = f64::from(cm) / 100.0;
            prop_assume!(v != 0.49);
            let new = WANDER.replace("0.49 m", &trp_grammar::print_quantity(v, Some(Unit::M)));
            let d = run(WANDER, &new);
            let details: Vec<&Detail> = d
                .items
                .iter()
                .flat_map(|i| &i.changes)
                .flat_map(|c| match c {
                    Change::RuleChanged { details, .. } => details.iter().collect(),
                    _ => Vec::new(),
                })
                .collect();
            prop_assert_eq!(details.len(), 1);
            let is_threshold = matches!(
                details[0],
                Detail::Threshold { old_value, new_value, .. } if *old_value == 0.49 && *new_value == v
            );
            prop_assert!(is_threshold, "{:?}", details[0]);
        }
    }
}
