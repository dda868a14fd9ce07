//! `[robot]`: which description, where its tool is, how it is carried, and how each joint is
//! commanded. Every structural value is derived from the description unless given (see
//! `derived.rs` for the rules); `pathwise robot init URDF` prints them all.

use super::error::{check_range, ConfigError};
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

/// How the arm is carried.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "lowercase")]
pub enum BaseKind {
    /// On a fixed stand: no base joints, no base inputs.
    Fixed,
    /// On a holonomic base (the RoyalPanda's Ridgeback): the planner commands x', y', yaw'.
    #[default]
    Holonomic,
    /// On a differential base (paper eq. 34): the planner commands forward speed and yaw rate.
    Differential,
}

impl BaseKind {
    /// Planner inputs of the base: 0, 3 or 2.
    pub fn inputs(self) -> usize {
        match self {
            Self::Fixed => 0,
            Self::Holonomic => 3,
            Self::Differential => 2,
        }
    }

    /// The name as written in a file.
    pub fn as_str(self) -> &'static str {
        match self {
            Self::Fixed => "fixed",
            Self::Holonomic => "holonomic",
            Self::Differential => "differential",
        }
    }
}

impl std::str::FromStr for BaseKind {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        match s {
            "fixed" => Ok(Self::Fixed),
            "holonomic" => Ok(Self::Holonomic),
            "differential" => Ok(Self::Differential),
            _ => Err(format!(
                "base '{s}', allowed: fixed, holonomic, differential"
            )),
        }
    }
}

/// `[robot]`. Empty strings and lists mean "derived from the description".
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct RobotConfig {
    /// URDF file; a relative path is relative to the configuration file's folder. Default:
    /// none, the built-in RoyalPanda (`shared/robots/royal_panda.urdf`).
    pub urdf: Option<PathBuf>,
    /// The tool link (end effector). Default: the RoyalPanda's `hand_tip`; for another
    /// description the end of its path through the most actuated joints, gripper fingers not
    /// counted (`RobotDescription::default_tip`).
    pub tip_link: String,
    /// How the arm is carried: `"fixed"`, `"holonomic"` or `"differential"`. A description
    /// with a planar base of its own (prismatic x, prismatic y, revolute z as its first joints,
    /// as the RoyalPanda's) uses it; any other is mounted on a generated base (joints `base_x`,
    /// `base_y`, `base_yaw`, link `mobile_base_link`). Default `"holonomic"`.
    pub base: BaseKind,
    /// Where the arm sits on a generated base: x, y, z (m), then roll, pitch, yaw (rad).
    /// Default the RoyalPanda's (0.295, 0.005, 0.445, 0, 0, 0).
    pub mount: [f64; 6],
    /// The link the arm is mounted on. Default: the base's yaw link (`mobile_base_link` on a
    /// generated base), or the description's root on a fixed stand.
    pub base_link: String,
    /// The arm's first link. Default: the parent link of the first actuated joint after the
    /// base's.
    pub arm_root: String,
    /// Joints commanded by velocity (the base, as the Ridgeback takes `cmd_vel`); all other
    /// actuated joints are commanded by torque. Default: the base's joints, and in the
    /// kinematic world (`sim.model = "kinematic"`) every joint.
    pub velocity_joints: Vec<String>,
    /// Acceleration limit per actuated joint (rad/s^2 or m/s^2), used for ramps and for
    /// slowing down before position limits. Default: base 2.0, 2.0, 3.0; the RoyalPanda's arm
    /// 15, 7.5, 10, 12.5, 15, 20, 20 (Franka's published limits); another arm 5 times each
    /// joint's velocity limit (its limit reached in 0.2 s).
    pub acceleration_limits: Vec<f64>,
    /// Start configuration of the simulated robot. Default: base at the origin; the
    /// RoyalPanda's arm in its "ready" pose (0, -0.785, 0, -2.356, 0, 1.571, 0.785); another
    /// arm at zero, or at the middle of a joint's range where zero is outside it.
    pub start_q: Vec<f64>,
}

impl Default for RobotConfig {
    fn default() -> Self {
        Self {
            urdf: None,
            tip_link: String::new(),
            base: BaseKind::Holonomic,
            mount: [0.295, 0.005, 0.445, 0.0, 0.0, 0.0],
            base_link: String::new(),
            arm_root: String::new(),
            velocity_joints: Vec::new(),
            acceleration_limits: Vec::new(),
            start_q: Vec::new(),
        }
    }
}

impl RobotConfig {
    /// The per-joint lists fit `chain`: an acceleration limit per actuated joint, and velocity
    /// joints that are joints of it.
    pub fn check_against(
        &self,
        file: &Path,
        chain: &crate::model::SerialChain,
    ) -> Result<(), ConfigError> {
        let n = chain.dof();
        if self.acceleration_limits.len() != n {
            return Err(ConfigError::invalid(
                file,
                "robot.acceleration_limits",
                self.acceleration_limits.len(),
                format!("one entry per actuated joint ({n})"),
            ));
        }
        for name in &self.velocity_joints {
            if !chain.joint_names.contains(name) {
                return Err(ConfigError::invalid(
                    file,
                    "robot.velocity_joints",
                    name,
                    format!("names of joints of the chain: {:?}", chain.joint_names),
                ));
            }
        }
        Ok(())
    }

    pub(crate) fn validate(&self, file: &Path) -> Result<(), ConfigError> {
        for (i, a) in self.acceleration_limits.iter().enumerate() {
            check_range(
                file,
                &format!("robot.acceleration_limits[{i}]"),
                *a,
                1e-3,
                1e4,
            )?;
        }
        if let Some(v) = self.mount.iter().find(|v| !v.is_finite()) {
            return Err(ConfigError::invalid(
                file,
                "robot.mount",
                v,
                "finite numbers",
            ));
        }
        for (i, q) in self.start_q.iter().enumerate() {
            if !q.is_finite() {
                return Err(ConfigError::invalid(
                    file,
                    format!("robot.start_q[{i}]"),
                    q,
                    "a finite number",
                ));
            }
        }
        Ok(())
    }
}
