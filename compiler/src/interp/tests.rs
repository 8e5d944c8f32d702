//! Interpreter tests on hand-built IR: rule order, goal/nil, delegation, generators and
//! backtracking (built-in and clause-defined), negation, memoisation, and the guards that keep
//! a bad program from looping or panicking.

use super::*;
use crate::ir::*;
use trp_runtime::{Landmark, LandmarkKind, Point, Pose};

const OBSTACLE: Value = Value::Enum(EnumId(0), 0);
const OBSTACLE_FREE: Value = Value::Enum(EnumId(0), 1);
const S: Operand = Operand::Reg(Reg(0));

fn r(i: u32) -> Operand {
    Operand::Reg(Reg(i))
}

fn num(x: f64) -> Operand {
    Operand::Const(Value::Num(x))
}

fn src(line: u32, text: &str) -> Source {
    Source {
        file: "test.trp".into(),
        line,
        text: text.into(),
    }
}

fn state_param() -> Vec<Param> {
    vec![Param {
        name: "S".into(),
        ty: RegType::State,
    }]
}

fn rule(kind: RuleKind, ops: Vec<Op>) -> Rule {
    Rule {
        regs: Vec::new(), // hand-built IR is untyped
        kind,
        cond: Cond { ops },
        source: src(1, "rule"),
    }
}

fn act(a: Action) -> RuleKind {
    RuleKind::Action(ActionTarget::Primitive(a))
}

fn delegate(trp: u32) -> RuleKind {
    RuleKind::Action(ActionTarget::Trp {
        trp: TrpId(trp),
        args: vec![S],
    })
}

fn trp(name: &str, num_regs: u32, rules: Vec<Rule>) -> Trp {
    Trp {
        name: name.into(),
        params: state_param(),
        num_regs,
        rules,
        source: src(1, name),
    }
}

fn cmp(lhs: Operand, op: CmpOp, rhs: Operand) -> Op {
    Op::Compare { lhs, op, rhs }
}

fn builtin(builtin: Builtin, inputs: Vec<Operand>, outputs: &[u32]) -> Op {
    Op::CallBuiltin {
        builtin,
        inputs,
        outputs: outputs.iter().map(|&i| Reg(i)).collect(),
    }
}

fn front_zone_is(value: Value) -> Vec<Op> {
    vec![
        Op::EvalConcept {
            concept: ConceptId(0),
            args: vec![S],
            out: Reg(1),
        },
        cmp(r(1), CmpOp::Eq, Operand::Const(value)),
    ]
}

/// The paper's wander (Sec. V) with its front_zone concept, as lowering would build it.
fn wander_program() -> Program {
    let front_zone = Concept {
        name: "front_zone".into(),
        params: state_param(),
        result: RegType::Enum(EnumId(0)),
        num_regs: 4,
        rules: vec![
            ConceptRule {
                regs: Vec::new(), // hand-built IR is untyped
                value: Operand::Const(OBSTACLE),
                cond: Cond {
                    ops: vec![
                        builtin(Builtin::ClosestObst, vec![S], &[1, 2, 3]),
                        cmp(r(2), CmpOp::Le, num(0.49)),
                    ],
                },
                source: src(5, "obstacle :- ..."),
            },
            ConceptRule {
                regs: Vec::new(), // hand-built IR is untyped
                value: Operand::Const(OBSTACLE_FREE),
                cond: Cond::default(),
                source: src(6, "obstacle_free."),
            },
        ],
        source: src(4, "concept front_zone(S: State) -> Zone"),
    };
    let mut turn_left = front_zone_is(OBSTACLE);
    turn_left.push(builtin(Builtin::ClosestObst, vec![S], &[2, 3, 4]));
    turn_left.push(cmp(r(4), CmpOp::Le, num(-1.51)));
    let wander = trp(
        "wander",
        5,
        vec![
            rule(act(Action::GoFwd), front_zone_is(OBSTACLE_FREE)),
            rule(act(Action::TurnLeft), turn_left),
            rule(act(Action::TurnRight), front_zone_is(OBSTACLE)),
        ],
    );
    Program {
        trps: vec![wander],
        concepts: vec![front_zone],
        enums: vec![Enum {
            name: "Zone".into(),
            variants: vec!["obstacle".into(), "obstacle_free".into()],
        }],
        ..Program::default()
    }
}

