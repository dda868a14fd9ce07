//! The paper's cost terms (eq. 25-29), each a unit over frames and joint values.

mod rotation_angle;
mod terms;

pub use rotation_angle::rotation_angle_from_trace;
pub use terms::{JointLimitCost, ObstacleCost, ReachCost, Se3Tracking};
