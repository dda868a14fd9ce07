//! `[hardware]`: the real robot behind `hwbridge`.

use super::error::{check_range, check_rt_priority, ConfigError};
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
    /// ROS 2 (the Ridgeback's driver): `geometry_msgs/TwistStamped` on `base_cmd_vel_topic`,
    /// `nav_msgs/Odometry` from `base_odom_topic`, optionally the pose from motion capture
    /// (`base_mocap_topic`). Needs hwbridge built with the `ros2` feature.
    Ros2,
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
    /// ROS 2 topic of the base's velocity command. Default `"/cmd_vel"`.
    pub base_cmd_vel_topic: String,
    /// ROS 2 topic of the base's odometry. Default `"/platform/odom/filtered"` (Clearpath).
    pub base_odom_topic: String,
    /// ROS 2 topic of the base's pose from motion capture (`geometry_msgs/PoseStamped`); when
    /// set, the base joints' positions come from it (the world is the capture's frame),
    /// otherwise from odometry (the world is the odometry frame). Default none.
    pub base_mocap_topic: Option<String>,
    /// ROS 2 topic of the object's handle pose from motion capture (`geometry_msgs/PoseStamped`,
    /// the capture's frame being the world); the object's configuration is the one that puts
    /// `sim.object`'s handle there, its velocity the filtered difference. Default none (the
    /// state's object fields stay zero). Needs the `ros2` feature.
    pub object_mocap_topic: Option<String>,
    /// Rate of the base's velocity commands (Hz). Default 50 (the Ridgeback's controller).
    pub base_rate_hz: f64,
    /// Odometry older than this is a lost base (s): the bridge stops. Default 0.5.
    pub base_odom_timeout_s: f64,
    /// How long hwbridge waits for the base's first odometry at start (s). Default 5.
    pub base_start_timeout_s: f64,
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
            base_cmd_vel_topic: "/cmd_vel".into(),
            base_odom_topic: "/platform/odom/filtered".into(),
            base_mocap_topic: None,
            object_mocap_topic: None,
            base_rate_hz: 50.0,
            base_odom_timeout_s: 0.5,
            base_start_timeout_s: 5.0,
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
        check_range(
            file,
            "hardware.base_rate_hz",
            self.base_rate_hz,
            1.0,
            1000.0,
        )?;
        check_range(
            file,
            "hardware.base_odom_timeout_s",
            self.base_odom_timeout_s,
            0.01,
            10.0,
        )?;
        check_range(
            file,
            "hardware.base_start_timeout_s",
            self.base_start_timeout_s,
            0.1,
            600.0,
        )?;
        let topics = [
            (
                "hardware.base_cmd_vel_topic",
                Some(&self.base_cmd_vel_topic),
            ),
            ("hardware.base_odom_topic", Some(&self.base_odom_topic)),
            ("hardware.base_mocap_topic", self.base_mocap_topic.as_ref()),
            (
                "hardware.object_mocap_topic",
                self.object_mocap_topic.as_ref(),
            ),
        ];
        for (key, topic) in topics {
            if let Some(t) = topic.filter(|t| !is_ros_topic(t)) {
                return Err(ConfigError::invalid(
                    file,
                    key,
                    t,
                    "an absolute ROS 2 topic name: '/' then letters, digits, '_' and '/', \
                     no '//', not ending in '/'",
                ));
            }
        }
        check_rt_priority(file, "hardware.rt_priority", self.rt_priority)?;
        check_range(
            file,
            "hardware.torque_rate_limit",
            self.torque_rate_limit,
            1e-3,
            1.0,
        )
    }
}

/// An absolute ROS 2 topic name (`/a/b_c`): what ros2-client accepts without a namespace.
pub(crate) fn is_ros_topic(t: &str) -> bool {
    t.len() > 1
        && t.starts_with('/')
        && !t.ends_with('/')
        && !t.contains("//")
        && !t.contains("__")
        && t.chars()
            .all(|c| c.is_ascii_alphanumeric() || c == '_' || c == '/')
        && t.split('/')
            .skip(1)
            .all(|p| !p.starts_with(|c: char| c.is_ascii_digit()))
}
