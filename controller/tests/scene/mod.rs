//! The manipulation tests' scene: an object of the catalogue, the reduced model of the robot,
//! hand and object, and joints that put the finger behind the object's bar.

use pathwise_controller::kinematic::KinematicManipulator;
use pathwise_controller::manipulation::{in_contact_configuration, ReducedManipulation};
use pathwise_controller::process::ManipulationProblem;
use pathwise_shared::config::{object_catalogue, PathwiseConfig};

/// The object of the catalogue at `oq`, and the robot's joints with the finger pressing its
/// bar from behind.
pub fn setup_at(object: &str, oq: f64) -> (PathwiseConfig, ReducedManipulation, Vec<f64>) {
    let mut cfg = PathwiseConfig::default();
    cfg.sim.object = object_catalogue(None)
        .unwrap()
        .into_iter()
        .find(|o| o.name == object)
        .unwrap();
    let desc = cfg.robot_description().unwrap();
    let robot = KinematicManipulator::new(&desc, &cfg.robot).unwrap();
    let reduced = ManipulationProblem::reduced_model(&cfg, &desc, robot).unwrap();
    let chain = cfg.robot_chain(&desc).unwrap();
    let q = in_contact_configuration(&chain, &cfg.robot.start_q, &reduced.object, oq).unwrap();
    (cfg, reduced, q)
}
