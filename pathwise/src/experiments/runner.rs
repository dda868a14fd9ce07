//! One run of an experiment: a real `pathwise sim reach` or `sim door` (the whole stack as
//! separate processes on the simulated clock) started as a child process of this binary with
//! the experiment's configuration, and what the experiments read back from it: the run report
//! and the recording's series.

use crate::plots::RunSeries;
use pathwise_shared::config::PathwiseConfig;
use serde_json::Value;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};

/// The task of a run.
#[derive(Debug, Clone, PartialEq)]
pub enum RunTask {
    /// `sim reach`: the end effector visits the targets of `targets` (TOML), else the six
    /// built-in ones.
    Reach {
        /// A targets file.
        targets: Option<PathBuf>,
    },
    /// `sim door --object NAME [--start-jitter]`.
    Door {
        /// Object from the catalogue.
        object: String,
        /// The base's start pose off its nominal one by up to 0.2 m and 0.3 rad, drawn from
        /// the seed.
        start_jitter: bool,
    },
}

/// What to run.
#[derive(Debug, Clone)]
pub struct RunSpec {
    /// Folder of the run (config, report, logs, recording).
    pub dir: PathBuf,
    /// The task.
    pub task: RunTask,
    /// Every process's configuration (seed included).
    pub config: PathwiseConfig,
    /// Simulated seconds at most.
    pub seconds: f64,
    /// The run's clock.
    pub clock: pathwise_shared::clock::ClockMode,
}

/// What a run left.
#[derive(Debug, Clone)]
pub struct RunResult {
    /// The run report.
    pub report: Value,
    /// The recording's series.
    pub series: RunSeries,
    /// The command's exit code (0 success, 1 failed task).
    pub exit_code: i32,
}

impl RunResult {
    /// The task succeeded (the report's `success`).
    pub fn success(&self) -> bool {
        self.report["success"].as_bool().unwrap_or(false)
    }

    /// Simulated seconds until success: the door task's `time_to_success_s`, the reach
    /// sequence's `sequence_done_s`.
    pub fn time_to_success_s(&self) -> Option<f64> {
        let t = &self.report["task"];
        t["time_to_success_s"]
            .as_f64()
            .or_else(|| t["sequence_done_s"].as_f64())
    }

    /// The planner's median rate (Hz, wall clock).
    pub fn planner_rate_hz(&self) -> f64 {
        self.report["planner"]["rate_hz"]["p50"]
            .as_f64()
            .unwrap_or(f64::NAN)
    }

    /// Mean of the nominal sequence's cost over the run.
    pub fn mean_cost(&self) -> f64 {
        let c: Vec<f64> = self
            .series
            .planner
            .iter()
            .map(|p| p.cost_nominal)
            .filter(|c| c.is_finite())
            .collect();
        if c.is_empty() {
            f64::NAN
        } else {
            c.iter().sum::<f64>() / c.len() as f64
        }
    }
}

/// Runs `spec` to its end with this binary; its output goes to `dir/run.log`. With `resume`,
/// a folder that already holds a report of a run of the same configuration, task and length
/// is read instead of run again (an interrupted `experiments` continues where it stopped).
pub fn run(spec: &RunSpec, resume: bool) -> Result<RunResult, String> {
    std::fs::create_dir_all(&spec.dir)
        .map_err(|e| format!("cannot create {}: {e}", spec.dir.display()))?;
    let config = spec.dir.join("config.toml");
    let text = toml::to_string(&spec.config)
        .map_err(|e| format!("cannot write the run's configuration: {e}"))?;
    let report = spec.dir.join("report.json");
    let what = spec.dir.join("run.txt");
    let what_text = format!(
        "{:?}, {} s, {} clock\n",
        spec.task,
        spec.seconds,
        spec.clock.as_str()
    );
    let same = |p: &Path, t: &str| std::fs::read_to_string(p).is_ok_and(|old| old == t);
    if resume && report.exists() && same(&config, &text) && same(&what, &what_text) {
        return read_result(&report, None);
    }
    std::fs::write(&config, text).map_err(|e| format!("{}: {e}", config.display()))?;
    std::fs::write(&what, what_text).map_err(|e| format!("{}: {e}", what.display()))?;
    let _ = std::fs::remove_file(&report);
    let exe = std::env::current_exe().map_err(|e| format!("cannot find this binary: {e}"))?;
    let mut cmd = Command::new(exe);
    match &spec.task {
        RunTask::Reach { targets } => {
            cmd.args(["sim", "reach"]);
            if let Some(t) = targets {
                cmd.arg("--targets").arg(t);
            }
        }
        RunTask::Door {
            object,
            start_jitter,
        } => {
            cmd.args(["sim", "door", "--object", object]);
            if *start_jitter {
                cmd.arg("--start-jitter");
            }
        }
    }
    cmd.arg("--seconds")
        .arg(spec.seconds.to_string())
        .arg("--wall-limit")
        .arg(wall_limit_s(spec).to_string())
        .arg("--clock")
        .arg(spec.clock.as_str())
        .arg("--config")
        .arg(&config)
        .arg("--report")
        .arg(&report);
    let log = std::fs::File::create(spec.dir.join("run.log"))
        .map_err(|e| format!("{}: {e}", spec.dir.join("run.log").display()))?;
    let log2 = log.try_clone().map_err(|e| e.to_string())?;
    let status = cmd
        .stdin(Stdio::null())
        .stdout(log)
        .stderr(log2)
        .status()
        .map_err(|e| format!("cannot start the run in {}: {e}", spec.dir.display()))?;
    read_result(&report, Some(status.code().unwrap_or(-1)))
}

