//! `pathwise status`: the health of a running stack from what its processes publish — each
//! process up or not (instance, pid, uptime, rate, age of its newest message), the tracker's
//! lateness, missed slots, plan age, safe stops and rejected plans per reason, the bridge's
//! watchdog stops, the task in force and its phase, the object's configuration.
//!
//! Exit code 1 when a process is missing or stale (each named on standard error), 0 when all
//! three are up: a health check for scripts and monitoring.

use pathwise_lowlevel::runner::rejection_name;
use pathwise_shared::clock::monotonic_ns;
use pathwise_shared::ipc;
use pathwise_shared::services::{ServiceNames, DEFAULT_PREFIX};
use pathwise_shared::{PlannerStats, RobotState, Task, TaskStatus, TrackerStats};
use serde_json::{json, Value};
use std::time::{Duration, Instant};

/// Arguments of `pathwise status`.
#[derive(Debug, Clone, clap::Args)]
pub struct StatusArgs {
    /// Service prefix of the stack (the installed units use `pathwise`).
    #[arg(long, default_value = DEFAULT_PREFIX, env = "PATHWISE_PREFIX")]
    pub prefix: String,
    /// Report again every second until interrupted.
    #[arg(long)]
    pub watch: bool,
    /// One JSON object per report on standard output instead of the table.
    #[arg(long)]
    pub json: bool,
    /// Seconds to listen before each report (rates are measured over it).
    #[arg(long, default_value_t = 0.5)]
    pub window: f64,
    /// A process whose newest message is older than this is stale (s).
    #[arg(long, default_value_t = 1.0)]
    pub stale_after: f64,
}

/// First and newest message of one service within the window.
#[derive(Default, Clone, Copy)]
struct Seen<T: Copy> {
    first: Option<(T, i64)>,
    last: Option<(T, i64)>,
    count: u64,
}

impl<T: Copy> Seen<T> {
    fn add(&mut self, v: T, at_ns: i64) {
        if self.first.is_none() {
            self.first = Some((v, at_ns));
        }
        self.last = Some((v, at_ns));
        self.count += 1;
    }
}

fn age_s(now: i64, wall_ns: i64) -> f64 {
    (now - wall_ns) as f64 * 1e-9
}

fn uptime_s(now: i64, started: i64) -> Option<f64> {
    (started > 0).then(|| (now - started) as f64 * 1e-9)
}

/// What a stack publishes about itself, observed over a window: the newest and the window's
/// first message of each service (for rates).
pub struct StackObserver {
    prefix: String,
    state_sub: ipc::LatestSubscriber<RobotState>,
    tracker_sub: ipc::LatestSubscriber<TrackerStats>,
    planner_sub: ipc::LatestSubscriber<PlannerStats>,
    task_sub: ipc::LatestSubscriber<TaskStatus>,
    st: Seen<RobotState>,
    tr: Seen<TrackerStats>,
    pl: Seen<PlannerStats>,
    ts: Seen<TaskStatus>,
}

impl StackObserver {
    /// Subscribes on `node` to the stack under `prefix`.
    pub fn open(node: &iceoryx2::prelude::Node<ipc::Ipc>, prefix: &str) -> Result<Self, String> {
        let names = ServiceNames::new(prefix);
        let err = |e: ipc::IpcError| e.to_string();
        Ok(Self {
            prefix: prefix.to_string(),
            state_sub: ipc::latest_subscriber(node, &names.state()).map_err(err)?,
            tracker_sub: ipc::latest_subscriber(node, &names.tracker_stats()).map_err(err)?,
            planner_sub: ipc::latest_subscriber(node, &names.planner_stats()).map_err(err)?,
            task_sub: ipc::latest_subscriber(node, &names.task_status()).map_err(err)?,
            st: Seen::default(),
            tr: Seen::default(),
            pl: Seen::default(),
            ts: Seen::default(),
        })
    }

    /// Takes what arrived since the last call.
    pub fn poll(&mut self) {
        let now = monotonic_ns();
        if let Some(s) = ipc::take_latest(&self.state_sub) {
            self.st.add(s, now);
        }
        if let Some(s) = ipc::take_latest(&self.tracker_sub) {
            self.tr.add(s, now);
        }
        if let Some(s) = ipc::take_latest(&self.planner_sub) {
            self.pl.add(s, now);
        }
        if let Some(s) = ipc::take_latest(&self.task_sub) {
            self.ts.add(s, now);
        }
    }

