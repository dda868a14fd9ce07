use super::error::{check_range, ConfigError};
use super::ObjectConfig;
use crate::clock::ClockMode;
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

/// `[robot]`: which description, which chain, and how each joint is commanded.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct RobotConfig {
    /// URDF file. Default: none, the built-in RoyalPanda (`shared/robots/royal_panda.urdf`).
    pub urdf: Option<PathBuf>,
    /// Root link of the controlled chain. Default `"world"`.
    pub root_link: String,
    /// Tip link (end effector). Default `"hand_tip"`.
    pub tip_link: String,
    /// Joints commanded by velocity (the base, as the Ridgeback takes `cmd_vel`); all other
    /// actuated joints are commanded by torque. Default `["base_x", "base_y", "base_yaw"]`.
    pub velocity_joints: Vec<String>,
    /// Acceleration limit per actuated joint (rad/s^2 or m/s^2), used for ramps and for
    /// slowing down before position limits. Default: base 2.0, 2.0, 3.0; Panda 15, 7.5, 10,
    /// 12.5, 15, 20, 20 (Franka's published limits).
    pub acceleration_limits: Vec<f64>,
    /// Start configuration of the simulated robot. Default: base at the origin, the Panda in
    /// its "ready" pose (0, -0.785, 0, -2.356, 0, 1.571, 0.785).
    pub start_q: Vec<f64>,
    /// Mount `urdf` (a bare arm) on a generated planar base (joints `base_x`, `base_y`,
    /// `base_yaw`, link `mobile_base_link`). Default false (the URDF has its own base).
    pub planar_base: bool,
    /// Where the arm sits on the generated base: x, y, z (m), then roll, pitch, yaw (rad).
    /// Default the RoyalPanda's (0.295, 0.005, 0.445, 0, 0, 0).
    pub mount: [f64; 6],
}

impl Default for RobotConfig {
    fn default() -> Self {
        Self {
            urdf: None,
            root_link: "world".into(),
            tip_link: "hand_tip".into(),
            velocity_joints: vec!["base_x".into(), "base_y".into(), "base_yaw".into()],
            acceleration_limits: vec![2.0, 2.0, 3.0, 15.0, 7.5, 10.0, 12.5, 15.0, 20.0, 20.0],
            start_q: vec![0.0, 0.0, 0.0, 0.0, -0.785, 0.0, -2.356, 0.0, 1.571, 0.785],
            planar_base: false,
            mount: [0.295, 0.005, 0.445, 0.0, 0.0, 0.0],
        }
    }
}

impl RobotConfig {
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

/// `[tracker]`: the 1 kHz interpolating PI velocity tracker (paper eq. 23).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct TrackerConfig {
    /// Loop rate (Hz). Default 1000.
    pub rate_hz: f64,
    /// Proportional gain per torque-controlled joint (Nm per rad/s). Default 60, 60, 50, 50,
    /// 15, 10, 5 (Panda joints 1-7).
    pub kp: Vec<f64>,
    /// Integral gain per torque-controlled joint (Nm per rad). Default 10 each (the paper's
    /// reference robot code).
    pub ki: Vec<f64>,
    /// Largest |integral term| (Nm), against wind-up. Default 10.
    pub integral_limit: f64,
    /// Largest torque change per tick (Nm). Default 1.0 (the reference robot code).
    pub torque_rate_limit: f64,
    /// Time to ramp the velocity reference to zero on a stale plan or state (s). Default 0.05.
    pub ramp_time_s: f64,
    /// A plan older than this is stale, wherever its knots end (s). Default 0.5.
    pub plan_max_age_s: f64,
    /// A state older than this (ticks of the clock without a new state) is stale (s).
    /// Default 0.005.
    pub state_max_age_s: f64,
    /// Largest accepted distance of a plan's time base from now (s). Default 0.5.
    pub plan_time_tolerance_s: f64,
    /// SCHED_FIFO priority of the loop; 0 keeps SCHED_OTHER. Default 80.
    pub rt_priority: i32,
    /// Core to pin the loop to, if any. Default 1.
    pub core: Option<usize>,
}

impl Default for TrackerConfig {
    fn default() -> Self {
        Self {
            rate_hz: 1000.0,
            kp: vec![60.0, 60.0, 50.0, 50.0, 15.0, 10.0, 5.0],
            ki: vec![10.0; 7],
            integral_limit: 10.0,
            torque_rate_limit: 1.0,
            ramp_time_s: 0.05,
            plan_max_age_s: 0.5,
            state_max_age_s: 0.005,
            plan_time_tolerance_s: 0.5,
            rt_priority: 80,
            core: Some(1),
        }
    }
}

