//! The values a configuration leaves to the robot description: the tool link, the base and
//! arm links, which joints take velocities, the start pose, acceleration limits, the
//! tracker's gains and the planner's per-input vectors. Each rule is written next to the code
//! that applies it; the RoyalPanda's values are the built-in description's defaults.

use super::robot::BaseKind;
use super::{ConfigError, PathwiseConfig, SimModel};
use crate::model::{
    planar_base_joints, CollisionShape, JointLimits, ModelError, RobotDescription, SerialChain,
};
use std::path::Path;

/// The built-in RoyalPanda's tool link.
const ROYAL_PANDA_TIP: &str = "hand_tip";
/// The RoyalPanda arm's "ready" pose.
const ROYAL_PANDA_READY: [f64; 7] = [0.0, -0.785, 0.0, -2.356, 0.0, 1.571, 0.785];
/// Franka's published acceleration limits of the Panda's joints (rad/s^2).
const PANDA_ACCELERATION: [f64; 7] = [15.0, 7.5, 10.0, 12.5, 15.0, 20.0, 20.0];
/// The tracker's proportional gains for the Panda's joints (Nm per rad/s).
const PANDA_KP: [f64; 7] = [60.0, 60.0, 50.0, 50.0, 15.0, 10.0, 5.0];
/// The tracker's integral gain for each Panda joint (Nm per rad; the paper's reference code).
const PANDA_KI: f64 = 10.0;
/// Acceleration limits of a base's x, y and yaw joints (m/s^2, rad/s^2).
const BASE_ACCELERATION: [f64; 3] = [2.0, 2.0, 3.0];
/// Another arm's acceleration limit: its velocity limit reached in 0.2 s.
const ACCELERATION_PER_VELOCITY: f64 = 5.0;
/// Another arm's velocity-loop bandwidth (1/s): kp = this x the joint's inertia. The Panda's
/// table divided by its joints' inertias at the ready pose (armature 0.1 included) gives 37 to
/// 107, median 50.
const KP_PER_INERTIA: f64 = 50.0;
/// Another arm's integral gain per unit of inertia (1/s^2): the Panda's first joint has 10 Nm
/// per rad at 0.62 kg m^2.
const KI_PER_INERTIA: f64 = 16.0;
/// The largest arm joint speed the planner samples (rad/s, m/s): the paper's 1 rad/s.
const ARM_INPUT_CAP: f64 = 1.0;

/// Planner defaults of one input: noise variance, bound, Savitzky-Golay window and order.
struct InputDefaults {
    sigma: f64,
    bound: f64,
    window: usize,
    order: usize,
}

/// A holonomic base's inputs: slow (0.2 m/s, rad/s) and smooth (a 50-step cubic window), with
/// enough noise to back away as a door swings open.
const HOLONOMIC_BASE_INPUT: InputDefaults = InputDefaults {
    sigma: 0.1,
    bound: 0.2,
    window: 50,
    order: 3,
};
/// A differential base's forward speed and yaw rate (the reaching task's, eq. 34).
const DIFFERENTIAL_BASE_INPUT: InputDefaults = InputDefaults {
    sigma: 0.05,
    bound: 0.5,
    window: 50,
    order: 3,
};

/// An arm joint's input: bounded by its velocity limit and [`ARM_INPUT_CAP`], with a
/// standard deviation of half the bound (variance 0.25 at 1 rad/s) and a 10-step linear
/// window.
fn arm_input(limit: &JointLimits) -> InputDefaults {
    let bound = limit.velocity.min(ARM_INPUT_CAP);
    InputDefaults {
        sigma: tidy((bound / 2.0).powi(2)),
        bound,
        window: 10,
        order: 1,
    }
}

/// The structure the configuration resolved to: the chain and where its base and arm are.
#[derive(Debug, Clone)]
pub struct RobotLayout {
    /// The description, on its generated base where one was needed.
    pub description: RobotDescription,
    /// Root to tool: every actuated joint the tracker drives.
    pub chain: SerialChain,
    /// The arm: `robot.arm_root` to the tool.
    pub arm: SerialChain,
    /// The base's x, y and yaw joints (none on a fixed stand).
    pub base_joints: Option<[String; 3]>,
}