    /// The newest state seen.
    pub fn state(&self) -> Option<&RobotState> {
        self.st.last.as_ref().map(|(s, _)| s)
    }

    /// The newest task status seen.
    pub fn task_status(&self) -> Option<&TaskStatus> {
        self.ts.last.as_ref().map(|(s, _)| s)
    }

    /// Starts a new window: rates are measured from the next message on, the newest messages
    /// are kept.
    pub fn new_window(&mut self) {
        self.st.first = self.st.last;
        self.tr.first = self.tr.last;
        self.pl.first = self.pl.last;
        self.ts.first = self.ts.last;
    }

    /// The report: JSON, and each process that is down with why. A process whose newest
    /// message is older than `stale` seconds is stale.
    pub fn report(&self, stale: f64) -> (Value, Vec<String>) {
        let (st, tr, pl, ts) = (&self.st, &self.tr, &self.pl, &self.ts);
        let prefix = &self.prefix;
        let now = monotonic_ns();
        let mut down = Vec::new();
        let mut judge = |name: &str, what: &str, wall: Option<i64>| -> &'static str {
            match wall {
                None => {
                    down.push(format!(
                        "{name}: missing (no {what} under prefix '{}')",
                        prefix
                    ));
                    "missing"
                }
                Some(w) if age_s(now, w) > stale => {
                    down.push(format!(
                        "{name}: stale (newest {what} {:.1} s old)",
                        age_s(now, w)
                    ));
                    "stale"
                }
                Some(_) => "up",
            }
        };
        // rates from the window's first and newest messages (sequence numbers, ticks, iterations)
        let rate = |a: Option<(u64, i64)>, b: Option<(u64, i64)>| -> Option<f64> {
            let ((n0, t0), (n1, t1)) = (a?, b?);
            (t1 > t0).then(|| n1.saturating_sub(n0) as f64 / ((t1 - t0) as f64 * 1e-9))
        };
        let bridge = st.last.map(|(s, _)| s);
        let bridge_health = judge("bridge", "state", bridge.map(|s| s.wall_ns));
        let bridge_json = bridge.map(|s| {
            json!({
                "instance": format!("{:016x}", s.header.producer_id),
                "pid": s.pid,
                "uptime_s": uptime_s(now, s.started_wall_ns),
                "rate_hz": rate(st.first.map(|(f, _)| (f.header.seq, f.wall_ns)), Some((s.header.seq, s.wall_ns))),
                "last_message_age_s": age_s(now, s.wall_ns),
                "clock_s": s.header.stamp_ns as f64 * 1e-9,
                "watchdog_stop": s.watchdog_stop != 0,
                "watchdog_stops": s.watchdog_stops,
                "object_q": (s.n_object > 0).then_some(s.object_q[0]),
            })
        });
        let tracker = tr.last.map(|(s, _)| s);
        let tracker_health = judge("lowlevel", "tracker statistics", tracker.map(|s| s.wall_ns));
        let tracker_json = tracker.map(|s| {
            let rejected: serde_json::Map<String, Value> = (1..s.rejected_by_reason.len())
                .filter(|&i| s.rejected_by_reason[i] > 0)
                .map(|i| (rejection_name(i as u32).to_string(), json!(s.rejected_by_reason[i])))
                .collect();
            json!({
                "instance": format!("{:016x}", s.header.producer_id),
                "pid": s.pid,
                "uptime_s": uptime_s(now, s.started_wall_ns),
                "rate_hz": rate(tr.first.map(|(f, _)| (f.ticks, f.wall_ns)), Some((s.ticks, s.wall_ns))),
                "last_message_age_s": age_s(now, s.wall_ns),
                "sched": if s.sched_fifo != 0 { "fifo" } else { "other" },
                "ticks": s.ticks,
                "missed_slots": s.overruns,
                "lateness_us": {"p50": s.lateness_us[0], "p99": s.lateness_us[1], "p999": s.lateness_us[2], "max": s.lateness_us[3]},
                "plan_age_ms": {"p50": s.plan_age_ms[0], "p99": s.plan_age_ms[1], "max": s.plan_age_ms[3]},
                "safe_stops": s.safe_stops,
                "in_safe_stop": s.in_safe_stop != 0,
                "rejected_plans": s.rejected_plans,
                "rejected_by_reason": rejected,
                "max_velocity_ratio": s.max_velocity_ratio,
            })
        });
        let task = ts.last.map(|(s, _)| s);
        let controller_health = judge("controller", "task status", task.map(|s| s.wall_ns));
        let planner = pl.last.map(|(s, _)| s);
        let controller_json = task.map(|t| {
            let planning = planner.filter(|p| age_s(now, p.wall_ns) <= stale);
            json!({
                "instance": format!("{:016x}", t.header.producer_id),
                "pid": t.pid,
                "uptime_s": uptime_s(now, t.started_wall_ns),
                "last_message_age_s": age_s(now, t.wall_ns),
                "planning": planning.is_some(),
                "rate_hz": planning.and_then(|p| rate(pl.first.map(|(f, _)| (f.iterations, f.wall_ns)), Some((p.iterations, p.wall_ns)))),
                "iteration_ms": planning.map(|p| p.iteration_ms),
                "rollouts": planning.map(|p| p.rollouts),
                "tasks_received": t.tasks_received,
                "tasks_rejected": t.tasks_rejected,
            })
        });
        let task_json = task.map(|t| {
            json!({
                "task_id": t.current.task_id,
                "kind": if t.current.task_id == 0 { "none" } else { Task::kind_name(t.current.kind) },
                "state": t.current.state().as_str(),
                "reason": t.current.text(),
                "phase": crate::task_cmd::phase_name(t.phase),
                "elapsed_s": t.elapsed_s,
                "position_error_m": t.position_error_m,
                "orientation_error_rad": t.orientation_error_rad,
                "object_q": t.object_q.is_finite().then_some(t.object_q),
                "object_target": t.object_target.is_finite().then_some(t.object_target),
                "last_event": (t.other.task_id != 0).then(|| json!({
                    "task_id": t.other.task_id,
                    "kind": Task::kind_name(t.other.kind),
                    "state": t.other.state().as_str(),
                    "reason": t.other.text(),
                })),
            })
        });
        let v = json!({
            "prefix": prefix,
            "healthy": down.is_empty(),
            "processes": {
                "bridge": {"health": bridge_health, "details": bridge_json},
                "lowlevel": {"health": tracker_health, "details": tracker_json},
                "controller": {"health": controller_health, "details": controller_json},
            },
            "task": task_json,
            "problems": down,
        });
        (v, down)
    }
}

