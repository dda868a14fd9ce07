//! The counting global allocator the no-alloc tests share: counts allocations made on the
//! planner's threads (the caller and the solver pool's workers) while counting is on. One
//! test per binary: the counter is process-wide.

use std::alloc::{GlobalAlloc, Layout, System};
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};

/// The allocator; install it with `#[global_allocator]` in the test file.
pub struct Counting;
static COUNTING: AtomicBool = AtomicBool::new(false);
static ALLOCS: AtomicU64 = AtomicU64::new(0);
thread_local! {
    /// Set on the planner's threads (the caller and the pool's workers): the test harness's
    /// own threads (its timeout watcher, output capture) allocate on their own schedule.
    static PLANNER_THREAD: std::cell::Cell<bool> = const { std::cell::Cell::new(false) };
}

fn counted() -> bool {
    COUNTING.load(Ordering::Relaxed) && PLANNER_THREAD.with(|c| c.get())
}

/// Marks this thread and every thread of the current rayon pool as planner threads (call it
/// inside `Mppi::with_pool`, before warm-up).
pub fn mark_planner_threads() {
    rayon::broadcast(|_| PLANNER_THREAD.with(|c| c.set(true)));
    PLANNER_THREAD.with(|c| c.set(true));
}

/// Counts the allocations the planner's threads make while `f` runs.
pub fn count_allocations(f: impl FnOnce()) -> u64 {
    ALLOCS.store(0, Ordering::Relaxed);
    COUNTING.store(true, Ordering::Relaxed);
    f();
    COUNTING.store(false, Ordering::Relaxed);
    ALLOCS.load(Ordering::Relaxed)
}

// SAFETY: forwards to the system allocator, only counting.
unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, l: Layout) -> *mut u8 {
        if counted() {
            ALLOCS.fetch_add(1, Ordering::Relaxed);
        }
        // SAFETY: same contract as the caller's.
        unsafe { System.alloc(l) }
    }
    unsafe fn dealloc(&self, p: *mut u8, l: Layout) {
        // SAFETY: same contract as the caller's.
        unsafe { System.dealloc(p, l) }
    }
    unsafe fn realloc(&self, p: *mut u8, l: Layout, n: usize) -> *mut u8 {
        if counted() {
            ALLOCS.fetch_add(1, Ordering::Relaxed);
        }
        // SAFETY: same contract as the caller's.
        unsafe { System.realloc(p, l, n) }
    }
}
