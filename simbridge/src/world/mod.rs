//! The rapier3d world: robot multibody, articulated object, contact detection.

mod any_world;
mod convert;
mod kinematic_world;
mod object;
mod obstacles;
mod robot;
mod sim_world;

pub use any_world::AnyWorld;
pub use convert::pose;
pub use kinematic_world::KinematicWorld;
pub use object::ObjectSim;
pub use obstacles::{obstacle_pose, obstacle_shape, ObstaclesSim};
pub use robot::{builder_rotation_fix, shape_collider, RobotSim};
pub use sim_world::{SimWorld, WorldError};
