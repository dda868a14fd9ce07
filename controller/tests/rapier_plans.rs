//! The rapier rollout model plans the same whatever the thread count: every rollout starts
//! from its own copy of the start world, so which worker ran which rollout before (work
//! stealing moves them between threads) leaves no trace in a plan. The plans of 1, 2 and 3
//! threads are compared bit for bit over iterations in which the finger presses the door's
//! bar, so the contact solver runs in every rollout; with each rollout in its own world, and
//! with batches of three sharing one (`manipulation.rapier_batch`: the 20 rollouts in six
//! full batches and a partial one).

#[path = "scene/mod.rs"]
mod scene;

use pathwise_controller::manipulation::{ManipulationCost, Phase, RapierManipulation};
use pathwise_controller::model::Dynamics;
use pathwise_controller::mppi::Mppi;
use scene::setup_at;

#[test]
fn the_rapier_model_plans_the_same_whatever_the_thread_count() {
    plans_the_same_whatever_the_thread_count(1);
}

#[test]
fn the_batched_rapier_model_plans_the_same_whatever_the_thread_count() {
    plans_the_same_whatever_the_thread_count(3);
}

fn plans_the_same_whatever_the_thread_count(batch: usize) {
    let (mut cfg, reduced, q) = setup_at("door", 0.3);
    cfg.manipulation.rapier_batch = batch;
    let rapier = RapierManipulation::new(&reduced, &cfg).unwrap();
    assert_eq!(rapier.batch_size(), batch);
    let x0 = reduced.state(reduced.robot.state([q[0], q[1], q[2]], &q[3..]), 0.3, 0.0);
    let mut cost = ManipulationCost::new(
        &cfg.manipulation,
        reduced.object.clone(),
        &reduced.robot,
        &cfg.robot.start_q[3..],
    );
    cost.phase = Phase::Manipulate;
    let plan = |threads: usize| {
        let mut p = cfg.planner.clone();
        p.threads = threads;
        p.pin_threads = false;
        // a short horizon keeps the test quick; the contact is there from the first step
        p.horizon_s = 20.0 * p.dt;
        let proto = rapier.clone();
        let mut mppi = Mppi::new(p, move || proto.clone());
        let mut depth = f64::NEG_INFINITY;
        for i in 0..6 {
            mppi.iterate(&x0, i as f64 * 0.01, &cost);
            mppi.rollout_solution(&x0, |_, x, _| depth = depth.max(x.contact_depth));
        }
        (mppi.solution().to_vec(), depth)
    };
    let (one, depth) = plan(1);
    // the plan pushes into the bar: the rollouts are in contact, not in free space
    assert!(depth > -0.002, "deepest contact of the plan {depth} m");
    assert_eq!(one, plan(2).0, "1 vs 2 threads");
    assert_eq!(one, plan(3).0, "1 vs 3 threads");
}