fn lm(dist: f64, angle: f64) -> Landmark {
    Landmark {
        dist,
        angle,
        attr: 1.0,
        kind: LandmarkKind::Wall,
    }
}

fn state_with(landmarks: Vec<Landmark>) -> State {
    State {
        landmarks,
        ..State::default()
    }
}

fn run(program: Program, state: &State) -> (Decision, Interpreter) {
    let mut interp = Interpreter::new(Arc::new(program), TrpId(0)).unwrap();
    let decision = interp.tick(state);
    (decision, interp)
}

fn firing(trp: u32, rule: u32) -> Firing {
    Firing { trp, rule }
}

#[test]
fn first_rule_that_holds_fires() {
    let cases = [
        (vec![], Action::GoFwd, 0),
        (vec![lm(3.0, 0.0)], Action::GoFwd, 0),
        (vec![lm(0.3, -1.6), lm(2.0, 0.0)], Action::TurnLeft, 1),
        (vec![lm(0.3, 0.2)], Action::TurnRight, 2),
        // Exactly at the thresholds: <= holds.
        (vec![lm(0.49, -1.51)], Action::TurnLeft, 1),
    ];
    for (landmarks, action, rule) in cases {
        let (d, _) = run(wander_program(), &state_with(landmarks.clone()));
        assert_eq!(d.action, action, "{landmarks:?}");
        assert_eq!(d.chain, vec![firing(0, rule)]);
        assert!(!d.no_rule);
    }
}

#[test]
fn nan_distances_never_count_as_obstacles() {
    let (d, interp) = run(wander_program(), &state_with(vec![lm(f64::NAN, -2.0)]));
    assert_eq!(d.action, Action::GoFwd);
    assert_eq!(interp.fault(), None);
}

/// goto: goal in_goal(S). wander :- orient(S) = nil. ...; here: goal, then delegate to wander.
fn goal_then_wander() -> Program {
    let mut p = wander_program();
    p.trps.push(trp(
        "goto",
        1,
        vec![
            rule(RuleKind::Goal, vec![builtin(Builtin::InGoal, vec![S], &[])]),
            rule(delegate(0), vec![]),
        ],
    ));
    p
}

#[test]
fn goal_answers_nil_and_delegation_extends_the_chain() {
    let program = Arc::new(goal_then_wander());
    let mut interp = Interpreter::new(program, TrpId(1)).unwrap();
    let mut at_goal = state_with(vec![lm(0.3, 0.2)]);
    at_goal.goal = Some(Point { x: 0.2, y: 0.1 });
    let d = interp.tick(&at_goal);
    assert_eq!(
        (d.action, d.chain.clone()),
        (Action::Nil, vec![firing(1, 0)])
    );

    at_goal.goal = Some(Point { x: 5.0, y: 0.0 });
    let d = interp.tick(&at_goal);
    assert_eq!(d.action, Action::TurnRight);
    assert_eq!(d.chain, vec![firing(1, 1), firing(0, 2)]);
    assert_eq!(interp.trp_name(1), "goto");
    assert_eq!(interp.trp_name(7), "<unknown>");
}

#[test]
fn no_rule_answers_stop_with_the_flag() {
    let program = Program {
        trps: vec![trp(
            "picky",
            1,
            vec![rule(
                act(Action::GoFwd),
                vec![builtin(Builtin::Rear, vec![S], &[])],
            )],
        )],
        ..Program::default()
    };
    let (d, interp) = run(program, &State::default());
    assert_eq!(
        d,
        Decision {
            action: Action::Stop,
            chain: vec![],
            no_rule: true
        }
    );
    assert_eq!(interp.fault(), None);
}

#[test]
fn no_rule_in_a_delegate_keeps_the_chain_so_far() {
    let program = Program {
        trps: vec![
            trp("top", 1, vec![rule(delegate(1), vec![])]),
            trp("empty", 1, vec![]),
        ],
        ..Program::default()
    };
    let (d, _) = run(program, &State::default());
    assert!(d.no_rule);
    assert_eq!(d.action, Action::Stop);
    assert_eq!(d.chain, vec![firing(0, 0)]);
}

