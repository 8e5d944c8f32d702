//! The interpreter's steady-state tick allocates nothing but the returned decision's chain:
//! checked with a counting global allocator (its own test binary, so no other test sees it).

use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;
use std::path::PathBuf;
use std::sync::Arc;
use trp_compiler::interp::Interpreter;
use trp_runtime::{Controller, Landmark, LandmarkKind, Point, Pose, State};

struct Counting;

thread_local! {
    static COUNTING: Cell<bool> = const { Cell::new(false) };
    static ALLOCATIONS: Cell<u64> = const { Cell::new(0) };
}

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        if COUNTING.with(Cell::get) {
            ALLOCATIONS.with(|a| a.set(a.get() + 1));
        }
        System.alloc(layout)
    }

    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        System.dealloc(ptr, layout)
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

/// Allocations made on this thread while running `f`.
fn allocations<T>(f: impl FnOnce() -> T) -> (T, u64) {
    ALLOCATIONS.with(|a| a.set(0));
    COUNTING.with(|c| c.set(true));
    let out = f();
    COUNTING.with(|c| c.set(false));
    (out, ALLOCATIONS.with(Cell::get))
}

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

#[test]
fn a_steady_state_tick_allocates_only_the_chain() {
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../examples/nav/goto.trp");
    let compilation = trp_compiler::compile_files(&[path]);
    let program = compilation.program.expect("goto.trp compiles");
    let top = program.trp_by_name("goto").expect("goto");
    let mut interp = Interpreter::new(Arc::new(program), top).expect("tickable");
    let states = [
        state(&[(3.0, 0.0), (4.0, 1.0)], (-5.0, 1.0)),
        state(&[(0.3, -1.6)], (5.0, 0.0)),
        state(&[(0.3, 0.1)], (-5.0, 0.0)),
        state(&[], (0.1, 0.1)),
    ];
    for s in &states {
        interp.tick(s); // warm up: the register file and memo table reach their size
    }
    for s in &states {
        let (decision, count) = allocations(|| interp.tick(s));
        assert!(!decision.chain.is_empty());
        assert_eq!(count, 1, "one allocation (the chain) for {decision:?}");
    }
}
