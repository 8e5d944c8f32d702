//! Tests of FOSeq: the paper's worked example, hand-counted evaluations, and the incremental
//! induction checked against a naive rescanning one.

use super::text::read_sequences;
use super::*;
use proptest::prelude::*;

fn seqs(text: &str) -> (Symbols, Vec<Vec<Terminal>>) {
    let mut symbols = Symbols::new();
    let s = read_sequences(text, &mut symbols).expect("test sequences are well formed");
    (symbols, s.into_iter().map(|s| s.terms).collect())
}

/// The paper's sequence (Sec. VI) with its elided middle completed by a second
/// `orient(turn_left) wander(go_fwd) orient(turn_right) wander(go_fwd)`: the robot turned
/// towards the goal to the left and to the right twice each.
const PAPER: &str = "orient(turn_left) wander(go_fwd) wander(turn_left) wander(go_fwd) \
    orient(turn_right) wander(go_fwd) orient(turn_left) wander(go_fwd) orient(turn_right) \
    wander(go_fwd) wander(turn_right) wander(go_fwd) in_goal(nil)";

#[test]
fn paper_worked_example() {
    let (symbols, s) = seqs(PAPER);
    let g = induce(&s[0], &InduceOptions::default());
    assert_eq!(
        g.display(&symbols).to_string(),
        "R1 -> orient(turn_left) wander(go_fwd)\n\
         R2 -> orient(turn_right) wander(go_fwd)\n\
         S -> R1 wander(turn_left) wander(go_fwd) R2 R1 R2 wander(turn_right) wander(go_fwd) in_goal(nil)\n"
    );
    assert_eq!(g.expand(), s[0]);
}

#[test]
fn longer_ngrams_are_flattened() {
    let (symbols, s) = seqs("a b c x a b c y a b c");
    let g = induce(&s[0], &InduceOptions::default());
    assert_eq!(
        g.display(&symbols).to_string(),
        "R1 -> a b c\nS -> R1 x R1 y R1\n"
    );
    let g = induce(
        &s[0],
        &InduceOptions {
            flatten: false,
            ..InduceOptions::default()
        },
    );
    assert_eq!(
        g.display(&symbols).to_string(),
        "R1 -> a b\nR2 -> R1 c\nS -> R2 x R2 y R2\n"
    );
}

#[test]
fn runs_count_non_overlapping() {
    // a a a: one occurrence of `a a`, not two, so no rule at t = 2.
    let (symbols, s) = seqs("a a a b");
    let g = induce(&s[0], &InduceOptions::default());
    assert_eq!(g.display(&symbols).to_string(), "S -> a a a b\n");
    // a a a a: two, replaced left to right; then R1 R1 occurs once.
    let (symbols, s) = seqs("a a a a b a a");
    let g = induce(&s[0], &InduceOptions::default());
    assert_eq!(
        g.display(&symbols).to_string(),
        "R1 -> a a\nS -> R1 R1 b R1\n"
    );
}

#[test]
fn min_support_three() {
    let (symbols, s) = seqs("a b x a b y a b z c d c d");
    let opts = InduceOptions {
        min_support: 3,
        ..InduceOptions::default()
    };
    let g = induce(&s[0], &opts);
    assert_eq!(
        g.display(&symbols).to_string(),
        "R1 -> a b\nS -> R1 x R1 y R1 z c d c d\n"
    );
}

