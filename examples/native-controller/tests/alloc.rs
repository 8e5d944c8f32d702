//! A counting global allocator: a compiled tick through `Controller::tick_into` with a
//! reused `Decision` allocates nothing, on states from empty to 10^5 landmarks.

#[allow(dead_code)] // each test crate uses part of the shared helpers
mod support;

use native_controller::{follow, goto, hostile};
use trp_runtime::Controller;

#[global_allocator]
static GLOBAL: trp_alloc_count::Counting = trp_alloc_count::Counting;

/// Allocations on this thread while `f` runs (tests running beside it are not counted).
fn count(f: impl FnOnce()) -> usize {
    trp_alloc_count::allocations(f).1 as usize
}

#[test]
fn compiled_ticks_allocate_nothing() {
    let states = support::awkward_states();
    let mut controllers: Vec<Box<dyn Controller>> = vec![
        Box::new(goto::Native::new("goto").unwrap()),
        Box::new(goto::Native::new("orient").unwrap()),
        Box::new(follow::Native::new("follow").unwrap()),
        Box::new(hostile::Native::new("match").unwrap()),
    ];
    for c in &mut controllers {
        let mut out = c.new_decision();
        let mut ticks = 0;
        let n = count(|| {
            for _ in 0..3 {
                for s in &states {
                    c.tick_into(s, &mut out);
                    ticks += 1;
                }
            }
        });
        assert_eq!(n, 0, "{n} allocations in {ticks} ticks");
        assert!(ticks > 0);
    }
}

#[test]
fn the_counter_counts() {
    // The allocator is live in this binary: a growing Vec is seen.
    let n = count(|| {
        let v: Vec<u64> = (0..100).collect();
        std::hint::black_box(v);
    });
    assert!(n > 0);
}
