//! The states the interpreter is measured on, shared by `benches/interp.rs` (criterion) and
//! `examples/interp_ticks.rs` (the same workload for instruction counting under valgrind):
//! 20 landmarks each (what a 361-beam scan of an office gives), seeded.

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use trp_runtime::{Landmark, LandmarkKind, Point, Pose, State};

pub fn states(count: usize) -> Vec<State> {
    let mut rng = ChaCha8Rng::seed_from_u64(42);
    (0..count)
        .map(|_| State {
            robot: Pose {
                x: rng.gen_range(-5.0..5.0),
                y: rng.gen_range(-5.0..5.0),
                theta: rng.gen_range(-3.1..3.1),
            },
            rear: rng.gen_bool(0.1),
            goal: Some(Point { x: 4.0, y: -2.0 }),
            landmarks: (0..20)
                .map(|i| Landmark {
                    dist: rng.gen_range(0.2..6.0),
                    angle: rng.gen_range(-1.57..1.57),
                    attr: rng.gen_range(0.0..3.0),
                    kind: LandmarkKind::ALL[i % 4],
                })
                .collect(),
        })
        .collect()
}