#[test]
fn eval_counted_by_hand() {
    // G: R1 -> a b, R2 -> R1 c (yield a b c).
    let (_, s) = seqs("a b c\na b c a b\nd a b d\nd d d\na c b");
    let (a, b, c) = (Sym::T(s[0][0]), Sym::T(s[0][1]), Sym::T(s[0][2]));
    let g = Grammar::new(vec![vec![a, b], vec![Sym::N(0), c]], vec![Sym::N(1)]).unwrap();
    // "a b c": R2 covers 3 of 3 -> 1.
    // "a b c a b": R2 + R1 cover 5 of 5 -> 1.
    // "d a b d": R1 covers 2 of 4 -> 0.5.
    // "d d d": nothing -> 0.
    // "a c b": nothing (no yield is a substring) -> 0.
    let parses: Vec<Parse> = s.iter().map(|q| parse(&g, q)).collect();
    let counts: Vec<(usize, usize)> = parses.iter().map(|p| (p.covered, p.failed)).collect();
    assert_eq!(counts, vec![(3, 0), (5, 0), (2, 2), (0, 3), (0, 3)]);
    assert_eq!(
        parses[1].pieces,
        vec![
            Piece::Rule {
                rule: 1,
                start: 0,
                len: 3
            },
            Piece::Rule {
                rule: 0,
                start: 3,
                len: 2
            }
        ]
    );
    assert_eq!(eval(&g, &s), 2.5);
}

#[test]
fn eval_prefers_the_parse_covering_most() {
    // Yields `a b` and `b c d`: in "a b c d" the greedy leftmost match `a b` leaves c d
    // uncovered (2 of 4); the exact parse takes a + `b c d` (3 of 4).
    let (_, s) = seqs("a b c d\nx");
    let (a, b, c, d) = (
        Sym::T(s[0][0]),
        Sym::T(s[0][1]),
        Sym::T(s[0][2]),
        Sym::T(s[0][3]),
    );
    let g = Grammar::new(vec![vec![a, b], vec![b, c, d]], vec![]).unwrap();
    let p = parse(&g, &s[0]);
    assert_eq!((p.covered, p.failed), (3, 1));
    assert_eq!(eval(&g, &s), 0.75);
}

#[test]
fn grammar_new_rejects_forward_references() {
    assert_eq!(
        Grammar::new(vec![vec![Sym::N(0), Sym::T(1)]], vec![]),
        Err(GrammarError::ForwardReference { rule: 1, target: 1 })
    );
    assert_eq!(
        Grammar::new(vec![vec![Sym::T(0)]], vec![]),
        Err(GrammarError::ShortBody { rule: 1, len: 1 })
    );
}

#[test]
fn generalisation_modifies_and_adds() {
    // Three demonstrations: the first turns left, the second right, the third both. The seed
    // (the third, covering most) lacks the second's `wander(turn_right) wander(go_fwd)` loop.
    let text = "\
        orient(turn_left) wander(go_fwd) wander(turn_left) orient(turn_left) wander(go_fwd) in_goal(nil)\n\
        wander(turn_right) wander(go_fwd) orient(turn_right) wander(turn_right) wander(go_fwd) orient(turn_right) in_goal(nil)\n\
        orient(turn_left) wander(go_fwd) orient(turn_right) orient(turn_left) wander(go_fwd) orient(turn_right) in_goal(nil)\n";
    let (symbols, s) = seqs(text);
    let learned = learn(&s, &LearnOptions::default());
    let show = |g: &Grammar| g.display(&symbols).to_string();
    assert_eq!(
        show(&learned.grammars[0]),
        "R1 -> orient(turn_left) wander(go_fwd)\nS -> R1 wander(turn_left) R1 in_goal(nil)\n"
    );
    assert_eq!(
        show(&learned.grammars[1]),
        "R1 -> wander(turn_right) wander(go_fwd) orient(turn_right)\nS -> R1 R1 in_goal(nil)\n"
    );
    // Scores: G0 covers 4/6, 0/7, 4/7; G1 0/6, 6/7, 0/7; G2 (R1 = the 3-gram) 0/6, 0/7, 6/7.
    let expect = [4.0 / 6.0 + 4.0 / 7.0, 6.0 / 7.0, 6.0 / 7.0];
    for (got, want) in learned.scores.iter().zip(expect) {
        assert!((got - want).abs() < 1e-12, "{got} vs {want}");
    }
    assert_eq!(learned.best, vec![0, 1, 2]);
    // G1 and G2 each have one rule new to G0 and the same gap: sequence order. G1's 3-gram is
    // two edits from R1, so it is added; G2's 3-gram extends R1 by one item, but that
    // modification loses 4/6 on the first demonstration for 2/7 on the third, so it is added.
    assert_eq!(learned.adaptations.len(), 2);
    assert!(matches!(
        learned.adaptations[0],
        Adaptation::Add { source: 1, .. }
    ));
    assert!(matches!(
        learned.adaptations[1],
        Adaptation::Add { source: 2, .. }
    ));
    assert_eq!(
        show(&learned.grammar),
        "R1 -> orient(turn_left) wander(go_fwd)\n\
         R2 -> wander(turn_right) wander(go_fwd) orient(turn_right)\n\
         R3 -> orient(turn_left) wander(go_fwd) orient(turn_right)\n\
         S -> R1 wander(turn_left) R1 in_goal(nil)\n"
    );
    assert!((learned.score - (4.0 / 6.0 + 6.0 / 7.0 + 6.0 / 7.0)).abs() < 1e-12);
    assert_eq!(learned.grammar.expand(), s[0]);
}