/// `go_fwd :- landmark(S, L), dist(L) < 1 m, angle(L) > 0 rad.` with registers L=1, D=2, A=3.
fn near_left_rule() -> Vec<Op> {
    vec![
        Op::ForEachLandmark {
            state: S,
            out: Reg(1),
        },
        builtin(Builtin::Dist, vec![r(1)], &[2]),
        cmp(r(2), CmpOp::Lt, num(1.0)),
        builtin(Builtin::Angle, vec![r(1)], &[3]),
        cmp(r(3), CmpOp::Gt, num(0.0)),
    ]
}

#[test]
fn generators_backtrack_and_the_first_solution_is_kept() {
    // The concept's value is the distance of the first landmark satisfying the whole body.
    let concept = Concept {
        name: "near_left_dist".into(),
        params: state_param(),
        result: RegType::Meters,
        num_regs: 4,
        rules: vec![ConceptRule {
            regs: Vec::new(), // hand-built IR is untyped
            value: r(2),
            cond: Cond {
                ops: near_left_rule(),
            },
            source: src(1, "D :- ..."),
        }],
        source: src(1, "concept"),
    };
    let top = trp(
        "t",
        2,
        vec![rule(
            act(Action::TurnLeft),
            vec![
                Op::EvalConcept {
                    concept: ConceptId(0),
                    args: vec![S],
                    out: Reg(1),
                },
                cmp(r(1), CmpOp::Eq, num(0.7)),
            ],
        )],
    );
    let program = Program {
        trps: vec![top],
        concepts: vec![concept],
        ..Program::default()
    };
    // First landmark passes dist but fails angle; second fails dist; third and fourth pass.
    let s = state_with(vec![
        lm(0.5, -1.0),
        lm(3.0, 1.0),
        lm(0.7, 0.5),
        lm(0.2, 0.3),
    ]);
    let (d, _) = run(program.clone(), &s);
    assert_eq!(d.action, Action::TurnLeft);
    let (d, _) = run(program, &state_with(vec![lm(0.5, -1.0), lm(3.0, 1.0)]));
    assert!(d.no_rule);
}

#[test]
fn negation_as_failure() {
    let program = Program {
        trps: vec![trp(
            "t",
            4,
            vec![
                rule(
                    act(Action::GoFwd),
                    vec![Op::Not(Cond {
                        ops: near_left_rule(),
                    })],
                ),
                rule(act(Action::Stop), vec![]),
            ],
        )],
        ..Program::default()
    };
    let (d, _) = run(
        program.clone(),
        &state_with(vec![lm(0.5, -1.0), lm(3.0, 1.0)]),
    );
    assert_eq!(d.action, Action::GoFwd);
    let (d, _) = run(program.clone(), &state_with(vec![]));
    assert_eq!(d.action, Action::GoFwd);
    let (d, _) = run(program, &state_with(vec![lm(0.5, 0.5)]));
    assert_eq!((d.action, d.chain), (Action::Stop, vec![firing(0, 1)]));
}

/// `pred near(+S: State, -L: Landmark) { near(S, L) :- landmark(S, L), dist(L) <= 1 m.
/// near(S, L) :- closest_obst(S, L, _, _). }`: two clauses, the first a generator.
fn near_pred() -> Pred {
    Pred {
        name: "near".into(),
        params: vec![
            PredParam {
                name: "S".into(),
                mode: PredMode::In,
                ty: RegType::State,
            },
            PredParam {
                name: "L".into(),
                mode: PredMode::Out,
                ty: RegType::Landmark,
            },
        ],
        result: None,
        clauses: vec![
            PredClause {
                regs: Vec::new(), // hand-built IR is untyped
                num_regs: 3,
                inputs: vec![Reg(0)],
                body: Cond {
                    ops: vec![
                        Op::ForEachLandmark {
                            state: r(0),
                            out: Reg(1),
                        },
                        builtin(Builtin::Dist, vec![r(1)], &[2]),
                        cmp(r(2), CmpOp::Le, num(1.0)),
                    ],
                },
                outputs: vec![r(1)],
                source: src(2, "near(S, L) :- landmark(S, L), dist(L) <= 1 m."),
            },
            PredClause {
                regs: Vec::new(), // hand-built IR is untyped
                num_regs: 5,
                inputs: vec![Reg(0)],
                body: Cond {
                    ops: vec![builtin(Builtin::ClosestObst, vec![r(0)], &[1, 2, 3])],
                },
                outputs: vec![r(1)],
                source: src(3, "near(S, L) :- closest_obst(S, L, _, _)."),
            },
        ],
        source: src(1, "pred near(+S: State, -L: Landmark)"),
    }
}

