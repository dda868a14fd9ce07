//! The hwbridge process: the hardware clocks the loop (one cycle per arm state, 1 kHz on the
//! Panda); each cycle publishes the state, takes the newest command, checks it
//! ([`CommandGate`]) and sends it. The loop never waits for the tracker: a missing or late
//! command is answered with the hold, never with an old command.

use crate::command_gate::{CommandGate, GateParams};
use crate::cycle::BridgeLoop;
use crate::hardware::{HardwareInterface, HeldBase, RoyalPandaHardware, StartError, BASE_DOF};
use crate::obstacle_feed::{ObstacleFeed, PoseSource};
use pathwise_shared::clock::ClockMode;
use pathwise_shared::config::{BaseDriverKind, ConfigError, PathwiseConfig};
use pathwise_shared::ipc::{self, IpcError};
use pathwise_shared::model::{ModelError, SerialChain};
use pathwise_shared::process::{ProcessArgs, ProcessSetup};
use pathwise_shared::MAX_DOF;
use serde::Serialize;
use std::path::PathBuf;
use std::sync::atomic::Ordering;

/// Command-line arguments of the hwbridge process.
#[derive(Debug, Clone, clap::Args)]
pub struct HwbridgeArgs {
    /// Prefix, configuration, clock (realtime only), statistics file.
    #[command(flatten)]
    pub process: ProcessArgs,
    /// Stop after this many seconds (default: until SIGINT/SIGTERM or the hardware is lost).
    #[arg(long)]
    pub seconds: Option<f64>,
    /// The arm's FCI address, `host[:port]` (overrides `hardware.arm_address`).
    #[arg(long)]
    pub arm_address: Option<String>,
}

