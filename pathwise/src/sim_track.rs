//! `pathwise sim track`: bridge, tracker and the plan tool as separate processes; checks that
//! the simulated joints follow a scripted velocity plan, and that they come to rest when the
//! plan stops.

use crate::faults::FaultKind;
use crate::plan_tool::{pattern_value, Pattern, ProfileArgs};
use crate::stack::{run_stack, Observer};
use pathwise_lowlevel::tracker::{interpolate, Interpolated};
use pathwise_shared::clock::ClockMode;
use pathwise_shared::config::{config_path, PathwiseConfig};
use pathwise_shared::{Command, Plan, RobotState, MAX_DOF};
use serde_json::json;

/// Velocity counted as "at rest" (rad/s or m/s).
pub const REST_VELOCITY: f64 = 0.01;
/// Settling time after the plan starts (s) before tracking errors count.
const SETTLE_S: f64 = 0.5;
/// Stated tracking tolerance: RMS velocity error over each joint, as a fraction of the
/// scripted amplitude.
pub const RMS_TOLERANCE_FRACTION: f64 = 0.2;

/// Tracking statistics gathered from the launcher's state samples.
struct TrackObserver {
    n: usize,
    first_plan_s: Option<f64>,
    sum_sq: [f64; MAX_DOF],
    max_abs: [f64; MAX_DOF],
    samples: u64,
    last_moving_s: f64,
    last_moving_joint: usize,
    scratch: [f64; MAX_DOF],
    stop_window: Option<(f64, f64)>,
    /// First safe-stop command after the plan stopped, and the first all-zero command.
    safe_stop_at: Option<f64>,
    zero_command_at: Option<f64>,
    max_position_violation: f64,
    limits: Vec<pathwise_shared::model::JointLimits>,
    /// Producer of the states seen, and the stamp of the first state of the newest world
    /// (a restarted bridge).
    state_producer: u64,
    world_start_ns: Option<i64>,
    /// The bridge's step on the simulated clock (ns): there a bridge's state `seq` is stamped
    /// `(seq - 1)` steps after its first, so the first state of a new world is known exactly
    /// even when the launcher's polling missed it. `None` on the realtime clock.
    sim_step_ns: Option<i64>,
    /// Commands of the newest world that followed a plan from an older one.
    old_world_commands: u64,
}

impl Observer for TrackObserver {
    fn observe_command(&mut self, t: f64, c: &Command) {
        if let Some(w) = self.world_start_ns {
            if c.header.stamp_ns >= w && c.safe_stop == 0 && c.plan_stamp_ns < w {
                self.old_world_commands += 1;
            }
        }
        let Some((from, to)) = self.stop_window else {
            return;
        };
        if t < from || t > to {
            return;
        }
        if c.safe_stop != 0 && self.safe_stop_at.is_none() {
            self.safe_stop_at = Some(t);
        }
        if self.safe_stop_at.is_some()
            && self.zero_command_at.is_none()
            && c.velocity[..self.n].iter().all(|v| *v == 0.0)
        {
            self.zero_command_at = Some(t);
        }
    }

    fn observe(&mut self, t: f64, s: &RobotState, plan: Option<&Plan>) {
        if s.header.producer_id != self.state_producer {
            if self.state_producer != 0 {
                // the tracker, in lock step, saw the new world's first state; the launcher may
                // have seen a later one first, and would then count the commands of a plan
                // stamped in between as following the old world
                let missed = s.header.seq.saturating_sub(1) as i64;
                let first = s.header.stamp_ns - self.sim_step_ns.map_or(0, |dt| missed * dt);
                self.world_start_ns = Some(first);
            }
            self.state_producer = s.header.producer_id;
        }
        if let Some(j) = s.qdot[..self.n]
            .iter()
            .position(|v| v.abs() > REST_VELOCITY)
        {
            self.last_moving_s = t;
            self.last_moving_joint = j;
        }
        for (j, l) in self.limits.iter().enumerate() {
            let beyond = (s.q[j] - l.upper).max(l.lower - s.q[j]).max(0.0);
            self.max_position_violation = self.max_position_violation.max(beyond);
        }
        let Some(plan) = plan else { return };
        let t_plan = *self.first_plan_s.get_or_insert(t);
        if t - t_plan < SETTLE_S {
            return;
        }
        if self.stop_window.is_some_and(|(a, b)| t >= a && t <= b) {
            return;
        }
        // plans are scripted from the clock, so u(t) of the newest plan is the reference
        if interpolate(plan, s.header.stamp_ns, &mut self.scratch) != Interpolated::Within {
            return;
        }
        if s.header.stamp_ns - plan.header.stamp_ns > 100_000_000 {
            return; // the plan tool is gone; the tracker is stopping, not tracking
        }
        self.samples += 1;
        for j in 0..self.n {
            let e = s.qdot[j] - self.scratch[j];
            self.sum_sq[j] += e * e;
            self.max_abs[j] = self.max_abs[j].max(e.abs());
        }
    }
}

