//! A planner iteration of the whole-body manipulation task (the reduced-order contact model,
//! the phased cost) allocates nothing after warm-up (counting global allocator), with the
//! rollouts running on the thread pool. (The rapier model does allocate, inside rapier's own
//! step, but never reaches the system allocator after warm-up: `no_alloc_rapier.rs`.)

use pathwise_controller::kinematic::KinematicManipulator;
use pathwise_controller::manipulation::{in_contact_configuration, ManipulationCost, Phase};
use pathwise_controller::mppi::Mppi;
use pathwise_controller::process::ManipulationProblem;
use pathwise_shared::config::PathwiseConfig;

mod common;

#[global_allocator]
static A: common::Counting = common::Counting;

// One test only in this file: the counter is process-wide.
#[test]
fn a_manipulation_iteration_allocates_nothing_after_warm_up() {
    let cfg = PathwiseConfig::default();
    let desc = cfg.robot_description().unwrap();
    let robot = KinematicManipulator::new(&desc, &cfg.robot).unwrap();
    let model = ManipulationProblem::reduced_model(&cfg, &desc, robot.clone()).unwrap();
    let chain = cfg.robot_chain(&desc).unwrap();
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
