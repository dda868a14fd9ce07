//! A planner iteration with the rapier rollout model never reaches the system allocator after
//! warm-up. rapier allocates inside its own step (contact and solver scratch, some of it
//! SIMD-aligned) and each batch of rollouts steps a fresh copy of the start world, so the
//! iteration does allocate; what it frees, its thread gets back from its own free lists
//! ([`RtAllocator`], the planner's threads marked real-time, with their reserve), in O(1) and
//! without a lock. Counted here behind the allocator every pathwise binary runs on, over the
//! solver's own pool, for batches of 1, 3 (a partial last batch) and 16 (the most).

use pathwise_controller::manipulation::RapierManipulation;
use pathwise_controller::mppi::Mppi;
use pathwise_shared::config::{PathwiseConfig, MAX_RAPIER_BATCH};
use pathwise_shared::rt_alloc::{thread_cached_bytes, RtAllocator};

mod common;
mod in_contact;

#[global_allocator]
static A: RtAllocator<common::Counting> = RtAllocator::new(common::Counting);

/// System allocations of 200 iterations after 30 of warm-up, and the bytes each pool thread
/// then keeps in its free lists.
fn system_allocations(batch: usize) -> (u64, Vec<usize>) {
    let mut cfg = PathwiseConfig::default();
    cfg.manipulation.rapier_batch = batch;
    let (model, x0, cost) = in_contact::door_in_contact(&cfg);
    let rapier = RapierManipulation::new(&model, &cfg).unwrap();
    let mut params = cfg.planner.clone();
    params.pin_threads = false;
    let mut mppi = Mppi::new(params, move || rapier.clone());
    mppi.with_pool(|mppi| {
        common::mark_planner_threads();
        for i in 0..30 {
            mppi.iterate(&x0, i as f64 * 0.01, &cost);
        }
        let allocs = common::count_allocations(|| {
            for i in 30..230 {
                mppi.iterate(&x0, i as f64 * 0.01, &cost);
            }
        });
        (allocs, rayon::broadcast(|_| thread_cached_bytes()))
    })
}

// One test only in this file: the counter is process-wide.
#[test]
fn a_rapier_iteration_reaches_no_system_allocator_after_warm_up() {
    for batch in [1, 3, MAX_RAPIER_BATCH] {
        let (allocs, kept) = system_allocations(batch);
        eprintln!("batch {batch}: bytes kept per pool thread {kept:?}");
        assert_eq!(
            allocs, 0,
            "system allocations in 200 iterations, batch {batch}"
        );
    }
}
