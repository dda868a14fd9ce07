//! A planner iteration of the whole-body manipulation task (the reduced-order contact model,
//! the phased cost) allocates nothing after warm-up (counting global allocator), with the
//! rollouts running on the thread pool. (The rapier model clones a world per rollout and is
//! not allocation-free; see its module documentation.)

use pathwise_controller::kinematic::KinematicManipulator;
use pathwise_controller::manipulation::{in_contact_configuration, ManipulationCost, Phase};
use pathwise_controller::mppi::Mppi;
use pathwise_controller::process::ManipulationProblem;
use pathwise_shared::config::PathwiseConfig;
use pathwise_shared::model::SerialChain;
use std::alloc::{GlobalAlloc, Layout, System};
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};

struct Counting;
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

// SAFETY: forwards to the system allocator, only counting (on every thread: the rollouts run
// on the pool's threads).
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

#[global_allocator]
static A: Counting = Counting;

// One test only in this file: the counter is process-wide.
#[test]
fn a_manipulation_iteration_allocates_nothing_after_warm_up() {
    let cfg = PathwiseConfig::default();
    let desc = cfg.robot_description().unwrap();
    let robot = KinematicManipulator::holonomic(&desc, &cfg.kinematic).unwrap();
    let model = ManipulationProblem::reduced_model(&cfg, &desc, robot.clone()).unwrap();
    let chain = SerialChain::new(&desc, Some(&cfg.robot.root_link), &cfg.robot.tip_link).unwrap();
    let q = in_contact_configuration(&chain, &cfg.robot.start_q, &model.object, 0.4).unwrap();
    let x0 = model.state(robot.state([q[0], q[1], q[2]], &q[3..]), 0.4, 0.0);
    let mut cost = ManipulationCost::new(
        &cfg.manipulation,
        model.object.clone(),
        &robot,
        &cfg.robot.start_q[3..],
    );
    cost.phase = Phase::Manipulate;
    let mut params = cfg.planner.clone();
    params.pin_threads = false;
    let proto = model.clone();
    let mut mppi = Mppi::new(params, move || proto.clone());
    mppi.with_pool(|mppi| {
        // every thread of the solver's pool, and this one, is a planner thread
        rayon::broadcast(|_| PLANNER_THREAD.with(|c| c.set(true)));
        PLANNER_THREAD.with(|c| c.set(true));
        for i in 0..20 {
            mppi.iterate(&x0, i as f64 * 0.01, &cost);
        }
        ALLOCS.store(0, Ordering::Relaxed);
        COUNTING.store(true, Ordering::Relaxed);
        for i in 20..220 {
            mppi.iterate(&x0, i as f64 * 0.01, &cost);
        }
        COUNTING.store(false, Ordering::Relaxed);
    });
    assert_eq!(
        ALLOCS.load(Ordering::Relaxed),
        0,
        "allocations in 200 iterations"
    );
}
