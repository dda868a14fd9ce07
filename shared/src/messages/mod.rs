//! Zero-copy message contracts.
//!
//! Every payload is `#[repr(C)]`, fixed-size, free of pointers, and carries an explicit
//! versioned iceoryx2 type name (`pathwise::<Name>::v<N>`): bump N whenever a layout changes,
//! so that binaries built from different versions refuse to connect instead of misreading
//! memory.

mod command;
mod disturbance;
mod header;
mod obstacle;
mod plan;
mod state;
mod task;
mod task_status;
mod telemetry;

pub use command::Command;
pub use disturbance::Disturbance;
pub use header::Header;
pub use obstacle::{ObstacleRejection, ObstacleState, ObstacleStates};
pub use plan::{Plan, PlanLimits, PlanRejection};
pub use state::{RobotState, MAX_OBJECT_DOF};
pub use task::{
    fixed_str, write_fixed_str, write_fixed_str_truncated, PlannerStats, Task, OBJECT_NAME_LEN,
};
pub use task_status::{TaskOutcome, TaskState, TaskStatus, STATUS_TEXT_LEN};
pub use telemetry::TrackerStats;

/// Largest number of robot joints (actuated degrees of freedom) a message can carry.
pub const MAX_DOF: usize = 16;
/// Largest number of knots in one plan (an optimal input sequence).
pub const MAX_KNOTS: usize = 128;
