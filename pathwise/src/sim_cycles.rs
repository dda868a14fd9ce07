//! `pathwise sim cycles`: kills and restarts each process of the stack (bridge, tracker,
//! planner) many times while the others run, and checks what a robot PC that restarts a
//! crashed service must be able to count on: every restart reopens its services and serves
//! again, the processes that stayed up do not grow, and no shared memory is left behind.
//!
//! Runs on the realtime clock: in lock-step a dead bridge would stop the clock the restart
//! schedule needs, and the planner gate would hold it for every dead planner.

use crate::supervisor::Role;
use pathwise_shared::config::{config_path, PathwiseConfig};
use pathwise_shared::ipc::{self, LatestSubscriber};
use pathwise_shared::services::ServiceNames;
use pathwise_shared::{Command, Plan, RobotState, Task};
use serde::Serialize;
use serde_json::json;
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

/// Cycles after which the memory of the processes that stay up is taken as the baseline
/// (allocators and iceoryx2's port tables settle during the first restarts).
const WARM_CYCLES: u32 = 10;
/// Allowed growth (KiB of resident memory) of a process that stayed up, from the baseline to
/// the end: a few pages of allocator noise; a leak per restart of 100 restarts exceeds it.
const RSS_GROWTH_LIMIT_KIB: i64 = 1024;

/// Arguments of `pathwise sim cycles`.
#[derive(Debug, Clone, clap::Args)]
pub struct SimCyclesArgs {
    /// Process to kill and restart: controller, lowlevel, simbridge, or all (one after the
    /// other).
    #[arg(long, default_value = "all")]
    pub role: String,
    /// Kill/restart cycles per process.
    #[arg(long, default_value_t = 100)]
    pub cycles: u32,
    /// Wall time (s) a killed process stays dead before it is started again.
    #[arg(long, default_value_t = 0.05)]
    pub down: f64,
    /// Wall time (s) a restarted process has to serve again (publish from a new instance).
    #[arg(long, default_value_t = 10.0)]
    pub up_timeout: f64,
    /// Configuration file (TOML) for every process.
    #[arg(long)]
    pub config: Option<PathBuf>,
    /// Run report (JSON); default runs/<stamp>-sim-cycles/report.json.
    #[arg(long)]
    pub report: Option<PathBuf>,
    /// Service prefix; default unique per run.
    #[arg(long)]
    pub prefix: Option<String>,
    /// Wall-clock limit of the run (s); the cycles stop there and the run fails.
    #[arg(long, default_value_t = 600.0)]
    pub wall_limit: f64,
}

/// What the cycles of one process measured.
#[derive(Debug, Clone, Serialize)]
pub struct RoleCycles {
    /// The process killed and restarted.
    pub role: &'static str,
    /// Cycles run.
    pub cycles: u32,
    /// Restarts that served again within the timeout.
    pub served_again: u32,
    /// Wall time from start to serving (ms): median and maximum.
    pub up_ms_p50: f64,
    /// Maximum of the above.
    pub up_ms_max: f64,
    /// Resident memory (KiB) of every process after [`WARM_CYCLES`] cycles and at the end.
    pub rss_kib: Vec<RssChange>,
    /// Processes that died without being killed (name, exit code).
    pub unexpected_exits: Vec<(String, i32)>,
}

/// Resident memory of one process over a role's cycles.
#[derive(Debug, Clone, Serialize)]
pub struct RssChange {
    /// Process.
    pub process: &'static str,
    /// True when it was the one restarted (its figures are of fresh instances).
    pub restarted: bool,
    /// After the warm-up cycles.
    pub baseline: i64,
    /// At the end.
    pub end: i64,
}

/// The index, service and name of each role, in start order.
const ROLES: [&str; 3] = ["simbridge", "lowlevel", "controller"];

struct Ports {
    state: LatestSubscriber<RobotState>,
    command: LatestSubscriber<Command>,
    plan: LatestSubscriber<Plan>,
    producer: [u64; 3],
    /// The manipulation task, republished every 100 ms for each new planner instance.
    tasks: crate::task_client::TaskClient,
    task: Task,
    last_task: Option<Instant>,
}

