//! `[planner]`, `[kinematic]` and `[reach]`: the MPPI solver's parameters with the paper's
//! reference defaults (DESIGN.md section 4), the kinematic model's mount and the reaching
//! task's cost weights.

use super::ConfigError;
use crate::MAX_KNOTS;
use serde::{Deserialize, Serialize};
use std::path::Path;

/// Invalid parameters (the shared configuration error: file, key, value, allowed range).
pub type ParamsError = ConfigError;

/// `[planner]`: the MPPI solver. Per-input vectors are in input order (the base's inputs, then
/// the arm's joints); left empty, they are derived from the robot (the paper's door-task
/// reference values for the 10-DOF RoyalPanda).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct MppiParams {
    /// Sampled rollouts per iteration, K. Default 20.
    pub rollouts: usize,
    /// Horizon (s). Default 1.0.
    pub horizon_s: f64,
    /// Rollout time step (s). Default 0.015 (67 steps).
    pub dt: f64,
    /// Adaptive-temperature sharpness h (eq. 33). Default 10.
    pub h: f64,
    /// Share of the best previous rollouts kept and re-evaluated (warm start). Default 0.3.
    pub cached_fraction: f64,
    /// Momentum step size alpha (eq. 32); 1 with beta 0 is plain MPPI. Default 0.1.
    pub alpha: f64,
    /// Momentum decay beta (eq. 31). Default 0.8 (the paper's hardware value).
    pub beta: f64,
    /// Weight of the input term of the modified cumulative cost (eq. 22), relative to the
    /// task cost; 0 switches it off. Default 0.
    pub input_cost_weight: f64,
    /// Noise variance per input (Sigma's diagonal). Default: a holonomic base's inputs 0.1
    /// (the paper's 0.05 explores too little for the base to back away as a door swings open),
    /// a differential base's 0.05, each arm joint's (bound / 2)^2 (0.25 at 1 rad/s).
    pub sigma: Vec<f64>,
    /// Lower input bound per input. Default: a holonomic base -0.2 m/s (rad/s), a
    /// differential base -0.5, each arm joint minus the smaller of its velocity limit and
    /// 1 rad/s.
    pub input_min: Vec<f64>,
    /// Upper input bound per input. Default: the negated `input_min`.
    pub input_max: Vec<f64>,
    /// Savitzky-Golay window per input (samples). Default base 50, arm 10.
    pub filter_window: Vec<usize>,
    /// Savitzky-Golay polynomial order per input. Default base 3, arm 1.
    pub filter_order: Vec<usize>,
    /// Rollout threads. Default 2.
    pub threads: usize,
    /// Pin rollout threads to cores where permitted. Default true.
    pub pin_threads: bool,
    /// Noise seed: the same seed and inputs give the same plan whatever the thread count.
    /// Default 1.
    pub seed: u64,
    /// Time (ms) one solver iteration may take. Above 0, each iteration runs as many rollouts
    /// as the measured time per rollout of the iterations before fits into it (at least
    /// `rollouts`, at most `max_rollouts`), so a faster model or a quieter machine buys more
    /// samples; plans then depend on the machine's speed as well as the seed. 0 keeps K at
    /// `rollouts`. Default 0.
    pub iteration_budget_ms: f64,
    /// Most rollouts an iteration under `iteration_budget_ms` runs; the solver's buffers are
    /// sized to it at start. Default 200.
    pub max_rollouts: usize,
}

impl Default for MppiParams {
    fn default() -> Self {
        Self {
            rollouts: 20,
            horizon_s: 1.0,
            dt: 0.015,
            h: 10.0,
            cached_fraction: 0.3,
            alpha: 0.1,
            beta: 0.8,
            input_cost_weight: 0.0,
            sigma: Vec::new(),
            input_min: Vec::new(),
            input_max: Vec::new(),
            filter_window: Vec::new(),
            filter_order: Vec::new(),
            threads: 2,
            pin_threads: true,
            seed: 1,
            iteration_budget_ms: 0.0,
            max_rollouts: 200,
        }
    }
}

impl MppiParams {
    /// Horizon in steps, N = round(horizon / dt).
    pub fn steps(&self) -> usize {
        (self.horizon_s / self.dt).round() as usize
    }

