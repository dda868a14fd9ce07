//! The per-run figures of a run folder: drawn at the end of every `sim` run, and again by
//! `pathwise plot RUN_DIR` (e.g. after changing the figures, or for a run of an older build).

use super::run_animation::{render_animation, AnimationInputs};
use super::run_plots::{render_run, RunPlotInputs};
use super::run_series::RunSeries;
use pathwise_lowlevel::runner::TrackerSummary;
use pathwise_shared::config::PathwiseConfig;
use pathwise_shared::model::SerialChain;
use serde_json::Value;
use std::path::{Path, PathBuf};

/// The per-run figures of the run folder `run_dir` (its `recording.mcap`), drawn with the
/// robot of `config` (the defaults when `None`) and the tracker's histogram of `tracker`.
pub fn render_run_dir(
    run_dir: &Path,
    config: Option<&Path>,
    object_target: Option<f64>,
    tracker: Option<&TrackerSummary>,
) -> Result<Vec<PathBuf>, String> {
    let cfg = PathwiseConfig::load(config).map_err(|e| e.to_string())?;
    let desc = cfg.robot_description().ok();
    let chain = desc
        .as_ref()
        .and_then(|d| SerialChain::new(d, None, &cfg.robot.tip_link).ok());
    let (bins, meaning) = match tracker {
        Some(t) => (
            t.lateness_histogram_us
                .iter()
                .map(|b| (b[0], b[1], b[2]))
                .collect(),
            if t.clock == "sim" {
                "State-to-command latency per tick (simulated clock: the bridge waits for the tick)"
            } else {
                "Wake-up lateness per tick (realtime clock)"
            },
        ),
        None => (Vec::new(), "no tracker statistics"),
    };
    let recording = run_dir.join("recording.mcap");
    let mut paths = render_run(&RunPlotInputs {
        out_dir: run_dir,
        recording: &recording,
        lateness_bins: bins,
        lateness_meaning: meaning,
        object_target,
        chain: chain.as_ref(),
    })?;
    // the moving picture, from the same recording
    if let (Some(desc), Some(chain)) = (&desc, &chain) {
        let run = RunSeries::read(&recording)?;
        let inputs = AnimationInputs {
            desc,
            chain,
            object: object_target.map(|_| &cfg.sim.object),
            object_target,
        };
        paths.push(render_animation(run_dir, &run, &inputs)?);
    }
    Ok(paths)
}

/// Arguments of `pathwise plot`.
#[derive(Debug, Clone, clap::Args)]
pub struct PlotArgs {
    /// A run folder (holds `report.json`, `recording.mcap` and `lowlevel.json`).
    pub run_dir: PathBuf,
}

/// `pathwise plot RUN_DIR`: draws the run's figures again; prints their paths.
pub fn plot_command(a: &PlotArgs) -> Result<i32, String> {
    let read = |name: &str| std::fs::read_to_string(a.run_dir.join(name));
    let report: Value = match read("report.json") {
        Ok(t) => serde_json::from_str(&t).map_err(|e| {
            format!(
                "{}: not a run report: {e}",
                a.run_dir.join("report.json").display()
            )
        })?,
        Err(e) => {
            return Err(format!(
                "{}: {e} (a run folder holds report.json)",
                a.run_dir.join("report.json").display()
            ))
        }
    };
    let tracker: Option<TrackerSummary> = read("lowlevel.json")
        .ok()
        .and_then(|t| serde_json::from_str(&t).ok());
    let config = report["artifacts"]["config"].as_str().map(PathBuf::from);
    let paths = render_run_dir(
        &a.run_dir,
        config.as_deref(),
        report["task"]["object_target"].as_f64(),
        tracker.as_ref(),
    )?;
    for p in paths {
        println!("{}", p.display());
    }
    Ok(0)
}
