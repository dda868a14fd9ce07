use super::{Header, MAX_DOF};
use iceoryx2::prelude::ZeroCopySend;

/// Largest number of degrees of freedom of an articulated object.
pub const MAX_OBJECT_DOF: usize = 2;

/// The measured state of robot and world, published by a bridge at 1 kHz.
///
/// In simulated-clock mode `header.stamp_ns` *is* the clock: every other process follows it.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, ZeroCopySend)]
#[type_name("pathwise::RobotState::v3")]
pub struct RobotState {
    /// Producer, sequence number, and the time the state was measured.
    pub header: Header,
    /// CLOCK_MONOTONIC time of publication (ns), for latency measurement in either clock mode.
    pub wall_ns: i64,
    /// Number of valid entries in `q` and `qdot`.
    pub n_dof: u32,
    /// Number of valid entries in `object_q` and `object_qdot`.
    pub n_object: u32,
    /// Joint positions (rad or m), in the robot model's joint order.
    pub q: [f64; MAX_DOF],
    /// Joint velocities (rad/s or m/s).
    pub qdot: [f64; MAX_DOF],
    /// Measured joint efforts (Nm or N) as applied in the last step.
    pub effort: [f64; MAX_DOF],
    /// Articulated object configuration (door angle in rad, drawer opening in m).
    pub object_q: [f64; MAX_OBJECT_DOF],
    /// Articulated object velocity.
    pub object_qdot: [f64; MAX_OBJECT_DOF],
    /// 1 when the end effector touches the object, else 0.
    pub contact: u32,
    /// 1 when the bridge's command watchdog has stopped the robot, else 0.
    pub watchdog_stop: u32,
    /// Times the bridge's command watchdog has stopped the robot since the bridge started.
    pub watchdog_stops: u32,
    /// Process id of the bridge.
    pub pid: u32,
    /// CLOCK_MONOTONIC time the bridge process started (ns).
    pub started_wall_ns: i64,
    /// 1 when the bridge holds the simulated clock for the planner's plans (`simbridge
    /// --planner-gate`): the tracker answers this state with the plan [`Self::plan`] names,
    /// whichever of the two reached it first; 0 (the realtime clock, a hardware bridge):
    /// with the newest plan it has.
    pub plan_lockstep: u32,
    /// With [`Self::plan_lockstep`]: the header of the newest plan the bridge had received
    /// when it published this state (all zero: none yet).
    pub plan: Header,
}

impl Default for RobotState {
    fn default() -> Self {
        Self {
            header: Header::default(),
            wall_ns: 0,
            n_dof: 0,
            n_object: 0,
            q: [0.0; MAX_DOF],
            qdot: [0.0; MAX_DOF],
            effort: [0.0; MAX_DOF],
            object_q: [0.0; MAX_OBJECT_DOF],
            object_qdot: [0.0; MAX_OBJECT_DOF],
            contact: 0,
            watchdog_stop: 0,
            watchdog_stops: 0,
            pid: 0,
            started_wall_ns: 0,
            plan_lockstep: 0,
            plan: Header::default(),
        }
    }
}

impl RobotState {
    /// Joint positions as a slice of the valid length.
    pub fn q(&self) -> &[f64] {
        &self.q[..self.n_dof as usize]
    }
    /// Joint velocities as a slice of the valid length.
    pub fn qdot(&self) -> &[f64] {
        &self.qdot[..self.n_dof as usize]
    }
}