impl Ports {
    /// Reads the newest producer id of each role's output; keeps the task published.
    fn poll(&mut self) {
        if self
            .last_task
            .is_none_or(|t| t.elapsed() > Duration::from_millis(100))
        {
            self.tasks.send(&self.task, 0);
            self.last_task = Some(Instant::now());
        }
        if let Some(s) = ipc::take_latest(&self.state) {
            self.producer[0] = s.header.producer_id;
        }
        if let Some(c) = ipc::take_latest(&self.command) {
            self.producer[1] = c.header.producer_id;
        }
        if let Some(p) = ipc::take_latest(&self.plan) {
            self.producer[2] = p.header.producer_id;
        }
    }

    /// Waits until role `i` publishes from an instance other than `old`; the wall time taken.
    fn wait_for_new(&mut self, i: usize, old: u64, timeout: Duration) -> Option<Duration> {
        let t0 = Instant::now();
        while t0.elapsed() < timeout {
            self.poll();
            if self.producer[i] != 0 && self.producer[i] != old {
                return Some(t0.elapsed());
            }
            std::thread::sleep(Duration::from_millis(1));
        }
        None
    }
}

/// Resident set size of `pid` in KiB (0 when unreadable).
fn rss_kib(pid: u32) -> i64 {
    std::fs::read_to_string(format!("/proc/{pid}/status"))
        .ok()
        .and_then(|s| {
            s.lines()
                .find(|l| l.starts_with("VmRSS:"))
                .and_then(|l| l.split_whitespace().nth(1))
                .and_then(|v| v.parse().ok())
        })
        .unwrap_or(0)
}

/// Files iceoryx2 keeps: shared-memory segments in /dev/shm and its folder under /tmp.
pub fn iceoryx2_files() -> usize {
    let shm = std::fs::read_dir("/dev/shm")
        .map(|d| {
            d.flatten()
                .filter(|e| e.file_name().to_string_lossy().starts_with("iox2_"))
                .count()
        })
        .unwrap_or(0);
    fn count(p: &Path) -> usize {
        match std::fs::read_dir(p) {
            Ok(d) => d
                .flatten()
                .map(|e| {
                    let p = e.path();
                    if p.is_dir() {
                        count(&p)
                    } else {
                        1
                    }
                })
                .sum(),
            Err(_) => 0,
        }
    }
    shm + count(Path::new("/tmp/iceoryx2"))
}

