//! The compiled code and the interpreter agree: the same action, the same chain of fired rules
//! and the same `no_rule`, and both give up on the step budget on the same states. Checked on
//! random states (proptest, NaN and empty included), hard states (10^5 landmarks), the demo's
//! recorded trace, FR079's real scans, every example program, a program of hostile names,
//! a program that exhausts the step budget and the random checked programs compiled by
//! build.rs.

#[allow(dead_code)] // each test crate uses part of the shared helpers
mod support;

use native_controller::{follow, goto, hostile, leave_trap, orient, wander};
use proptest::prelude::*;
use support::*;
use trp_runtime::{Controller, Decision, Landmark, LandmarkKind, Point, Pose, State};

mod random {
    include!(concat!(env!("OUT_DIR"), "/random/index.rs"));
}

const EXAMPLES: &[(&str, &str)] = &[
    ("examples/nav/goto.trp", "goto"),
    ("examples/nav/goto.trp", "orient"),
    ("examples/nav/goto.trp", "wander"),
    ("examples/nav/wander.trp", "wander"),
    ("examples/nav/orient.trp", "orient"),
    ("examples/nav/follow.trp", "follow"),
    ("examples/nav/leave_trap.trp", "leave_trap"),
    ("examples/native-controller/tests/hostile.trp", "match"),
    ("examples/native-controller/tests/hostile.trp", "unsafe"),
    ("examples/native-controller/tests/hostile.trp", "impl"),
];

/// A compiled controller for an entry of [`EXAMPLES`], and whether its last tick gave up.
type TickFn = Box<dyn FnMut(&State, &mut Decision)>;

struct Compiled {
    tick: TickFn,
    gave_up: Box<dyn Fn() -> bool>,
}

fn compiled(file: &str, trp: &str) -> Compiled {
    use std::cell::Cell;
    use std::rc::Rc;
    macro_rules! make {
        ($m:ident) => {{
            let mut c = $m::Native::new(trp).expect("tickable TRP");
            let flag = Rc::new(Cell::new(false));
            let f2 = Rc::clone(&flag);
            Compiled {
                tick: Box::new(move |s, d| {
                    c.tick_into(s, d);
                    f2.set(c.fault() == Some($m::Fault::TooManySteps));
                }),
                gave_up: Box::new(move || flag.get()),
            }
        }};
    }
    match file {
        "examples/nav/goto.trp" => make!(goto),
        "examples/nav/wander.trp" => make!(wander),
        "examples/nav/orient.trp" => make!(orient),
        "examples/nav/follow.trp" => make!(follow),
        "examples/nav/leave_trap.trp" => make!(leave_trap),
        _ => make!(hostile),
    }
}

/// Compare one example TRP on `states`.
fn check_example(file: &str, trp: &str, states: &[State]) -> Result<(), String> {
    let mut interp = interpreter_for_file(file, trp);
    let mut native = compiled(file, trp);
    let (mut a, mut b) = (interp.new_decision(), Decision::default());
    for s in states {
        interp.tick_into(s, &mut a);
        (native.tick)(s, &mut b);
        let interp_gave_up = interp.fault() == Some(trp_compiler::interp::Fault::TooManySteps);
        if interp.fault().is_some() && !interp_gave_up {
            return Err(format!(
                "{file} {trp}: interpreter fault {:?}",
                interp.fault()
            ));
        }
        if a != b || interp_gave_up != (native.gave_up)() {
            return Err(format!(
                "{file} {trp}: interpreter {a:?} (gave up {interp_gave_up}) != compiled {b:?} on {s:?}"
            ));
        }
    }
    Ok(())
}

fn num() -> impl Strategy<Value = f64> {
    prop_oneof![
        8 => -4.0f64..8.0,
        1 => Just(f64::NAN),
        1 => prop::sample::select(&[f64::INFINITY, f64::NEG_INFINITY, 0.0, -0.0, 0.49, 1.5][..]),
    ]
}

