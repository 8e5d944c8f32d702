//! A counting global allocator for trp's tests and benchmarks: how many allocations a piece of
//! code makes, and how far its heap rises, on the calling thread.
//!
//! A test or bench binary installs it once:
//!
//! ```
//! #[global_allocator]
//! static GLOBAL: trp_alloc_count::Counting = trp_alloc_count::Counting;
//!
//! fn main() {
//!     let (v, n) = trp_alloc_count::allocations(|| vec![1, 2, 3]);
//!     assert_eq!((v.len(), n), (3, 1));
//! }
//! ```
//!
//! and then measures with [`allocations`] or [`peak_bytes`]. Counting is per thread, so the
//! test harness and tests running beside the measured one are not counted; the counters are
//! const-initialised `Cell`s, which need no allocation to reach. Memory freed on another
//! thread than the one that allocated it is seen by the freeing thread, so measure code that
//! keeps its work on one thread (every use here does).
//!
//! This is the one place in the workspace where a global allocator is written; it is for
//! tests and benches only (a dev-dependency), never linked into trp or a compiled controller.

use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;

/// Forwards to the system allocator and counts on the calling thread.
pub struct Counting;

thread_local! {
    static ALLOCATIONS: Cell<u64> = const { Cell::new(0) };
    /// Live heap bytes of this thread (signed: a thread may free what another allocated).
    static LIVE: Cell<i64> = const { Cell::new(0) };
    static PEAK: Cell<i64> = const { Cell::new(0) };
}

fn grew(bytes: usize, counts_as_allocation: bool) {
    // `try_with`: the slots may already be gone while a thread is being torn down.
    if counts_as_allocation {
        let _ = ALLOCATIONS.try_with(|n| n.set(n.get() + 1));
    }
    let _ = LIVE.try_with(|live| {
        let now = live.get() + bytes as i64;
        live.set(now);
        let _ = PEAK.try_with(|peak| peak.set(peak.get().max(now)));
    });
}

fn shrank(bytes: usize) {
    let _ = LIVE.try_with(|live| live.set(live.get() - bytes as i64));
}

// SAFETY: every method forwards its arguments unchanged to `System`, which upholds the
// `GlobalAlloc` contract; the bookkeeping touches only const-initialised thread-locals and
// never allocates.
unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        // SAFETY: forwarded unchanged (see the impl).
        let p = unsafe { System.alloc(layout) };
        if !p.is_null() {
            grew(layout.size(), true);
        }
        p
    }

    unsafe fn alloc_zeroed(&self, layout: Layout) -> *mut u8 {
        // SAFETY: forwarded unchanged (see the impl).
        let p = unsafe { System.alloc_zeroed(layout) };
        if !p.is_null() {
            grew(layout.size(), true);
        }
        p
    }

    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        // SAFETY: forwarded unchanged (see the impl).
        unsafe { System.dealloc(ptr, layout) };
        shrank(layout.size());
    }

    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        // SAFETY: forwarded unchanged (see the impl).
        let p = unsafe { System.realloc(ptr, layout, new_size) };
        if !p.is_null() {
            // A reallocation is an allocation for "allocates nothing"; the heap moves by the
            // difference.
            grew(new_size, true);
            shrank(layout.size());
        }
        p
    }
}

/// Allocations (including reallocations) made on this thread while `f` runs.
pub fn allocations<T>(f: impl FnOnce() -> T) -> (T, u64) {
    let before = ALLOCATIONS.with(Cell::get);
    let out = f();
    (out, ALLOCATIONS.with(Cell::get) - before)
}

/// How far this thread's heap rose above its level at the start while `f` ran, in bytes.
pub fn peak_bytes<T>(f: impl FnOnce() -> T) -> (T, usize) {
    let base = LIVE.with(Cell::get);
    let outer_peak = PEAK.with(|p| p.replace(base));
    let out = f();
    let peak = PEAK.with(Cell::get);
    // Keep the enclosing measurement's peak, if one is running.
    PEAK.with(|p| p.set(peak.max(outer_peak)));
    (out, (peak - base).max(0) as usize)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[global_allocator]
    static GLOBAL: Counting = Counting;

    #[test]
    fn counts_allocations_and_not_reuse() {
        let (v, n) = allocations(|| Vec::<u8>::with_capacity(64));
        assert_eq!(n, 1);
        let (_, again) = allocations(|| {
            let mut v = v;
            v.clear();
            v.extend_from_slice(&[1, 2, 3]);
            v
        });
        assert_eq!(again, 0);
    }

    #[test]
    fn a_reallocation_counts() {
        let mut v = Vec::<u8>::with_capacity(1);
        let (_, n) = allocations(|| v.extend_from_slice(&[0; 4096]));
        assert!(n >= 1, "{n}");
    }

    #[test]
    fn the_peak_is_what_was_live_at_once_not_the_total() {
        let ((), peak) = peak_bytes(|| {
            for _ in 0..10 {
                drop(std::hint::black_box(vec![0u8; 1 << 20]));
            }
        });
        assert!((1 << 20..2 << 20).contains(&peak), "{peak}");
        let (kept, peak) = peak_bytes(|| vec![0u8; 3 << 20]);
        assert!(peak >= 3 << 20, "{peak}");
        drop(kept);
    }

    #[test]
    fn another_thread_is_not_counted() {
        let (_, n) = allocations(|| {
            std::thread::scope(|s| {
                s.spawn(|| {
                    for _ in 0..1000 {
                        drop(std::hint::black_box(vec![0u8; 100]));
                    }
                });
            })
        });
        // Spawning allocates a little here (the thread's handle and stack bookkeeping); the
        // thousand vectors of the other thread are not counted.
        assert!(n < 100, "{n}");
    }
}
