//! `[task]`: how the controller judges the tasks it is given (`pathwise task`, ROS goals, the
//! `sim` launchers).

use super::error::{check_range, ConfigError};
use serde::{Deserialize, Serialize};
use std::path::Path;

/// `[task]`: acceptance and completion of tasks.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct TaskConfig {
    /// A reach target counts as reached with the tip closer than this (m). Default 0.02.
    pub position_tolerance_m: f64,
    /// ... and turned less than this from the target orientation (rad). Default 0.05.
    pub orientation_tolerance_rad: f64,
    /// An object counts as at its target after this long within its tolerance (s).
    /// Default 0.5.
    pub object_hold_s: f64,
    /// Farthest a reach target may lie from the arm's mount, horizontally, when the task is
    /// accepted (m): a mobile base could drive anywhere, and a mistyped target should not
    /// send it across the room. Default 3.0.
    pub max_distance_m: f64,
}

impl Default for TaskConfig {
    fn default() -> Self {
        Self {
            position_tolerance_m: 0.02,
            orientation_tolerance_rad: 0.05,
            object_hold_s: 0.5,
            max_distance_m: 3.0,
        }
    }
}

impl TaskConfig {
    pub(crate) fn validate(&self, file: &Path) -> Result<(), ConfigError> {
        check_range(
            file,
            "task.position_tolerance_m",
            self.position_tolerance_m,
            1e-4,
            0.5,
        )?;
        check_range(
            file,
            "task.orientation_tolerance_rad",
            self.orientation_tolerance_rad,
            1e-4,
            std::f64::consts::PI,
        )?;
        check_range(file, "task.object_hold_s", self.object_hold_s, 0.0, 60.0)?;
        check_range(file, "task.max_distance_m", self.max_distance_m, 0.1, 100.0)
    }
}
