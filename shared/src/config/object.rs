use super::error::{check_range, ConfigError};
use serde::{Deserialize, Serialize};
use std::path::Path;

/// How an articulated object moves.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum ObjectKind {
    /// A door or flap on a hinge (configuration in rad).
    Revolute,
    /// A drawer on a slide (configuration in m).
    Prismatic,
}

/// An articulated object: a static frame, a moving panel on a joint, a handle on the panel.
/// All poses are in the world frame at configuration zero; boxes are given by full extents.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ObjectConfig {
    /// Name used in reports. Default `"door"`.
    pub name: String,
    /// Joint type. Default revolute.
    pub kind: ObjectKind,
    /// Joint origin in the world (m). Default (1.3, -0.35, 0.0): hinge 1.3 m ahead of the base.
    pub joint_position: [f64; 3],
    /// Joint axis in the world (unit; opening is positive about or along it).
    /// Default (0, 0, 1).
    pub joint_axis: [f64; 3],
    /// Lowest and highest configuration. Default 0 ..= 1.7 rad.
    pub limits: [f64; 2],
    /// Viscous damping of the joint (Nm s/rad or N s/m). Default 2.
    pub damping: f64,
    /// Mass of the panel (kg). Default 5.8.
    pub panel_mass: f64,
    /// Panel box extents (m). Default 0.02 x 0.70 x 0.90.
    pub panel_size: [f64; 3],
    /// Panel centre relative to the joint origin (m). Default (0, 0.35, 0.75).
    pub panel_offset: [f64; 3],
    /// Handle bar extents (m). Default 0.02 x 0.02 x 0.20 (a vertical bar).
    pub handle_size: [f64; 3],
    /// Handle centre relative to the joint origin (m). Default (-0.07, 0.62, 0.75): 5 cm clear
    /// of the panel's face towards the robot, near the free edge.
    pub handle_offset: [f64; 3],
    /// Target configuration of the task. Default 1.57 rad.
    pub target: f64,
    /// Success tolerance on the configuration. Default 0.05 rad.
    pub tolerance: f64,
}

impl Default for ObjectConfig {
    fn default() -> Self {
        Self {
            name: "door".into(),
            kind: ObjectKind::Revolute,
            joint_position: [1.3, -0.35, 0.0],
            joint_axis: [0.0, 0.0, 1.0],
            limits: [0.0, 1.7],
            damping: 2.0,
            panel_mass: 5.8,
            panel_size: [0.02, 0.70, 0.90],
            panel_offset: [0.0, 0.35, 0.75],
            handle_size: [0.02, 0.02, 0.20],
            handle_offset: [-0.07, 0.62, 0.75],
            target: 1.57,
            tolerance: 0.05,
        }
    }
}

impl ObjectConfig {
    pub(crate) fn validate(&self, file: &Path) -> Result<(), ConfigError> {
        let n = (self.joint_axis.iter().map(|a| a * a).sum::<f64>()).sqrt();
        if !(n.is_finite() && n > 1e-9) {
            return Err(ConfigError::invalid(
                file,
                "sim.object.joint_axis",
                self.joint_axis,
                "a finite non-zero vector",
            ));
        }
        if !(self.limits[0].is_finite() && self.limits[1].is_finite())
            || self.limits[0] >= self.limits[1]
        {
            return Err(ConfigError::invalid(
                file,
                "sim.object.limits",
                self.limits,
                "[lower, upper] with lower < upper",
            ));
        }
        check_range(file, "sim.object.damping", self.damping, 0.0, 1e4)?;
        check_range(file, "sim.object.panel_mass", self.panel_mass, 1e-3, 1e3)?;
        for (i, s) in self.panel_size.iter().chain(&self.handle_size).enumerate() {
            check_range(file, &format!("sim.object size[{i}]"), *s, 1e-3, 10.0)?;
        }
        check_range(
            file,
            "sim.object.target",
            self.target,
            self.limits[0],
            self.limits[1],
        )?;
        check_range(file, "sim.object.tolerance", self.tolerance, 1e-4, 1.0)
    }
}
