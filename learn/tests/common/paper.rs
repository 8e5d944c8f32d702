//! The paper-shaped wander problem (Vargas & Morales, Sec. V), shared by the ILP tests and
//! benches: states with one to three landmarks, the closest within 1 m (so about half have an
//! obstacle in the front zone, the program's `front_zone` concept: closest within 0.49 m),
//! bearings across the laser's 180 degrees; labels "free: go_fwd; obstacle and angle <=
//! -0.35 rad: turn_left; otherwise turn_right", and with probability 0.05 a label replaced by
//! one of the three actions drawn uniformly (label noise).

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::sync::Arc;
use trp_learn::ilp::{self, Example, Problem};
use trp_runtime::{nav, Action, Landmark, LandmarkKind, Pose, State};

/// The paper's wander program with its `learn wander` block.
pub const WANDER: &str = include_str!("../../../examples/nav/wander.trp");

/// The decision threshold on the closest obstacle's bearing.
pub const THRESHOLD: f64 = -0.35;

/// The noise-free label of a state.
pub fn label(state: &State) -> Action {
    match nav::closest_obst(state) {
        Some((_, d, a)) if d <= 0.49 => {
            if a <= THRESHOLD {
                Action::TurnLeft
            } else {
                Action::TurnRight
            }
        }
        _ => Action::GoFwd,
    }
}

fn landmark(rng: &mut ChaCha8Rng, dist: f64) -> Landmark {
    Landmark {
        dist,
        angle: rng.gen_range(-std::f64::consts::FRAC_PI_2..std::f64::consts::FRAC_PI_2),
        attr: rng.gen_range(0.0..3.0),
        kind: LandmarkKind::ALL[rng.gen_range(0..4)],
    }
}

/// `n` states and their noisy labels from `seed`.
pub fn states(n: usize, seed: u64) -> Vec<(State, Action)> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    const ACTIONS: [Action; 3] = [Action::GoFwd, Action::TurnLeft, Action::TurnRight];
    (0..n)
        .map(|_| {
            let closest = rng.gen_range(0.1..1.0);
            let mut landmarks = vec![landmark(&mut rng, closest)];
            for _ in 0..rng.gen_range(0..3) {
                let d = closest + rng.gen_range(0.05..3.0);
                landmarks.push(landmark(&mut rng, d));
            }
            let state = State {
                robot: Pose {
                    x: rng.gen_range(-5.0..5.0),
                    y: rng.gen_range(-5.0..5.0),
                    theta: rng.gen_range(-3.0..3.0),
                },
                rear: rng.gen_bool(0.2),
                goal: None,
                landmarks,
            };
            let mut action = label(&state);
            if rng.gen_bool(0.05) {
                action = ACTIONS[rng.gen_range(0..3)];
            }
            (state, action)
        })
        .collect()
}

/// The learning problem of wander.trp's `learn wander` block over `n` states from `seed`.
pub fn problem(n: usize, seed: u64) -> Problem {
    let compiled = trp_compiler::compile_source("wander.trp", WANDER);
    let program = Arc::new(compiled.program.clone().expect("wander.trp compiles"));
    let bias = ilp::bias::root_biases(&compiled)[0];
    let mut problem = ilp::bias::problem(&compiled, bias, program).expect("bias");
    problem.examples = states(n, seed)
        .into_iter()
        .map(|(state, action)| Example {
            class: problem
                .target
                .classes
                .iter()
                .position(|c| *c == ilp::Value::Action(action))
                .expect("a primitive action") as u32,
            state,
        })
        .collect();
    problem
}