/// Runs the command; returns the process exit code.
pub fn run(args: &SimCyclesArgs) -> Result<i32, String> {
    let which: Vec<usize> = match args.role.as_str() {
        "all" => vec![2, 1, 0],
        r => vec![ROLES.iter().position(|n| *n == r).ok_or_else(|| {
            format!("--role '{r}': allowed: controller, lowlevel, simbridge, all")
        })?],
    };
    if args.cycles == 0 || !(args.down >= 0.0 && args.down < 60.0) || args.up_timeout <= 0.0 {
        return Err(format!(
            "--cycles {} / --down {} / --up-timeout {}: allowed: cycles >= 1, 0 <= down < 60, \
             up-timeout > 0",
            args.cycles, args.down, args.up_timeout
        ));
    }
    let stamp = std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .map(|d| d.as_millis())
        .unwrap_or(0);
    let report_path = args.report.clone().unwrap_or_else(|| {
        PathBuf::from("runs")
            .join(format!("{stamp}-sim-cycles"))
            .join("report.json")
    });
    let run_dir = report_path
        .parent()
        .filter(|p| !p.as_os_str().is_empty())
        .unwrap_or(Path::new("."))
        .join(format!("sim-cycles-{}", std::process::id()));
    std::fs::create_dir_all(&run_dir)
        .map_err(|e| format!("cannot create {}: {e}", run_dir.display()))?;
    let prefix = args
        .prefix
        .clone()
        .unwrap_or_else(|| format!("pathwise-cycles-{}-{}", std::process::id(), stamp % 100_000));
    let exe = std::env::current_exe().map_err(|e| format!("cannot find own executable: {e}"))?;
    let files_before = iceoryx2_files();
    let mut roles: Vec<Role> = ROLES
        .iter()
        .map(|name| {
            let mut a = vec![name.to_string()];
            if *name == "controller" {
                a.extend(["--task".into(), "manipulation".into()]);
            }
            a.extend(["--prefix".into(), prefix.clone()]);
            a.extend(["--clock".into(), "realtime".into()]);
            if let Some(c) = &args.config {
                a.extend(["--config".into(), c.display().to_string()]);
            }
            Role::new(name, a, run_dir.join(format!("{name}.log")))
        })
        .collect();
    let cfg = PathwiseConfig::load(config_path(args.config.clone()).as_deref())
        .map_err(|e| e.to_string())?;
    let names = ServiceNames::new(&prefix);
    let node = ipc::node("launcher-cycles").map_err(|e| e.to_string())?;
    let mut tasks = crate::task_client::TaskClient::open(&node, &names)?;
    let mut task = tasks.new_task(Task::MANIPULATE);
    task.object_target = cfg.sim.object.target;
    let mut ports = Ports {
        state: ipc::latest_subscriber(&node, &names.state()).map_err(|e| e.to_string())?,
        command: ipc::latest_subscriber(&node, &names.command()).map_err(|e| e.to_string())?,
        plan: ipc::latest_subscriber(&node, &names.plan()).map_err(|e| e.to_string())?,
        producer: [0; 3],
        tasks,
        task,
        last_task: None,
    };
    let wall0 = Instant::now();
    let up_timeout = Duration::from_secs_f64(args.up_timeout);
    let mut start_error = None;
    for (i, r) in roles.iter_mut().enumerate() {
        r.start(&exe)
            .map_err(|e| format!("cannot start {}: {e}", r.name))?;
        if ports.wait_for_new(i, 0, up_timeout).is_none() {
            start_error = Some(format!(
                "{} did not serve within {:.1} s; its log: {}",
                r.name,
                args.up_timeout,
                r.log().display()
            ));
            break;
        }
    }
    let mut results = Vec::new();
    if start_error.is_none() {
        for &i in &which {
            let res = cycle_role(&mut roles, &mut ports, i, args, &exe, up_timeout, wall0)?;
            let failed = res.served_again < args.cycles || !res.unexpected_exits.is_empty();
            tracing::info!(
                "sim cycles: {} restarted {} times, served again {} (up p50 {:.0} ms, max {:.0} ms)",
                res.role,
                res.cycles,
                res.served_again,
                res.up_ms_p50,
                res.up_ms_max
            );
            results.push(res);
            if failed {
                break;
            }
        }
    }
    for r in roles.iter_mut().rev() {
        r.stop(Duration::from_secs(3));
    }
    drop(ports);
    drop(node);
    let leftover_services = ipc::services_under(&format!("{prefix}/"));
    let files_after = iceoryx2_files();
    let complete = results.len() == which.len();
    let all_served = results
        .iter()
        .all(|r| r.served_again == args.cycles && r.unexpected_exits.is_empty());
    let no_growth = results.iter().all(|r| {
        r.rss_kib
            .iter()
            .filter(|m| !m.restarted)
            .all(|m| m.end - m.baseline <= RSS_GROWTH_LIMIT_KIB)
    });
    let clean_exit = roles.iter().all(|r| r.exit_code == Some(0));
    let ok = start_error.is_none()
        && complete
        && all_served
        && no_growth
        && clean_exit
        && leftover_services.is_empty()
        && files_after <= files_before;
    let report = json!({
        "command": "sim cycles",
        "success": ok,
        "wall_seconds": wall0.elapsed().as_secs_f64(),
        "scenario": {"clock": "realtime", "cycles": args.cycles, "down_s": args.down,
                     "up_timeout_s": args.up_timeout, "roles": which.iter().map(|i| ROLES[*i]).collect::<Vec<_>>()},
        "start_error": start_error,
        "cycles": results,
        "rss_growth_limit_kib": RSS_GROWTH_LIMIT_KIB,
        "rss_warm_cycles": WARM_CYCLES,
        "iceoryx2_files": {"before": files_before, "after": files_after},
        "ipc": {"leftover_services": leftover_services},
        "processes": roles.iter().map(|r| json!({
            "name": r.name, "pid": r.pid, "exit_code": r.exit_code, "restarts": r.restarts,
        })).collect::<Vec<_>>(),
        "artifacts": {"logs": ROLES.iter().map(|n| run_dir.join(format!("{n}.log")).display().to_string()).collect::<Vec<_>>()},
    });
    crate::report::write(&report_path, &report)?;
    let summary: Vec<String> = results
        .iter()
        .map(|r| {
            let growth = r
                .rss_kib
                .iter()
                .filter(|m| !m.restarted)
                .map(|m| format!("{} {:+} KiB", m.process, m.end - m.baseline))
                .collect::<Vec<_>>()
                .join(", ");
            format!(
                "{} {}/{} served again (up p50 {:.0} ms; others {})",
                r.role, r.served_again, r.cycles, r.up_ms_p50, growth
            )
        })
        .collect();
    eprintln!(
        "sim cycles: {} — {}; iceoryx2 files {} -> {}; report {}",
        if ok { "OK" } else { "FAILED" },
        if let Some(e) = &report["start_error"].as_str() {
            e.to_string()
        } else {
            summary.join("; ")
        },
        files_before,
        files_after,
        report_path.display()
    );
    Ok(if ok { 0 } else { 1 })
}