#[test]
fn clause_defined_predicates_backtrack_across_solutions_and_clauses() {
    // turn_left :- near(S, L), angle(L) > 0.4 rad.   (regs: L=1, A=2)
    let top = trp(
        "t",
        3,
        vec![rule(
            act(Action::TurnLeft),
            vec![
                Op::CallPred {
                    pred: PredId(0),
                    inputs: vec![S],
                    outputs: vec![Reg(1)],
                },
                builtin(Builtin::Angle, vec![r(1)], &[2]),
                cmp(r(2), CmpOp::Gt, num(0.4)),
            ],
        )],
    );
    let program = Program {
        trps: vec![top],
        preds: vec![near_pred()],
        ..Program::default()
    };
    // Clause 1's first solution (angle -1) fails the caller; its second (0.5 rad) succeeds.
    let (d, _) = run(
        program.clone(),
        &state_with(vec![lm(0.5, -1.0), lm(3.0, 1.0), lm(0.8, 0.5)]),
    );
    assert_eq!(d.action, Action::TurnLeft);
    // No landmark within 1 m: clause 2 gives the closest (2 m at 0.6 rad).
    let (d, _) = run(
        program.clone(),
        &state_with(vec![lm(3.0, 1.0), lm(2.0, 0.6)]),
    );
    assert_eq!(d.action, Action::TurnLeft);
    // Every solution of both clauses fails the caller.
    let (d, interp) = run(program, &state_with(vec![lm(0.9, 0.1), lm(2.0, -0.6)]));
    assert!(d.no_rule);
    assert_eq!(interp.fault(), None);
}

#[test]
fn trp_outputs_are_values_in_conditions() {
    // orient :- wander(S) = go_fwd  ->  turn_left; otherwise stop.
    let mut p = wander_program();
    p.trps.push(trp(
        "uses_wander",
        2,
        vec![
            rule(
                act(Action::TurnLeft),
                vec![
                    Op::EvalTrp {
                        trp: TrpId(0),
                        args: vec![S],
                        out: Reg(1),
                    },
                    cmp(
                        r(1),
                        CmpOp::Eq,
                        Operand::Const(Value::Action(Action::GoFwd)),
                    ),
                ],
            ),
            rule(act(Action::Stop), vec![]),
        ],
    ));
    let mut interp = Interpreter::new(Arc::new(p), TrpId(1)).unwrap();
    let d = interp.tick(&state_with(vec![]));
    // The inner evaluation of wander is not part of the chain.
    assert_eq!((d.action, d.chain), (Action::TurnLeft, vec![firing(1, 0)]));
    let d = interp.tick(&state_with(vec![lm(0.2, 0.0)]));
    assert_eq!(d.action, Action::Stop);
}

#[test]
fn memoised_subterms_run_once_per_tick() {
    let obstacle_right = state_with(vec![lm(0.3, 0.2), lm(2.0, 1.0)]);
    // Unshared: front_zone three times (one closest_obst each) and rule 1's closest_obst.
    let (d, interp) = run(wander_program(), &obstacle_right);
    assert_eq!(d.action, Action::TurnRight);
    assert_eq!(interp.builtin_calls(), 4);

    let mut shared = wander_program();
    shared.memoize();
    // One slot for closest_obst(S) (shared by the concept and rule 1), one for front_zone(S).
    assert_eq!(shared.memo_slots.len(), 2);
    let before = shared.clone();
    shared.memoize();
    assert_eq!(shared, before, "memoize is idempotent");

    let mut interp = Interpreter::new(Arc::new(shared), TrpId(0)).unwrap();
    for expected_calls in 1..=3 {
        let d = interp.tick(&obstacle_right);
        assert_eq!(
            (d.action, d.chain.clone()),
            (Action::TurnRight, vec![firing(0, 2)])
        );
        assert_eq!(
            interp.builtin_calls(),
            expected_calls,
            "recomputed each tick, once"
        );
    }
    // Memo results do not leak into the next tick.
    let d = interp.tick(&state_with(vec![lm(0.3, -1.6)]));
    assert_eq!(d.action, Action::TurnLeft);
    let d = interp.tick(&state_with(vec![]));
    assert_eq!(d.action, Action::GoFwd);
}