/// Arguments of `pathwise sim track`.
#[derive(Debug, Clone, clap::Args)]
pub struct SimTrackArgs {
    /// Simulated seconds to run.
    #[arg(long, default_value_t = 10.0)]
    pub seconds: f64,
    /// The scripted plan's velocity profile.
    #[command(flatten)]
    pub profile: ProfileArgs,
    /// Joints the plan moves (indices, comma-separated); the others are held at zero
    /// velocity. Default all.
    #[arg(long, value_delimiter = ',')]
    pub joints: Option<Vec<usize>>,
    /// Drive the real robot's bridge (hwbridge) against the arm at this FCI address,
    /// `host:port`, instead of simbridge (realtime clock; a fake FCI server in the tests).
    #[arg(long)]
    pub hwbridge: Option<String>,
    /// Flags every `sim` command takes.
    #[command(flatten)]
    pub common: crate::cli::SimCommon,
}

/// Runs the command; returns the process exit code.
pub fn run(args: &SimTrackArgs) -> Result<i32, String> {
    let path = config_path(args.common.config.clone());
    let cfg = PathwiseConfig::load(path.as_deref()).map_err(|e| e.to_string())?;
    let desc = cfg.robot_description().map_err(|e| e.to_string())?;
    let chain = cfg.robot_chain(&desc).map_err(|e| e.to_string())?;
    let mut opts = args.common.stack_options(&cfg, args.seconds, "sim-track")?;
    opts.hardware_arm = args.hwbridge.clone();
    let scripted = |j: usize| args.joints.as_ref().is_none_or(|js| js.contains(&j));
    let kill_at = opts
        .faults
        .iter()
        .find(|f| f.kind == FaultKind::KillController)
        .map(|f| f.at_s);
    let tracker_kill_at = opts
        .faults
        .iter()
        .find(|f| f.kind == FaultKind::KillLowlevel)
        .map(|f| f.at_s);
    let bridge_kill_at = opts
        .faults
        .iter()
        .find(|f| f.kind == FaultKind::KillSimbridge)
        .map(|f| f.at_s);
    let first_stop = [kill_at, tracker_kill_at, bridge_kill_at]
        .into_iter()
        .flatten()
        .min_by(f64::total_cmp);
    let restart_at = opts
        .faults
        .iter()
        .find(|f| f.kind == FaultKind::Restart && first_stop.is_some_and(|k| f.at_s > k))
        .map(|f| f.at_s);
    let mut obs = TrackObserver {
        n: chain.dof(),
        first_plan_s: None,
        sum_sq: [0.0; MAX_DOF],
        max_abs: [0.0; MAX_DOF],
        samples: 0,
        last_moving_s: 0.0,
        last_moving_joint: 0,
        scratch: [0.0; MAX_DOF],
        stop_window: first_stop.map(|k| (k, restart_at.map(|r| r + SETTLE_S).unwrap_or(f64::MAX))),
        max_position_violation: 0.0,
        safe_stop_at: None,
        zero_command_at: None,
        limits: chain.limits.clone(),
        state_producer: 0,
        world_start_ns: None,
        sim_step_ns: (opts.clock == ClockMode::Sim).then(|| (cfg.sim.dt * 1e9).round() as i64),
        old_world_commands: 0,
    };
    let mut controller = vec!["plan".to_string(), "publish".into()];
    controller.extend(args.profile.to_flags());
    if let Some(js) = &args.joints {
        let list: Vec<String> = js.iter().map(|j| j.to_string()).collect();
        controller.extend(["--joints".into(), list.join(",")]);
    }
    let outcome = run_stack(&mut opts, controller, &mut obs)?;
    let n = chain.dof();
    let rms: Vec<f64> = (0..n)
        .map(|j| (obs.sum_sq[j] / obs.samples.max(1) as f64).sqrt())
        .collect();
    let amplitude: Vec<f64> = chain
        .limits
        .iter()
        .enumerate()
        .map(|(j, l)| {
            let a = if scripted(j) {
                args.profile.amplitude
            } else {
                0.0
            };
            pattern_value(Pattern::Step, a, 1.0, l.velocity, 0.0).abs()
        })
        .collect();
    let tol: Vec<f64> = amplitude
        .iter()
        .map(|a| (a * RMS_TOLERANCE_FRACTION).max(1e-3))
        .collect();
    let tracked = obs.samples > 100 && rms.iter().zip(&tol).all(|(r, t)| r <= t);
    let ramp = cfg.tracker.ramp_time_s;
    // from a kill to the last sample with any joint moving (before a restart)
    let rest_after = |k: f64| {
        let end = restart_at.unwrap_or(f64::MAX);
        if obs.last_moving_s > k && obs.last_moving_s < end {
            obs.last_moving_s - k
        } else {
            0.0
        }
    };
    let stopped_after = kill_at.map(rest_after);
    let t = outcome.tracker.clone().unwrap_or_default();
    let b = outcome.bridge.clone().unwrap_or_default();
    let measured_ratio = match &outcome.hw_bridge {
        Some(h) => h.max_measured_velocity_ratio,
        None => b.max_measured_velocity_ratio,
    };
    let safe =
        t.max_velocity_ratio <= 1.0 && measured_ratio <= 1.0 && obs.max_position_violation <= 1e-3;
    let ok = tracked
        && safe
        && obs.old_world_commands == 0
        && outcome.unexpected_exits.is_empty()
        && !outcome.timed_out
        && outcome.leftover_services.is_empty()
        // a process killed by a fault and not restarted writes no statistics
        && (outcome.tracker.is_some() || tracker_kill_at.is_some())
        && (outcome.bridge.is_some() || outcome.hw_bridge.is_some() || bridge_kill_at.is_some());
    let report = crate::report::build(
        "sim track",
        ok,
        json!({"object": cfg.sim.object.name, "seed": 0, "clock": opts.clock.as_str(),
               "pattern": format!("{:?}", args.profile.pattern).to_lowercase(),
               "amplitude_fraction": args.profile.amplitude, "period_s": args.profile.period}),
        json!({
            "kind": "track",
            "joints": chain.joint_names,
            "samples": obs.samples,
            "rms_velocity_error": rms,
            "max_velocity_error": &obs.max_abs[..n],
            "rms_tolerance": tol,
            "tracked": tracked,
            "max_position_limit_violation": obs.max_position_violation,
            "plan_stopped_at_s": kill_at,
            "bridge_killed_at_s": bridge_kill_at,
            "safe_stop_after_bridge_kill_s": bridge_kill_at.zip(obs.safe_stop_at).map(|(k, s)| s - k),
            "zero_command_after_bridge_kill_s": bridge_kill_at.zip(obs.zero_command_at).map(|(k, z)| z - k),
            "state_max_age_s": cfg.tracker.state_max_age_s,
            "new_world_at_s": obs.world_start_ns.map(|w| w as f64 * 1e-9),
            "commands_on_older_world_plans": obs.old_world_commands,
            "bridge_restarts": outcome.roles.first().map(|r| r.3),
            "tracker_killed_at_s": tracker_kill_at,
            "at_rest_after_tracker_kill_s": tracker_kill_at.map(rest_after),
            "command_timeout_s": cfg.sim.command_timeout_s,
            "at_rest_after_plan_stop_s": stopped_after,
            "last_joint_to_rest": chain.joint_names.get(obs.last_moving_joint),
            "safe_stop_after_plan_stop_s": kill_at.zip(obs.safe_stop_at).map(|(k, s)| s - k),
            "zero_command_after_safe_stop_s": obs.safe_stop_at.zip(obs.zero_command_at).map(|(s, z)| z - s),
            "at_rest_after_safe_stop_s": obs.safe_stop_at.zip(stopped_after.zip(kill_at)).map(|(s, (a, k))| (k + a - s).max(0.0)),
            "ramp_time_s": ramp,
            "plan_max_age_s": cfg.tracker.plan_max_age_s,
        }),
        json!({"model": "scripted", "plans_seen_by_launcher": outcome.plans_seen}),
        &outcome,
        &opts.run_dir,
    );
    crate::report::write(&args.common.report_path(&opts.run_dir), &report)?;
    let (worst_joint, worst_ratio) =
        rms.iter()
            .zip(&tol)
            .map(|(e, t)| e / t)
            .enumerate()
            .fold(
                (0, 0.0),
                |best, (j, r)| if r > best.1 { (j, r) } else { best },
            );
    eprintln!(
        "sim track: {} — {:.1} s simulated in {:.1} s; worst joint {} at {:.0}% of its RMS velocity tolerance ({:.4} of {:.4}); max velocity ratio {:.3}; report {}",
        if ok { "OK" } else { "FAILED" },
        outcome.sim_seconds,
        outcome.wall_seconds,
        chain.joint_names[worst_joint],
        worst_ratio * 100.0,
        rms[worst_joint],
        tol[worst_joint],
        t.max_velocity_ratio,
        args.common.report_path(&opts.run_dir).display()
    );
    Ok(if ok { 0 } else { 1 })
}