#[test]
fn generalisation_modifies_a_rule() {
    // The seed turns `a b c` where the two other demonstrations turn `a b d`; the seed is the
    // best grammar for its long `m1 m2 m3 m4`, which the others show once each.
    let (symbols, s) = seqs(
        "k1 k2 x1 m1 m2 m3 m4 x2 a b c x3 k1 k2 x4 m1 m2 m3 m4 x5 a b c\n\
         k1 k2 y1 m1 m2 m3 m4 y2 a b d y3 k1 k2 y4 a b d\n\
         k1 k2 z1 m1 m2 m3 m4 z2 a b d z3 k1 k2 z4 a b d",
    );
    let learned = learn(&s, &LearnOptions::default());
    // G0: 18/23 + 8/18 + 8/18; G1 and G2: 4/23 + 10/18 + 10/18 (M occurs once in each).
    assert_eq!(learned.best[0], 0);
    assert!((learned.scores[0] - (18.0 / 23.0 + 16.0 / 18.0)).abs() < 1e-12);
    // a b c -> a b d loses 6/23 on the seed and gains 6/18 on each other: +0.406, applied
    // before the addition (+0.667) because a modification that helps comes first.
    assert_eq!(learned.adaptations.len(), 1, "{:?}", learned.adaptations);
    assert!(matches!(
        learned.adaptations[0],
        Adaptation::Modify {
            rule: 2,
            source: 1,
            ..
        }
    ));
    assert_eq!(
        learned.grammar.display(&symbols).to_string(),
        "R1 -> k1 k2\nR2 -> m1 m2 m3 m4\nR3 -> a b d\n\
         S -> R1 x1 R2 x2 a b c x3 R1 x4 R2 x5 a b c\n"
    );
    assert!((learned.score - (12.0 / 23.0 + 28.0 / 18.0)).abs() < 1e-12);
    assert_eq!(learned.final_coverage.len(), 3);
}

#[test]
fn text_errors_name_line_and_column() {
    let mut symbols = Symbols::new();
    let errs = read_sequences("a b\n\n  c( d\nok f(x,1) g(x))\n", &mut symbols).unwrap_err();
    let shown: Vec<String> = errs.iter().map(ToString::to_string).collect();
    assert_eq!(
        shown,
        vec![
            "line 3, column 5: term `c(`: expected an argument (a name or a number)",
            "line 4, column 15: term `g(x))`: text after the closing `)`",
        ]
    );
}