#[test]
fn recursion_is_cut_off_by_the_depth_guard() {
    // trp loop(S) { loop. }
    let program = Program {
        trps: vec![trp("loop", 1, vec![rule(delegate(0), vec![])])],
        ..Program::default()
    };
    let (d, interp) = run(program, &State::default());
    assert!(d.no_rule);
    assert_eq!(d.action, Action::Stop);
    assert_eq!(interp.fault(), Some(Fault::TooDeep));

    // concept c(S) -> Bool { true :- c(S) = true. }
    let concept = Concept {
        name: "c".into(),
        params: state_param(),
        result: RegType::Bool,
        num_regs: 2,
        rules: vec![ConceptRule {
            regs: Vec::new(), // hand-built IR is untyped
            value: Operand::Const(Value::Bool(true)),
            cond: Cond {
                ops: vec![Op::EvalConcept {
                    concept: ConceptId(0),
                    args: vec![S],
                    out: Reg(1),
                }],
            },
            source: src(1, "true :- c(S) = true."),
        }],
        source: src(1, "concept c"),
    };
    let top = trp(
        "t",
        2,
        vec![rule(
            act(Action::GoFwd),
            vec![Op::EvalConcept {
                concept: ConceptId(0),
                args: vec![S],
                out: Reg(1),
            }],
        )],
    );
    let program = Program {
        trps: vec![top],
        concepts: vec![concept],
        ..Program::default()
    };
    let (d, interp) = run(program.clone(), &State::default());
    assert!(d.no_rule);
    assert_eq!(interp.fault(), Some(Fault::TooDeep));

    // pred p() { p() :- landmark(S, L), p(). }: recursion through a generator and a clause.
    let looping = Pred {
        name: "p".into(),
        params: vec![],
        result: None,
        clauses: vec![PredClause {
            regs: Vec::new(), // hand-built IR is untyped
            num_regs: 1,
            inputs: vec![],
            body: Cond {
                ops: vec![
                    Op::ForEachLandmark {
                        state: Operand::Const(Value::State),
                        out: Reg(0),
                    },
                    Op::CallPred {
                        pred: PredId(0),
                        inputs: vec![],
                        outputs: vec![],
                    },
                ],
            },
            outputs: vec![],
            source: src(1, "p() :- landmark(S, L), p()."),
        }],
        source: src(1, "pred p()"),
    };
    let top = trp(
        "t",
        1,
        vec![rule(
            act(Action::GoFwd),
            vec![Op::CallPred {
                pred: PredId(0),
                inputs: vec![],
                outputs: vec![],
            }],
        )],
    );
    let recursive_pred = Program {
        trps: vec![top],
        preds: vec![looping],
        ..Program::default()
    };
    let (d, interp) = run(
        recursive_pred,
        &state_with(vec![lm(1.0, 0.0), lm(2.0, 0.0)]),
    );
    assert!(d.no_rule);
    assert_eq!(interp.fault(), Some(Fault::TooDeep));

    // Memoised, the same recursion is a cycle through a memo slot.
    let mut memoised = program;
    memoised.memoize();
    let (d, interp) = run(memoised, &State::default());
    assert!(d.no_rule);
    assert_eq!(interp.fault(), Some(Fault::MemoCycle));
}

#[test]
fn runaway_work_is_cut_off_by_the_step_budget() {
    // Three nested generators over 200 landmarks with a test that never holds: 8 million tries.
    let ops = vec![
        Op::ForEachLandmark {
            state: S,
            out: Reg(1),
        },
        Op::ForEachLandmark {
            state: S,
            out: Reg(2),
        },
        Op::ForEachLandmark {
            state: S,
            out: Reg(3),
        },
        cmp(num(1.0), CmpOp::Lt, num(0.0)),
    ];
    let program = Program {
        trps: vec![trp("slow", 4, vec![rule(act(Action::GoFwd), ops)])],
        ..Program::default()
    };
    let s = state_with((0..200).map(|i| lm(f64::from(i), 0.0)).collect());
    let (d, interp) = run(program, &s);
    assert!(d.no_rule);
    assert_eq!(interp.fault(), Some(Fault::TooManySteps));
}

