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
    /// Handle bar extents (m). Default 0.02 x 0.02 x 0.30 (a vertical bar).
    pub handle_size: [f64; 3],
    /// Handle centre relative to the joint origin (m). Default (-0.09, 0.675, 0.75): 7 cm clear
    /// of the panel's face towards the robot, near the free edge.
    pub handle_offset: [f64; 3],
    /// Target configuration of the task. Default 1.57 rad.
    pub target: f64,
    /// Success tolerance on the configuration. Default 0.05 rad.
    pub tolerance: f64,
    /// Joint spring towards the lower limit (Nm/rad or N/m), e.g. a dishwasher door's
    /// counterbalance. Default 0.
    pub spring: f64,
    /// Share of the panel's gravity torque (force) about the joint that a counterbalance
    /// mechanism cancels, as a dishwasher door's springs do: the joint feels
    /// (1 - counterbalance) of gravity's torque at every angle. Above 1 the panel returns
    /// to its lower limit by itself. Default 0 (no counterbalance); 0 to 2. May be left out
    /// of a catalogue entry.
    #[serde(default)]
    pub counterbalance: f64,
    /// Grasp point: where the tip of the finger goes, relative to the handle centre, in the
    /// object's axes at configuration zero (m). Default (0.045, -0.035, 0): in the gap behind
    /// the bar, 3.5 cm past it.
    pub grasp_offset: [f64; 3],
    /// Direction the finger points at the grasp (unit, object axes at zero): across the bar,
    /// parallel to the panel. Default (0, -1, 0) (towards the hinge).
    pub grasp_direction: [f64; 3],
    /// Direction the hook points at the grasp (unit, perpendicular to `grasp_direction`):
    /// along the bar, so that it slides in without touching it. Default (0, 0, 1).
    pub hook_direction: [f64; 3],
    /// Pre-grasp: the tip first goes here relative to the grasp point (object axes at zero),
    /// outside the gap, then slides in. Default (0, 0.16, 0).
    pub approach_offset: [f64; 3],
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
            handle_size: [0.02, 0.02, 0.30],
            handle_offset: [-0.09, 0.675, 0.75],
            target: 1.57,
            tolerance: 0.05,
            spring: 0.0,
            counterbalance: 0.0,
            grasp_offset: [0.045, -0.035, 0.0],
            grasp_direction: [0.0, -1.0, 0.0],
            hook_direction: [0.0, 0.0, 1.0],
            approach_offset: [0.0, 0.16, 0.0],
        }
    }
}

/// One box of an object's moving part.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ObjectPart {
    /// What it is: "panel", "handle" or "standoff".
    pub name: &'static str,
    /// Centre relative to the joint origin, in world axes at configuration zero (m).
    pub offset: [f64; 3],
    /// Full extents (m).
    pub size: [f64; 3],
}

impl ObjectConfig {
    /// The boxes of the moving part: the panel, the handle bar and, when the bar stands off
    /// the panel's face by more than its own thickness, a standoff at each end of its long
    /// axis bridging the gap (2 cm along the bar). The simulated world's colliders and the
    /// viewers' scene are these boxes.
    pub fn parts(&self) -> Vec<ObjectPart> {
        let (po, ps, ho, hs) = (
            self.panel_offset,
            self.panel_size,
            self.handle_offset,
            self.handle_size,
        );
        let mut parts = vec![
            ObjectPart {
                name: "panel",
                offset: po,
                size: ps,
            },
            ObjectPart {
                name: "handle",
                offset: ho,
                size: hs,
            },
        ];
        let face_x = po[0] - ps[0] / 2.0 * (ho[0] - po[0]).signum();
        let gap = (ho[0] - face_x).abs();
        let long = if hs[1] > hs[2] { 1 } else { 2 };
        if gap > hs[0] {
            for end in [-1.0, 1.0] {
                let mut offset = ho;
                offset[0] = (ho[0] + face_x) / 2.0;
                offset[long] += end * (hs[long] / 2.0 - 0.01).max(0.0);
                let mut size = [gap, hs[1], hs[2]];
                size[long] = 0.02;
                parts.push(ObjectPart {
                    name: "standoff",
                    offset,
                    size,
                });
            }
        }
        parts
    }

    /// The unit joint axis.
    pub fn axis(&self) -> [f64; 3] {
        unit(self.joint_axis)
    }

    /// The handle centre in the world at configuration `q`.
    pub fn handle_at(&self, q: f64) -> [f64; 3] {
        let (a, r, o) = (self.axis(), self.handle_offset, self.joint_position);
        let moved = match self.kind {
            ObjectKind::Prismatic => [r[0] + a[0] * q, r[1] + a[1] * q, r[2] + a[2] * q],
            // Rodrigues: r cos q + (a x r) sin q + a (a . r)(1 - cos q)
            ObjectKind::Revolute => {
                let (s, c) = q.sin_cos();
                let d = dot(a, r);
                let x = cross(a, r);
                [0, 1, 2].map(|i| r[i] * c + x[i] * s + a[i] * d * (1.0 - c))
            }
        };
        [o[0] + moved[0], o[1] + moved[1], o[2] + moved[2]]
    }

