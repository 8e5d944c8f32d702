//! The interpreter's steady-state tick allocates nothing: checked with a counting global
//! allocator (its own test binary, so no other test sees it). The decision is the caller's,
//! reused across ticks, with its chain sized from the program's static delegation depth.

use std::path::PathBuf;
use std::sync::Arc;
use trp_compiler::interp::Interpreter;
use trp_runtime::{Controller, Landmark, LandmarkKind, Point, Pose, State};

#[global_allocator]
static GLOBAL: trp_alloc_count::Counting = trp_alloc_count::Counting;

use trp_alloc_count::allocations;

fn state(landmarks: &[(f64, f64)], goal: (f64, f64)) -> State {
    State {
        robot: Pose::default(),
        rear: false,
        goal: Some(Point {
            x: goal.0,
            y: goal.1,
        }),
        landmarks: landmarks
            .iter()
            .map(|&(dist, angle)| Landmark {
                dist,
                angle,
                attr: 1.0,
                kind: LandmarkKind::Wall,
            })
            .collect(),
    }
}

/// Every example's top TRP, and a state per branch of goto (the deepest hierarchy).
fn examples() -> Vec<(&'static str, Interpreter)> {
    let dir = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../examples/nav");
    ["wander", "orient", "leave_trap", "follow", "goto"]
        .into_iter()
        .map(|name| {
            let compilation = trp_compiler::compile_files(&[dir.join(format!("{name}.trp"))]);
            let program = compilation.program.expect("the example compiles");
            let top = program.trp_by_name(name).expect("the example's TRP");
            (
                name,
                Interpreter::new(Arc::new(program), top).expect("tickable"),
            )
        })
        .collect()
}

#[test]
fn a_steady_state_tick_allocates_nothing() {
    let states = [
        state(&[(3.0, 0.0), (4.0, 1.0)], (-5.0, 1.0)),
        state(&[(0.3, -1.6)], (5.0, 0.0)),
        state(&[(0.3, 0.1)], (-5.0, 0.0)),
        state(&[(0.2, 0.0), (0.25, 1.5), (0.3, -1.5)], (-5.0, 0.0)),
        state(&[], (0.1, 0.1)),
    ];
    for (name, mut interp) in examples() {
        let mut decision = interp.new_decision();
        let capacity = decision.chain.capacity();
        for s in &states {
            interp.tick_into(s, &mut decision); // warm up: the register file reaches its size
        }
        for s in &states {
            let ((), count) = allocations(|| interp.tick_into(s, &mut decision));
            assert!(!decision.chain.is_empty(), "{name}: {decision:?}");
            assert_eq!(
                count, 0,
                "{name}: allocations in a tick deciding {decision:?}"
            );
        }
        // The chain never outgrew the capacity computed from the program.
        assert_eq!(decision.chain.capacity(), capacity, "{name}");
    }
}

#[test]
fn a_fresh_decision_has_room_for_the_longest_chain() {
    // goto delegates down to orient / leave_trap / wander: chains of more than one firing.
    let (_, mut interp) = examples()
        .into_iter()
        .find(|(n, _)| *n == "goto")
        .expect("goto");
    let mut longest = 0;
    let mut decision = interp.new_decision();
    let capacity = decision.chain.capacity();
    for s in [
        state(&[(3.0, 0.0), (4.0, 1.0)], (-5.0, 1.0)),
        state(&[(0.3, -1.6)], (5.0, 0.0)),
        state(&[(0.3, 0.1)], (-5.0, 0.0)),
        state(&[], (0.1, 0.1)),
    ] {
        interp.tick_into(&s, &mut decision);
        longest = longest.max(decision.chain.len());
        assert_eq!(interp.tick(&s), decision, "tick and tick_into agree");
    }
    assert!(longest > 1, "goto delegates");
    assert!(
        capacity >= longest && capacity <= 128,
        "capacity {capacity}"
    );
}
