//! What stands between the tracker's commands and the hardware, in the bridge: a command
//! older than its deadline is never sent (the arm is damped and the base stopped instead),
//! and everything that is sent is clamped to the model's limits and the torque rate limit,
//! behind the tracker's own clamps (defence in depth). Never allocates.

use pathwise_shared::model::JointLimits;
use pathwise_shared::{Command, RobotState, MAX_DOF};

/// Why a cycle's command was not applied.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum StaleCommand {
    /// No command has come yet.
    Missing,
    /// The newest command is older than the deadline.
    TooOld,
    /// The command is for another number of joints.
    WrongDof,
    /// A velocity or effort is NaN or infinite.
    NonFinite,
}

/// The outcome of one cycle.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct GateOutcome {
    /// `None` when the command was applied; otherwise why the hold was applied instead.
    pub stale: Option<StaleCommand>,
    /// Values beyond a velocity or effort limit the bridge had to clamp (the tracker never
    /// sends any; rate limiting is not counted).
    pub clamped: u32,
}

/// Limits and the hold of [`CommandGate`]; the defaults come from `[hardware]`.
#[derive(Debug, Clone)]
pub struct GateParams {
    /// Joints.
    pub n: usize,
    /// Per joint: commanded by velocity (the base) rather than torque (the arm).
    pub velocity_joint: [bool; MAX_DOF],
    /// Per joint: velocity and effort limits.
    pub limits: Vec<JointLimits>,
    /// Deadline of a command (ns of the clock after its stamp).
    pub timeout_ns: i64,
    /// Damping of the hold (Nm per rad/s).
    pub hold_damping: f64,
    /// Largest torque change per cycle (Nm).
    pub torque_rate_limit: f64,
}

/// The bridge's command checks; one [`Self::apply`] per hardware cycle.
pub struct CommandGate {
    p: GateParams,
    last_tau: [f64; MAX_DOF],
}

impl CommandGate {
    /// A gate that starts from zero torque.
    pub fn new(p: GateParams) -> Self {
        Self {
            p,
            last_tau: [0.0; MAX_DOF],
        }
    }

    /// Writes this cycle's velocities and efforts for the hardware at clock time `now_ns`
    /// from the newest command (if any) and the state just read.
    pub fn apply(
        &mut self,
        now_ns: i64,
        cmd: Option<&Command>,
        state: &RobotState,
        velocity: &mut [f64; MAX_DOF],
        effort: &mut [f64; MAX_DOF],
    ) -> GateOutcome {
        let n = self.p.n;
        let stale = match cmd {
            None => Some(StaleCommand::Missing),
            Some(c) if c.n_dof as usize != n => Some(StaleCommand::WrongDof),
            Some(c) if now_ns - c.header.stamp_ns > self.p.timeout_ns => Some(StaleCommand::TooOld),
            Some(c)
                if !c.velocity[..n]
                    .iter()
                    .chain(&c.effort[..n])
                    .all(|v| v.is_finite()) =>
            {
                Some(StaleCommand::NonFinite)
            }
            Some(_) => None,
        };
        let mut clamped = 0;
        for j in 0..n {
            let lim = &self.p.limits[j];
            let (v, tau) = match (stale, cmd) {
                (None, Some(c)) => (c.velocity[j], c.effort[j]),
                // hold: base at rest, arm damped against its measured velocity
                _ => (0.0, -self.p.hold_damping * finite_or_zero(state.qdot[j])),
            };
            if self.p.velocity_joint[j] {
                let vc = lim.clamp_velocity(v);
                clamped += u32::from(vc != v);
                velocity[j] = vc;
                effort[j] = 0.0;
                self.last_tau[j] = 0.0;
            } else {
                let r = self.p.torque_rate_limit;
                let last = self.last_tau[j];
                let limited = lim.clamp_effort(tau);
                clamped += u32::from(limited != tau);
                // never faster than the rate limit, also into and out of the hold
                let tc = limited.clamp(last - r, last + r);
                effort[j] = tc;
                velocity[j] = 0.0;
                self.last_tau[j] = tc;
            }
        }
        for j in n..MAX_DOF {
            velocity[j] = 0.0;
            effort[j] = 0.0;
        }
        GateOutcome { stale, clamped }
    }
}

fn finite_or_zero(v: f64) -> f64 {
    if v.is_finite() {
        v
    } else {
        0.0
    }
}

#[cfg(test)]
mod tests;
