//! The simulated stack as separate OS processes: start in order (bridge, tracker, planner),
//! monitor on the simulated clock with a live status line, inject faults, stop cleanly.

use crate::faults::{Fault, FaultKind};
use crate::recording::Recording;
use crate::scene::{LiveServer, RobotFrames, SceneLog};
use crate::supervisor::Role;
use pathwise_lowlevel::runner::TrackerSummary;
use pathwise_shared::clock::ClockMode;
use pathwise_shared::ipc::{self, LatestSubscriber};
use pathwise_shared::services::ServiceNames;
use pathwise_shared::{Command, Plan, PlannerStats, RobotState, TrackerStats};
use pathwise_simbridge::bridge::BridgeSummary;
use std::io::{IsTerminal, Write};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;
use std::time::{Duration, Instant};

/// Index of each role in start order.
const SIMBRIDGE: usize = 0;
const LOWLEVEL: usize = 1;
const CONTROLLER: usize = 2;

/// What every `sim` command shares.
#[derive(Debug, Clone)]
pub struct StackOptions {
    /// Service prefix of this run (unique per run unless given).
    pub prefix: String,
    /// Configuration file passed to every process.
    pub config: Option<PathBuf>,
    /// Clock.
    pub clock: ClockMode,
    /// Simulated seconds to run.
    pub seconds: f64,
    /// Folder for logs and statistics.
    pub run_dir: PathBuf,
    /// Faults to inject.
    pub faults: Vec<Fault>,
    /// Wall-clock limit for the whole run (s), against hangs.
    pub wall_limit_s: f64,
    /// Extra arguments for simbridge (e.g. `--planner-gate 0.01`).
    pub bridge_extra: Vec<String>,
    /// Write one Chrome/Perfetto trace of every process's spans here (`--trace`).
    pub trace: Option<PathBuf>,
    /// Run hwbridge against the arm at this FCI address instead of simbridge (realtime
    /// clock only).
    pub hardware_arm: Option<String>,
    /// Serve the run's channels live over the Foxglove WebSocket protocol at this
    /// `HOST:PORT` (`--live`).
    pub live: Option<String>,
}

/// Observes the run, one state sample at a time (the launcher samples the newest state).
pub trait Observer {
    /// A new state sample, with the newest plan seen (if any).
    fn observe(&mut self, t_s: f64, state: &RobotState, plan: Option<&Plan>);
    /// A new tracker command sample, at `t_s` of the run's clock.
    fn observe_command(&mut self, _t_s: f64, _command: &Command) {}
    /// Called on every pass of the launcher's loop, whether or not a state came (e.g. to keep
    /// republishing a task a late controller must see).
    fn poll(&mut self) {}
    /// True when the task is over and the run can stop early.
    fn done(&self) -> bool {
        false
    }
}

/// The launcher's view of a finished run.
pub struct StackOutcome {
    /// Simulated seconds observed.
    pub sim_seconds: f64,
    /// Per-role results (name, pid, exit code, restarts, killed on purpose).
    pub roles: Vec<(String, u32, Option<i32>, u32, bool)>,
    /// Tracker statistics (from its file).
    pub tracker: Option<TrackerSummary>,
    /// Bridge statistics (from its file).
    pub bridge: Option<BridgeSummary>,
    /// hwbridge's statistics, when it was the bridge.
    pub hw_bridge: Option<pathwise_hwbridge::bridge_loop::HwbridgeSummary>,
    /// Plans seen by the launcher and their distinct producers.
    pub plans_seen: u64,
    /// States of the bridge the launcher never saw: more came while it was held up than its
    /// subscriber keeps ([`ipc::STATE_ORDERED_DEPTH`]); the run was judged and recorded
    /// without them.
    pub states_missed: u64,
    /// The run's MCAP recording and the messages in it.
    pub recording: (PathBuf, u64),
    /// Faults as injected.
    pub faults: Vec<Fault>,
    /// Stopped by Ctrl-C.
    pub interrupted: bool,
    /// A process died that was not killed on purpose (name and code).
    pub unexpected_exits: Vec<(String, i32)>,
    /// Wall seconds.
    pub wall_seconds: f64,
    /// Hit the wall-clock limit.
    pub timed_out: bool,
    /// Services of this run's prefix still present after shutdown (leaked shared memory).
    pub leftover_services: Vec<String>,
    /// The configuration file every process read (`None`: the defaults).
    pub config: Option<PathBuf>,
}