fn state() -> impl Strategy<Value = State> {
    let landmark = (num(), num(), num(), 0usize..6).prop_map(|(dist, angle, attr, k)| Landmark {
        dist,
        angle,
        attr,
        kind: LandmarkKind::ALL[k],
    });
    (
        prop::collection::vec(landmark, 0..40),
        any::<bool>(),
        prop::option::of((num(), num())),
        (num(), num(), num()),
    )
        .prop_map(|(landmarks, rear, goal, (x, y, theta))| State {
            robot: Pose { x, y, theta },
            rear,
            goal: goal.map(|(x, y)| Point { x, y }),
            landmarks,
        })
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]

    #[test]
    fn examples_agree_on_random_states(states in prop::collection::vec(state(), 1..16)) {
        for (file, trp) in EXAMPLES {
            let r = check_example(file, trp, &states);
            prop_assert!(r.is_ok(), "{}", r.unwrap_err());
        }
    }

    #[test]
    fn random_programs_agree_on_random_states(states in prop::collection::vec(state(), 1..8)) {
        for (i, (text, make)) in random::PROGRAMS.iter().enumerate() {
            let mut interp = interpreter_for_source(text, "top");
            let mut native = make().expect("top is tickable");
            let (mut a, mut b) = (interp.new_decision(), native.new_decision());
            for s in &states {
                // The random programs cannot exhaust the budget on 40 landmarks.
                let r = same_tick(&mut interp, native.as_mut(), &|_| false, &mut a, &mut b, s);
                prop_assert!(r.is_ok(), "program {i}:\n{text}\n{}", r.unwrap_err());
            }
        }
    }
}

/// The steps one tick takes (the interpreter's count) never pass the static bound the
/// compiled `decide` trusts to skip counting (`trp_compiler::backend::budget`), on the
/// examples and the random programs, on the awkward states and on `n` landmarks for many `n`.
/// Were a bound too low, the compiled tick could go on where the interpreter gives up.
fn check_step_bounds(interp: &mut trp_compiler::interp::Interpreter, states: &[State]) -> usize {
    let Some(bound) = trp_compiler::backend::budget::tick_bound(interp.program(), interp.top())
    else {
        return 0;
    };
    let mut out = interp.new_decision();
    for s in states {
        interp.tick_into(s, &mut out);
        let n = s.landmarks.len() as u64;
        assert!(
            interp.steps() <= bound.eval(n),
            "{} steps, above the bound {:?} = {} at n = {n}",
            interp.steps(),
            bound.0,
            bound.eval(n)
        );
    }
    states.len()
}

/// States of 0..=60 landmarks near the robot, half to each side, and the awkward states: the
/// loops of `not (landmark ...)` literals then run over all or most of them.
fn bound_states() -> Vec<State> {
    let mut states = awkward_states();
    for n in 0..=60usize {
        states.push(State {
            robot: Pose::default(),
            rear: n % 2 == 0,
            goal: Some(Point {
                x: 1.0,
                y: (n as f64) - 30.0,
            }),
            landmarks: (0..n)
                .map(|i| Landmark {
                    dist: 0.3 + (i % 7) as f64 * 0.5,
                    angle: if i % 2 == 0 { 0.4 } else { -0.4 },
                    attr: 1.0,
                    kind: LandmarkKind::ALL[i % 6],
                })
                .collect(),
        });
    }
    states
}

#[test]
fn the_step_bounds_hold() {
    let states = bound_states();
    let mut bounded = 0;
    for (file, trp) in EXAMPLES {
        bounded += check_step_bounds(&mut interpreter_for_file(file, trp), &states);
    }
    for (text, _) in random::PROGRAMS.iter() {
        bounded += check_step_bounds(&mut interpreter_for_source(text, "top"), &states);
    }
    // Most programs have a bound, so the compiled code mostly runs without counting.
    assert!(
        bounded > states.len() * EXAMPLES.len(),
        "only {bounded} ticks had a bound"
    );
}