#[test]
fn malformed_ir_fails_the_tick_instead_of_panicking() {
    let bad_ops: Vec<Vec<Op>> = vec![
        vec![cmp(r(99), CmpOp::Eq, num(1.0))],
        vec![Op::Move {
            dst: Reg(5),
            src: num(1.0),
        }],
        vec![builtin(Builtin::Dist, vec![S], &[0])],
        vec![builtin(Builtin::ClosestObst, vec![S], &[0])],
        vec![builtin(Builtin::Landmark, vec![S], &[0])],
        vec![Op::EvalConcept {
            concept: ConceptId(3),
            args: vec![S],
            out: Reg(0),
        }],
        vec![Op::EvalTrp {
            trp: TrpId(9),
            args: vec![],
            out: Reg(0),
        }],
        vec![Op::CallPred {
            pred: PredId(0),
            inputs: vec![],
            outputs: vec![],
        }],
        vec![Op::Memo {
            slot: MemoId(0),
            outputs: vec![],
        }],
        vec![Op::ForEachLandmark {
            state: num(1.0),
            out: Reg(0),
        }],
    ];
    for ops in bad_ops {
        let program = Program {
            trps: vec![trp("bad", 1, vec![rule(act(Action::GoFwd), ops.clone())])],
            ..Program::default()
        };
        // Validation is structural; a value of the wrong kind (a state where a landmark is
        // due) is the checker's business and only shows at run time.
        let ill_typed = matches!(
            ops.as_slice(),
            [Op::CallBuiltin {
                builtin: Builtin::Dist,
                ..
            }]
        );
        assert_eq!(
            program.validate().is_err(),
            !ill_typed,
            "validate on {ops:?}"
        );
        let (d, interp) = run(program, &state_with(vec![lm(1.0, 0.0)]));
        assert!(d.no_rule, "{ops:?}");
        assert_eq!(interp.fault(), Some(Fault::MalformedIr), "{ops:?}");
    }
}

#[test]
fn hand_built_programs_meet_the_ir_contract() {
    let mut programs = vec![wander_program(), goal_then_wander()];
    let mut shared = wander_program();
    shared.memoize();
    programs.push(shared);
    programs.push(Program {
        trps: vec![trp(
            "t",
            4,
            vec![rule(
                act(Action::GoFwd),
                vec![Op::Not(Cond {
                    ops: near_left_rule(),
                })],
            )],
        )],
        preds: vec![near_pred()],
        ..Program::default()
    });
    for p in programs {
        assert_eq!(p.validate(), Ok(()));
    }
    // Read before write, and a binding made inside `not` used after it.
    let unbound = Program {
        trps: vec![trp(
            "t",
            3,
            vec![rule(
                act(Action::GoFwd),
                vec![
                    cmp(r(1), CmpOp::Lt, num(1.0)),
                    Op::Not(Cond {
                        ops: vec![Op::Move {
                            dst: Reg(2),
                            src: num(0.0),
                        }],
                    }),
                    cmp(r(2), CmpOp::Lt, num(1.0)),
                ],
            )],
        )],
        ..Program::default()
    };
    let errors = unbound.validate().unwrap_err();
    let text: Vec<String> = errors.iter().map(ToString::to_string).collect();
    assert_eq!(
        text,
        [
            "trp t, rule 0, op 0: register 1 is read before it is written",
            "trp t, rule 0, op 2: register 2 is read before it is written",
        ]
    );
}

#[test]
fn the_top_trp_must_be_tickable() {
    let p = Arc::new(wander_program());
    assert_eq!(
        Interpreter::new(p.clone(), TrpId(4)).err(),
        Some(InterpError::NoSuchTrp(4))
    );
    let mut q = wander_program();
    q.trps[0].params.push(Param {
        name: "L".into(),
        ty: RegType::Landmark,
    });
    let err = Interpreter::new(Arc::new(q), TrpId(0)).err().unwrap();
    assert_eq!(
        err.to_string(),
        "TRP `wander` cannot be ticked directly: its parameter `L` is not a State"
    );
}

#[test]
fn comparisons_follow_ieee_and_variant_equality() {
    let nan = Value::Num(f64::NAN);
    assert!(!compare(nan, CmpOp::Le, Value::Num(1.0)));
    assert!(!compare(nan, CmpOp::Eq, nan));
    assert!(compare(nan, CmpOp::Ne, nan));
    assert!(compare(OBSTACLE, CmpOp::Eq, OBSTACLE));
    assert!(compare(OBSTACLE, CmpOp::Ne, OBSTACLE_FREE));
    assert!(!compare(OBSTACLE, CmpOp::Lt, OBSTACLE_FREE));
    assert!(!compare(Value::Num(1.0), CmpOp::Eq, Value::Bool(true)));
    let pose = Value::Pose(Pose::default());
    assert!(compare(pose, CmpOp::Eq, pose));
}

