//! Whole-body collision for the planner (paper eq. 26 carried from the end effector to every
//! link): the robot's links as shapes placed by the kinematic state, the scene's obstacles
//! predicted over the horizon, the pairs of links that can meet, and the clearance cost.

mod body;
mod clearance;
mod distance;
mod scene;
mod self_pairs;

pub use body::{BodyPart, LocalShape, RobotBody, MAX_BODY_SHAPES, NO_SHAPE};
pub use clearance::{Clearances, ObstacleFreshness, WholeBodyClearance};
pub use distance::{
    capsule_distance, obstacle_distance, shape_distance, upright_boxes_distance, PlacedShape,
};
pub use scene::{PlannedObstacle, PlannedScene};
pub use self_pairs::{self_collision_pairs, PairCensus};
