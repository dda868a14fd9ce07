use super::error::{check_range, check_rt_priority, ConfigError};
use super::ObjectConfig;
use crate::clock::ClockMode;
use serde::{Deserialize, Serialize};
use std::path::Path;

/// `[tracker]`: the 1 kHz interpolating PI velocity tracker (paper eq. 23).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct TrackerConfig {
    /// Loop rate (Hz). Default 1000.
    pub rate_hz: f64,
    /// Proportional gain per torque-controlled joint (Nm per rad/s). Default: the Panda's
    /// 60, 60, 50, 50, 15, 10, 5; another arm's 50/s times the inertia the joint moves (its
    /// diagonal of the joint-space inertia matrix at `robot.start_q`, plus `sim.arm_armature`),
    /// about the Panda's bandwidth. Derived only when both `kp` and `ki` are left empty.
    pub kp: Vec<f64>,
    /// Integral gain per torque-controlled joint (Nm per rad). Default: the Panda's 10 each
    /// (the paper's reference robot code); another arm's 16/s^2 times the same inertia.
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
            kp: Vec::new(),
            ki: Vec::new(),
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
        check_rt_priority(file, "tracker.rt_priority", self.rt_priority)?;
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

impl std::str::FromStr for SimModel {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        match s {
            "physics" => Ok(Self::Physics),
            "kinematic" => Ok(Self::Kinematic),
            _ => Err(format!("world '{s}', allowed: physics, kinematic")),
        }
    }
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
    /// SCHED_FIFO priority of the world's loop on the realtime clock, where it stands for the
    /// robot's own hardware, which keeps its 1 kHz whatever the planner costs; 0 keeps
    /// SCHED_OTHER (unpinned, memory not locked), and the sim clock never asks. Default 70:
    /// below the tracker's 80, so that the pinned tracker's tick preempts a step (about
    /// 0.2 ms) and the world moves to the other core. Left to SCHED_OTHER beside the rapier
    /// planner's two busy threads the world took 0.89-0.97 of its steps and the tracker,
    /// seeing stale states, ramped to rest 13-137 times in 25 s; under FIFO 1.00 and 0-10.
    pub rt_priority: i32,
    /// Core to pin the world's loop to on the realtime clock, if any. Default none: the
    /// scheduler moves it off the core where the tracker's tick preempts it (pinned to 0 it
    /// ramped the tracker to rest 2-7 times in 25 s of the rapier door, unpinned 0-1).
    pub core: Option<usize>,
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
            rt_priority: 70,
            core: None,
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
        check_rt_priority(file, "sim.rt_priority", self.rt_priority)?;
        self.object.validate(file)
    }
}

#[cfg(test)]
mod tests {
    use crate::config::PathwiseConfig;
    use std::path::Path;

    #[test]
    fn a_world_priority_beyond_fifo_range_names_its_key_and_the_range() {
        let file = Path::new("robot.toml");
        let parse = |text: &str| {
            let cfg = PathwiseConfig::from_toml_str(text, file).unwrap();
            cfg.validate(file).map(|_| cfg)
        };
        let err = parse("[sim]\nrt_priority = 120\n").unwrap_err().to_string();
        assert!(err.contains("robot.toml"), "{err}");
        assert!(err.contains("sim.rt_priority"), "{err}");
        assert!(err.contains("120") && err.contains("0 ..= 99"), "{err}");
        assert_eq!(
            parse("[sim]\nrt_priority = 0\n").unwrap().sim.rt_priority,
            0
        );
    }
}