#[test]
fn examples_agree_on_awkward_states_and_ten_thousand_landmarks() {
    let states = awkward_states();
    for (file, trp) in EXAMPLES {
        check_example(file, trp, &states).unwrap();
    }
}

/// States whose goal bearing sits on, or just off, a constant that orient compares it with
/// (0, +-0.1 rad) and near the wrap at +-pi: there the compiled code cannot decide by the
/// bearing's cheap bounds (`nav::goal_angle_bounds`) and computes the bearing itself, and
/// just outside the bounds' reach it decides by them. Headings from several turns.
#[test]
fn goal_bearings_at_the_compared_constants_agree() {
    let offsets = [
        0.0, 1e-300, -1e-300, 1e-15, -1e-15, 1e-9, -1e-9, 5e-5, -5e-5, 9.9e-5, -9.9e-5, 1e-4,
        -1e-4, 1.01e-4, -1.01e-4, 3e-4, -3e-4, 1e-2, -1e-2,
    ];
    let far = |angle: f64| Landmark {
        dist: 4.0,
        angle,
        attr: 1.0,
        kind: LandmarkKind::Wall,
    };
    let mut states = Vec::new();
    for c in [0.0, 0.1, -0.1, std::f64::consts::PI, -std::f64::consts::PI] {
        for d in offsets {
            for theta in [0.0, 1.0, -2.5, 6.2, -6.2, 7.0] {
                // The goal at bearing c + d from a robot at (1, -2) heading theta.
                let world = theta + c + d;
                let goal = Point {
                    x: 1.0 + 3.0 * world.cos(),
                    y: -2.0 + 3.0 * world.sin(),
                };
                for landmarks in [vec![], vec![far(0.5), far(-0.5)]] {
                    states.push(State {
                        robot: Pose {
                            x: 1.0,
                            y: -2.0,
                            theta,
                        },
                        rear: false,
                        goal: Some(goal),
                        landmarks,
                    });
                }
            }
        }
    }
    // The bounds straddle a compared constant on many of them: the slow path ran.
    let straddled = states
        .iter()
        .filter(|s| {
            let Some((lo, hi)) = trp_runtime::nav::goal_angle_bounds(s) else {
                return false;
            };
            [0.0, 0.1, -0.1].iter().any(|&c| lo <= c && c <= hi)
        })
        .count();
    assert!(
        straddled >= 100,
        "only {straddled} states straddle a constant"
    );
    for (file, trp) in [
        ("examples/nav/goto.trp", "goto"),
        ("examples/nav/orient.trp", "orient"),
    ] {
        check_example(file, trp, &states).unwrap();
    }
}

#[test]
fn random_programs_agree_on_awkward_states() {
    let states = awkward_states();
    let mut gave_up = 0;
    for (i, (text, make)) in random::PROGRAMS.iter().enumerate() {
        let mut interp = interpreter_for_source(text, "top");
        let mut native = make().expect("top");
        let (mut a, mut b) = (interp.new_decision(), native.new_decision());
        for s in &states {
            // The pair-of-landmarks literal over 10^5 landmarks exhausts the budget in both;
            // `no_rule` and the chain then say so in both decisions.
            interp.tick_into(s, &mut a);
            native.tick_into(s, &mut b);
            assert_eq!(
                a,
                b,
                "program {i}:\n{text}\non a state of {} landmarks",
                s.landmarks.len()
            );
            if interp.fault() == Some(trp_compiler::interp::Fault::TooManySteps) {
                assert!(b.no_rule);
                gave_up += 1;
            }
        }
    }
    // The budget was reached (by the pair literal), so "gives up identically" was tested.
    assert!(gave_up > 0, "no random program reached the step budget");
}

