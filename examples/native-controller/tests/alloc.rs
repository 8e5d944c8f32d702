//! A counting global allocator: a compiled tick through `Controller::tick_into` with a
//! reused `Decision` allocates nothing, on states from empty to 10^5 landmarks.

#[allow(dead_code)] // each test crate uses part of the shared helpers
mod support;

use native_controller::{follow, goto, hostile};
use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;
use trp_runtime::Controller;

struct Counting;

thread_local! {
    // Per thread, so that the harness and tests running beside this one are not counted;
    // a const-initialised `Cell` needs no allocation to reach.
    static ALLOCATIONS: Cell<usize> = const { Cell::new(0) };
}

fn counted() {
    // `try_with`: the slot may already be gone while a thread is being torn down.
    let _ = ALLOCATIONS.try_with(|n| n.set(n.get() + 1));
}

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        counted();
        // SAFETY: forwarded unchanged to the system allocator.
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        // SAFETY: forwarded unchanged to the system allocator.
        unsafe { System.dealloc(ptr, layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        counted();
        // SAFETY: forwarded unchanged to the system allocator.
        unsafe { System.realloc(ptr, layout, new_size) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

fn count(f: impl FnOnce()) -> usize {
    let before = ALLOCATIONS.with(Cell::get);
    f();
    ALLOCATIONS.with(Cell::get) - before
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
