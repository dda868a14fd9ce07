//! Planner rate with different end-effector collision shapes through the whole door task
//! (paper Table I and Fig. 8): the rapier rollout model with the hand as its triangle mesh, as
//! the convex hull of that mesh, as the hook's primitives (two boxes) and as capsules, the
//! paper's 20 rollouts, 1 s horizon and 0.015 s step (our defaults).

use super::experiment::{
    results_of, seeded_runs, Experiment, ExperimentOutput, FinishedRun, PlannedRun, Size,
};
use super::runner::{door_config, RunTask};
use super::stats::{grid, mean_band, mean_std};
use super::table::{mean_pm, num, Table};
use crate::plots::{render, window_means, Panel, Series};
use pathwise_shared::config::{HandShapeKind, ManipulationModelKind};
use serde_json::json;
use std::path::Path;

/// The shapes experiment.
pub struct Shapes;

/// The door of the paper's experiment.
const OBJECT: &str = "door";

impl Experiment for Shapes {
    fn name(&self) -> &'static str {
        "shapes"
    }

    fn title(&self) -> &'static str {
        "Planner rate per end-effector collision shape, door task (paper Table I, Fig. 8)"
    }

    fn plan(&self, size: &Size, dir: &Path) -> Vec<PlannedRun> {
        let task = RunTask::Door {
            object: OBJECT.into(),
            start_jitter: false,
        };
        HandShapeKind::ALL
            .iter()
            .flat_map(|shape| {
                let mut config = door_config();
                config.manipulation.model = ManipulationModelKind::Rapier;
                config.manipulation.hand_shape = *shape;
                let name = shape.as_str();
                let size = Size {
                    seeds: size.shapes_seeds,
                    ..size.clone()
                };
                seeded_runs(&size, dir, name, name, &task, &config, size.shapes_seconds)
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
            "hand shape",
            "runs",
            "succeeded",
            "rate mean ± std (Hz)",
            "rate min (Hz)",
            "rate max (Hz)",
            "rate in contact (Hz)",
            "iterations",
        ]);
        let mut series = Vec::new();
        for shape in HandShapeKind::ALL {
            let res = results_of(runs, shape.as_str());
            let rates: Vec<f64> = res
                .iter()
                .flat_map(|r| r.series.iteration_hz().into_iter().map(|p| p.1))
                .collect();
            let contact: Vec<f64> = res
                .iter()
                .flat_map(|r| {
                    r.series
                        .planner
                        .iter()
                        .filter(|p| p.phase == 3 && p.iteration_ms > 0.0)
                        .map(|p| 1e3 / p.iteration_ms)
                        .collect::<Vec<_>>()
                })
                .collect();
            let (m, s) = mean_std(&rates);
            let lo = rates.iter().copied().fold(f64::INFINITY, f64::min);
            let hi = rates.iter().copied().fold(f64::NEG_INFINITY, f64::max);
            table.push(vec![
                json!(shape.as_str()),
                json!(res.len()),
                json!(res.iter().filter(|r| r.success()).count()),
                mean_pm(m, s),
                num(lo),
                num(hi),
                num(mean_std(&contact).0),
                json!(rates.len()),
            ]);
            // Fig. 8: the rate over the run, in 0.25 s windows of the run's clock
            let windows: Vec<Vec<(f64, f64)>> = res
                .iter()
                .map(|r| window_means(&r.series.iteration_hz(), 0.25))
                .collect();
            let (line, band) = mean_band(&windows, &grid(size.shapes_seconds, 200));
            series.push(Series {
                label: shape.as_str().into(),
                points: line,
                band,
                markers: false,
            });
        }
        let figure = dir.join("shapes.png");
        render(
            &figure,
            self.title(),
            &[Panel::lines(
                "Planner rate (wall clock, 0.25 s windows of the run's clock, mean +- std over seeds)",
                size.time_axis(),
                "Hz",
                series,
            )],
        )?;
        Ok(ExperimentOutput {
            figure,
            table,
            caption: format!(
                "`sim door --object {OBJECT}` with the rapier rollout model \
                 (`manipulation.model = \"rapier\"`) and each `manipulation.hand_shape`, {} \
                 seed(s), at most {} s on the {} clock. Rate in contact: iterations of the \
                 manipulate phase.",
                size.shapes_seeds,
                size.shapes_seconds,
                size.clock.as_str()
            ),
        })
    }
}
