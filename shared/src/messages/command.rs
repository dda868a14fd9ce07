use super::{Header, MAX_DOF};
use iceoryx2::prelude::ZeroCopySend;

/// The tracker's command to a bridge, one per 1 kHz tick.
///
/// Velocity-controlled joints (the base) take `velocity`; torque-controlled joints (the arm)
/// take `effort`, on top of the arm's own gravity compensation. Both arrays are always
/// filled and always within the model's limits.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, ZeroCopySend)]
#[type_name("pathwise::Command::v2")]
pub struct Command {
    /// Producer, sequence number, and the clock time the command is for.
    pub header: Header,
    /// Sequence number of the state this command answers (lock-step in simulated time).
    pub state_seq: u64,
    /// Number of valid joints.
    pub n_dof: u32,
    /// 1 when the tracker is ramping down or holding because its inputs are stale.
    pub safe_stop: u32,
    /// Stamp of the plan this command follows (the stamp of the state it was planned from);
    /// 0 in safe stop, when the command follows no plan.
    pub plan_stamp_ns: i64,
    /// Velocity reference per joint (rad/s or m/s), clamped to the limits.
    pub velocity: [f64; MAX_DOF],
    /// Effort per joint (Nm or N), clamped to the limits.
    pub effort: [f64; MAX_DOF],
}

impl Default for Command {
    fn default() -> Self {
        Self {
            header: Header::default(),
            state_seq: 0,
            n_dof: 0,
            safe_stop: 0,
            plan_stamp_ns: 0,
            velocity: [0.0; MAX_DOF],
            effort: [0.0; MAX_DOF],
        }
    }
}