#[test]
fn the_recorded_demo_trace_agrees() {
    let text = std::fs::read_to_string(repo().join("cli/src/demo/trace.jsonl")).unwrap();
    let states: Vec<State> = text
        .lines()
        .map(|l| {
            let r: trp_runtime::trace::TraceRecord = serde_json::from_str(l).unwrap();
            r.state
        })
        .collect();
    assert!(states.len() >= 10);
    for (file, trp) in EXAMPLES {
        check_example(file, trp, &states).unwrap();
    }
}

#[test]
fn a_simulated_episode_agrees_tick_by_tick() {
    // The states of one goto episode in the office world, as the simulator senses them.
    let mut interp = interpreter_for_file("examples/nav/goto.trp", "goto");
    let episode = native_controller::Episode {
        world: &repo().join("examples/worlds/office.yaml"),
        seed: 3,
        task: trp_sim::Skill::Goto,
        ticks: Some(400),
    };
    let (_, records) = native_controller::run(&episode, &mut interp).unwrap();
    let mut abstractor = trp_learn::abstraction::Abstractor::new(Default::default());
    let states: Vec<State> = records.iter().map(|r| abstractor.state_of(r)).collect();
    for trp in ["goto", "orient", "wander"] {
        check_example("examples/nav/goto.trp", trp, &states).unwrap();
    }
}

/// FR079's real scans (../shared/data or TRP_REAL_DATA; required with CI=true), landmarks
/// extracted by the runtime, with and without a goal.
#[test]
#[cfg_attr(
    trp_no_real_data,
    ignore = "real data missing: set TRP_REAL_DATA to the data folder (see the book, Testing)"
)]
fn fr079_real_scans_agree() {
    // The first 400 scans (a debug build takes about 15 s per 400 through all ten TRPs);
    // `a_million_states_agree` runs all 4791 in release.
    let Some(states) = fr079_states(400) else {
        return;
    };
    assert_eq!(states.len(), 400);
    for (file, trp) in EXAMPLES {
        check_example(file, trp, &states).unwrap();
    }
}

pub fn fr079_states(limit: usize) -> Option<Vec<State>> {
    use trp_learn::carmen::{CarmenOptions, CarmenReader};
    let dir = std::env::var_os("TRP_REAL_DATA")
        .map(std::path::PathBuf::from)
        .unwrap_or_else(|| repo().join("../shared/data"));
    if !dir.is_dir() {
        assert!(
            !std::env::var("CI").is_ok_and(|v| v == "true"),
            "real data missing at {} (CI=true)",
            dir.display()
        );
        eprintln!("skipping: real data missing at {}", dir.display());
        return None;
    }
    let path = dir.join("logs/freiburg-079-corrected.log.gz");
    let file = trp_learn::input::open(&path, None).unwrap();
    let reader = CarmenReader::new(file, path.display().to_string(), CarmenOptions::default());
    let mut abstractor = trp_learn::abstraction::Abstractor::new(Default::default());
    let mut states = Vec::new();
    for (i, r) in reader.take(limit).enumerate() {
        let (_, raw) = r.unwrap();
        let mut s = abstractor.state_of(&raw);
        // Half the scans with a goal 5 m ahead of the start, so orient and goto decide too.
        if i % 2 == 0 {
            s.goal = Some(Point { x: 5.0, y: 0.0 });
        }
        states.push(s);
    }
    Some(states)
}

