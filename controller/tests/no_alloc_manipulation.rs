//! A planner iteration of the whole-body manipulation task (the reduced-order contact model,
//! the phased cost) allocates nothing after warm-up (counting global allocator), with the
//! rollouts running on the thread pool. (The rapier model does allocate, inside rapier's own
//! step, but never reaches the system allocator after warm-up: `no_alloc_rapier.rs`.)

use pathwise_controller::mppi::Mppi;
use pathwise_shared::config::PathwiseConfig;

mod common;
mod in_contact;

#[global_allocator]
static A: common::Counting = common::Counting;

// One test only in this file: the counter is process-wide.
#[test]
fn a_manipulation_iteration_allocates_nothing_after_warm_up() {
    let cfg = PathwiseConfig::default();
    let (model, x0, cost) = in_contact::door_in_contact(&cfg);
    let mut params = cfg.planner.clone();
    params.pin_threads = false;
    let proto = model.clone();
    let mut mppi = Mppi::new(params, move || proto.clone());
    let allocs = mppi.with_pool(|mppi| {
        common::mark_planner_threads();
        for i in 0..20 {
            mppi.iterate(&x0, i as f64 * 0.01, &cost);
        }
        common::count_allocations(|| {
            for i in 20..220 {
                mppi.iterate(&x0, i as f64 * 0.01, &cost);
            }
        })
    });
    assert_eq!(allocs, 0, "allocations in 200 iterations");
}