/// Why the bridge could not run.
#[derive(Debug, thiserror::Error)]
pub enum HwbridgeError {
    /// Bad configuration or flags (exit code 2).
    #[error(transparent)]
    Config(#[from] ConfigError),
    /// The robot model does not fit (exit code 2).
    #[error(transparent)]
    Model(#[from] ModelError),
    /// The hardware could not be brought up (exit code 1; systemd restarts the unit).
    #[error(transparent)]
    Start(#[from] StartError),
    /// Shared memory, or another bridge runs.
    #[error(transparent)]
    Ipc(#[from] IpcError),
    /// Writing the statistics failed.
    #[error("cannot write {0}: {1}")]
    Stats(PathBuf, String),
}

impl HwbridgeError {
    /// Process exit code: 2 for bad input, 1 otherwise.
    pub fn exit_code(&self) -> i32 {
        match self {
            Self::Config(_) | Self::Model(_) => 2,
            _ => 1,
        }
    }
}

/// What the bridge measured, written at exit.
#[derive(Debug, Clone, Default, Serialize, serde::Deserialize)]
pub struct HwbridgeSummary {
    /// The hardware driven.
    pub hardware: String,
    /// Hardware cycles (states published).
    pub cycles: u64,
    /// Seconds from the first state to the last.
    pub seconds: f64,
    /// Cycles in which the hold was sent instead of a command.
    pub watchdog_cycles: u64,
    /// Times the hold engaged after commands had come.
    pub watchdog_stops: u64,
    /// Values beyond a limit the bridge clamped (the tracker never sends any).
    pub clamped_values: u64,
    /// Base velocity commands the base could not carry out (`hardware.base = "none"`).
    pub dropped_base_commands: u64,
    /// Why the run ended early: the hardware failed (the process exits 1).
    pub hardware_lost: Option<String>,
    /// States published with an object configuration older than 100 ms (motion capture lost
    /// the handle); the last value was sent.
    pub stale_object_states: u64,
    /// The object's configuration in the last state (0 without motion capture).
    pub object_final: f64,
    /// Largest |measured joint velocity| / limit.
    pub max_measured_velocity_ratio: f64,
    /// Largest distance beyond a position limit (rad or m).
    pub max_position_limit_violation: f64,
    /// Time from a state's arrival to its command going out (us): median, 99th percentile.
    pub cycle_us_p50: f64,
    /// See `cycle_us_p50`.
    pub cycle_us_p99: f64,
    /// See `cycle_us_p50`.
    pub cycle_us_max: f64,
    /// Longest time between two consecutive states (us): the hardware's period plus any
    /// stall of this process (the Panda aborts after a few missed milliseconds).
    pub max_state_gap_us: f64,
    /// Obstacle messages published (`[[scene.obstacle]]`, configured or tracked).
    #[serde(default)]
    pub obstacle_messages: u64,
    /// Every configured obstacle as last published.
    #[serde(default)]
    pub obstacles: Vec<crate::obstacle_feed::PublishedObstacle>,
}

/// Runs the bridge until SIGINT/SIGTERM, `--seconds`, or the hardware fails.
pub fn run(args: &HwbridgeArgs) -> Result<HwbridgeSummary, HwbridgeError> {
    let ProcessSetup {
        config: cfg,
        file,
        names,
        ..
    } = args.process.setup()?;
    if args.process.clock == Some(ClockMode::Sim) {
        return Err(ConfigError::invalid(
            std::path::Path::new("command line"),
            "--clock",
            "sim",
            "realtime (the hardware is the clock; use simbridge for simulated time)",
        )
        .into());
    }
    let desc = cfg.robot_description()?;
    let chain = cfg.robot_chain(&desc)?;
    let n = chain.dof();
    let mut velocity_joint = [false; MAX_DOF];
    for (j, name) in chain.joint_names.iter().enumerate() {
        velocity_joint[j] = cfg.robot.velocity_joints.contains(name);
    }
    let gate_params = GateParams {
        n,
        velocity_joint,
        limits: chain.limits.clone(),
        timeout_ns: (cfg.hardware.command_timeout_s * 1e9) as i64,
        hold_damping: cfg.hardware.hold_damping,
        torque_rate_limit: cfg.hardware.torque_rate_limit,
    };
    // ports and buffers first: once the arm's torque control runs it needs a command every
    // millisecond, and touching megabytes of statistics buffer takes tens of them
    let node = ipc::node("hwbridge")?;
    let topics = ObstacleFeed::topics(&cfg.scene);
    let poses = if topics.is_empty() {
        None
    } else {
        Some(tracked_poses(&topics)?)
    };
    let feed = ObstacleFeed::open(&node, &names, &cfg.scene, poses)?;
    if let Some(f) = &feed {
        tracing::info!("hwbridge: publishing {}", f.describe());
    }
    let mut lp =
        BridgeLoop::open(&node, &names, CommandGate::new(gate_params))?.with_obstacles(feed);
    let stop = pathwise_shared::rt::termination_flag();
    let limit_ns = args.seconds.map(|s| (s * 1e9) as i64);
    let address = args
        .arm_address
        .clone()
        .unwrap_or_else(|| cfg.hardware.arm_address.clone());
    // memory locked and the core pinned before the arm runs; the FIFO priority again after
    // connecting, which (in libfranka's manner) asks for the highest
    let hw_cfg = &cfg.hardware;
    pathwise_shared::rt::make_realtime(hw_cfg.rt_priority, hw_cfg.core);
    let mut hw = connect(&cfg, &chain, &address)?;
    if hw_cfg.rt_priority > 0 {
        pathwise_shared::rt::set_fifo_priority(hw_cfg.rt_priority);
    }
    let description = hw.describe();
    tracing::info!(
        "hwbridge: {description}; {n} joints, command deadline {} ms (config {}, prefix '{}')",
        cfg.hardware.command_timeout_s * 1e3,
        file.display(),
        args.process.prefix
    );
    let mut summary = HwbridgeSummary {
        hardware: description,
        ..HwbridgeSummary::default()
    };
    let mut outcome = Ok(());
    while !stop.load(Ordering::Relaxed) {
        match lp.cycle(&mut hw, &chain, &mut summary) {
            Ok(()) if limit_ns.is_some_and(|l| (summary.seconds * 1e9) as i64 >= l) => break,
            Ok(()) => {}
            Err(e) => {
                outcome = Err(e);
                break;
            }
        }
    }
    lp.finish(&mut summary);
    if let Some(f) = lp.obstacles() {
        summary.obstacle_messages = f.messages;
        summary.obstacles = f.published();
    }
    hw.safe_stop();
    summary.dropped_base_commands = hw.dropped_base_commands();
    summary.stale_object_states = hw.stale_object_states();
    if let Err(e) = outcome {
        tracing::error!(
            "hwbridge: {e}; base stopped, arm motion ended; exiting 1 (systemd restarts the unit)"
        );
        summary.hardware_lost = Some(e.to_string());
    }
    if let Some(p) = &args.process.stats {
        std::fs::write(
            p,
            serde_json::to_string_pretty(&summary).expect("serialises"),
        )
        .map_err(|e| HwbridgeError::Stats(p.clone(), e.to_string()))?;
    }
    tracing::info!(
        "hwbridge: {} cycles in {:.2} s (p50 {:.0} us state-to-command), {} watchdog stops, {} clamped",
        summary.cycles,
        summary.seconds,
        summary.cycle_us_p50,
        summary.watchdog_stops,
        summary.clamped_values
    );
    Ok(summary)
}

/// Brings up the configured hardware: the arm's driver (franka-rs) at `address` and the base.
pub fn connect(
    cfg: &PathwiseConfig,
    chain: &SerialChain,
    address: &str,
) -> Result<RoyalPandaHardware, HwbridgeError> {
    let base = match cfg.hardware.base {
        BaseDriverKind::None => {
            let mut q = [0.0; BASE_DOF];
            let mut k = 0;
            for (j, name) in chain.joint_names.iter().enumerate() {
                if cfg.robot.velocity_joints.contains(name) && k < BASE_DOF {
                    q[k] = cfg.robot.start_q.get(j).copied().unwrap_or(0.0);
                    k += 1;
                }
            }
            Box::new(HeldBase::new(q))
        }
        BaseDriverKind::Ros2 => base_ros2(cfg)?,
    };
    let arm = arm_driver(address)?;
    let hw = RoyalPandaHardware::new(&chain.joint_names, &cfg.robot.velocity_joints, arm, base)?;
    Ok(match &cfg.hardware.object_mocap_topic {
        Some(topic) => hw.with_object(object_mocap(cfg, topic)?),
        None => hw,
    })
}

#[cfg(feature = "ros2")]
fn base_ros2(cfg: &PathwiseConfig) -> Result<Box<dyn crate::hardware::BaseDriver>, StartError> {
    Ok(Box::new(crate::hardware::Ros2Base::start(&cfg.hardware)?))
}

#[cfg(feature = "ros2")]
fn tracked_poses(topics: &[String]) -> Result<Box<dyn PoseSource>, StartError> {
    Ok(Box::new(crate::hardware::Ros2Poses::start(topics)?))
}

#[cfg(not(feature = "ros2"))]
fn tracked_poses(topics: &[String]) -> Result<Box<dyn PoseSource>, StartError> {
    Err(StartError {
        device: "obstacle motion capture",
        address: topics.join(", "),
        reason: "scene.obstacle[..].mocap_topic needs hwbridge built with the `ros2` feature"
            .into(),
    })
}

#[cfg(feature = "ros2")]
fn object_mocap(
    cfg: &PathwiseConfig,
    topic: &str,
) -> Result<Box<dyn crate::hardware::ObjectSource>, StartError> {
    Ok(Box::new(crate::hardware::Ros2Object::start(
        topic,
        &cfg.sim.object,
        cfg.hardware.base_start_timeout_s,
    )?))
}

#[cfg(not(feature = "ros2"))]
fn object_mocap(
    _cfg: &PathwiseConfig,
    topic: &str,
) -> Result<Box<dyn crate::hardware::ObjectSource>, StartError> {
    Err(StartError {
        device: "object motion capture",
        address: topic.to_string(),
        reason: "needs hwbridge built with the `ros2` feature".into(),
    })
}

#[cfg(not(feature = "ros2"))]
fn base_ros2(cfg: &PathwiseConfig) -> Result<Box<dyn crate::hardware::BaseDriver>, StartError> {
    Err(StartError {
        device: "base",
        address: cfg.hardware.base_cmd_vel_topic.clone(),
        reason: "hardware.base = \"ros2\" needs hwbridge built with the `ros2` feature \
                 (cargo build --release --features ros2)"
            .into(),
    })
}

#[cfg(feature = "franka")]
fn arm_driver(address: &str) -> Result<Box<dyn crate::hardware::ArmDriver>, StartError> {
    Ok(Box::new(crate::hardware::FrankaArm::connect(address)?))
}

#[cfg(not(feature = "franka"))]
fn arm_driver(address: &str) -> Result<Box<dyn crate::hardware::ArmDriver>, StartError> {
    Err(StartError {
        device: "arm",
        address: address.to_string(),
        reason: "this hwbridge was built without the `franka` feature (no arm driver)".into(),
    })
}

/// Raises the summary's largest measured velocity ratio and position-limit violation.
pub(crate) fn track_safety(
    chain: &SerialChain,
    s: &pathwise_shared::RobotState,
    summary: &mut HwbridgeSummary,
) {
    for (j, lim) in chain.limits.iter().enumerate() {
        if lim.velocity > 0.0 {
            summary.max_measured_velocity_ratio = summary
                .max_measured_velocity_ratio
                .max(s.qdot[j].abs() / lim.velocity);
        }
        let beyond = (s.q[j] - lim.upper).max(lim.lower - s.q[j]).max(0.0);
        summary.max_position_limit_violation = summary.max_position_limit_violation.max(beyond);
    }
}