/// One report: listens for `args.window`, then judges.
fn report(args: &StatusArgs) -> Result<(Value, Vec<String>), String> {
    let node = ipc::node("status").map_err(|e| e.to_string())?;
    let mut obs = StackObserver::open(&node, &args.prefix)?;
    let window = Duration::from_secs_f64(args.window.clamp(0.1, 60.0));
    let start = Instant::now();
    while start.elapsed() < window {
        obs.poll();
        std::thread::sleep(Duration::from_millis(2));
    }
    Ok(obs.report(args.stale_after))
}

fn num(v: &Value, key: &str, digits: usize) -> String {
    match v.get(key).and_then(Value::as_f64) {
        Some(x) => format!("{:.digits$}", crate::task_cmd::tidy(x, digits)),
        None => "-".into(),
    }
}

/// The report as a table for people.
fn print_table(v: &Value) {
    println!(
        "pathwise stack '{}': {}",
        v["prefix"].as_str().unwrap_or(""),
        if v["healthy"].as_bool() == Some(true) {
            "healthy"
        } else {
            "UNHEALTHY"
        }
    );
    println!(
        "  {:<11} {:<8} {:<17} {:>8} {:>10} {:>10} {:>9}",
        "process", "health", "instance", "pid", "uptime s", "rate Hz", "age ms"
    );
    for name in ["bridge", "lowlevel", "controller"] {
        let p = &v["processes"][name];
        let d = &p["details"];
        let age = d
            .get("last_message_age_s")
            .and_then(Value::as_f64)
            .map(|a| format!("{:.0}", a * 1e3))
            .unwrap_or_else(|| "-".into());
        println!(
            "  {:<11} {:<8} {:<17} {:>8} {:>10} {:>10} {:>9}",
            name,
            p["health"].as_str().unwrap_or(""),
            d.get("instance").and_then(Value::as_str).unwrap_or("-"),
            d.get("pid")
                .map(|x| x.to_string())
                .unwrap_or_else(|| "-".into()),
            num(d, "uptime_s", 1),
            num(d, "rate_hz", 1),
            age
        );
    }
    let t = &v["processes"]["lowlevel"]["details"];
    if t.is_object() {
        println!(
            "  tracker: {} ticks ({}), lateness p99 {} us max {} us, missed slots {}, plan age p99 {} ms, safe stops {}{}, rejected plans {}{}, max velocity ratio {}",
            t["ticks"], t["sched"].as_str().unwrap_or(""),
            num(&t["lateness_us"], "p99", 1), num(&t["lateness_us"], "max", 1),
            t["missed_slots"], num(&t["plan_age_ms"], "p99", 1), t["safe_stops"],
            if t["in_safe_stop"].as_bool() == Some(true) { " (at rest, no plan)" } else { "" },
            t["rejected_plans"],
            match t["rejected_by_reason"].as_object() {
                Some(m) if !m.is_empty() => format!(" {}", t["rejected_by_reason"]),
                _ => String::new(),
            },
            num(t, "max_velocity_ratio", 2)
        );
    }
    let b = &v["processes"]["bridge"]["details"];
    if b.is_object() {
        println!(
            "  bridge: clock {} s, watchdog stops {}{}, object {}",
            num(b, "clock_s", 2),
            b["watchdog_stops"],
            if b["watchdog_stop"].as_bool() == Some(true) {
                " (stopped now)"
            } else {
                ""
            },
            num(b, "object_q", 3)
        );
    }
    let c = &v["processes"]["controller"]["details"];
    if c.is_object() {
        println!(
            "  planner: {}, {} iterations/s, last {} ms; tasks received {}, rejected {}",
            if c["planning"].as_bool() == Some(true) {
                "planning"
            } else {
                "idle"
            },
            num(c, "rate_hz", 0),
            num(c, "iteration_ms", 2),
            c["tasks_received"],
            c["tasks_rejected"]
        );
    }
    let k = &v["task"];
    if k.is_object() {
        let kind = k["kind"].as_str().unwrap_or("none");
        if kind == "none" {
            println!("  task: none given yet");
        } else {
            let detail = match kind {
                "open" => format!(
                    ", phase {}, object {} (target {}), tip {} m from the tracked frame",
                    k["phase"].as_str().unwrap_or(""),
                    num(k, "object_q", 3),
                    num(k, "object_target", 3),
                    num(k, "position_error_m", 3)
                ),
                "reach" | "hold" => format!(
                    ", {} m / {} rad from the target",
                    num(k, "position_error_m", 3),
                    num(k, "orientation_error_rad", 3)
                ),
                _ => String::new(),
            };
            println!(
                "  task: {} {} {} ({}), accepted {} s ago{detail}",
                k["task_id"],
                kind,
                k["state"].as_str().unwrap_or(""),
                k["reason"].as_str().unwrap_or(""),
                num(k, "elapsed_s", 1),
            );
        }
        if let Some(e) = k.get("last_event").filter(|e| e.is_object()) {
            println!(
                "  last event: task {} {} {}: {}",
                e["task_id"],
                e["kind"].as_str().unwrap_or(""),
                e["state"].as_str().unwrap_or(""),
                e["reason"].as_str().unwrap_or("")
            );
        }
    }
}

/// Runs `pathwise status`; returns the exit code.
pub fn run(args: &StatusArgs) -> Result<i32, String> {
    if !(args.window.is_finite() && args.window > 0.0) {
        return Err(format!("--window = {}, allowed: > 0 s", args.window));
    }
    if !(args.stale_after.is_finite() && args.stale_after > 0.0) {
        return Err(format!(
            "--stale-after = {}, allowed: > 0 s",
            args.stale_after
        ));
    }
    let stop = pathwise_shared::rt::termination_flag();
    loop {
        let (v, down) = report(args)?;
        if args.json {
            println!("{v}");
        } else {
            print_table(&v);
        }
        for d in &down {
            eprintln!("status: {d}");
        }
        if !args.watch || stop.load(std::sync::atomic::Ordering::Relaxed) {
            return Ok(if down.is_empty() { 0 } else { 1 });
        }
        std::thread::sleep(Duration::from_millis(500));
        if stop.load(std::sync::atomic::Ordering::Relaxed) {
            return Ok(if down.is_empty() { 0 } else { 1 });
        }
    }
}
