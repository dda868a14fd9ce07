//! The kinematic mobile manipulator of the target-reaching task (paper eq. 34): a serial arm
//! from any URDF on a non-holonomic base (forward and yaw velocity).

mod fast_chain;
mod model;

pub use fast_chain::{FastChain, Frame};
pub(crate) use model::{draw_within, sin_cos_after, uniform_samples};
pub use model::{KinematicManipulator, KinematicState, MAX_ARM_DOF};
