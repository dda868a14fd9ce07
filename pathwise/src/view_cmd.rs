//! `pathwise view`: a running stack (simulated or the deployed one) in Foxglove, live — the
//! robot's links on their transforms, the object at its measured configuration, the planner's
//! optimal tip path, states, commands and statistics — over the Foxglove WebSocket protocol,
//! and optionally recorded to an MCAP file at the same time.
//!
//! It only reads the stack's newest-value services (a subscriber like any other, never waited
//! for), runs at nice 10, and its server queues at most a bounded backlog per client, so a
//! slow or vanished viewer costs the tracker and the planner nothing.

use crate::recording::Recording;
use crate::scene::{LiveServer, RobotFrames, SceneLog, DEFAULT_ADDRESS};
use pathwise_shared::config::{config_path, PathwiseConfig};
use pathwise_shared::ipc;
use pathwise_shared::services::{ServiceNames, DEFAULT_PREFIX};
use pathwise_shared::{Command, Plan, PlannerStats, RobotState, TrackerStats};
use std::path::PathBuf;
use std::sync::atomic::Ordering;
use std::time::{Duration, Instant};

/// Arguments of `pathwise view`.
#[derive(Debug, Clone, clap::Args)]
pub struct ViewArgs {
    /// Service prefix of the stack (the installed units use `pathwise`).
    #[arg(long, default_value = DEFAULT_PREFIX, env = "PATHWISE_PREFIX")]
    pub prefix: String,
    /// Configuration file of the stack (its robot and object); default $PATHWISE_CONFIG,
    /// else the defaults.
    #[arg(long)]
    pub config: Option<PathBuf>,
    /// Where to serve (HOST:PORT). Loopback by default; another address is your choice to
    /// make (the protocol has no authentication).
    #[arg(long, default_value = DEFAULT_ADDRESS)]
    pub address: String,
    /// Also record what is served to this MCAP file (closed on Ctrl-C or SIGTERM).
    #[arg(long)]
    pub record: Option<PathBuf>,
    /// Seconds to wait for the stack's first state before giving up.
    #[arg(long, default_value_t = 3.0)]
    pub wait: f64,
}

/// Runs until SIGINT/SIGTERM; returns the exit code (1: no stack under the prefix).
pub fn run(args: &ViewArgs) -> Result<i32, String> {
    if !(args.wait.is_finite() && (0.0..=3600.0).contains(&args.wait)) {
        return Err(format!("--wait = {}, allowed: 0 ..= 3600 s", args.wait));
    }
    let cfg = PathwiseConfig::load(config_path(args.config.clone()).as_deref())
        .map_err(|e| e.to_string())?;
    let mut scene = SceneLog::new(RobotFrames::from_config(&cfg)?, cfg.sim.object.clone())?;
    // a viewer gives way to everything else on the robot PC
    // SAFETY: setpriority only reads its arguments
    if unsafe { libc::setpriority(libc::PRIO_PROCESS, 0, 10) } != 0 {
        tracing::warn!("view: cannot lower own priority (nice 10)");
    }
    let server = LiveServer::start(scene.context(), &args.address, "pathwise")?;
    let recording = match &args.record {
        Some(p) => Some(Recording::create(p, &scene)?),
        None => None,
    };
    let names = ServiceNames::new(&args.prefix);
    let node = ipc::node("view").map_err(|e| e.to_string())?;
    let err = |e: ipc::IpcError| e.to_string();
    let state_sub = ipc::latest_subscriber::<RobotState>(&node, &names.state()).map_err(err)?;
    let plan_sub = ipc::latest_subscriber::<Plan>(&node, &names.plan()).map_err(err)?;
    let cmd_sub = ipc::latest_subscriber::<Command>(&node, &names.command()).map_err(err)?;
    let mut obstacle_sources =
        pathwise_shared::obstacle_sources::ObstacleSources::open(&node, &names).map_err(err)?;
    let tracker_sub =
        ipc::latest_subscriber::<TrackerStats>(&node, &names.tracker_stats()).map_err(err)?;
    let planner_sub =
        ipc::latest_subscriber::<PlannerStats>(&node, &names.planner_stats()).map_err(err)?;
    eprintln!(
        "view: ws://{} serving the stack '{}' (Foxglove: Open connection -> Foxglove WebSocket)",
        server.address(),
        args.prefix
    );
    let stop = pathwise_shared::rt::termination_flag();
    // systemd (Type=notify): ready once a state from the bridge came in, watchdog per loop
    let mut notifier = pathwise_shared::sd_notify::Notifier::from_env();
    let started = Instant::now();
    let mut seen_state = false;
    while !stop.load(Ordering::Relaxed) {
        // each sample is taken once: what arrived since the last pass, the newest of it
        if let Some(s) = ipc::take_latest(&state_sub) {
            if !seen_state {
                notifier.ready("serving the stack in Foxglove");
            }
            seen_state = true;
            scene.state(&s);
        }
        if let Some(p) = ipc::take_latest(&plan_sub) {
            scene.plan(&p);
        }
        if let (true, _) = obstacle_sources.poll(scene.robot_base_xy()) {
            if let Some(o) = obstacle_sources.merged() {
                scene.obstacles(o);
            }
        }
        if let Some(c) = ipc::take_latest(&cmd_sub) {
            scene.command(&c);
        }
        if let Some(s) = ipc::take_latest(&tracker_sub) {
            scene.tracker_stats(&s);
        }
        if let Some(s) = ipc::take_latest(&planner_sub) {
            scene.planner_stats(&s);
        }
        if !seen_state && started.elapsed().as_secs_f64() > args.wait {
            eprintln!(
                "view: no stack under prefix '{}' (no robot state within {} s); is it running?",
                args.prefix, args.wait
            );
            return Ok(1);
        }
        notifier.watchdog();
        // the state at 1 kHz is logged at most at 200 Hz: sampling at 500 Hz sees each slot
        std::thread::sleep(Duration::from_millis(2));
    }
    if let Some(r) = recording {
        let path = r.finish()?;
        eprintln!(
            "view: recorded {} messages to {}",
            scene.messages(),
            path.display()
        );
    }
    Ok(0)
}