/// Re-Pair by rescanning, with the same tie-breaks: the reference the incremental engine must
/// agree with (flattening off).
fn naive(seq: &[Terminal], t: u32) -> Grammar {
    let terminals = seq.iter().copied().max().map_or(0, |m| m + 1);
    let mut s: Vec<u32> = seq.to_vec();
    let mut rules: Vec<(u32, u32)> = Vec::new();
    loop {
        let mut best: Option<(u32, std::cmp::Reverse<usize>, (u32, u32))> = None;
        let mut seen: std::collections::HashMap<(u32, u32), (u32, usize, usize)> =
            Default::default();
        for i in 0..s.len().saturating_sub(1) {
            let key = (s[i], s[i + 1]);
            let e = seen.entry(key).or_insert((0, i, usize::MAX));
            // Non-overlapping, left to right: skip an occurrence overlapping the last one.
            if e.2 != usize::MAX && e.2 + 1 == i {
                continue;
            }
            e.0 += 1;
            e.2 = i;
        }
        for (&key, &(count, first, _)) in &seen {
            let cand = (count, std::cmp::Reverse(first), key);
            if count >= t && best.is_none_or(|b| (cand.0, cand.1) > (b.0, b.1)) {
                best = Some(cand);
            }
        }
        let Some((_, _, pair)) = best else { break };
        let x = terminals + rules.len() as u32;
        rules.push(pair);
        let mut out = Vec::new();
        let mut i = 0;
        while i < s.len() {
            if i + 1 < s.len() && (s[i], s[i + 1]) == pair {
                out.push(x);
                i += 2;
            } else {
                out.push(s[i]);
                i += 1;
            }
        }
        s = out;
    }
    let sym = |v: u32| {
        if v < terminals {
            Sym::T(v)
        } else {
            Sym::N(v - terminals)
        }
    };
    Grammar::new(
        rules.iter().map(|&(a, b)| vec![sym(a), sym(b)]).collect(),
        s.iter().map(|&v| sym(v)).collect(),
    )
    .unwrap()
}

/// Non-overlapping left-to-right occurrences of each pair of `s`.
fn max_pair_support(s: &[Sym]) -> u32 {
    let mut seen: std::collections::HashMap<(Sym, Sym), (u32, usize)> = Default::default();
    for i in 0..s.len().saturating_sub(1) {
        let e = seen.entry((s[i], s[i + 1])).or_insert((0, usize::MAX));
        if e.1 != usize::MAX && e.1 + 1 == i {
            continue;
        }
        e.0 += 1;
        e.1 = i;
    }
    seen.values().map(|v| v.0).max().unwrap_or(0)
}

fn sequence(alphabet: u32, max_len: usize) -> impl Strategy<Value = Vec<Terminal>> {
    prop::collection::vec(0..alphabet, 0..max_len)
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(512))]

    #[test]
    fn grammar_reexpands_to_its_sequence(
        seq in prop_oneof![sequence(2, 300), sequence(4, 300), sequence(12, 200)],
        t in 2u32..4,
        flatten in any::<bool>(),
    ) {
        let g = induce(&seq, &InduceOptions { min_support: t, flatten });
        prop_assert_eq!(g.expand(), seq.clone());
        prop_assert!(max_pair_support(g.start()) < t);
        prop_assert!(Grammar::new(g.rules().to_vec(), g.start().to_vec()).is_ok());
        // Every rule is used: from S or from a later rule's body.
        let mut used = vec![false; g.rules().len()];
        for s in g.start().iter().chain(g.rules().iter().flatten()) {
            if let Sym::N(r) = *s { used[r as usize] = true; }
        }
        prop_assert!(used.iter().all(|&u| u));
    }

    #[test]
    fn incremental_matches_rescanning(
        seq in prop_oneof![sequence(2, 200), sequence(3, 200), sequence(8, 150)],
        t in 2u32..4,
    ) {
        let g = induce(&seq, &InduceOptions { min_support: t, flatten: false });
        prop_assert_eq!(g, naive(&seq, t));
    }
}

mod applicable {
    use super::super::applicable::{label, Candidate};
    use trp_runtime::{Action, Controller, Decision, Firing, Point, State};

    /// A TRP stand-in: the action for the robot's x (a tick's "state"), through `depth` firings.
    struct Table {
        actions: Vec<Option<Action>>,
        depth: usize,
    }

