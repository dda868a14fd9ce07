//! Success rate and time to success per object over seeds: `sim door --start-jitter` on every
//! object of the catalogue (the success protocol): the seed draws the base's start pose, up to
//! 0.2 m and 0.3 rad off its nominal one, and the planner's noise.

use super::experiment::{
    results_of, seeded_runs, Experiment, ExperimentOutput, FinishedRun, PlannedRun, Size,
};
use super::runner::{door_config, RunTask};
use super::stats::{mean_std, median};
use super::table::{mean_pm, num, Table};
use crate::plots::{render, Bar, Panel};
use pathwise_shared::clock::ClockMode;
use serde_json::json;
use std::path::Path;

/// The success experiment.
pub struct Success;

impl Experiment for Success {
    fn name(&self) -> &'static str {
        "success"
    }

    fn title(&self) -> &'static str {
        "Success rate and time to success per object"
    }

    fn plan(&self, size: &Size, dir: &Path) -> Vec<PlannedRun> {
        let mut config = door_config();
        config.manipulation.model = size.model;
        if let Some(hz) = size.sim_rate_hz {
            config.kinematic.sim_rate_hz = hz;
        }
        if let Some(b) = size.rapier_batch {
            config.manipulation.rapier_batch = b;
        }
        size.objects
            .iter()
            .flat_map(|object| {
                let task = RunTask::Door {
                    object: object.clone(),
                    start_jitter: true,
                };
                seeded_runs(size, dir, object, object, &task, &config, size.door_seconds)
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
            "object",
            "runs",
            "succeeded",
            "success rate",
            "time to success (s)",
            "planner p50 (Hz)",
        ]);
        let (mut rate_bars, mut time_bars) = (Vec::new(), Vec::new());
        for object in &size.objects {
            let res = results_of(runs, object);
            let ok = res.iter().filter(|r| r.success()).count();
            let rate = if res.is_empty() {
                f64::NAN
            } else {
                ok as f64 / res.len() as f64
            };
            let times: Vec<f64> = res
                .iter()
                .filter(|r| r.success())
                .filter_map(|r| r.time_to_success_s())
                .collect();
            let (mt, st) = mean_std(&times);
            let hz = median(&res.iter().map(|r| r.planner_rate_hz()).collect::<Vec<_>>());
            rate_bars.push(Bar {
                label: object.clone(),
                value: if rate.is_finite() { rate } else { 0.0 },
                error: 0.0,
            });
            time_bars.push(Bar {
                label: object.clone(),
                value: if mt.is_finite() { mt } else { 0.0 },
                error: if st.is_finite() { st } else { 0.0 },
            });
            table.push(vec![
                json!(object),
                json!(res.len()),
                json!(ok),
                num(rate),
                mean_pm(mt, st),
                num(hz),
            ]);
        }
        let bars = |title: &str, y: &str, b: Vec<Bar>| Panel::bars(title, "object", y, b);
        let figure = dir.join("success.png");
        render(
            &figure,
            self.title(),
            &[
                bars("Success rate over seeds", "fraction", rate_bars),
                bars(
                    "Time to success of the successful runs, mean +- std",
                    "s (of the run's clock)",
                    time_bars,
                ),
            ],
        )?;
        Ok(ExperimentOutput {
            figure,
            table,
            caption: format!(
                "`sim door --object NAME --start-jitter --seed S`, {} seed(s) per object (the \
                 seed draws the base's start pose, up to 0.2 m and 0.3 rad off, and the \
                 planner's noise), the {} rollout model, at most {} s on the {} clock{}; \
                 success: the object within its tolerance of the target for 0.5 s and no \
                 command beyond a limit.",
                size.seeds,
                size.model.as_str(),
                size.door_seconds,
                size.clock.as_str(),
                match size.clock {
                    ClockMode::Sim => format!(
                        " ({} plans per simulated second)",
                        size.sim_rate_hz
                            .unwrap_or_else(|| door_config().kinematic.sim_rate_hz)
                    ),
                    ClockMode::Realtime => String::new(),
                }
            ),
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use pathwise_shared::config::ManipulationModelKind;

    #[test]
    fn every_run_plans_at_the_sim_rate_and_with_the_model_and_batch_asked_for() {
        let size = Size {
            seeds: 2,
            reach_seconds: 1.0,
            reach_targets: None,
            door_seconds: 60.0,
            shapes_seconds: 1.0,
            shapes_seeds: 1,
            rollouts: vec![20],
            objects: vec!["door".into(), "drawer".into()],
            manipulation_object: "drawer".into(),
            clock: ClockMode::Sim,
            model: ManipulationModelKind::Rapier,
            sim_rate_hz: Some(100.0),
            rapier_batch: Some(7),
        };
        let runs = Success.plan(&size, Path::new("unused"));
        assert_eq!(runs.len(), 4);
        for r in &runs {
            assert_eq!(r.spec.config.kinematic.sim_rate_hz, 100.0);
            assert_eq!(
                r.spec.config.manipulation.model,
                ManipulationModelKind::Rapier
            );
            assert_eq!(r.spec.config.manipulation.rapier_batch, 7);
        }
        let default = Success.plan(
            &Size {
                sim_rate_hz: None,
                rapier_batch: None,
                ..size
            },
            Path::new("unused"),
        );
        assert_eq!(
            default[0].spec.config.kinematic.sim_rate_hz,
            door_config().kinematic.sim_rate_hz
        );
        assert_eq!(
            default[0].spec.config.manipulation.rapier_batch,
            door_config().manipulation.rapier_batch
        );
    }
}