/// Random IR, most of it ill-formed: registers past their frame, unknown ids, wrong arities,
/// recursion everywhere. The interpreter must answer every tick without panicking.
mod hostile {
    use super::*;
    use proptest::prelude::*;
    use proptest::test_runner::{Config, RngAlgorithm, TestRng, TestRunner};

    fn operand() -> impl Strategy<Value = Operand> {
        prop_oneof![
            (0u32..6).prop_map(|i| Operand::Reg(Reg(i))),
            Just(Operand::Const(Value::State)),
            (-2.0..2.0f64).prop_map(|x| Operand::Const(Value::Num(x))),
            Just(Operand::Const(Value::Num(f64::NAN))),
            Just(Operand::Const(OBSTACLE)),
            Just(Operand::Const(Value::Action(Action::GoFwd))),
        ]
    }

    fn regs() -> impl Strategy<Value = Vec<Reg>> {
        prop::collection::vec((0u32..6).prop_map(Reg), 0..4)
    }

    fn leaf_op() -> impl Strategy<Value = Op> {
        let op = prop_oneof![
            Just(CmpOp::Lt),
            Just(CmpOp::Le),
            Just(CmpOp::Eq),
            Just(CmpOp::Ne)
        ];
        let builtin = (0..Builtin::ALL.len()).prop_map(|i| Builtin::ALL[i]);
        let args = || prop::collection::vec(operand(), 0..3);
        prop_oneof![
            (builtin, args(), regs()).prop_map(|(builtin, inputs, outputs)| Op::CallBuiltin {
                builtin,
                inputs,
                outputs
            }),
            (operand(), 0u32..6).prop_map(|(state, o)| Op::ForEachLandmark { state, out: Reg(o) }),
            (0u32..3, args(), regs()).prop_map(|(p, inputs, outputs)| Op::CallPred {
                pred: PredId(p),
                inputs,
                outputs
            }),
            (0u32..3, args(), 0u32..6).prop_map(|(c, args, o)| Op::EvalConcept {
                concept: ConceptId(c),
                args,
                out: Reg(o)
            }),
            (0u32..3, args(), 0u32..6).prop_map(|(t, args, o)| Op::EvalTrp {
                trp: TrpId(t),
                args,
                out: Reg(o)
            }),
            (operand(), op, operand()).prop_map(|(lhs, op, rhs)| Op::Compare { lhs, op, rhs }),
            (0u32..6, operand()).prop_map(|(d, src)| Op::Move { dst: Reg(d), src }),
            (0u32..3, regs()).prop_map(|(m, outputs)| Op::Memo {
                slot: MemoId(m),
                outputs
            }),
        ]
    }

    fn cond() -> impl Strategy<Value = Cond> {
        leaf_op()
            .prop_recursive(3, 24, 4, |inner| {
                prop_oneof![
                    4 => inner.clone(),
                    1 => prop::collection::vec(inner, 0..4).prop_map(|ops| Op::Not(Cond { ops })),
                ]
            })
            .prop_map(|op| vec![op])
            .prop_flat_map(|first| {
                prop::collection::vec(leaf_op(), 0..4).prop_map(move |mut rest| {
                    rest.insert(0, first[0].clone());
                    Cond { ops: rest }
                })
            })
    }

    fn rule_kind() -> impl Strategy<Value = RuleKind> {
        prop_oneof![
            Just(RuleKind::Goal),
            Just(act(Action::TurnLeft)),
            (0u32..3, prop::collection::vec(operand(), 0..3)).prop_map(|(t, args)| {
                RuleKind::Action(ActionTarget::Trp {
                    trp: TrpId(t),
                    args,
                })
            }),
        ]
    }