    impl Controller for Table {
        fn tick(&mut self, state: &State) -> Decision {
            let x = state.robot.x as usize;
            match self.actions.get(x).copied().flatten() {
                Some(action) => Decision {
                    action,
                    chain: vec![Firing { trp: 0, rule: 1 }; self.depth],
                    no_rule: false,
                },
                None => Decision {
                    no_rule: true,
                    ..Decision::default()
                },
            }
        }

        fn trp_name(&self, _: u32) -> &str {
            "table"
        }
    }

    fn at(x: f64) -> State {
        let mut s = State::default();
        s.robot.x = x;
        s.goal = Some(Point { x: 9.0, y: 0.0 });
        s
    }

    #[test]
    fn steps_become_terms_with_ties_broken_and_runs_collapsed() {
        use Action::*;
        // orient turns at 1-2 and 5, else delegates to wander (depth 2); wander goes forward
        // except at 4 (turn_left).
        let mut orient = Table {
            actions: vec![
                Some(GoFwd),
                Some(TurnLeft),
                Some(TurnLeft),
                Some(GoFwd),
                Some(TurnLeft),
                Some(TurnRight),
                Some(GoFwd),
                Some(GoFwd),
            ],
            depth: 2,
        };
        let mut wander = Table {
            actions: vec![
                Some(GoFwd),
                Some(GoFwd),
                Some(GoFwd),
                Some(GoFwd),
                Some(TurnLeft),
                Some(GoFwd),
                Some(GoFwd),
                Some(GoFwd),
            ],
            depth: 1,
        };
        let states: Vec<State> = (0..10).map(|x| at(x as f64)).collect();
        // Demonstrated: fwd, left, left, fwd, left, right, backward (nobody), fwd, then goal.
        let demo = [
            GoFwd, TurnLeft, TurnLeft, GoFwd, TurnLeft, TurnRight, GoBackward, GoFwd, Nil, Nil,
        ];
        let steps = states.iter().zip(demo);
        let mut candidates = [
            Candidate {
                name: "orient".into(),
                controller: &mut orient,
            },
            Candidate {
                name: "wander".into(),
                controller: &mut wander,
            },
        ];
        let mut goal = |s: &State| s.robot.x >= 8.0;
        let l = label(steps, &mut candidates, &mut goal, true);
        assert_eq!(
            l.terms,
            vec![
                "wander(go_fwd)",     // both agree; wander's own rule (shorter chain)
                "orient(turn_left)",  // 1, 2 collapsed
                "wander(go_fwd)",     // 3
                "wander(turn_left)",  // 4: both turn left; wander's own rule did
                "orient(turn_right)", // 5
                "unexplained(go_backward)",
                "wander(go_fwd)",
                "in_goal(nil)", // 8, 9 collapsed
            ]
        );
        assert_eq!(l.goal, 2);
        assert_eq!(l.unexplained, 1);
        assert_eq!(l.ties, 4); // steps 0, 3, 4, 7
        assert_eq!(l.explained, vec![3, 4]);
    }

    #[test]
    fn equal_ties_keep_the_previous_trp_then_the_first() {
        use Action::*;
        let mut a = Table {
            actions: vec![Some(GoFwd), Some(TurnLeft), Some(TurnLeft), Some(GoFwd)],
            depth: 1,
        };
        let mut b = Table {
            actions: vec![Some(TurnLeft), Some(TurnLeft), Some(TurnRight), Some(GoFwd)],
            depth: 1,
        };
        let states: Vec<State> = (0..4).map(|x| at(x as f64)).collect();
        let demo = [TurnLeft, TurnLeft, TurnLeft, GoFwd];
        let mut candidates = [
            Candidate {
                name: "a".into(),
                controller: &mut a,
            },
            Candidate {
                name: "b".into(),
                controller: &mut b,
            },
        ];
        let mut goal = |_: &State| false;
        let l = label(states.iter().zip(demo), &mut candidates, &mut goal, false);
        // 0: only b; 1: both, b explained the step before; 2: only a; 3: both, a before.
        assert_eq!(
            l.terms,
            vec!["b(turn_left)", "b(turn_left)", "a(turn_left)", "a(go_fwd)"]
        );
    }
}
