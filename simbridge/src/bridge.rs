//! The simbridge process: steps the world at 1 kHz, applies the tracker's commands the way the
//! robot takes them, publishes state (and so, in simulated-clock mode, the clock).
//!
//! Simulated clock: lock-step. The bridge publishes the state of step k and waits (up to
//! `sim.lockstep_wait_s` of wall time) for the tracker's command answering it, then steps.
//! Simulated time therefore advances only as fast as the stack keeps up, which makes a run
//! independent of machine load. Before the first command the clock does not advance at all;
//! once the tracker misses a deadline it is considered absent and the clock runs free (the
//! watchdog holds the robot) until it answers again.
//!
//! Watchdog: a command older than `sim.command_timeout_s` of the clock is not applied; the
//! base gets zero velocity and the arm is damped to rest (as the Panda's reflex would stop it).

use crate::obstacle_monitor::{ObstacleMonitor, ObstacleReport};
use crate::self_contact_monitor::{SelfContactMonitor, SelfContactReport};
use crate::world::{AnyWorld, WorldError};
use iceoryx2::port::update_connections::UpdateConnections;
use pathwise_shared::clock::{monotonic_ns, sleep_until_ns, ClockMode};
use pathwise_shared::config::ConfigError;
use pathwise_shared::ipc::{self, IpcError};
use pathwise_shared::process::{ProcessArgs, ProcessSetup};
use pathwise_shared::{Command, Disturbance, Header, ObstacleStates, Plan, RobotState, MAX_DOF};
use serde::Serialize;
use std::collections::BTreeMap;
use std::path::PathBuf;
use std::sync::atomic::Ordering;
use std::time::Duration;

/// Longest planning period a plan may announce (`Plan::next_plan_ns`) for the gate to honour.
const MAX_PLANNING_PERIOD_NS: i64 = 1_000_000_000;
/// Poll interval while the clock is held for the planner (a planner iteration takes
/// milliseconds; polling faster would only take CPU from it).
const GATE_POLL: Duration = Duration::from_micros(100);
/// Wall time the clock waits for the planner's plan of a period before running on.
const PLANNER_WAIT_NS: i64 = 2_000_000_000;
/// Wall time an absent tracker is given per step to answer and rejoin lock-step.
const ABSENT_WAIT_NS: i64 = 2_000_000;

/// Command-line arguments of the bridge process.
#[derive(Debug, Clone, clap::Args)]
pub struct SimbridgeArgs {
    /// Prefix, configuration, clock, statistics file.
    #[command(flatten)]
    pub process: ProcessArgs,
    /// Stop after this many seconds of simulated time.
    #[arg(long)]
    pub seconds: Option<f64>,
    /// Simulated clock only: hold the clock until the planner has published a plan computed
    /// at most this many seconds ago (its planning period), so the planner's rate in simulated
    /// time does not depend on machine load. Off by default (scripted plans).
    #[arg(long)]
    pub planner_gate: Option<f64>,
    /// Simulated clock only: the time (s) the clock starts at, so that a bridge restarted
    /// after a crash continues the clock of the one it replaces (the stack's other processes
    /// never see time run backwards). The world itself starts afresh.
    #[arg(long, default_value_t = 0.0)]
    pub clock_start: f64,
}