impl PathwiseConfig {
    /// The robot description this configuration names (the built-in RoyalPanda by default),
    /// on a generated planar base when `robot.base` asks for one and the description has none.
    pub fn robot_description(&self) -> Result<RobotDescription, ModelError> {
        self.mounted(self.bare_description()?)
    }

    /// `desc` on a generated planar base where `robot.base` asks for one.
    fn mounted(&self, desc: RobotDescription) -> Result<RobotDescription, ModelError> {
        if self.robot.base == BaseKind::Fixed {
            return Ok(desc);
        }
        let tip = self.tip_or_default(&desc)?;
        if planar_base_joints(&SerialChain::new(&desc, None, &tip)?).is_some() {
            return Ok(desc);
        }
        let m = self.robot.mount;
        desc.on_planar_base(nalgebra::Isometry3::from_parts(
            nalgebra::Translation3::new(m[0], m[1], m[2]),
            nalgebra::UnitQuaternion::from_euler_angles(m[3], m[4], m[5]),
        ))
    }

    /// The chain from the description's root to `robot.tip_link`, as every process drives it.
    pub fn robot_chain(&self, desc: &RobotDescription) -> Result<SerialChain, ModelError> {
        SerialChain::new(desc, None, &self.robot.tip_link)
    }

    fn bare_description(&self) -> Result<RobotDescription, ModelError> {
        match &self.robot.urdf {
            Some(p) => RobotDescription::from_urdf_file(p),
            None => Ok(RobotDescription::royal_panda()),
        }
    }

    fn tip_or_default(&self, desc: &RobotDescription) -> Result<String, ModelError> {
        if !self.robot.tip_link.is_empty() {
            Ok(self.robot.tip_link.clone())
        } else if self.robot.urdf.is_none() {
            Ok(ROYAL_PANDA_TIP.into())
        } else {
            desc.default_tip()
        }
    }

    /// The chain, base and arm this configuration gives (after [`Self::resolve`]).
    pub fn robot_layout(&self, file: &Path) -> Result<RobotLayout, ConfigError> {
        let description = self
            .robot_description()
            .map_err(|e| ConfigError::robot(file, "robot.urdf", e))?;
        let chain = self
            .robot_chain(&description)
            .map_err(|e| ConfigError::robot(file, "robot.tip_link", e))?;
        let arm = SerialChain::new(&description, Some(&self.robot.arm_root), &chain.tip)
            .map_err(|e| ConfigError::robot(file, "robot.arm_root", e))?;
        Ok(RobotLayout {
            base_joints: planar_base_joints(&chain),
            description,
            chain,
            arm,
        })
    }

