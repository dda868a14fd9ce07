//! Momentum vs plain MPPI (paper Fig. 5): the momentum update with alpha 0.1, beta 0.99
//! against the plain update it reduces to at alpha 1, beta 0 (eqs. 31-32), on target reaching
//! (the kinematic non-holonomic robot) and on object manipulation (the dynamic 10-DOF robot
//! opening an object through contact), cost over time as mean +- std over seeds.

use super::experiment::{
    results_of, seeded_runs, Experiment, ExperimentOutput, FinishedRun, PlannedRun, Size,
};
use super::runner::{door_config, reach_config, RunTask};
use super::stats::{grid, mean_band, mean_std};
use super::table::{mean_pm, num, Table};
use crate::plots::{render, Panel, Series};
use serde_json::json;
use std::path::Path;

/// The momentum experiment.
pub struct Momentum;

/// (name, alpha, beta).
const VARIANTS: [(&str, f64, f64); 2] = [("momentum", 0.1, 0.99), ("plain", 1.0, 0.0)];

fn tasks(size: &Size) -> [(&'static str, RunTask, f64); 2] {
    [
        (
            "reach",
            RunTask::Reach {
                targets: size.reach_targets.clone(),
            },
            size.reach_seconds,
        ),
        (
            "manipulation",
            RunTask::Door {
                object: size.manipulation_object.clone(),
                start_jitter: false,
            },
            size.door_seconds,
        ),
    ]
}

impl Experiment for Momentum {
    fn name(&self) -> &'static str {
        "momentum"
    }

    fn title(&self) -> &'static str {
        "Momentum vs plain MPPI (paper Fig. 5)"
    }

    fn plan(&self, size: &Size, dir: &Path) -> Vec<PlannedRun> {
        let mut out = Vec::new();
        for (task, run_task, seconds) in tasks(size) {
            for (variant, alpha, beta) in VARIANTS {
                let mut config = match run_task {
                    RunTask::Reach { .. } => reach_config(),
                    RunTask::Door { .. } => door_config(),
                };
                config.planner.alpha = alpha;
                config.planner.beta = beta;
                let (key, folder) = (format!("{task}/{variant}"), format!("{task}-{variant}"));
                out.extend(seeded_runs(
                    size, dir, &key, &folder, &run_task, &config, seconds,
                ));
            }
        }
        out
    }

    fn summarise(
        &self,
        size: &Size,
        runs: &[FinishedRun],
        dir: &Path,
    ) -> Result<ExperimentOutput, String> {
        let mut table = Table::new(&[
            "task",
            "variant (alpha, beta)",
            "runs",
            "succeeded",
            "mean cost",
            "time to success (s)",
            "planner (Hz)",
        ]);
        let mut panels = Vec::new();
        for (task, _, seconds) in tasks(size) {
            let mut series = Vec::new();
            for (variant, alpha, beta) in VARIANTS {
                let res = results_of(runs, &format!("{task}/{variant}"));
                let costs: Vec<Vec<(f64, f64)>> =
                    res.iter().map(|r| r.series.cost_windows(0.25)).collect();
                let (line, band) = mean_band(&costs, &grid(seconds, 200));
                series.push(Series {
                    label: format!("{variant} (alpha {alpha}, beta {beta})"),
                    points: line,
                    band,
                    markers: false,
                });
                let mean_costs: Vec<f64> = res.iter().map(|r| r.mean_cost()).collect();
                let times: Vec<f64> = res
                    .iter()
                    .filter(|r| r.success())
                    .filter_map(|r| r.time_to_success_s())
                    .collect();
                let rates: Vec<f64> = res.iter().map(|r| r.planner_rate_hz()).collect();
                let (mc, sc) = mean_std(&mean_costs);
                let (mt, st) = mean_std(&times);
                table.push(vec![
                    json!(task),
                    json!(format!("{variant} ({alpha}, {beta})")),
                    json!(res.len()),
                    json!(res.iter().filter(|r| r.success()).count()),
                    mean_pm(mc, sc),
                    mean_pm(mt, st),
                    num(mean_std(&rates).0),
                ]);
            }
            panels.push(
                Panel::lines(
                    &format!("{task}: nominal cost, mean +- std over seeds (0.25 s windows)"),
                    size.time_axis(),
                    "cost",
                    series,
                )
                .with_log_y(),
            );
        }
        let figure = dir.join("momentum.png");
        render(&figure, self.title(), &panels)?;
        Ok(ExperimentOutput {
            figure,
            table,
            caption: format!(
                "Each variant {} seed(s); reach: `sim reach` with the kinematic configuration \
                 ({} s simulated), manipulation: `sim door --object {}` ({} s simulated). Mean \
                 cost: the nominal sequence's cost averaged over the run.",
                size.seeds, size.reach_seconds, size.manipulation_object, size.door_seconds
            ),
        })
    }
}
