//! `pathwise plan publish`: scripted plans over the controller's plan service, for bring-up
//! without the planner.

use pathwise_shared::clock::{monotonic_ns, ClockMode};
use pathwise_shared::config::{config_path, PathwiseConfig};
use pathwise_shared::ipc;
use pathwise_shared::services::{ServiceNames, DEFAULT_PREFIX};
use pathwise_shared::{Header, Plan, RobotState, MAX_KNOTS};
use std::path::PathBuf;
use std::sync::atomic::Ordering;
use std::time::Duration;

/// The scripted velocity profile.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum Pattern {
    /// u(t) = a sin(2 pi t / period).
    Sine,
    /// A square wave: +a for the first half of each period, -a for the second.
    Step,
    /// Zero velocity: hold the current configuration.
    Hold,
}

/// The scripted velocity profile (shared by `plan publish` and `sim track`).
#[derive(Debug, Clone, clap::Args)]
pub struct ProfileArgs {
    /// Velocity profile.
    #[arg(long, value_enum, default_value = "sine")]
    pub pattern: Pattern,
    /// Amplitude as a fraction of each joint's velocity limit (0..=1).
    #[arg(long, default_value_t = 0.15)]
    pub amplitude: f64,
    /// Period of the profile (s).
    #[arg(long, default_value_t = 2.0)]
    pub period: f64,
}

impl ProfileArgs {
    /// The same profile as `plan publish` flags.
    pub fn to_flags(&self) -> Vec<String> {
        vec![
            "--pattern".into(),
            format!("{:?}", self.pattern).to_lowercase(),
            "--amplitude".into(),
            self.amplitude.to_string(),
            "--period".into(),
            self.period.to_string(),
        ]
    }
}

/// Arguments of `pathwise plan publish`.
#[derive(Debug, Clone, clap::Args)]
pub struct PlanPublishArgs {
    /// Service prefix.
    #[arg(long, default_value = DEFAULT_PREFIX, env = "PATHWISE_PREFIX")]
    pub prefix: String,
    /// Configuration file (for the robot model).
    #[arg(long)]
    pub config: Option<PathBuf>,
    /// The scripted profile.
    #[command(flatten)]
    pub profile: ProfileArgs,
    /// Joints to move (indices, comma-separated); default all.
    #[arg(long, value_delimiter = ',')]
    pub joints: Option<Vec<usize>>,
    /// Plans per second of the clock.
    #[arg(long, default_value_t = 50.0)]
    pub rate: f64,
    /// Horizon of each plan (s).
    #[arg(long, default_value_t = 1.0)]
    pub horizon: f64,
    /// Knot spacing (s).
    #[arg(long, default_value_t = 0.01)]
    pub knot_dt: f64,
    /// Clock: sim (follow the bridge's state stamps) or realtime.
    #[arg(long)]
    pub clock: Option<ClockMode>,
    /// Stop after this many seconds of the clock.
    #[arg(long)]
    pub seconds: Option<f64>,
}

/// The scripted reference of `pattern` for joint velocity limit `vmax` at time `t` (s).
pub fn pattern_value(pattern: Pattern, amplitude: f64, period: f64, vmax: f64, t: f64) -> f64 {
    let a = amplitude * vmax;
    match pattern {
        Pattern::Sine => a * (2.0 * std::f64::consts::PI * t / period).sin(),
        Pattern::Step => {
            if t.rem_euclid(period) < period / 2.0 {
                a
            } else {
                -a
            }
        }
        Pattern::Hold => 0.0,
    }
}

