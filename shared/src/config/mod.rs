//! TOML configuration. Every field has a documented default; unknown keys are refused; every
//! value is validated at start with an error naming the file, the key, the value and the
//! allowed range.

mod commented;
mod derived;
mod error;
mod hardware;
mod manipulation;
mod object;
mod planner;
mod robot;
mod scene;
mod sections;
mod task;

pub use derived::RobotLayout;
pub use error::ConfigError;
pub use hardware::{BaseDriverKind, HardwareConfig};
pub use manipulation::{
    HandShapeKind, ManipulationConfig, ManipulationModelKind, MAX_RAPIER_BATCH,
};
pub use object::{object_catalogue, ObjectConfig, ObjectKind, ObjectPart, OBJECTS_TOML};
pub use planner::{KinematicConfig, MppiParams, ParamsError, ReachConfig};
pub use robot::{BaseKind, RobotConfig};
pub use scene::{CollisionConfig, ObstacleConfig, ObstacleShapeKind, SceneConfig, MAX_OBSTACLES};
pub use sections::{SimConfig, SimModel, TrackerConfig};
pub use task::TaskConfig;

use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

/// The whole configuration of one stack. Sections a file leaves out take their defaults;
/// values left to the robot description are filled by [`PathwiseConfig::resolve`], which
/// `load` and `from_toml_str` run. `Default` is the resolved built-in RoyalPanda.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default = "PathwiseConfig::unresolved")]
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
    /// Obstacles around the robot.
    pub scene: SceneConfig,
    /// The planner's whole-body clearance from obstacles and from itself.
    pub collision: CollisionConfig,
}

impl Default for PathwiseConfig {
    fn default() -> Self {
        let mut cfg = Self::unresolved();
        cfg.resolve(Path::new("<defaults>"))
            .expect("the built-in RoyalPanda resolves");
        cfg
    }
}

impl PathwiseConfig {
    /// Every section's defaults, with the values left to the description still empty.
    pub fn unresolved() -> Self {
        Self {
            robot: RobotConfig::default(),
            tracker: TrackerConfig::default(),
            sim: SimConfig::default(),
            planner: MppiParams::default(),
            kinematic: KinematicConfig::default(),
            reach: ReachConfig::default(),
            manipulation: ManipulationConfig::default(),
            hardware: HardwareConfig::default(),
            task: TaskConfig::default(),
            scene: SceneConfig::default(),
            collision: CollisionConfig::default(),
        }
    }

    /// Loads, resolves and validates `path`; `None` gives the validated defaults.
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

    /// Parses TOML text and resolves it against its robot description (not yet validated);
    /// `file` names it in errors, and its folder is where a relative `robot.urdf` is.
    pub fn from_toml_str(text: &str, file: &Path) -> Result<Self, ConfigError> {
        let mut cfg: Self = toml::from_str(text).map_err(|e| ConfigError::Parse {
            file: file.to_path_buf(),
            reason: e.to_string(),
        })?;
        cfg.resolve(file)?;
        Ok(cfg)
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
        self.scene.validate(file)?;
        self.collision.validate(file)?;
        self.sim.validate(file)
    }
}

/// Default config file search: `--config PATH` wins, then `$PATHWISE_CONFIG`.
pub fn config_path(cli: Option<PathBuf>) -> Option<PathBuf> {
    cli.or_else(|| std::env::var_os("PATHWISE_CONFIG").map(PathBuf::from))
}
