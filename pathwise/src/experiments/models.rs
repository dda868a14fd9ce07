//! Planner rate and rollout throughput of every manipulation rollout model, side by side: the
//! reduced-order model and rapier3d (the paper's choice: the simulator itself in the rollouts)
//! on the same door task, with the same rollouts and horizon.

use super::experiment::{
    results_of, seeded_runs, Experiment, ExperimentOutput, FinishedRun, PlannedRun, Size,
};
use super::runner::{door_config, RunTask};
use super::stats::median;
use super::table::{num, Table};
use crate::plots::{render, Bar, Panel};
use pathwise_shared::config::ManipulationModelKind;
use serde_json::json;
use std::path::Path;

/// The models experiment.
pub struct Models;

const MODELS: [ManipulationModelKind; 2] = [
    ManipulationModelKind::Reduced,
    ManipulationModelKind::Rapier,
];

impl Experiment for Models {
    fn name(&self) -> &'static str {
        "models"
    }

    fn title(&self) -> &'static str {
        "Planner rate and rollout throughput per manipulation model"
    }

    fn plan(&self, size: &Size, dir: &Path) -> Vec<PlannedRun> {
        let task = RunTask::Door {
            object: size.manipulation_object.clone(),
            start_jitter: false,
        };
        MODELS
            .iter()
            .flat_map(|model| {
                let mut config = door_config();
                config.manipulation.model = *model;
                let name = model.as_str();
                seeded_runs(size, dir, name, name, &task, &config, size.door_seconds)
            })
            .collect()
    }

    fn summarise(
        &self,
        size: &Size,
        runs: &[FinishedRun],
        dir: &Path,
    ) -> Result<ExperimentOutput, String> {
        let mut table = Table::new(&[
            "model",
            "runs",
            "succeeded",
            "planner p50 (Hz)",
            "iteration p50 (ms)",
            "rollout stage p50 (ms)",
            "rollouts x steps",
            "rollout steps per second",
        ]);
        let (mut rate_bars, mut steps_bars) = (Vec::new(), Vec::new());
        for model in MODELS {
            let res = results_of(runs, model.as_str());
            let p = |key: &str, sub: &str| {
                median(
                    &res.iter()
                        .map(|r| r.report["planner"][key][sub].as_f64().unwrap_or(f64::NAN))
                        .collect::<Vec<_>>(),
                )
            };
            let hz = p("rate_hz", "p50");
            let ms = p("iteration_ms", "p50");
            let rollout_us = p("stage_us_p50", "rollout");
            let shape = res.first().map(|r| {
                let pl = &r.report["planner"];
                (
                    pl["rollouts"].as_f64().unwrap_or(0.0),
                    pl["horizon_steps"].as_f64().unwrap_or(0.0),
                )
            });
            let (rollouts, steps) = shape.unwrap_or((f64::NAN, f64::NAN));
            // every rollout step of an iteration, per second of rollout stage
            let throughput = rollouts * steps / (rollout_us * 1e-6);
            rate_bars.push(Bar {
                label: model.as_str().into(),
                value: if hz.is_finite() { hz } else { 0.0 },
                error: 0.0,
            });
            steps_bars.push(Bar {
                label: model.as_str().into(),
                value: if throughput.is_finite() {
                    throughput * 1e-3
                } else {
                    0.0
                },
                error: 0.0,
            });
            table.push(vec![
                json!(model.as_str()),
                json!(res.len()),
                json!(res.iter().filter(|r| r.success()).count()),
                num(hz),
                num(ms),
                num(rollout_us * 1e-3),
                json!(format!("{rollouts} x {steps}")),
                num(throughput),
            ]);
        }
        let bars = |title: &str, y: &str, b: Vec<Bar>| Panel::bars(title, "rollout model", y, b);
        let figure = dir.join("models.png");
        render(
            &figure,
            self.title(),
            &[
                bars("Planner rate (median of the runs' p50)", "Hz", rate_bars),
                bars(
                    "Rollout throughput (rollout steps per second of the rollout stage)",
                    "thousand steps / s",
                    steps_bars,
                ),
            ],
        )?;
        Ok(ExperimentOutput {
            figure,
            table,
            caption: format!(
                "`sim door --object {}`, {} seed(s) per model, at most {} s simulated, the \
                 default planner (rollouts, horizon, threads) for both.",
                size.manipulation_object, size.seeds, size.door_seconds
            ),
        })
    }
}
