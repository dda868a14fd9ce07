//! The manipulation problem the no-alloc tests plan on: the default configuration's robot with
//! its finger on the door's handle at 0.4 rad, the phased cost in its manipulate phase.

use pathwise_controller::kinematic::KinematicManipulator;
use pathwise_controller::manipulation::{
    in_contact_configuration, ManipulationCost, ManipulationState, Phase, ReducedManipulation,
};
use pathwise_controller::process::ManipulationProblem;
use pathwise_shared::config::PathwiseConfig;

/// The reduced model of `cfg`, the start state in contact with the handle, and the cost.
pub fn door_in_contact(
    cfg: &PathwiseConfig,
) -> (ReducedManipulation, ManipulationState, ManipulationCost) {
    let desc = cfg.robot_description().unwrap();
    let robot = KinematicManipulator::new(&desc, &cfg.robot).unwrap();
    let model = ManipulationProblem::reduced_model(cfg, &desc, robot.clone()).unwrap();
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
    (model, x0, cost)
}