/// Wall seconds a run may take before its stack is stopped. On the simulated clock the clock
/// waits for every plan, so a slow planner slows the run: the rapier rollout model ran the
/// door 14-17 times slower than real time with two runs at a time on 2 cores (success at
/// 20-30 s simulated after 345-427 s of wall time), and the default limit of `sim` (600 s)
/// stopped a 60 s run half-way. 40 wall seconds per simulated second leave room for that; on
/// the realtime clock a run takes its length plus the stack's start and stop.
fn wall_limit_s(spec: &RunSpec) -> f64 {
    match spec.clock {
        pathwise_shared::clock::ClockMode::Sim => (40.0 * spec.seconds).max(600.0),
        pathwise_shared::clock::ClockMode::Realtime => spec.seconds + 120.0,
    }
}

/// The result a run left in `report` (its exit code when it was just run). A run stopped at
/// its wall-clock limit has no outcome of its task, and is an error.
fn read_result(report: &Path, exit_code: Option<i32>) -> Result<RunResult, String> {
    let dir = report.parent().unwrap_or(Path::new("."));
    let text = std::fs::read_to_string(report).map_err(|e| {
        format!(
            "the run in {} wrote no report (exit code {exit_code:?}; see run.log): {e}",
            dir.display()
        )
    })?;
    let report: Value =
        serde_json::from_str(&text).map_err(|e| format!("{}: {e}", dir.display()))?;
    if report["timed_out"] == true {
        return Err(format!(
            "the run in {} hit its wall-clock limit after {:.1} s simulated, {:.0} s wall: \
             its task has no outcome",
            dir.display(),
            report["sim_seconds"].as_f64().unwrap_or(f64::NAN),
            report["wall_seconds"].as_f64().unwrap_or(f64::NAN)
        ));
    }
    let recording = report["artifacts"]["recording"]
        .as_str()
        .map(PathBuf::from)
        .ok_or_else(|| format!("{}: no recording in the report", dir.display()))?;
    let series = RunSeries::read(&recording)?;
    let exit_code = exit_code.unwrap_or(if report["success"] == true { 0 } else { 1 });
    Ok(RunResult {
        report,
        series,
        exit_code,
    })
}

/// The built-in reach configuration (`config/kinematic.toml`, what `sim reach` uses by
/// default).
pub fn reach_config() -> PathwiseConfig {
    PathwiseConfig::from_toml_str(
        crate::sim_reach::KINEMATIC_TOML,
        Path::new("<builtin config/kinematic.toml>"),
    )
    .expect("the built-in kinematic configuration is valid")
}

/// The default configuration (what `sim door` uses by default).
pub fn door_config() -> PathwiseConfig {
    PathwiseConfig::default()
}

#[cfg(test)]
mod tests {
    use super::*;
    use pathwise_shared::clock::ClockMode;

    fn spec(seconds: f64, clock: ClockMode) -> RunSpec {
        RunSpec {
            dir: PathBuf::from("unused"),
            config: door_config(),
            task: RunTask::Door {
                object: "door".into(),
                start_jitter: false,
            },
            seconds,
            clock,
        }
    }

    #[test]
    fn a_run_on_the_simulated_clock_may_take_forty_wall_seconds_per_simulated_second() {
        assert_eq!(wall_limit_s(&spec(60.0, ClockMode::Sim)), 2400.0);
        assert_eq!(wall_limit_s(&spec(5.0, ClockMode::Sim)), 600.0);
        assert_eq!(wall_limit_s(&spec(60.0, ClockMode::Realtime)), 180.0);
    }

    #[test]
    fn a_run_stopped_at_its_wall_clock_limit_has_no_outcome() {
        let dir = std::env::temp_dir().join(format!("pw-wall-limit-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let report = dir.join("report.json");
        std::fs::write(
            &report,
            r#"{"timed_out": true, "sim_seconds": 33.088, "wall_seconds": 600.4, "success": false}"#,
        )
        .unwrap();
        let err = read_result(&report, Some(1)).expect_err("an error");
        assert!(
            err.contains("wall-clock limit after 33.1 s simulated, 600 s wall"),
            "{err}"
        );
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
