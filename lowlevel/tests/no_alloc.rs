//! The tracker loop allocates nothing of its own after warm-up: a counting global allocator
//! watches whole cycles (iceoryx2 receive of state and plans, the tick, the command send).
//!
//! One allocation request per cycle is iceoryx2's, not ours: in 0.10 every
//! `Publisher::loan_uninit` (and so `send_copy`) boxes a small reference-counted sample state
//! (`Rc::new` in `ChunkMutSharedState::new`), freed when the sample is sent. The processes run
//! on [`RtAllocator`], which recycles such blocks per thread, so after warm-up the loop never
//! reaches the system allocator: that is what is counted here, behind the same allocator.

use pathwise_lowlevel::runner::{LoopCounters, TrackerLoop};
use pathwise_lowlevel::{Tracker, TrackerParams};
use pathwise_shared::config::PathwiseConfig;
use pathwise_shared::ipc;
use pathwise_shared::model::{RobotDescription, SerialChain};
use pathwise_shared::rt_alloc::RtAllocator;
use pathwise_shared::services::ServiceNames;
use pathwise_shared::{Header, Plan, RobotState};
use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;
use std::sync::Arc;

struct Counting;
thread_local! {
    // per thread, so tests running in parallel do not count each other
    static COUNTING: Cell<bool> = const { Cell::new(false) };
    static ALLOCS: Cell<u64> = const { Cell::new(0) };
}

fn count(_size: usize) {
    if COUNTING.with(Cell::get) {
        ALLOCS.with(|a| a.set(a.get() + 1));
    }
}

fn set_counting(on: bool) {
    COUNTING.with(|c| c.set(on));
}

fn allocs() -> u64 {
    ALLOCS.with(Cell::get)
}

// SAFETY: forwards to the system allocator, only counting.
unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, l: Layout) -> *mut u8 {
        count(l.size());
        // SAFETY: same contract as the caller's.
        unsafe { System.alloc(l) }
    }
    unsafe fn dealloc(&self, p: *mut u8, l: Layout) {
        // SAFETY: same contract as the caller's.
        unsafe { System.dealloc(p, l) }
    }
    unsafe fn realloc(&self, p: *mut u8, l: Layout, n: usize) -> *mut u8 {
        count(n);
        // SAFETY: same contract as the caller's.
        unsafe { System.realloc(p, l, n) }
    }
}

#[global_allocator]
static A: RtAllocator<Counting> = RtAllocator::new(Counting);

#[test]
fn the_tracker_loop_never_reaches_the_system_allocator_after_warm_up() {
    let cfg = PathwiseConfig::default();
    let chain = SerialChain::new(&RobotDescription::royal_panda(), None, "hand_tip").unwrap();
    let params = TrackerParams::from_config(&cfg, &chain, "<defaults>".as_ref()).unwrap();
    let names = ServiceNames::new(&format!("pathwise-test-noalloc-{}", std::process::id()));
    let node = ipc::node("noalloc").unwrap();
    let state_pub = ipc::sole_publisher::<RobotState>(&node, &names.state()).unwrap();
    let plan_pub = ipc::sole_publisher::<Plan>(&node, &names.plan()).unwrap();
    let mut lp = TrackerLoop::new(
        &node,
        &names,
        Tracker::new(params),
        5_000_000,
        Arc::new(LoopCounters::default()),
    )
    .unwrap();
    let mut state = RobotState {
        n_dof: 10,
        ..RobotState::default()
    };
    state.q[..10].copy_from_slice(&cfg.robot.start_q);
    let mut plan = Plan {
        n_dof: 10,
        n_knots: 100,
        dt_ns: 10_000_000,
        ..Plan::default()
    };
    let mut run = |from: i64, to: i64, lp: &mut TrackerLoop, counting: bool| {
        for ms in from..to {
            let now = ms * 1_000_000;
            state.header = Header::new(ms as u64 + 1, 1, now);
            state_pub.send_copy(state).unwrap();
            if ms % 10 == 0 {
                // a new plan every 10 ticks; every 50th one is corrupt (rejected path too)
                plan.header = Header::new(ms as u64 / 10 + 1, 2, now);
                plan.t0_ns = now;
                for k in 0..100 {
                    plan.u[k][..10].fill(0.1 * ((ms + k as i64) as f64 * 0.01).sin());
                }
                if ms % 500 == 0 {
                    plan.u[3][2] = f64::NAN;
                }
                plan_pub.send_copy(plan).unwrap();
            }
            set_counting(counting);
            lp.cycle_realtime(now);
            set_counting(false);
        }
    };
    run(0, 2_000, &mut lp, false);
    let before = allocs();
    run(2_000, 7_000, &mut lp, true);
    assert_eq!(
        allocs() - before,
        0,
        "system allocations in 5000 cycles (iceoryx2's per-send sample state is recycled)"
    );
}

#[test]
fn the_tracker_tick_itself_allocates_nothing() {
    use pathwise_lowlevel::TickInput;
    use pathwise_shared::Command;
    let cfg = PathwiseConfig::default();
    let chain = SerialChain::new(&RobotDescription::royal_panda(), None, "hand_tip").unwrap();
    let params = TrackerParams::from_config(&cfg, &chain, "<defaults>".as_ref()).unwrap();
    let mut t = Tracker::new(params);
    let mut out = Command::default();
    let mut s = RobotState {
        n_dof: 10,
        ..RobotState::default()
    };
    s.q[..10].copy_from_slice(&cfg.robot.start_q);
    let mut plan = Plan {
        n_dof: 10,
        n_knots: 50,
        dt_ns: 10_000_000,
        ..Plan::default()
    };
    let mut run = |from: i64, to: i64, counting: bool| {
        for ms in from..to {
            let now = ms * 1_000_000;
            if ms % 20 == 0 && ms % 1000 < 700 {
                plan.header = Header::new(ms as u64 + 1, 3, now);
                plan.t0_ns = now;
                plan.u[10][4] = if ms % 200 == 0 { f64::INFINITY } else { 0.3 };
                set_counting(counting);
                let _ = t.offer_plan(&plan, now);
                set_counting(false);
            }
            set_counting(counting);
            t.tick(
                TickInput {
                    now_ns: now,
                    state: &s,
                    state_fresh: ms % 3000 < 2500,
                },
                &mut out,
            );
            set_counting(false);
        }
    };
    run(0, 1000, false);
    let before = allocs();
    run(1000, 10_000, true);
    assert_eq!(allocs() - before, 0, "tracking, ramps, rejections");
}
