//! The states the backend's tick is measured on, shared by `benches/backend.rs` (criterion)
//! and `examples/native_ticks.rs` (the same workload for instruction counting under valgrind
//! and for batch timing): 64 states of 30 landmarks each, a goal, seeded; a mix that reaches
//! every rule of goto.

use rand::{Rng, SeedableRng};
use trp_runtime::{Landmark, LandmarkKind, Point, Pose, State};

pub fn states() -> Vec<State> {
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(30);
    (0..64)
        .map(|_| State {
            robot: Pose {
                x: rng.gen_range(-5.0..5.0),
                y: rng.gen_range(-5.0..5.0),
                theta: rng.gen_range(-3.0..3.0),
            },
            rear: false,
            goal: Some(Point { x: 4.0, y: 2.0 }),
            landmarks: (0..30)
                .map(|_| Landmark {
                    dist: rng.gen_range(0.3..6.0),
                    angle: rng.gen_range(-2.0..2.0),
                    attr: rng.gen_range(0.1..3.0),
                    kind: LandmarkKind::ALL[rng.gen_range(0..5)],
                })
                .collect(),
        })
        .collect()
}
