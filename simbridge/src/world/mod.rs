//! The rapier3d world: robot multibody, articulated object, contact detection.

mod convert;
mod object;
mod robot;
mod sim_world;

pub use object::ObjectSim;
pub use robot::RobotSim;
pub use sim_world::{SimWorld, WorldError};