    fn program() -> impl Strategy<Value = Program> {
        let rules = prop::collection::vec(
            (rule_kind(), cond()).prop_map(|(kind, cond)| Rule {
                regs: Vec::new(), // hand-built IR is untyped
                kind,
                cond,
                source: src(1, "r"),
            }),
            0..4,
        );
        let trps = prop::collection::vec((rules, 0u32..8), 1..3).prop_map(|ts| {
            ts.into_iter()
                .enumerate()
                .map(|(i, (rules, num_regs))| Trp {
                    num_regs,
                    ..trp(&format!("t{i}"), 0, rules)
                })
                .collect::<Vec<_>>()
        });
        let concepts = prop::collection::vec((cond(), operand(), 0u32..8), 0..3).prop_map(|cs| {
            cs.into_iter()
                .map(|(cond, value, num_regs)| Concept {
                    name: "c".into(),
                    params: state_param(),
                    result: RegType::Real,
                    num_regs,
                    rules: vec![ConceptRule {
                        regs: Vec::new(), // hand-built IR is untyped
                        value,
                        cond,
                        source: src(1, "c"),
                    }],
                    source: src(1, "c"),
                })
                .collect::<Vec<_>>()
        });
        let preds =
            prop::collection::vec((cond(), regs(), operand(), 0u32..8), 0..3).prop_map(|ps| {
                ps.into_iter()
                    .map(|(body, inputs, out, num_regs)| Pred {
                        name: "p".into(),
                        params: vec![],
                        result: None,
                        clauses: vec![PredClause {
                            regs: Vec::new(), // hand-built IR is untyped
                            num_regs,
                            inputs,
                            body,
                            outputs: vec![out],
                            source: src(1, "p"),
                        }],
                        source: src(1, "p"),
                    })
                    .collect::<Vec<_>>()
            });
        (trps, concepts, preds, any::<bool>()).prop_map(|(trps, concepts, preds, memoize)| {
            let mut p = Program {
                trps,
                concepts,
                preds,
                ..Program::default()
            };
            if memoize {
                p.memoize();
            }
            p
        })
    }

    #[test]
    fn memoizing_never_changes_a_decision() {
        let config = Config {
            cases: 300,
            failure_persistence: None,
            ..Config::default()
        };
        let rng = TestRng::from_seed(RngAlgorithm::ChaCha, &[5; 32]);
        let mut runner = TestRunner::new_with_rng(config, rng);
        let states = [
            state_with(vec![lm(0.3, -1.6), lm(2.0, 0.1)]),
            state_with(vec![]),
            state_with(vec![lm(0.7, 0.4)]),
        ];
        // How many decisions of programs with memo slots were compared, so the property cannot
        // hold vacuously.
        let compared = std::cell::Cell::new(0u32);
        runner
            .run(&program(), |plain| {
                let mut shared = plain.clone();
                shared.memoize();
                let mut a = Interpreter::new(Arc::new(plain), TrpId(0)).expect("tickable");
                let mut b = Interpreter::new(Arc::new(shared), TrpId(0)).expect("tickable");
                for s in &states {
                    let (da, db) = (a.tick(s), b.tick(s));
                    // A faulty program may fault differently (a memo cycle instead of depth).
                    if a.fault().is_none() && b.fault().is_none() {
                        prop_assert_eq!(da, db);
                        if !b.program().memo_slots.is_empty() {
                            compared.set(compared.get() + 1);
                        }
                    }
                }
                Ok(())
            })
            .expect("memoize preserves decisions");
        assert!(
            compared.get() > 150,
            "only {} decisions compared",
            compared.get()
        );
    }

    #[test]
    fn random_ir_never_panics() {
        let config = Config {
            cases: 300,
            failure_persistence: None,
            ..Config::default()
        };
        let rng = TestRng::from_seed(RngAlgorithm::ChaCha, &[3; 32]);
        let mut runner = TestRunner::new_with_rng(config, rng);
        let s = state_with(vec![lm(0.3, -1.6), lm(f64::NAN, 0.5), lm(2.0, 0.1)]);
        runner
            .run(&program(), |p| {
                let valid = p.validate().is_ok();
                // The listing names whatever it can and never panics on bad indices.
                prop_assert!(p.to_string().contains("trp 0 t0(S: State)"));
                let mut interp = Interpreter::new(Arc::new(p), TrpId(0)).expect("t0 takes a state");
                let first = interp.tick(&s);
                // Ticks are pure: the same state gives the same decision.
                prop_assert_eq!(interp.tick(&s), first.clone());
                if first.no_rule {
                    prop_assert_eq!(first.action, Action::Stop);
                }
                // Valid IR never trips the interpreter's own contract checks.
                if valid {
                    prop_assert_ne!(interp.fault(), Some(Fault::MalformedIr));
                }
                Ok(())
            })
            .expect("the interpreter survives any IR");
    }
}