    /// Checks every value, and the per-input vectors against `nu` inputs.
    pub fn validate(&self, file: &Path, nu: usize) -> Result<(), ParamsError> {
        let bad = |key: &str, v: &dyn std::fmt::Debug, allowed: String| {
            Err(ConfigError::invalid(
                file,
                format!("planner.{key}"),
                v,
                allowed,
            ))
        };
        if self.rollouts < 1 || self.rollouts > 100_000 {
            return bad("rollouts", &self.rollouts, "1 ..= 100000".into());
        }
        if !(self.iteration_budget_ms >= 0.0 && self.iteration_budget_ms <= 10_000.0) {
            return bad(
                "iteration_budget_ms",
                &self.iteration_budget_ms,
                "0 (off) ..= 10000".into(),
            );
        }
        if self.iteration_budget_ms > 0.0 && !(self.rollouts..=100_000).contains(&self.max_rollouts)
        {
            return bad(
                "max_rollouts",
                &self.max_rollouts,
                format!("rollouts ({}) ..= 100000", self.rollouts),
            );
        }
        if !(self.dt > 0.0 && self.dt <= 1.0) {
            return bad("dt", &self.dt, "0 < dt <= 1".into());
        }
        let n = self.steps();
        if self.horizon_s.is_nan() || self.horizon_s <= 0.0 || !(2..=MAX_KNOTS).contains(&n) {
            return bad(
                "horizon_s",
                &self.horizon_s,
                format!("a horizon of 2 ..= {MAX_KNOTS} steps of dt = {} s", self.dt),
            );
        }
        if !(self.h > 0.0 && self.h.is_finite()) {
            return bad("h", &self.h, "> 0".into());
        }
        if !(0.0..1.0).contains(&self.cached_fraction) {
            return bad("cached_fraction", &self.cached_fraction, "0 ..< 1".into());
        }
        if !(self.alpha > 0.0 && self.alpha <= 1.0) {
            return bad("alpha", &self.alpha, "0 < alpha <= 1".into());
        }
        if !(0.0..1.0).contains(&self.beta) {
            return bad("beta", &self.beta, "0 ..< 1".into());
        }
        if !(self.input_cost_weight >= 0.0 && self.input_cost_weight.is_finite()) {
            return bad("input_cost_weight", &self.input_cost_weight, ">= 0".into());
        }
        if self.threads < 1 || self.threads > 256 {
            return bad("threads", &self.threads, "1 ..= 256".into());
        }
        for (key, len) in [
            ("sigma", self.sigma.len()),
            ("input_min", self.input_min.len()),
            ("input_max", self.input_max.len()),
            ("filter_window", self.filter_window.len()),
            ("filter_order", self.filter_order.len()),
        ] {
            if len != nu {
                return bad(key, &len, format!("one entry per input ({nu})"));
            }
        }
        for i in 0..nu {
            let s = self.sigma[i];
            if !(s >= 0.0 && s.is_finite()) {
                return bad(&format!("sigma[{i}]"), &s, "a variance >= 0".into());
            }
            let (lo, hi) = (self.input_min[i], self.input_max[i]);
            if !(lo.is_finite() && hi.is_finite() && lo <= hi) {
                return bad(
                    &format!("input_min[{i}]/input_max[{i}]"),
                    &(lo, hi),
                    "finite bounds with min <= max".into(),
                );
            }
            let (w, o) = (self.filter_window[i], self.filter_order[i]);
            if w > n {
                return bad(
                    &format!("filter_window[{i}]"),
                    &w,
                    format!("at most the horizon ({n} steps)"),
                );
            }
            if w != 0 && w <= o {
                return bad(
                    &format!("filter_order[{i}]"),
                    &o,
                    format!("less than the window ({w}); window 0 disables the filter"),
                );
            }
        }
        Ok(())
    }
}

/// `[kinematic]`: the kinematic mobile manipulator (eq. 34).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct KinematicConfig {
    /// Simulated-clock planning rate (Hz of simulated time): the bridge holds the clock until
    /// the plan of each period is out, so runs do not depend on machine load. Default 400
    /// (the door with a jittered start: 10 of 10 seeds at 200 Hz, 4 of 10 at 100 Hz; eight
    /// jittered door runs at 500 Hz took 21.9 s on average to succeed, 35.3 s at 200 Hz; the
    /// reaching task's `config/kinematic.toml` sets 100). A period that is not a multiple of
    /// `sim.dt` is kept on average.
    pub sim_rate_hz: f64,
}

impl Default for KinematicConfig {
    fn default() -> Self {
        Self { sim_rate_hz: 400.0 }
    }
}

/// `[reach]`: cost weights of the target-reaching task (eq. 25, 27, 28, 26).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ReachConfig {
    /// Translation tracking weight. Default 100.
    pub w_lin: f64,
    /// Rotation tracking weight. Default 10.
    pub w_ang: f64,
    /// Joint-limit constant. Default 1000.
    pub joint_limit_constant: f64,
    /// Joint-limit quadratic weight. Default 100.
    pub joint_limit_quadratic: f64,
    /// Reach without cost (m). Default 1.0.
    pub r_max: f64,
    /// Reach constant. Default 100.
    pub reach_constant: f64,
    /// Reach quadratic weight. Default 10.
    pub reach_quadratic: f64,
    /// Cost while the end effector is inside an obstacle. Default 10.
    pub obstacle_weight: f64,
    /// Obstacle spheres (x, y, z, radius). Default none.
    pub obstacles: Vec<[f64; 4]>,
}

impl Default for ReachConfig {
    fn default() -> Self {
        Self {
            w_lin: 100.0,
            w_ang: 10.0,
            joint_limit_constant: 1000.0,
            joint_limit_quadratic: 100.0,
            r_max: 1.0,
            reach_constant: 100.0,
            reach_quadratic: 10.0,
            obstacle_weight: 10.0,
            obstacles: Vec::new(),
        }
    }
}

impl ReachConfig {
    pub(crate) fn validate(&self, file: &Path) -> Result<(), ConfigError> {
        for (k, v) in [
            ("w_lin", self.w_lin),
            ("w_ang", self.w_ang),
            ("joint_limit_constant", self.joint_limit_constant),
            ("joint_limit_quadratic", self.joint_limit_quadratic),
            ("reach_constant", self.reach_constant),
            ("reach_quadratic", self.reach_quadratic),
            ("obstacle_weight", self.obstacle_weight),
        ] {
            super::error::check_range(file, &format!("reach.{k}"), v, 0.0, 1e9)?;
        }
        super::error::check_range(file, "reach.r_max", self.r_max, 0.0, 100.0)
    }
}

impl KinematicConfig {
    pub(crate) fn validate(&self, file: &Path) -> Result<(), ConfigError> {
        super::error::check_range(file, "kinematic.sim_rate_hz", self.sim_rate_hz, 1.0, 1000.0)
    }
}
