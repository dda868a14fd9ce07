//! The paper's cost terms (eq. 25-29), each a unit over frames and joint values.

mod terms;

pub use terms::{JointLimitCost, ObstacleCost, ReachCost, Se3Tracking};