/// The long run of the issue, in release: `cargo test --release -p native-controller --test
/// equivalence -- --ignored a_million`. 1,000,000 states drawn by the proptest strategy of the
/// tests above (NaN, infinities, empty and crowded states) through goto, orient and wander;
/// the recorded traces (the demo's, and three simulated goto episodes) and every FR079 scan
/// through all ten example TRPs; 10,000 of the states through every random program. Each
/// comparison is the action, the chain of fired rules, `no_rule` and giving up.
#[test]
#[ignore = "long: over 10^6 states, minutes even in release; run with --release --ignored"]
fn a_million_states_agree() {
    use proptest::strategy::ValueTree;
    use proptest::test_runner::TestRunner;
    let mut runner = TestRunner::deterministic();
    let strategy = state();
    let mut sample = Vec::new();
    let mut drawn = 0usize;
    let goto_trps = ["goto", "orient", "wander"];
    while drawn < 1_000_000 {
        let batch: Vec<State> = (0..10_000)
            .map(|_| strategy.new_tree(&mut runner).expect("a state").current())
            .collect();
        for trp in goto_trps {
            check_example("examples/nav/goto.trp", trp, &batch).unwrap();
        }
        if sample.is_empty() {
            sample = batch.clone();
        }
        drawn += batch.len();
    }
    // Recorded traces: the demo's, and the states of three simulated goto episodes.
    let mut recorded: Vec<State> = std::fs::read_to_string(repo().join("cli/src/demo/trace.jsonl"))
        .unwrap()
        .lines()
        .map(|l| {
            serde_json::from_str::<trp_runtime::trace::TraceRecord>(l)
                .unwrap()
                .state
        })
        .collect();
    for seed in 1..=3 {
        let mut interp = interpreter_for_file("examples/nav/goto.trp", "goto");
        let episode = native_controller::Episode {
            world: &repo().join("examples/worlds/office.yaml"),
            seed,
            task: trp_sim::Skill::Goto,
            ticks: Some(1000),
        };
        let (_, records) = native_controller::run(&episode, &mut interp).unwrap();
        let mut abstractor = trp_learn::abstraction::Abstractor::new(Default::default());
        recorded.extend(records.iter().map(|r| abstractor.state_of(r)));
    }
    for (file, trp) in EXAMPLES {
        check_example(file, trp, &recorded).unwrap();
    }
    let real = fr079_states(usize::MAX);
    if let Some(real) = &real {
        assert!(real.len() > 4000, "{} scans", real.len());
        for (file, trp) in EXAMPLES {
            check_example(file, trp, real).unwrap();
        }
    }
    let mut a = Decision::with_chain_capacity(4);
    let mut b = Decision::with_chain_capacity(4);
    for (i, (text, make)) in random::PROGRAMS.iter().enumerate() {
        let mut interp = interpreter_for_source(text, "top");
        let mut native = make().expect("top");
        for s in &sample {
            let r = same_tick(&mut interp, native.as_mut(), &|_| false, &mut a, &mut b, s);
            assert!(r.is_ok(), "program {i}:\n{text}\n{}", r.unwrap_err());
        }
    }
    let real = real.map_or(0, |r| r.len());
    eprintln!(
        "agree: {drawn} proptest states x 3 TRPs; {} recorded states and {real} FR079 scans x {} \
         TRPs; {} states x {} random programs; {} states in all",
        recorded.len(),
        EXAMPLES.len(),
        sample.len(),
        random::PROGRAMS.len(),
        drawn + recorded.len() + real + sample.len() * random::PROGRAMS.len()
    );
}

/// `cargo run -p native-controller` gives the same episode as `trp sim` with the interpreter:
/// the same summary and the same raw trace, record by record.
#[test]
fn the_compiled_goto_drives_the_same_episode_as_the_interpreter() {
    let world = repo().join("examples/worlds/office.yaml");
    let episode = native_controller::Episode {
        world: &world,
        seed: 3,
        task: trp_sim::Skill::Goto,
        ticks: Some(600),
    };
    let mut interp = interpreter_for_file("examples/nav/goto.trp", "goto");
    let (s1, r1) = native_controller::run(&episode, &mut interp).unwrap();
    let mut native = goto::Native::new("goto").unwrap();
    let (s2, r2) = native_controller::run(&episode, &mut native).unwrap();
    assert!(r1.len() > 100, "{} ticks", r1.len());
    assert_eq!(r1, r2);
    assert_eq!(
        serde_json::to_string(&s1).unwrap(),
        serde_json::to_string(&s2).unwrap()
    );
}