    /// Fills every value left to the description and checks that the given ones fit it. A
    /// relative `robot.urdf` becomes relative to `file`'s folder.
    pub fn resolve(&mut self, file: &Path) -> Result<(), ConfigError> {
        if let (Some(p), Some(dir)) = (&self.robot.urdf, file.parent()) {
            if p.is_relative() && !dir.as_os_str().is_empty() {
                self.robot.urdf = Some(dir.join(p));
            }
        }
        let urdf_err = |e| ConfigError::robot(file, "robot.urdf", e);
        let bare = self.bare_description().map_err(urdf_err)?;
        bare.root_link().map_err(urdf_err)?;
        self.robot.tip_link = self
            .tip_or_default(&bare)
            .map_err(|e| ConfigError::robot(file, "robot.tip_link", e))?;
        if bare.link(&self.robot.tip_link).is_none() {
            return Err(ConfigError::invalid(
                file,
                "robot.tip_link",
                &self.robot.tip_link,
                format!(
                    "a link of {} (its chain ends: {:?})",
                    bare.source.display(),
                    bare.leaf_links()
                ),
            ));
        }
        SerialChain::new(&bare, None, &self.robot.tip_link)
            .map_err(|e| ConfigError::robot(file, "robot.tip_link", e))?;
        let desc = self.mounted(bare).map_err(urdf_err)?;
        let chain = self
            .robot_chain(&desc)
            .map_err(|e| ConfigError::robot(file, "robot.tip_link", e))?;
        let base_joints = planar_base_joints(&chain);
        if let (BaseKind::Fixed, Some(j)) = (self.robot.base, &base_joints) {
            return Err(ConfigError::invalid(
                file,
                "robot.base",
                "fixed",
                format!(
                    "\"holonomic\" or \"differential\": the description carries a planar base \
                     ({}, {}, {})",
                    j[0], j[1], j[2]
                ),
            ));
        }
        self.resolve_links(file, &desc, &chain, base_joints.as_ref())?;
        let arm = SerialChain::new(&desc, Some(&self.robot.arm_root), &chain.tip)
            .map_err(|e| ConfigError::robot(file, "robot.arm_root", e))?;
        let n_base = base_joints.as_ref().map_or(0, |_| 3);
        if self.robot.velocity_joints.is_empty() {
            self.robot.velocity_joints = if self.sim.model == SimModel::Kinematic {
                chain.joint_names.clone()
            } else {
                base_joints.iter().flatten().cloned().collect()
            };
        }
        if self.robot.start_q.is_empty() {
            self.robot.start_q = vec![0.0; n_base];
            if self.robot.urdf.is_none() && arm.dof() == ROYAL_PANDA_READY.len() {
                self.robot.start_q.extend(ROYAL_PANDA_READY);
            } else {
                self.robot
                    .start_q
                    .extend(chain.limits[n_base..].iter().map(start_angle));
            }
        }
        if self.robot.acceleration_limits.is_empty() {
            self.robot.acceleration_limits = BASE_ACCELERATION[..n_base].to_vec();
            if self.robot.urdf.is_none() && arm.dof() == PANDA_ACCELERATION.len() {
                self.robot.acceleration_limits.extend(PANDA_ACCELERATION);
            } else {
                self.robot.acceleration_limits.extend(
                    chain.limits[n_base..]
                        .iter()
                        .map(|l| tidy(ACCELERATION_PER_VELOCITY * l.velocity)),
                );
            }
        }
        check_limits(file, &desc, &chain, &self.robot.velocity_joints)?;
        self.resolve_tracker(&desc, &chain);
        self.resolve_planner(&arm);
        self.resolve_hand(file, &desc, &chain)?;
        self.check_start(file, &chain)
    }

    /// `robot.base_link` and `robot.arm_root`: the base's yaw link (or the root on a fixed
    /// stand), and the parent of the first actuated joint after the base's.
    fn resolve_links(
        &mut self,
        file: &Path,
        desc: &RobotDescription,
        chain: &SerialChain,
        base_joints: Option<&[String; 3]>,
    ) -> Result<(), ConfigError> {
        let skip = base_joints.map_or(0, |_| 3);
        if self.robot.base_link.is_empty() {
            self.robot.base_link = match base_joints {
                Some(j) => desc
                    .joint(&j[2])
                    .map(|j| j.child.clone())
                    .unwrap_or_else(|| chain.root.clone()),
                None => chain.root.clone(),
            };
        }
        if self.robot.arm_root.is_empty() {
            let first = chain
                .elements
                .iter()
                .position(|e| e.dof == Some(skip))
                .ok_or_else(|| {
                    ConfigError::invalid(
                        file,
                        "robot.tip_link",
                        &chain.tip,
                        "a tool link below at least one arm joint",
                    )
                })?;
            self.robot.arm_root = if first == 0 {
                chain.root.clone()
            } else {
                chain.elements[first - 1].child.clone()
            };
        }
        let mount = SerialChain::new(desc, Some(&self.robot.base_link), &self.robot.arm_root)
            .map_err(|e| ConfigError::robot(file, "robot.base_link", e))?;
        if mount.dof() != 0 {
            return Err(ConfigError::invalid(
                file,
                "robot.arm_root",
                &self.robot.arm_root,
                format!(
                    "a link fixed to robot.base_link '{}' (joints {:?} move between them)",
                    self.robot.base_link, mount.joint_names
                ),
            ));
        }
        Ok(())
    }

