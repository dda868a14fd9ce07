//! `[hardware]`: the real robot behind `hwbridge`.

use super::error::{check_range, ConfigError};
use serde::{Deserialize, Serialize};
use std::path::Path;

/// Which driver moves the base.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "lowercase")]
pub enum BaseDriverKind {
    /// No base driver: the base joints stay where `robot.start_q` puts them, at zero velocity,
    /// and base velocity commands are dropped and counted (an arm on a fixed stand, or a base
    /// whose driver is not built in).
    #[default]
    None,
}

/// `[hardware]`: addresses, timeouts and the safe-stop behaviour of `hwbridge`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct HardwareConfig {
    /// The Panda's FCI address, `host` or `host:port`. Default `"172.16.0.2"` (port 1337).
    pub arm_address: String,
    /// A command older than this is never sent to the hardware (s); the arm is damped and the
    /// base stopped instead. Default 0.005 (five ticks).
    pub command_timeout_s: f64,
    /// Joint damping while the bridge holds the arm (Nm per rad/s): torque `-d * dq` on top
    /// of the robot's own gravity compensation. Default 10.
    pub hold_damping: f64,
    /// Largest torque change the bridge sends per 1 ms cycle (Nm), behind the tracker's own
    /// limit (FCI rejects more than 1000 Nm/s). Default 1.0.
    pub torque_rate_limit: f64,
    /// The base's driver. Default `"none"`.
    pub base: BaseDriverKind,
    /// SCHED_FIFO priority of the bridge's loop; 0 keeps SCHED_OTHER. Default 90 (above the
    /// tracker's 80: the arm aborts on missed cycles, the tracker only loses one tick).
    pub rt_priority: i32,
    /// Core to pin the loop to, if any. Default 0 (the tracker has 1).
    pub core: Option<usize>,
}

impl Default for HardwareConfig {
    fn default() -> Self {
        Self {
            arm_address: "172.16.0.2".into(),
            command_timeout_s: 0.005,
            hold_damping: 10.0,
            torque_rate_limit: 1.0,
            base: BaseDriverKind::None,
            rt_priority: 90,
            core: Some(0),
        }
    }
}

impl HardwareConfig {
    pub(crate) fn validate(&self, file: &Path) -> Result<(), ConfigError> {
        if self.arm_address.trim().is_empty() {
            return Err(ConfigError::invalid(
                file,
                "hardware.arm_address",
                &self.arm_address,
                "a host name or IP address, optionally with :port",
            ));
        }
        check_range(
            file,
            "hardware.command_timeout_s",
            self.command_timeout_s,
            1e-3,
            0.1,
        )?;
        check_range(file, "hardware.hold_damping", self.hold_damping, 0.0, 100.0)?;
        if !(0..=99).contains(&self.rt_priority) {
            return Err(ConfigError::invalid(
                file,
                "hardware.rt_priority",
                self.rt_priority,
                "0 ..= 99 (0: SCHED_OTHER)",
            ));
        }
        check_range(
            file,
            "hardware.torque_rate_limit",
            self.torque_rate_limit,
            1e-3,
            1.0,
        )
    }
}