/// Kills and restarts role `i` `args.cycles` times.
fn cycle_role(
    roles: &mut [Role],
    ports: &mut Ports,
    i: usize,
    args: &SimCyclesArgs,
    exe: &Path,
    up_timeout: Duration,
    wall0: Instant,
) -> Result<RoleCycles, String> {
    let mut up_ms = Vec::new();
    let mut baseline = [0i64; 3];
    let mut unexpected = Vec::new();
    let mut cycles = 0;
    for c in 0..args.cycles {
        if wall0.elapsed().as_secs_f64() > args.wall_limit {
            tracing::error!("sim cycles: wall-clock limit reached after {c} cycles");
            break;
        }
        cycles += 1;
        ports.poll();
        let old = ports.producer[i];
        let r = &mut roles[i];
        r.signal(libc::SIGKILL);
        let until = Instant::now() + Duration::from_secs(2);
        while r.running() && Instant::now() < until {
            std::thread::sleep(Duration::from_millis(1));
        }
        std::thread::sleep(Duration::from_secs_f64(args.down));
        r.start(exe)
            .map_err(|e| format!("cannot restart {}: {e}", r.name))?;
        if let Some(d) = ports.wait_for_new(i, old, up_timeout) {
            up_ms.push(d.as_secs_f64() * 1e3);
        } else {
            tracing::error!(
                "sim cycles: {} did not serve again within {:?} (cycle {}); its log: {}",
                roles[i].name,
                up_timeout,
                c + 1,
                roles[i].log().display()
            );
        }
        for (k, other) in roles.iter_mut().enumerate() {
            if k != i && !other.running() {
                unexpected.push((other.name.to_string(), other.exit_code.unwrap_or(0)));
            }
        }
        if !unexpected.is_empty() {
            break;
        }
        if c + 1 == WARM_CYCLES.min(args.cycles) {
            for (k, r) in roles.iter().enumerate() {
                baseline[k] = rss_kib(r.pid);
            }
        }
    }
    let served_again = up_ms.len() as u32;
    up_ms.sort_by(f64::total_cmp);
    Ok(RoleCycles {
        role: ROLES[i],
        cycles,
        served_again,
        up_ms_p50: up_ms.get(up_ms.len() / 2).copied().unwrap_or(0.0),
        up_ms_max: up_ms.last().copied().unwrap_or(0.0),
        rss_kib: roles
            .iter()
            .enumerate()
            .map(|(k, r)| RssChange {
                process: ROLES[k],
                restarted: k == i,
                baseline: baseline[k],
                end: rss_kib(r.pid),
            })
            .collect(),
        unexpected_exits: unexpected,
    })
}
