//! TOML configuration. Every field has a documented default; unknown keys are refused; every
//! value is validated at start with an error naming the file, the key, the value and the
//! allowed range.

mod error;
mod hardware;
mod manipulation;
mod object;
mod planner;
mod sections;
mod task;

pub use error::ConfigError;
pub use hardware::{BaseDriverKind, HardwareConfig};
pub use manipulation::{HandShapeKind, ManipulationConfig, ManipulationModelKind};
pub use object::{object_catalogue, ObjectConfig, ObjectKind, ObjectPart, OBJECTS_TOML};
pub use planner::{KinematicConfig, MppiParams, ParamsError, ReachConfig};
pub use sections::{RobotConfig, SimConfig, SimModel, TrackerConfig};
pub use task::TaskConfig;

use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

/// The whole configuration of one stack.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, Default)]
#[serde(deny_unknown_fields, default)]
pub struct PathwiseConfig {
    /// The robot model and its joint roles.
    pub robot: RobotConfig,
    /// The 1 kHz tracker.
    pub tracker: TrackerConfig,
    /// The simulated world.
    pub sim: SimConfig,
    /// The planner (MPPI).
    pub planner: MppiParams,
    /// The kinematic mobile-manipulator model.
    pub kinematic: KinematicConfig,
    /// The target-reaching task's costs.
    pub reach: ReachConfig,
    /// The manipulation task: rollout model, phased costs.
    pub manipulation: ManipulationConfig,
    /// The real robot behind `hwbridge`.
    pub hardware: HardwareConfig,
    /// How the controller judges its tasks.
    pub task: TaskConfig,
}

impl PathwiseConfig {
    /// Loads and validates `path`; `None` gives the validated defaults.
    pub fn load(path: Option<&Path>) -> Result<Self, ConfigError> {
        let cfg = match path {
            None => Self::default(),
            Some(p) => {
                let text = std::fs::read_to_string(p).map_err(|e| ConfigError::Io {
                    file: p.to_path_buf(),
                    reason: e.to_string(),
                })?;
                Self::from_toml_str(&text, p)?
            }
        };
        cfg.validate(path.unwrap_or(Path::new("<defaults>")))?;
        Ok(cfg)
    }

    /// Parses TOML text (not yet validated); `file` names it in errors.
    pub fn from_toml_str(text: &str, file: &Path) -> Result<Self, ConfigError> {
        toml::from_str(text).map_err(|e| ConfigError::Parse {
            file: file.to_path_buf(),
            reason: e.to_string(),
        })
    }

    /// Checks every value against its allowed range.
    pub fn validate(&self, file: &Path) -> Result<(), ConfigError> {
        self.robot.validate(file)?;
        self.tracker.validate(file)?;
        self.kinematic.validate(file)?;
        self.reach.validate(file)?;
        self.manipulation.validate(file)?;
        self.hardware.validate(file)?;
        self.task.validate(file)?;
        self.sim.validate(file)
    }

    /// The robot description this configuration names (the built-in RoyalPanda by default).
    pub fn robot_description(
        &self,
    ) -> Result<crate::model::RobotDescription, crate::model::ModelError> {
        let desc = match &self.robot.urdf {
            Some(p) => crate::model::RobotDescription::from_urdf_file(p)?,
            None => crate::model::RobotDescription::royal_panda(),
        };
        if !self.robot.planar_base {
            return Ok(desc);
        }
        let m = self.robot.mount;
        desc.on_planar_base(nalgebra::Isometry3::from_parts(
            nalgebra::Translation3::new(m[0], m[1], m[2]),
            nalgebra::UnitQuaternion::from_euler_angles(m[3], m[4], m[5]),
        ))
    }
}

/// Default config file search: `--config PATH` wins, then `$PATHWISE_CONFIG`.
pub fn config_path(cli: Option<PathBuf>) -> Option<PathBuf> {
    cli.or_else(|| std::env::var_os("PATHWISE_CONFIG").map(PathBuf::from))
}