/// Runs the plan tool; returns the number of plans published.
pub fn run(args: &PlanPublishArgs) -> Result<u64, Box<dyn std::error::Error>> {
    let bad = |flag: &str, v: f64, allowed: &str| -> Box<dyn std::error::Error> {
        format!("--{flag} = {v}, allowed: {allowed}").into()
    };
    if !(0.0..=1.0).contains(&args.profile.amplitude) {
        return Err(bad(
            "amplitude",
            args.profile.amplitude,
            "0 ..= 1 (fraction of the limit)",
        ));
    }
    if !(args.profile.period > 0.0 && args.profile.period.is_finite()) {
        return Err(bad("period", args.profile.period, "> 0"));
    }
    if !(args.rate > 0.0 && args.rate <= 1000.0) {
        return Err(bad("rate", args.rate, "0 < rate <= 1000"));
    }
    let knots = (args.horizon / args.knot_dt).round() as usize + 1;
    if args.knot_dt.is_nan() || args.knot_dt <= 0.0 || !(2..=MAX_KNOTS).contains(&knots) {
        return Err(format!(
            "--horizon {} / --knot-dt {} gives {knots} knots, allowed 2 ..= {MAX_KNOTS}",
            args.horizon, args.knot_dt
        )
        .into());
    }
    let path = config_path(args.config.clone());
    let cfg = PathwiseConfig::load(path.as_deref())?;
    let desc = cfg.robot_description()?;
    let chain = cfg.robot_chain(&desc)?;
    let n = chain.dof();
    let joints: Vec<usize> = args.joints.clone().unwrap_or_else(|| (0..n).collect());
    if let Some(j) = joints.iter().find(|j| **j >= n) {
        return Err(format!("--joints: index {j} out of range, allowed 0 ..= {}", n - 1).into());
    }
    let clock = args.clock.unwrap_or(cfg.sim.clock);
    let names = ServiceNames::new(&args.prefix);
    let node = ipc::node("plan-tool")?;
    let publisher = ipc::sole_publisher::<Plan>(&node, &names.plan())?;
    let state_sub = ipc::latest_subscriber::<RobotState>(&node, &names.state())?;
    let stop = pathwise_shared::rt::termination_flag();
    let producer = ipc::new_producer_id();
    let period_ns = (1e9 / args.rate) as i64;
    let dt_ns = (args.knot_dt * 1e9).round() as i64;
    let mut plan = Plan {
        n_dof: n as u32,
        n_knots: knots as u32,
        dt_ns,
        ..Plan::default()
    };
    let mut t_start: Option<i64> = None;
    let mut next_ns = i64::MIN;
    let mut seq = 0u64;
    let mut state = RobotState::default();
    tracing::info!(
        "plan tool: {:?} on joints {joints:?}, amplitude {} of the limits, period {} s",
        args.profile.pattern,
        args.profile.amplitude,
        args.profile.period
    );
    while !stop.load(Ordering::Relaxed) {
        let now = match clock {
            ClockMode::Sim => {
                if let Some(s) = ipc::take_latest(&state_sub) {
                    state = s;
                }
                if state.header.seq == 0 {
                    std::thread::sleep(Duration::from_micros(200));
                    continue;
                }
                state.header.stamp_ns
            }
            ClockMode::Realtime => monotonic_ns(),
        };
        let t0 = *t_start.get_or_insert(now);
        if args.seconds.is_some_and(|s| (now - t0) as f64 * 1e-9 >= s) {
            break;
        }
        if now >= next_ns {
            seq += 1;
            plan.header = Header::new(seq, producer, now);
            plan.state_seq = state.header.seq;
            plan.t0_ns = now;
            for k in 0..knots {
                let t = (now - t0 + k as i64 * dt_ns) as f64 * 1e-9;
                plan.u[k] = [0.0; pathwise_shared::MAX_DOF];
                for &j in &joints {
                    plan.u[k][j] = pattern_value(
                        args.profile.pattern,
                        args.profile.amplitude,
                        args.profile.period,
                        chain.limits[j].velocity,
                        t,
                    );
                }
            }
            let _ = publisher.send_copy(plan);
            next_ns = if next_ns == i64::MIN {
                now + period_ns
            } else {
                next_ns + period_ns
            };
            if next_ns <= now {
                next_ns = now + period_ns;
            }
        }
        std::thread::sleep(Duration::from_micros(100));
    }
    tracing::info!("plan tool: {seq} plans published");
    Ok(seq)
}