    /// The configuration that puts the handle centre at `p` (a motion-capture measurement of
    /// the handle): the angle about the hinge between the handle at zero and at `p`, or the
    /// displacement along the slide. The inverse of [`Self::handle_at`] for any `p` on the
    /// handle's path.
    pub fn configuration_from_handle(&self, p: [f64; 3]) -> f64 {
        let (a, r, o) = (self.axis(), self.handle_offset, self.joint_position);
        let m = [p[0] - o[0], p[1] - o[1], p[2] - o[2]];
        match self.kind {
            ObjectKind::Prismatic => dot(a, [m[0] - r[0], m[1] - r[1], m[2] - r[2]]),
            ObjectKind::Revolute => {
                // both radii projected into the plane of rotation
                let flat = |v: [f64; 3]| {
                    let d = dot(a, v);
                    [v[0] - a[0] * d, v[1] - a[1] * d, v[2] - a[2] * d]
                };
                let (r0, m0) = (flat(r), flat(m));
                dot(a, cross(r0, m0)).atan2(dot(r0, m0))
            }
        }
    }

    pub(crate) fn validate(&self, file: &Path) -> Result<(), ConfigError> {
        for (key, v) in [
            ("joint_axis", self.joint_axis),
            ("grasp_direction", self.grasp_direction),
            ("hook_direction", self.hook_direction),
        ] {
            let n = (v.iter().map(|a| a * a).sum::<f64>()).sqrt();
            if !(n.is_finite() && n > 1e-9) {
                return Err(ConfigError::invalid(
                    file,
                    format!("sim.object.{key}"),
                    v,
                    "a finite non-zero vector",
                ));
            }
        }
        let (g, h) = (unit(self.grasp_direction), unit(self.hook_direction));
        if (g[0] * h[0] + g[1] * h[1] + g[2] * h[2]).abs() > 1e-3 {
            return Err(ConfigError::invalid(
                file,
                "sim.object.hook_direction",
                self.hook_direction,
                "a direction perpendicular to sim.object.grasp_direction",
            ));
        }
        for (key, v) in [
            ("joint_position", self.joint_position),
            ("panel_offset", self.panel_offset),
            ("handle_offset", self.handle_offset),
            ("grasp_offset", self.grasp_offset),
            ("approach_offset", self.approach_offset),
        ] {
            if v.iter().any(|x| !x.is_finite() || x.abs() > 100.0) {
                return Err(ConfigError::invalid(
                    file,
                    format!("sim.object.{key}"),
                    v,
                    "finite coordinates within 100 m",
                ));
            }
        }
        check_range(file, "sim.object.spring", self.spring, 0.0, 1e4)?;
        check_range(
            file,
            "sim.object.counterbalance",
            self.counterbalance,
            0.0,
            2.0,
        )?;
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
            let key = if i < 3 {
                format!("sim.object.panel_size[{i}]")
            } else {
                format!("sim.object.handle_size[{}]", i - 3)
            };
            check_range(file, &key, *s, 1e-3, 10.0)?;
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

fn dot(a: [f64; 3], b: [f64; 3]) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

fn cross(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}

fn unit(v: [f64; 3]) -> [f64; 3] {
    let n = (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
    [v[0] / n, v[1] / n, v[2] / n]
}

/// The built-in catalogue of articulated objects (`shared/objects.toml`): the paper's door,
/// shelf door, dishwasher, microwave and drawer.
pub const OBJECTS_TOML: &str = include_str!("../../objects.toml");

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct Catalogue {
    object: Vec<ObjectConfig>,
}

/// The objects of a catalogue file (`[[object]]` tables with every [`ObjectConfig`] field),
/// each validated; `None` reads the built-in catalogue.
pub fn object_catalogue(path: Option<&Path>) -> Result<Vec<ObjectConfig>, ConfigError> {
    let (text, file) = match path {
        Some(p) => (
            std::fs::read_to_string(p).map_err(|e| ConfigError::Io {
                file: p.to_path_buf(),
                reason: e.to_string(),
            })?,
            p.to_path_buf(),
        ),
        None => (OBJECTS_TOML.to_string(), "<built-in objects.toml>".into()),
    };
    let cat: Catalogue = toml::from_str(&text).map_err(|e| ConfigError::Parse {
        file: file.clone(),
        reason: e.to_string(),
    })?;
    for o in &cat.object {
        o.validate(&file)?;
    }
    Ok(cat.object)
}