    /// Gains for each torque-commanded joint: the Panda's table, or proportional to what the
    /// joint moves: its diagonal of the joint-space inertia matrix at the start pose, plus the
    /// armature (`sim.arm_armature`), so that every joint's velocity loop has about the
    /// Panda's bandwidth.
    fn resolve_tracker(&mut self, desc: &RobotDescription, chain: &SerialChain) {
        if !(self.tracker.kp.is_empty() && self.tracker.ki.is_empty()) {
            return;
        }
        let torque: Vec<usize> = (0..chain.dof())
            .filter(|&j| !self.robot.velocity_joints.contains(&chain.joint_names[j]))
            .collect();
        if self.robot.urdf.is_none() && torque.len() == PANDA_KP.len() {
            self.tracker.kp = PANDA_KP.to_vec();
            self.tracker.ki = vec![PANDA_KI; torque.len()];
            return;
        }
        let inertia = chain.joint_inertia_diagonal(desc, &self.robot.start_q);
        let moved = |j: usize| inertia[j] + self.sim.arm_armature;
        self.tracker.kp = torque
            .iter()
            .map(|&j| tidy(KP_PER_INERTIA * moved(j)))
            .collect();
        self.tracker.ki = torque
            .iter()
            .map(|&j| tidy(KI_PER_INERTIA * moved(j)))
            .collect();
    }

    /// The planner's per-input vectors: the base's inputs, then one per arm joint.
    fn resolve_planner(&mut self, arm: &SerialChain) {
        let base = match self.robot.base {
            BaseKind::Fixed => None,
            BaseKind::Holonomic => Some(HOLONOMIC_BASE_INPUT),
            BaseKind::Differential => Some(DIFFERENTIAL_BASE_INPUT),
        };
        let mut inputs: Vec<InputDefaults> = Vec::new();
        if let Some(b) = base {
            for _ in 0..self.robot.base.inputs() {
                inputs.push(InputDefaults { ..b });
            }
        }
        inputs.extend(arm.limits.iter().map(arm_input));
        let p = &mut self.planner;
        if p.sigma.is_empty() {
            p.sigma = inputs.iter().map(|i| i.sigma).collect();
        }
        if p.input_min.is_empty() {
            p.input_min = inputs.iter().map(|i| -i.bound).collect();
        }
        if p.input_max.is_empty() {
            p.input_max = inputs.iter().map(|i| i.bound).collect();
        }
        if p.filter_window.is_empty() {
            p.filter_window = inputs.iter().map(|i| i.window).collect();
        }
        if p.filter_order.is_empty() {
            p.filter_order = inputs.iter().map(|i| i.order).collect();
        }
    }