impl TrackerConfig {
    pub(crate) fn validate(&self, file: &Path) -> Result<(), ConfigError> {
        check_range(file, "tracker.rate_hz", self.rate_hz, 10.0, 10_000.0)?;
        for (name, v) in [("kp", &self.kp), ("ki", &self.ki)] {
            for (i, g) in v.iter().enumerate() {
                check_range(file, &format!("tracker.{name}[{i}]"), *g, 0.0, 1e4)?;
            }
        }
        if self.kp.len() != self.ki.len() {
            return Err(ConfigError::invalid(
                file,
                "tracker.ki",
                self.ki.len(),
                format!("as many entries as tracker.kp ({})", self.kp.len()),
            ));
        }
        check_range(
            file,
            "tracker.integral_limit",
            self.integral_limit,
            0.0,
            1e3,
        )?;
        check_range(
            file,
            "tracker.torque_rate_limit",
            self.torque_rate_limit,
            1e-3,
            1e3,
        )?;
        check_range(file, "tracker.ramp_time_s", self.ramp_time_s, 1e-3, 5.0)?;
        check_range(
            file,
            "tracker.plan_max_age_s",
            self.plan_max_age_s,
            1e-3,
            60.0,
        )?;
        check_range(
            file,
            "tracker.state_max_age_s",
            self.state_max_age_s,
            1e-4,
            1.0,
        )?;
        check_range(
            file,
            "tracker.plan_time_tolerance_s",
            self.plan_time_tolerance_s,
            1e-3,
            60.0,
        )?;
        if !(0..=99).contains(&self.rt_priority) {
            return Err(ConfigError::invalid(
                file,
                "tracker.rt_priority",
                self.rt_priority,
                "0 ..= 99 (0: SCHED_OTHER)",
            ));
        }
        Ok(())
    }
}

/// What simbridge simulates.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "lowercase")]
pub enum SimModel {
    /// rapier3d: robot multibody under torques and base velocity motors, object, contact.
    #[default]
    Physics,
    /// Kinematic: every joint follows its velocity command exactly (no object).
    Kinematic,
}

/// `[sim]`: the simulated world of simbridge.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct SimConfig {
    /// Physics step (s); the state is published every step. Default 0.001.
    pub dt: f64,
    /// Clock: `"sim"` (lock-step simulated time) or `"realtime"`. Default `"sim"`.
    pub clock: ClockMode,
    /// A command older than this stops the robot: base velocity zero, arm damped to rest
    /// (s of the clock). Default 0.005 (5 ticks: a torque command is meant for one tick).
    pub command_timeout_s: f64,
    /// Wall time the simulated clock waits for the tracker's answer before stepping without
    /// it (s). Default 0.2.
    pub lockstep_wait_s: f64,
    /// Arm joint damping used by the watchdog hold (Nm per rad/s). Default 20.
    pub hold_damping: f64,
    /// Friction coefficient of the hand's colliders. Default 0.01 (the paper's finding:
    /// low friction made the real robot succeed).
    pub hand_friction: f64,
    /// Reflected rotor inertia of each torque-commanded (arm) joint (kg m^2, MuJoCo's
    /// `armature`), added to the joint's diagonal of the mass matrix. Default 0.1 each (the
    /// MuJoCo Menagerie's Panda). Without it the wrist is a 5 g m^2 link that a contact impulse
    /// spins past its velocity limit in one step (measured 1.0 x the limit of joint 7 when the
    /// wrist struck a drawer's handle).
    pub arm_armature: f64,
    /// `"physics"` (rapier3d, default) or `"kinematic"`.
    pub model: SimModel,
    /// Kinematic model only: the base is differential (non-holonomic, paper eq. 34): the
    /// commanded planar velocity is projected onto the heading. Default false.
    pub differential_base: bool,
    /// The articulated object; default a door on a vertical hinge.
    pub object: ObjectConfig,
}

impl Default for SimConfig {
    fn default() -> Self {
        Self {
            dt: 0.001,
            clock: ClockMode::Sim,
            command_timeout_s: 0.005,
            lockstep_wait_s: 0.2,
            hold_damping: 20.0,
            hand_friction: 0.01,
            arm_armature: 0.1,
            model: SimModel::Physics,
            differential_base: false,
            object: ObjectConfig::default(),
        }
    }
}

impl SimConfig {
    pub(crate) fn validate(&self, file: &Path) -> Result<(), ConfigError> {
        check_range(file, "sim.dt", self.dt, 1e-5, 0.01)?;
        check_range(
            file,
            "sim.command_timeout_s",
            self.command_timeout_s,
            1e-3,
            10.0,
        )?;
        check_range(
            file,
            "sim.lockstep_wait_s",
            self.lockstep_wait_s,
            1e-4,
            60.0,
        )?;
        check_range(file, "sim.hold_damping", self.hold_damping, 0.0, 1e4)?;
        check_range(file, "sim.hand_friction", self.hand_friction, 0.0, 10.0)?;
        check_range(file, "sim.arm_armature", self.arm_armature, 0.0, 10.0)?;
        self.object.validate(file)
    }
}
