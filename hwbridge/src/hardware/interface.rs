//! The device traits the bridge loop drives, and their errors.

/// Joints of a Panda arm.
pub const ARM_DOF: usize = 7;

/// Joints of a holonomic base (x, y, yaw).
pub const BASE_DOF: usize = 3;

/// Why an arm cycle failed. Small and `Copy`: it is returned from the 1 kHz loop.
#[derive(Debug, Clone, Copy, PartialEq, Eq, thiserror::Error)]
pub enum ArmError {
    /// No state came within the driver's receive timeout (cable pulled, controller off).
    #[error("no state from the arm within its receive timeout (cable, controller or FCI off)")]
    Timeout,
    /// The arm ended the motion itself: a reflex (collision, joint limit, communication
    /// constraints violated) or the user stop.
    #[error("the arm aborted the motion (reflex or user stop)")]
    Aborted,
    /// Any other failure of the connection or the protocol.
    #[error("the connection to the arm failed")]
    Connection,
    /// The driver refused the command (a non-finite torque; the bridge never sends one).
    #[error("the arm's driver refused the command")]
    Refused,
}

/// Why a base cycle failed.
#[derive(Debug, Clone, Copy, PartialEq, Eq, thiserror::Error)]
pub enum BaseError {
    /// No odometry within the driver's timeout.
    #[error("no odometry from the base within its timeout")]
    Timeout,
    /// The base's driver is gone.
    #[error("the connection to the base failed")]
    Connection,
}

/// One arm state: joint positions (rad), velocities (rad/s) and measured torques (Nm).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct ArmReading {
    /// Joint positions.
    pub q: [f64; ARM_DOF],
    /// Joint velocities.
    pub dq: [f64; ARM_DOF],
    /// Measured joint torques.
    pub tau: [f64; ARM_DOF],
}

/// A torque-controlled arm that clocks the bridge.
pub trait ArmDriver {
    /// Blocks until the arm's next state (1 kHz on the Panda) and writes it into `out`.
    fn read(&mut self, out: &mut ArmReading) -> Result<(), ArmError>;
    /// Sends this cycle's joint torques, on top of the arm's own gravity compensation. Must
    /// follow every successful [`Self::read`] (the Panda aborts on missing commands).
    fn write(&mut self, tau: &[f64; ARM_DOF]) -> Result<(), ArmError>;
    /// Ends the motion; the arm holds on its own controller (or brakes). Idempotent.
    fn stop(&mut self);
    /// What this arm is, for logs ("Panda over FCI v5 at 172.16.0.2").
    fn describe(&self) -> String;
}

/// A velocity-commanded base. Both calls return at once: any network I/O runs on the
/// driver's own thread, so the 1 kHz loop never waits for the base.
pub trait BaseDriver {
    /// The newest base pose (x, y, yaw) and velocity.
    fn read(&mut self, q: &mut [f64; BASE_DOF], qd: &mut [f64; BASE_DOF]) -> Result<(), BaseError>;
    /// The velocity to drive (x, y, yaw rate) from now on.
    fn write(&mut self, v: &[f64; BASE_DOF]) -> Result<(), BaseError>;
    /// Commands zero velocity. Idempotent.
    fn stop(&mut self);
    /// Base velocity commands this driver could not carry out (see [`HeldBase`]).
    fn dropped_commands(&self) -> u64 {
        0
    }
    /// What this base is, for logs.
    fn describe(&self) -> String;
}

/// Where the articulated object is (motion capture). Returns at once.
pub trait ObjectSource {
    /// The newest configuration and velocity; returns when they were measured (monotonic
    /// ns, 0 before the first measurement), so the caller can tell a stale one.
    fn read(&mut self, q: &mut f64, qd: &mut f64) -> i64;
    /// What this source is, for logs.
    fn describe(&self) -> String;
}

/// The base of `hardware.base = "none"`: it stays where `robot.start_q` puts it. Non-zero
/// velocity commands are dropped and counted, so a plan that needs the base shows up in the
/// report rather than silently.
pub struct HeldBase {
    q: [f64; BASE_DOF],
    dropped: u64,
}

impl HeldBase {
    /// A base held at pose `q`.
    pub fn new(q: [f64; BASE_DOF]) -> Self {
        Self { q, dropped: 0 }
    }
}

/// Velocity below which a base command counts as "stand still" (m/s or rad/s).
const BASE_STILL: f64 = 1e-6;

impl BaseDriver for HeldBase {
    fn read(&mut self, q: &mut [f64; BASE_DOF], qd: &mut [f64; BASE_DOF]) -> Result<(), BaseError> {
        *q = self.q;
        *qd = [0.0; BASE_DOF];
        Ok(())
    }

    fn write(&mut self, v: &[f64; BASE_DOF]) -> Result<(), BaseError> {
        if v.iter().any(|v| v.abs() > BASE_STILL) {
            self.dropped += 1;
        }
        Ok(())
    }

    fn stop(&mut self) {}

    fn dropped_commands(&self) -> u64 {
        self.dropped
    }

    fn describe(&self) -> String {
        format!("no base driver (held at {:?})", self.q)
    }
}