    /// `manipulation.hand_link` and `manipulation.wrist_links`.
    fn resolve_hand(
        &mut self,
        file: &Path,
        desc: &RobotDescription,
        chain: &SerialChain,
    ) -> Result<(), ConfigError> {
        let primitive = |link: &str| {
            desc.link(link).is_some_and(|l| {
                l.collisions
                    .iter()
                    .any(|(_, s)| !matches!(s, CollisionShape::Mesh { .. }))
            })
        };
        let m = &mut self.manipulation;
        if m.hand_link.is_empty() {
            if let Some(e) = chain.elements.iter().rev().find(|e| primitive(&e.child)) {
                m.hand_link = e.child.clone();
            }
        } else if !chain.elements.iter().any(|e| e.child == m.hand_link) {
            return Err(ConfigError::invalid(
                file,
                "manipulation.hand_link",
                &m.hand_link,
                format!("a link on the chain to the tool '{}'", chain.tip),
            ));
        }
        // candidates: the links after the last actuated joint, up to the hand, and the one
        // before that joint
        let last = chain.elements.iter().rposition(|e| e.dof.is_some());
        let mut candidates: Vec<&str> = Vec::new();
        if let Some(last) = last {
            for e in &chain.elements[last..] {
                if e.child == m.hand_link {
                    break;
                }
                candidates.push(&e.child);
            }
            candidates.push(if last == 0 {
                &chain.root
            } else {
                &chain.elements[last - 1].child
            });
        }
        if m.wrist_links.is_empty() {
            m.wrist_links = candidates
                .iter()
                .filter(|l| desc.link(l).is_some_and(|l| !l.collisions.is_empty()))
                .map(|l| l.to_string())
                .collect();
        }
        for (i, l) in m.wrist_links.iter().enumerate() {
            if !candidates.contains(&l.as_str()) {
                return Err(ConfigError::invalid(
                    file,
                    format!("manipulation.wrist_links[{i}]"),
                    l,
                    format!(
                        "a link next to the hand: rigid with the tool after the last arm joint,                          or the one before that joint ({candidates:?})"
                    ),
                ));
            }
        }
        Ok(())
    }

    /// The start pose fits the chain and its limits.
    fn check_start(&self, file: &Path, chain: &SerialChain) -> Result<(), ConfigError> {
        let q = &self.robot.start_q;
        if q.len() != chain.dof() {
            return Err(ConfigError::invalid(
                file,
                "robot.start_q",
                q.len(),
                format!(
                    "one entry per actuated joint of the chain ({}: {:?})",
                    chain.dof(),
                    chain.joint_names
                ),
            ));
        }
        for (i, (v, l)) in q.iter().zip(&chain.limits).enumerate() {
            if !l.contains(*v) {
                return Err(ConfigError::invalid(
                    file,
                    format!("robot.start_q[{i}]"),
                    v,
                    format!(
                        "within joint '{}' limits {} ..= {}",
                        chain.joint_names[i], l.lower, l.upper
                    ),
                ));
            }
        }
        self.robot.check_against(file, chain)
    }
}

/// `v` to four significant digits: a derived gain or variance as a person would write it.
fn tidy(v: f64) -> f64 {
    if v == 0.0 || !v.is_finite() {
        return v;
    }
    let scale = 10f64.powi(3 - v.abs().log10().floor() as i32);
    (v * scale).round() / scale
}

/// A joint's start: zero, or the middle of its range where zero is not at least 5 % of the
/// range inside it.
fn start_angle(l: &JointLimits) -> f64 {
    if !(l.lower.is_finite() && l.upper.is_finite()) {
        return 0.0;
    }
    let margin = 0.05 * (l.upper - l.lower);
    if l.lower + margin <= 0.0 && 0.0 <= l.upper - margin {
        0.0
    } else {
        0.5 * (l.lower + l.upper)
    }
}

/// Every joint the chain drives has a velocity limit, and every torque-commanded one an effort
/// limit.
fn check_limits(
    file: &Path,
    desc: &RobotDescription,
    chain: &SerialChain,
    velocity_joints: &[String],
) -> Result<(), ConfigError> {
    for (name, l) in chain.joint_names.iter().zip(&chain.limits) {
        let (field, value, allowed) = if l.velocity <= 0.0 || l.velocity.is_nan() {
            (
                "limit.velocity",
                l.velocity,
                "> 0: every joint between the root and the tool is driven",
            )
        } else if !velocity_joints.contains(name) && (l.effort <= 0.0 || l.effort.is_nan()) {
            (
                "limit.effort",
                l.effort,
                "> 0 for a joint commanded by torque (or list it in robot.velocity_joints)",
            )
        } else {
            continue;
        };
        return Err(ConfigError::robot(
            file,
            "robot.tip_link",
            ModelError::Joint {
                file: desc.source.clone(),
                joint_name: name.clone(),
                field,
                value: value.to_string(),
                allowed,
            },
        ));
    }
    Ok(())
}
