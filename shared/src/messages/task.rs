use super::Header;
use iceoryx2::prelude::ZeroCopySend;

/// What the controller is asked to do, from the operator or the launcher.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Default, ZeroCopySend)]
#[type_name("pathwise::Task::v1")]
pub struct Task {
    /// Producer, sequence number and the clock time the task was set.
    pub header: Header,
    /// Identifier of this task (e.g. the target's index); a change resets the solution.
    pub task_id: u64,
    /// [`Task::HOLD`], [`Task::REACH`] or [`Task::MANIPULATE`].
    pub kind: u32,
    /// Reserved (alignment).
    pub _reserved: u32,
    /// Target end-effector position in the world (m).
    pub target_position: [f64; 3],
    /// Target end-effector orientation, unit quaternion (x, y, z, w).
    pub target_quaternion: [f64; 4],
    /// Target object configuration (rad or m) for manipulation.
    pub object_target: f64,
}

impl Task {
    /// Keep still.
    pub const HOLD: u32 = 0;
    /// Bring the end effector to the target pose.
    pub const REACH: u32 = 1;
    /// Bring the object to its target configuration.
    pub const MANIPULATE: u32 = 2;
}

/// The planner's statistics, published with every plan.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Default, ZeroCopySend)]
#[type_name("pathwise::PlannerStats::v2")]
pub struct PlannerStats {
    /// Producer, sequence number, clock time of the state the iteration started from.
    pub header: Header,
    /// Iterations so far.
    pub iterations: u64,
    /// Task being worked on.
    pub task_id: u64,
    /// Wall time of the last iteration (ms).
    pub iteration_ms: f64,
    /// Lowest rollout cost of the last iteration.
    pub cost_min: f64,
    /// Cost of the noise-free rollout.
    pub cost_nominal: f64,
    /// Stage times of the last iteration (us): shift, rollout, weights, update, filter.
    pub stage_us: [f64; 5],
    /// Rollouts and horizon steps.
    pub rollouts: u32,
    /// Horizon steps.
    pub horizon_steps: u32,
    /// Threads.
    pub threads: u32,
    /// 1 when the current target lies outside the robot's reach.
    pub unreachable: u32,
    /// Manipulation phase: 0 none (reaching task), 1 approach, 2 insert, 3 manipulate.
    pub phase: u32,
    /// Times the manipulation lost the handle and went back to reaching.
    pub contact_losses: u32,
    /// Reserved (alignment).
    pub _reserved: u32,
    /// Distance of the tip to the frame the current phase tracks (m).
    pub tracking_error_m: f64,
}