/// Why the bridge could not run.
#[derive(Debug, thiserror::Error)]
pub enum SimbridgeError {
    /// Bad configuration (exit code 2).
    #[error(transparent)]
    Config(#[from] ConfigError),
    /// Bad robot model or a configuration that does not fit it (exit code 2).
    #[error(transparent)]
    World(#[from] WorldError),
    /// Shared memory, or another bridge runs.
    #[error(transparent)]
    Ipc(#[from] IpcError),
    /// Writing the statistics failed.
    #[error("cannot write {0}: {1}")]
    Stats(PathBuf, String),
}

impl SimbridgeError {
    /// Process exit code: 2 for bad input, 1 otherwise.
    pub fn exit_code(&self) -> i32 {
        match self {
            Self::Config(_) | Self::World(_) => 2,
            _ => 1,
        }
    }
}

/// What the bridge measured, written at exit.
#[derive(Debug, Clone, Default, Serialize, serde::Deserialize)]
pub struct BridgeSummary {
    /// Physics steps taken.
    pub steps: u64,
    /// Simulated seconds.
    pub sim_seconds: f64,
    /// Steps taken without a fresh command (watchdog hold).
    pub watchdog_steps: u64,
    /// Times the watchdog engaged.
    pub watchdog_stops: u64,
    /// Largest |measured joint velocity| / limit over the run.
    pub max_measured_velocity_ratio: f64,
    /// Joint (0-based, base x y yaw first) of `max_measured_velocity_ratio`.
    #[serde(default)]
    pub max_measured_velocity_joint: usize,
    /// Simulated time (s from the start) of `max_measured_velocity_ratio`.
    #[serde(default)]
    pub max_measured_velocity_at_s: f64,
    /// Largest distance beyond a position limit over the run (rad or m; 0 when never).
    pub max_position_limit_violation: f64,
    /// Final object configuration.
    pub object_final: f64,
    /// Disturbances applied.
    #[serde(default)]
    pub pushes: u64,
    /// Planning periods the lock-step clock gave up waiting for the planner's plan (2 s each)
    /// and ran on without it.
    #[serde(default)]
    pub planner_missed_periods: u64,
    /// Median physics step time (us).
    pub step_us_p50: f64,
    /// Seconds each robot link touched each part of the object ("panel", "handle",
    /// "standoff"); pairs that never touched are left out. Which links besides the hand met
    /// the object, and where.
    #[serde(default)]
    pub link_contact_s: BTreeMap<String, BTreeMap<String, f64>>,
    /// The links' clearance from the scene's obstacles and their contacts with them (none
    /// without obstacles).
    #[serde(default)]
    pub obstacles: Option<ObstacleReport>,
    /// The links' clearance from each other and their contacts (none: fewer than two links
    /// with collision shapes).
    #[serde(default)]
    pub self_contacts: Option<SelfContactReport>,
    /// The loop ran under SCHED_FIFO (`sim.rt_priority`, realtime clock only).
    #[serde(default)]
    pub sched_fifo: bool,
}

/// Runs the bridge until SIGINT/SIGTERM or `--seconds` of simulated time.
pub fn run(args: &SimbridgeArgs) -> Result<BridgeSummary, SimbridgeError> {
    let ProcessSetup {
        config: cfg,
        clock,
        names,
        ..
    } = args.process.setup()?;
    let mut world = AnyWorld::new(&cfg)?;
    let node = ipc::node("simbridge")?;
    let state_pub = ipc::sole_publisher::<RobotState>(&node, &names.state())?;
    let cmd_sub = ipc::latest_subscriber::<Command>(&node, &names.command())?;
    let plan_sub = ipc::latest_subscriber::<Plan>(&node, &names.plan())?;
    let push_sub = ipc::latest_subscriber::<Disturbance>(&node, &names.disturbance())?;
    let obstacle_pub = ipc::sole_publisher::<ObstacleStates>(&node, &names.obstacles())?;
    let desc = cfg.robot_description().map_err(WorldError::from)?;
    let mut monitor = ObstacleMonitor::new(&desc, world.chain(), &cfg.scene);
    let mut self_monitor = SelfContactMonitor::new(&desc, world.chain());
    // the links' poses of each step, placed once for both monitors
    let mut link_poses = Vec::with_capacity(world.chain().elements.len());
    let mut last_push = (0u64, 0u64);
    let gate_ns = args
        .planner_gate
        .filter(|_| clock == ClockMode::Sim)
        .map(|g| (g * 1e9).round() as i64);
    let mut newest_plan_due: Option<i64> = None;
    // the newest plan received, named in every state so the tracker answers it with that one
    let mut newest_plan = Header::default();
    let mut planner_present = false;
    let stop = pathwise_shared::rt::termination_flag();
    let producer = ipc::new_producer_id();
    let dt_ns = (cfg.sim.dt * 1e9).round() as i64;
    let timeout_ns = (cfg.sim.command_timeout_s * 1e9) as i64;
    let wait_ns = (cfg.sim.lockstep_wait_s * 1e9) as i64;
    let limit_ns = args.seconds.map(|s| (s * 1e9) as i64);
    let n = world.dof();
    tracing::info!(
        "simbridge: {} joints, {:?} model, object '{}', dt {} s, {} clock (prefix '{}')",
        n,
        cfg.sim.model,
        cfg.sim.object.name,
        cfg.sim.dt,
        clock.as_str(),
        args.process.prefix
    );
    let mut state = RobotState::default();
    let mut cmd = Command::default();
    let mut have_cmd = false;
    let mut cmd_producer = 0u64;
    let mut summary = BridgeSummary::default();
    let mut step_us: Vec<f64> = pathwise_shared::rt::prefaulted_vec(1 << 16);
    let mut tracker_present = false;
    // steps each link with colliders touched the object (sized before the loop)
    let parts = world.object_parts().len();
    let mut touching = vec![false; world.contact_links().len() * parts];
    let mut touching_steps = vec![0u64; touching.len()];
    let mut in_watchdog = false;
    // on the realtime clock the world keeps its rate as the robot's hardware would
    if clock == ClockMode::Realtime && cfg.sim.rt_priority > 0 {
        summary.sched_fifo =
            pathwise_shared::rt::make_realtime(cfg.sim.rt_priority, cfg.sim.core).fifo;
    }
    let t_start = monotonic_ns();
    if !(args.clock_start.is_finite() && args.clock_start >= 0.0) {
        return Err(SimbridgeError::Config(ConfigError::invalid(
            std::path::Path::new("command line"),
            "--clock-start",
            args.clock_start,
            "a number of seconds >= 0",
        )));
    }
    let clock_start_ns = (args.clock_start * 1e9).round() as i64;
    let mut t_ns: i64 = if clock == ClockMode::Sim {
        clock_start_ns
    } else {
        t_start
    };
    let mut seq = 0u64;
    let mut next_wall = t_start + dt_ns;
    let (mut velocity, mut effort) = ([0.0; MAX_DOF], [0.0; MAX_DOF]);
    // systemd (Type=notify): ready once the first state is out, watchdog fed by this loop
    let mut notifier = pathwise_shared::sd_notify::Notifier::from_env();
    while !stop.load(Ordering::Relaxed) {
        // publish the state of this step
        seq += 1;
        world.read_state(&mut state);
        state.header = Header::new(seq, producer, t_ns);
        state.watchdog_stop = u32::from(in_watchdog);
        state.watchdog_stops = summary.watchdog_stops as u32;
        state.pid = std::process::id();
        state.started_wall_ns = pathwise_shared::clock::process_started_ns();
        state.plan_lockstep = u32::from(gate_ns.is_some());
        state.plan = newest_plan;
        state.wall_ns = monotonic_ns();
        let _ = state_pub.send_copy(state);
        let run_s = summary.steps as f64 * cfg.sim.dt;
        if monitor.is_some() || self_monitor.is_some() {
            world.chain().link_poses(&state.q[..n], &mut link_poses);
        }
        if let Some(m) = monitor.as_mut() {
            // the obstacles where the world has them now, for the planner and the report
            let _ = obstacle_pub.send_copy(ObstacleStates::from_scene(
                &cfg.scene,
                run_s,
                Header::new(seq, producer, t_ns),
            ));
            m.observe(&link_poses, run_s);
        }
        if let Some(m) = self_monitor.as_mut() {
            m.observe(&link_poses, run_s);
        }
        notifier.ready("publishing state");
        notifier.watchdog();
        let origin = if clock == ClockMode::Sim {
            clock_start_ns
        } else {
            t_start
        };
        track_safety(&world, &state, (t_ns - origin) as f64 * 1e-9, &mut summary);
        if limit_ns.is_some_and(|l| t_ns - origin >= l) {
            break;
        }
        // get the command for it
        match clock {
            ClockMode::Sim => {
                // present: wait up to lockstep_wait; absent (it missed a deadline): give it a
                // short chance each step to rejoin; never started: wait for it
                let patience = if tracker_present {
                    wait_ns
                } else {
                    ABSENT_WAIT_NS
                };
                let deadline = monotonic_ns() + patience;
                let mut polls = 0u32;
                loop {
                    polls += 1;
                    if polls.is_multiple_of(64) {
                        // deliver the history (this state) to subscribers that joined late
                        let _ = state_pub.update_connections();
                    }
                    if let Some(c) = ipc::take_latest(&cmd_sub) {
                        cmd = c;
                        have_cmd = true;
                    }
                    if have_cmd && cmd.state_seq == seq {
                        if !tracker_present {
                            tracing::info!("simbridge: tracker in lock-step");
                        }
                        tracker_present = true;
                        break;
                    }
                    if stop.load(Ordering::Relaxed) {
                        break;
                    }
                    if have_cmd && monotonic_ns() > deadline {
                        if tracker_present {
                            tracing::warn!(
                                "simbridge: tracker missed its deadline; clock runs on without it"
                            );
                        }
                        tracker_present = false;
                        break;
                    }
                    std::thread::sleep(Duration::from_micros(10));
                }
            }
            ClockMode::Realtime => {
                if let Some(c) = ipc::take_latest(&cmd_sub) {
                    cmd = c;
                    have_cmd = true;
                }
            }
        }
        if have_cmd && cmd.header.producer_id != cmd_producer {
            if cmd_producer != 0 {
                tracing::info!("simbridge: a new tracker instance is commanding");
            }
            cmd_producer = cmd.header.producer_id;
        }
        // watchdog: never act on an old (or absent) command
        let fresh = have_cmd && t_ns - cmd.header.stamp_ns <= timeout_ns && cmd.n_dof as usize == n;
        if fresh {
            velocity[..n].copy_from_slice(&cmd.velocity[..n]);
            effort[..n].copy_from_slice(&cmd.effort[..n]);
            if in_watchdog {
                tracing::info!("simbridge: commands fresh again; watchdog released");
            }
            in_watchdog = false;
        } else {
            if !in_watchdog && have_cmd {
                tracing::warn!("simbridge: command stale; watchdog stops the robot");
                summary.watchdog_stops += 1;
            }
            in_watchdog = have_cmd || in_watchdog;
            summary.watchdog_steps += 1;
            velocity[..n].fill(0.0);
            effort[..n].fill(0.0);
        }
        world.set_hold((!fresh).then_some(cfg.sim.hold_damping));
        if let Some(gate) = gate_ns {
            // hold the clock until the plan of this planning period is out
            let deadline = monotonic_ns() + PLANNER_WAIT_NS;
            let mut gate_polls = 0u32;
            loop {
                if let Some(p) = ipc::take_latest(&plan_sub) {
                    newest_plan = p.header;
                    // the clock may run to the time the planner says its next plan is due
                    // (a slowed planner says later), else one gate period past this plan
                    let due = if p.next_plan_ns > p.header.stamp_ns {
                        p.next_plan_ns
                            .min(p.header.stamp_ns + MAX_PLANNING_PERIOD_NS)
                    } else {
                        p.header.stamp_ns + gate
                    };
                    newest_plan_due = Some(due);
                    if !planner_present {
                        tracing::info!(
                            "simbridge: planner in lock-step (period {} ms)",
                            gate / 1_000_000
                        );
                    }
                    planner_present = true;
                }
                if stop.load(Ordering::Relaxed) {
                    break;
                }
                let Some(due) = newest_plan_due else {
                    // a planner is expected: the clock starts with its first plan
                    let _ = state_pub.update_connections();
                    std::thread::sleep(Duration::from_micros(50));
                    continue;
                };
                // run on until a state at or past the due time is out (the planner plans on
                // the first such state): a period that is not a multiple of the step would
                // otherwise hold the clock one step short of it, each period then waiting
                // out PLANNER_WAIT_NS (sim_rate_hz = 400 at dt 1 ms: 1.4 s simulated in 600 s)
                if t_ns < due {
                    break;
                }
                if !planner_present || monotonic_ns() > deadline {
                    if planner_present {
                        tracing::warn!(
                            "simbridge: planner missed its period; clock runs on without it"
                        );
                        summary.planner_missed_periods += 1;
                    }
                    planner_present = false;
                    break;
                }
                gate_polls += 1;
                if gate_polls.is_multiple_of(64) {
                    // deliver the current state to subscribers that joined late
                    let _ = state_pub.update_connections();
                }
                std::thread::sleep(GATE_POLL);
            }
        }
        if let Some(d) = ipc::take_latest(&push_sub) {
            let id = (d.header.producer_id, d.header.seq);
            let finite = d.force.iter().all(|f| f.is_finite() && f.abs() <= 1e4);
            if id != last_push && finite && d.duration_ns > 0 {
                last_push = id;
                let steps = (d.duration_ns / dt_ns.max(1)).max(1) as u64;
                tracing::info!(
                    "simbridge: pushing the hand with ({:.0}, {:.0}, {:.0}) N for {} steps",
                    d.force[0],
                    d.force[1],
                    d.force[2],
                    steps
                );
                summary.pushes += 1;
                world.push_hand(d.force, steps);
            } else if id != last_push {
                last_push = id;
                tracing::warn!(
                    "simbridge: rejected a disturbance (force {:?}, duration {} ns)",
                    d.force,
                    d.duration_ns
                );
            }
        }
        let t0 = monotonic_ns();
        {
            let _step = tracing::trace_span!("physics_step").entered();
            world.step(&velocity[..n], &effort[..n]);
        }
        if step_us.len() < step_us.capacity() {
            step_us.push((monotonic_ns() - t0) as f64 * 1e-3);
        }
        summary.steps += 1;
        touching.fill(false);
        world.links_touching_object(&mut touching);
        for (n, t) in touching_steps.iter_mut().zip(&touching) {
            *n += u64::from(*t);
        }
        match clock {
            ClockMode::Sim => t_ns += dt_ns,
            ClockMode::Realtime => {
                sleep_until_ns(next_wall);
                t_ns = monotonic_ns();
                next_wall += dt_ns;
                if t_ns > next_wall {
                    next_wall = t_ns + dt_ns;
                }
            }
        }
    }
    notifier.stopping();
    summary.sim_seconds = summary.steps as f64 * cfg.sim.dt;
    summary.object_final = state.object_q[0];
    for (i, n) in touching_steps.iter().enumerate().filter(|(_, n)| **n > 0) {
        let (link, part) = (
            &world.contact_links()[i / parts],
            world.object_parts()[i % parts],
        );
        // the two standoffs share a name: the longer of the two
        let seconds = summary
            .link_contact_s
            .entry(link.clone())
            .or_default()
            .entry(part.to_string())
            .or_insert(0.0);
        *seconds = seconds.max(*n as f64 * cfg.sim.dt);
    }
    summary.obstacles = monitor.as_ref().map(|m| m.report(cfg.sim.dt));
    summary.self_contacts = self_monitor.as_ref().map(|m| m.report(cfg.sim.dt));
    step_us.sort_by(f64::total_cmp);
    summary.step_us_p50 = step_us.get(step_us.len() / 2).copied().unwrap_or(0.0);
    if let Some(p) = &args.process.stats {
        std::fs::write(
            p,
            serde_json::to_string_pretty(&summary).expect("serialises"),
        )
        .map_err(|e| SimbridgeError::Stats(p.clone(), e.to_string()))?;
    }
    tracing::info!(
        "simbridge: {:.2} s simulated in {} steps (p50 {:.0} us/step); object at {:.3}",
        summary.sim_seconds,
        summary.steps,
        summary.step_us_p50,
        summary.object_final
    );
    Ok(summary)
}

fn track_safety(world: &AnyWorld, s: &RobotState, t_s: f64, summary: &mut BridgeSummary) {
    for (j, lim) in world.chain().limits.iter().enumerate() {
        let ratio = s.qdot[j].abs() / lim.velocity;
        if ratio > summary.max_measured_velocity_ratio {
            summary.max_measured_velocity_ratio = ratio;
            summary.max_measured_velocity_joint = j;
            summary.max_measured_velocity_at_s = t_s;
        }
        let beyond = (s.q[j] - lim.upper).max(lim.lower - s.q[j]).max(0.0);
        summary.max_position_limit_violation = summary.max_position_limit_violation.max(beyond);
    }
}