/// The scene log of a run with the configuration `config` (the defaults when `None`).
fn scene_log(config: Option<&Path>) -> Result<SceneLog, String> {
    let cfg = pathwise_shared::config::PathwiseConfig::load(config).map_err(|e| e.to_string())?;
    SceneLog::new(RobotFrames::from_config(&cfg)?, cfg.sim.object.clone())
}

fn common_args(role: &str, o: &StackOptions) -> Vec<String> {
    let mut a = vec![role.to_string(), "--prefix".into(), o.prefix.clone()];
    a.extend(["--clock".into(), o.clock.as_str().into()]);
    if let Some(c) = &o.config {
        a.extend(["--config".into(), c.display().to_string()]);
    }
    a
}

/// Runs the stack: `controller_args` is the command line of the planner role (the plan tool
/// or the controller, e.g. `plan publish --pattern sine`); prefix, clock and config are
/// appended here.
pub fn run_stack(
    o: &mut StackOptions,
    controller_args: Vec<String>,
    observer: &mut dyn Observer,
) -> Result<StackOutcome, String> {
    std::fs::create_dir_all(&o.run_dir)
        .map_err(|e| format!("cannot create {}: {e}", o.run_dir.display()))?;
    let exe = std::env::current_exe().map_err(|e| format!("cannot find own executable: {e}"))?;
    let bridge_name = if o.hardware_arm.is_some() {
        if o.clock != ClockMode::Realtime {
            return Err("hwbridge runs on the realtime clock only: add --clock realtime".into());
        }
        "hwbridge"
    } else {
        "simbridge"
    };
    let stats_bridge = o.run_dir.join(format!("{bridge_name}.json"));
    let stats_tracker = o.run_dir.join("lowlevel.json");
    let _ = std::fs::remove_file(&stats_bridge);
    let _ = std::fs::remove_file(&stats_tracker);
    let mut bridge_args = common_args(bridge_name, o);
    bridge_args.extend(["--stats".into(), stats_bridge.display().to_string()]);
    match &o.hardware_arm {
        Some(a) => bridge_args.extend(["--arm-address".into(), a.clone()]),
        None => bridge_args.extend(o.bridge_extra.iter().cloned()),
    }
    let mut tracker_args = common_args("lowlevel", o);
    tracker_args.extend(["--stats".into(), stats_tracker.display().to_string()]);
    let mut ctl_args = controller_args;
    ctl_args.extend(common_args("", o).into_iter().skip(1));
    let mut roles = [
        Role::new(
            bridge_name,
            bridge_args,
            o.run_dir.join(format!("{bridge_name}.log")),
        ),
        Role::new("lowlevel", tracker_args, o.run_dir.join("lowlevel.log")),
        Role::new("controller", ctl_args, o.run_dir.join("controller.log")),
    ];
    if o.trace.is_some() {
        for r in roles.iter_mut() {
            let file = o.run_dir.join(format!("{}.trace.json", r.name));
            let _ = std::fs::remove_file(&file);
            r.set_env(pathwise_shared::process::TRACE_ENV, file);
        }
    }
    let names = ServiceNames::new(&o.prefix);
    let node = ipc::node("launcher").map_err(|e| e.to_string())?;
    // every state, in order: the run is judged and recorded from the bridge's timeline, not
    // from whichever states this loop happened to wake up to
    let state_sub: LatestSubscriber<RobotState> =
        ipc::ordered_state_subscriber(&node, &names.state()).map_err(|e| e.to_string())?;
    let plan_sub: LatestSubscriber<Plan> =
        ipc::latest_subscriber(&node, &names.plan()).map_err(|e| e.to_string())?;
    let cmd_sub: LatestSubscriber<Command> =
        ipc::latest_subscriber(&node, &names.command()).map_err(|e| e.to_string())?;
    let mut obstacle_sources =
        pathwise_shared::obstacle_sources::ObstacleSources::open(&node, &names)
            .map_err(|e| e.to_string())?;
    let stats_sub: LatestSubscriber<TrackerStats> =
        ipc::latest_subscriber(&node, &names.tracker_stats()).map_err(|e| e.to_string())?;
    let planner_sub: LatestSubscriber<PlannerStats> =
        ipc::latest_subscriber(&node, &names.planner_stats()).map_err(|e| e.to_string())?;
    let mut scene = scene_log(o.config.as_deref())?;
    let recording = Recording::create(&o.run_dir.join("recording.mcap"), &scene)?;
    let live = match &o.live {
        Some(address) => {
            let server = LiveServer::start(scene.context(), address, "pathwise sim")?;
            eprintln!(
                "live: ws://{} (Foxglove: Open connection -> Foxglove WebSocket)",
                server.address()
            );
            Some(server)
        }
        None => None,
    };
    let interrupted = Arc::new(AtomicBool::new(false));
    for sig in [libc::SIGINT, libc::SIGTERM] {
        let _ = signal_hook_register(sig, Arc::clone(&interrupted));
    }
    let wall0 = Instant::now();
    for r in roles.iter_mut() {
        r.start(&exe)
            .map_err(|e| format!("cannot start {}: {e}", r.name))?;
        std::thread::sleep(Duration::from_millis(30));
    }
    let tty = std::io::stderr().is_terminal();
    let mut last_status = Instant::now();
    let mut t0: Option<i64> = None;
    let mut t_s = 0.0;
    let mut plan: Option<Plan> = None;
    let mut plans_seen = 0u64;
    let mut states_missed = 0u64;
    let mut stats = TrackerStats::default();
    let mut unexpected = Vec::new();
    let mut timed_out = false;
    let mut killed: Vec<usize> = Vec::new();
    let mut last_header = pathwise_shared::Header::default();
    let mut last_planner_header = pathwise_shared::Header::default();
    let mut last_command_header = pathwise_shared::Header::default();
    let mut last_pass = Instant::now();
    loop {
        // while the bridge is dead nothing stamps the clock: the fault schedule (its
        // restart) follows wall time until a bridge publishes again
        let wall_dt = last_pass.elapsed().as_secs_f64();
        last_pass = Instant::now();
        if killed.contains(&SIMBRIDGE) {
            t_s += wall_dt;
        }
        if interrupted.load(Ordering::Relaxed) {
            break;
        }
        if wall0.elapsed().as_secs_f64() > o.wall_limit_s {
            timed_out = true;
            break;
        }
        if let Some(p) = ipc::take_latest(&plan_sub) {
            plans_seen += 1;
            scene.plan(&p);
            plan = Some(p);
        }
        if let (true, _) = obstacle_sources.poll(scene.robot_base_xy()) {
            if let Some(o) = obstacle_sources.merged() {
                scene.obstacles(o);
            }
        }
        if let Some(s) = ipc::take_latest(&stats_sub) {
            if s.header != stats.header {
                scene.tracker_stats(&s);
            }
            stats = s;
        }
        if let Some(s) = ipc::take_latest(&planner_sub) {
            if s.header != last_planner_header {
                last_planner_header = s.header;
                scene.planner_stats(&s);
            }
        }
        while let Some(s) = ipc::take_next(&state_sub) {
            if s.header == last_header {
                continue;
            }
            if s.header.producer_id == last_header.producer_id && s.header.seq > last_header.seq + 1
            {
                states_missed += s.header.seq - last_header.seq - 1;
            }
            last_header = s.header;
            let t = *t0.get_or_insert(s.header.stamp_ns);
            t_s = (s.header.stamp_ns - t) as f64 * 1e-9;
            scene.state(&s);
            observer.observe(t_s, &s, plan.as_ref());
            if observer.done() {
                // judged on this state: what follows is not part of the run
                break;
            }
        }
        observer.poll();
        if let (Some(c), Some(t)) = (ipc::take_latest(&cmd_sub), t0) {
            if c.header != last_command_header {
                last_command_header = c.header;
                scene.command(&c);
            }
            observer.observe_command((c.header.stamp_ns - t) as f64 * 1e-9, &c);
        }
        // faults, on the clock
        for f in o
            .faults
            .iter_mut()
            .filter(|f| f.injected_at_s.is_none() && t_s >= f.at_s)
        {
            f.injected_at_s = Some(t_s);
            tracing::info!("fault: {:?} at {:.3} s", f.kind, t_s);
            match f.kind {
                FaultKind::KillController | FaultKind::KillLowlevel | FaultKind::KillSimbridge => {
                    let i = match f.kind {
                        FaultKind::KillController => CONTROLLER,
                        FaultKind::KillLowlevel => LOWLEVEL,
                        _ => SIMBRIDGE,
                    };
                    roles[i].signal(libc::SIGKILL);
                    killed.push(i);
                }
                FaultKind::StopController => roles[CONTROLLER].signal(libc::SIGSTOP),
                FaultKind::CorruptPlan => {
                    roles[CONTROLLER].signal(pathwise_shared::fault_signals::CORRUPT_PLANS)
                }
                FaultKind::ContController => roles[CONTROLLER].signal(libc::SIGCONT),
                FaultKind::SlowController => {
                    roles[CONTROLLER].signal(pathwise_shared::fault_signals::slow_planner())
                }
                FaultKind::NormalController => {
                    roles[CONTROLLER].signal(pathwise_shared::fault_signals::normal_planner())
                }
                FaultKind::Restart => {
                    if o.clock == ClockMode::Sim {
                        // a new bridge continues the clock where the old one stopped
                        let now_s = t0.unwrap_or(0) as f64 * 1e-9 + t_s;
                        roles[SIMBRIDGE]
                            .set_restart_args(vec!["--clock-start".into(), format!("{now_s:.6}")]);
                    }
                    for i in killed.drain(..) {
                        // let the kernel reap it first
                        let r = &mut roles[i];
                        let until = Instant::now() + Duration::from_secs(2);
                        while r.running() && Instant::now() < until {
                            std::thread::sleep(Duration::from_millis(5));
                        }
                        r.start(&exe)
                            .map_err(|e| format!("cannot restart {}: {e}", r.name))?;
                    }
                }
            }
        }
        for r in roles.iter_mut() {
            if !r.running() {
                if let Some(code) = r.exit_code {
                    if !r.killed_on_purpose && !unexpected.iter().any(|(n, _)| n == r.name) {
                        tracing::error!(
                            "{} exited with code {code}; its log: {}",
                            r.name,
                            r.log().display()
                        );
                        unexpected.push((r.name.to_string(), code));
                    }
                }
            }
        }
        if !unexpected.is_empty() {
            break;
        }
        if t_s >= o.seconds || observer.done() {
            break;
        }
        if last_status.elapsed() > Duration::from_millis(if tty { 200 } else { 5000 }) {
            last_status = Instant::now();
            status_line(tty, t_s, o.seconds, &stats);
        }
        std::thread::sleep(Duration::from_micros(300));
    }
    if tty {
        eprintln!();
    }
    // stop in reverse order: planner, tracker, bridge
    for r in roles.iter_mut().rev() {
        r.stop(Duration::from_secs(3));
    }
    drop((
        state_sub,
        plan_sub,
        cmd_sub,
        obstacle_sources,
        stats_sub,
        planner_sub,
        node,
    ));
    drop(live);
    let recording = (recording.finish()?, scene.messages());
    if let Some(out) = &o.trace {
        match crate::trace::merge(&o.run_dir, &[bridge_name, "lowlevel", "controller"], out) {
            Ok(n) => tracing::info!("trace: {n} events in {}", out.display()),
            Err(e) => tracing::warn!("trace: {e}"),
        }
    }
    // services the caller still holds (e.g. its task publisher) are its own to check
    let leftover_services = ipc::services_under(&format!("{}/", o.prefix));
    let read = |p: &Path| std::fs::read_to_string(p).ok();
    Ok(StackOutcome {
        leftover_services,
        config: o.config.clone(),
        sim_seconds: t_s,
        roles: roles
            .iter()
            .map(|r| {
                (
                    r.name.to_string(),
                    r.pid,
                    r.exit_code,
                    r.restarts,
                    r.killed_on_purpose,
                )
            })
            .collect(),
        tracker: read(&stats_tracker).and_then(|t| serde_json::from_str(&t).ok()),
        bridge: read(&stats_bridge)
            .filter(|_| bridge_name == "simbridge")
            .and_then(|t| serde_json::from_str(&t).ok()),
        hw_bridge: read(&stats_bridge)
            .filter(|_| bridge_name == "hwbridge")
            .and_then(|t| serde_json::from_str(&t).ok()),
        plans_seen,
        states_missed,
        recording,
        faults: o.faults.clone(),
        interrupted: interrupted.load(Ordering::Relaxed),
        unexpected_exits: unexpected,
        wall_seconds: wall0.elapsed().as_secs_f64(),
        timed_out,
    })
}

fn signal_hook_register(sig: i32, flag: Arc<AtomicBool>) -> std::io::Result<()> {
    pathwise_shared::rt::register_flag(sig, flag)
}

fn status_line(tty: bool, t: f64, total: f64, s: &TrackerStats) {
    let line = format!(
        "sim {:6.2}/{:.0} s | tracker lateness p99 {:6.1} us max {:7.1} us | plan age p50 {:5.1} ms | rejected {} | {}",
        t,
        total,
        s.lateness_us[1],
        s.lateness_us[3],
        s.plan_age_ms[0],
        s.rejected_plans,
        if s.in_safe_stop != 0 { "SAFE-STOP" } else { "tracking" }
    );
    let mut err = std::io::stderr();
    if tty {
        let _ = write!(err, "\r{line}\x1b[K");
    } else {
        let _ = writeln!(err, "{line}");
    }
    let _ = err.flush();
}
