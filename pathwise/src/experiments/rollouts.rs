//! Average cost as a function of the number of rollouts (paper Fig. 6), on the reach task of
//! the mobile manipulator on a non-holonomic base, with the planner rate each count costs.

use super::experiment::{
    results_of, seeded_runs, Experiment, ExperimentOutput, FinishedRun, PlannedRun, Size,
};
use super::runner::{reach_config, RunTask};
use super::stats::{mean_std, median};
use super::table::{mean_pm, num, Table};
use crate::plots::{render, Panel, Series};
use serde_json::json;
use std::path::Path;

/// The rollouts experiment.
pub struct Rollouts;

impl Experiment for Rollouts {
    fn name(&self) -> &'static str {
        "rollouts"
    }

    fn title(&self) -> &'static str {
        "Average cost vs number of rollouts (paper Fig. 6)"
    }

    fn plan(&self, size: &Size, dir: &Path) -> Vec<PlannedRun> {
        let task = RunTask::Reach {
            targets: size.reach_targets.clone(),
        };
        size.rollouts
            .iter()
            .flat_map(|&n| {
                let mut config = reach_config();
                config.planner.rollouts = n;
                let (variant, folder) = (n.to_string(), format!("rollouts{n}"));
                seeded_runs(
                    size,
                    dir,
                    &variant,
                    &folder,
                    &task,
                    &config,
                    size.reach_seconds,
                )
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
            "rollouts",
            "runs",
            "sequence done",
            "mean cost",
            "planner p50 (Hz)",
            "iteration p50 (ms)",
        ]);
        let (mut cost, mut band, mut rate) = (Vec::new(), Vec::new(), Vec::new());
        for &n in &size.rollouts {
            let res = results_of(runs, &n.to_string());
            let (m, s) = mean_std(&res.iter().map(|r| r.mean_cost()).collect::<Vec<_>>());
            let hz = median(&res.iter().map(|r| r.planner_rate_hz()).collect::<Vec<_>>());
            let ms = median(
                &res.iter()
                    .map(|r| {
                        r.report["planner"]["iteration_ms"]["p50"]
                            .as_f64()
                            .unwrap_or(f64::NAN)
                    })
                    .collect::<Vec<_>>(),
            );
            if m.is_finite() {
                cost.push((n as f64, m));
                band.push((n as f64, m - s, m + s));
            }
            if hz.is_finite() {
                rate.push((n as f64, hz));
            }
            table.push(vec![
                json!(n),
                json!(res.len()),
                json!(res.iter().filter(|r| r.success()).count()),
                mean_pm(m, s),
                num(hz),
                num(ms),
            ]);
        }
        let figure = dir.join("rollouts.png");
        let mut cost_panel = Panel::lines(
            "Mean nominal cost over the run, mean +- std over seeds",
            "rollouts (log)",
            "cost",
            vec![Series {
                label: "reach".into(),
                points: cost,
                band,
                markers: true,
            }],
        );
        cost_panel.log_x = true;
        let mut rate_panel = Panel::lines(
            "Planner rate (median over seeds of each run's p50)",
            "rollouts (log)",
            "Hz",
            vec![Series {
                label: "planner".into(),
                points: rate,
                band: Vec::new(),
                markers: true,
            }],
        );
        rate_panel.log_x = true;
        render(&figure, self.title(), &[cost_panel, rate_panel])?;
        Ok(ExperimentOutput {
            figure,
            table,
            caption: format!(
                "`sim reach` with the kinematic configuration, {} seed(s) per count, {} s \
                 simulated; the planner shares the two cores with the bridge, the tracker and \
                 the launcher.",
                size.seeds, size.reach_seconds
            ),
        })
    }
}
