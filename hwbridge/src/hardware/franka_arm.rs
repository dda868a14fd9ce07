//! The Panda over the Franka Control Interface, through franka-rs (a pure-Rust libfranka):
//! torque control in the caller's own loop (`read_once` / `write_once`), FCI v10 (FR3) or
//! v5 (Panda), whichever the control box speaks.

use super::{ArmDriver, ArmError, ArmReading, StartError, ARM_DOF};
use franka::{
    ActiveTorqueControl, FrankaError, RealtimeConfig, Robot, RobotOptions, Torques, VersionPolicy,
};

/// A Panda under external torque control.
pub struct FrankaArm {
    // the `Robot` it borrows lives as long as the process
    control: Option<ActiveTorqueControl<'static>>,
    address: String,
    version: String,
}

impl FrankaArm {
    /// Connects to the control box at `address` (`host` or `host:port`) and starts torque
    /// control. Fails with what to check when the box is unreachable, speaks no known FCI
    /// version, or refuses the motion (user stop pressed, FCI not enabled in Desk).
    pub fn connect(address: &str) -> Result<Self, StartError> {
        let fail = |what: &str, e: FrankaError| StartError {
            device: "arm",
            address: address.to_string(),
            reason: format!("{what}: {e}"),
        };
        let options = RobotOptions::new(RealtimeConfig::Ignore)
            .with_version(VersionPolicy::Auto)
            .with_log_size(0);
        let robot = Robot::with_options(address, options)
            .map_err(|e| fail("no FCI connection (is the control box on, FCI enabled?)", e))?;
        let version = format!("{:?}", robot.fci_version());
        let robot: &'static Robot = Box::leak(Box::new(robot));
        let control = robot
            .start_torque_control()
            .map_err(|e| fail("torque control refused (user stop released?)", e))?;
        Ok(Self {
            control: Some(control),
            address: address.to_string(),
            version,
        })
    }
}

fn arm_error(e: &FrankaError) -> ArmError {
    match e {
        FrankaError::Network(m) if m.contains("Timeout") => ArmError::Timeout,
        FrankaError::Control(_) => ArmError::Aborted,
        FrankaError::InvalidArgument(_) => ArmError::Refused,
        _ => ArmError::Connection,
    }
}

impl ArmDriver for FrankaArm {
    fn read(&mut self, out: &mut ArmReading) -> Result<(), ArmError> {
        let control = self.control.as_mut().ok_or(ArmError::Aborted)?;
        match control.read_once() {
            Ok((s, _)) => {
                out.q = s.q;
                out.dq = s.dq;
                out.tau = s.tau_J;
                Ok(())
            }
            Err(e) => {
                tracing::error!("hwbridge: arm at {}: {e}", self.address);
                Err(arm_error(&e))
            }
        }
    }

    fn write(&mut self, tau: &[f64; ARM_DOF]) -> Result<(), ArmError> {
        let control = self.control.as_mut().ok_or(ArmError::Aborted)?;
        control.write_once(&Torques::new(*tau)).map_err(|e| {
            tracing::error!("hwbridge: arm at {}: {e}", self.address);
            arm_error(&e)
        })
    }

    fn stop(&mut self) {
        // dropping the control handle cancels the motion (StopMove, then the states until
        // the robot is idle); the robot then holds on its own
        drop(self.control.take());
    }

    fn describe(&self) -> String {
        format!("Panda over FCI {} at {}", self.version, self.address)
    }
}
