//! `pathwise bench live`: what a live viewer costs the stack. The drawer task on the realtime
//! clock, run again and again in three ways, interleaved: no live server; a server with a
//! viewer that reads everything; a server with a viewer that subscribes to everything and
//! then never reads (its socket fills, the server drops its backlog). Per way: the planner's
//! rate and iteration time and the tracker's wake-up lateness (medians over the repeats).

use crate::experiments::median;
use crate::scene::{LiveClient, SUBPROTOCOL};
use serde_json::{json, Value};
use std::net::TcpListener;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::sync::Arc;
use std::time::Duration;

/// Arguments of `bench live`.
#[derive(Debug, clap::Args)]
pub struct LiveBenchArgs {
    /// Seconds of each run (realtime clock).
    #[arg(long, default_value_t = 10.0)]
    pub seconds: f64,
    /// Runs of each way.
    #[arg(long, default_value_t = 3)]
    pub repeats: usize,
    /// Object of the task (from the catalogue).
    #[arg(long, default_value = "drawer")]
    pub object: String,
    /// Folder for the runs' reports; default a temporary one.
    #[arg(long)]
    pub out: Option<PathBuf>,
}

/// How the run is watched.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Viewer {
    None,
    Reading,
    Stalled,
}

impl Viewer {
    fn name(self) -> &'static str {
        match self {
            Self::None => "no_viewer",
            Self::Reading => "reading_viewer",
            Self::Stalled => "stalled_viewer",
        }
    }
}

fn free_port() -> Result<u16, String> {
    let l = TcpListener::bind("127.0.0.1:0").map_err(|e| format!("no free port: {e}"))?;
    l.local_addr().map(|a| a.port()).map_err(|e| e.to_string())
}

/// One run; its report.
fn run_once(a: &LiveBenchArgs, viewer: Viewer, dir: &Path) -> Result<(Value, u64), String> {
    let exe = std::env::current_exe().map_err(|e| e.to_string())?;
    let report = dir.join("report.json");
    let seconds = a.seconds.to_string();
    let hold = (a.seconds - 0.1).to_string();
    let mut args = vec![
        "sim",
        "door",
        "--object",
        &a.object,
        "--clock",
        "realtime",
        "--seconds",
        &seconds,
        "--hold",
        &hold,
    ];
    let report_s = report.display().to_string();
    args.extend(["--report", &report_s]);
    let address = format!("127.0.0.1:{}", free_port()?);
    if viewer != Viewer::None {
        args.extend(["--live", &address]);
    }
    let mut child = Command::new(&exe)
        .args(&args)
        .stdin(Stdio::null())
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .map_err(|e| format!("cannot start {}: {e}", exe.display()))?;
    let done = Arc::new(AtomicBool::new(false));
    let received = Arc::new(AtomicU64::new(0));
    let watcher = (viewer != Viewer::None).then(|| {
        let (done, received, address) = (Arc::clone(&done), Arc::clone(&received), address);
        std::thread::spawn(move || -> Result<(), String> {
            let mut c = LiveClient::connect(&address, Duration::from_secs(20))?;
            c.subscribe(&[], Duration::from_secs(20))?;
            while !done.load(Ordering::Relaxed) && !c.is_closed() {
                if viewer == Viewer::Stalled {
                    // connected and subscribed, never reads again
                    std::thread::sleep(Duration::from_millis(50));
                } else if c.next_message(Duration::from_millis(100))?.is_some() {
                    received.fetch_add(1, Ordering::Relaxed);
                }
            }
            Ok(())
        })
    });
    let status = child.wait().map_err(|e| e.to_string())?;
    done.store(true, Ordering::Relaxed);
    if let Some(w) = watcher {
        w.join()
            .map_err(|_| "viewer thread panicked".to_string())??;
    }
    let text = std::fs::read_to_string(&report)
        .map_err(|e| format!("{} ({status}): {e}", report.display()))?;
    let v = serde_json::from_str(&text).map_err(|e| format!("{}: {e}", report.display()))?;
    Ok((v, received.load(Ordering::Relaxed)))
}

/// Runs the benchmark; prints one JSON object.
pub fn run(a: &LiveBenchArgs) -> Result<i32, String> {
    if !(a.seconds.is_finite() && (2.0..=600.0).contains(&a.seconds)) {
        return Err(format!("--seconds = {}, allowed: 2 ..= 600", a.seconds));
    }
    if !(1..=50).contains(&a.repeats) {
        return Err(format!("--repeats = {}, allowed: 1 ..= 50", a.repeats));
    }
    let out = a.out.clone().unwrap_or_else(|| {
        std::env::temp_dir().join(format!("pathwise-bench-live-{}", std::process::id()))
    });
    let ways = [Viewer::None, Viewer::Reading, Viewer::Stalled];
    let mut runs: Vec<Vec<(Value, u64)>> = vec![Vec::new(); ways.len()];
    for i in 0..a.repeats {
        for (k, &w) in ways.iter().enumerate() {
            let dir = out.join(format!("{}-{i}", w.name()));
            std::fs::create_dir_all(&dir).map_err(|e| format!("{}: {e}", dir.display()))?;
            eprintln!("bench live: {} run {}/{}", w.name(), i + 1, a.repeats);
            runs[k].push(run_once(a, w, &dir)?);
        }
    }
    let num = |r: &Value, path: &[&str]| {
        path.iter()
            .fold(r, |v, k| &v[*k])
            .as_f64()
            .unwrap_or(f64::NAN)
    };
    let mut result = serde_json::Map::new();
    for (k, &w) in ways.iter().enumerate() {
        let m = |path: &[&str]| {
            let v: Vec<f64> = runs[k].iter().map(|(r, _)| num(r, path)).collect();
            median(&v)
        };
        result.insert(
            w.name().into(),
            json!({
                "planner_rate_hz_p50": m(&["planner", "rate_hz", "p50"]),
                "planner_iteration_ms_p50": m(&["planner", "iteration_ms", "p50"]),
                "planner_iteration_ms_p99": m(&["planner", "iteration_ms", "p99"]),
                "tracker_lateness_us_p99": m(&["lowlevel", "lateness_us", "p99"]),
                "tracker_lateness_us_max": m(&["lowlevel", "lateness_us", "max"]),
                "tracker_overruns": m(&["lowlevel", "overruns"]),
                "viewer_messages_received": median(&runs[k].iter().map(|(_, n)| *n as f64).collect::<Vec<_>>()),
            }),
        );
    }
    let rate = |w: Viewer| {
        result[w.name()]["planner_rate_hz_p50"]
            .as_f64()
            .unwrap_or(f64::NAN)
    };
    let v = json!({
        "bench": "live",
        "object": a.object,
        "seconds": a.seconds,
        "repeats": a.repeats,
        "clock": "realtime",
        "protocol": SUBPROTOCOL,
        "ways": result,
        "planner_rate_ratio_reading_vs_none": rate(Viewer::Reading) / rate(Viewer::None),
        "planner_rate_ratio_stalled_vs_none": rate(Viewer::Stalled) / rate(Viewer::None),
        "reports": out.display().to_string(),
    });
    println!("{v}");
    Ok(0)
}
