//! The whole-body scenes over a jittered batch: the reach sequence past a wall and over a
//! table, the reach sequence with a person walking across it, and the door beside a cabinet
//! (`sim reach --scene`, `sim door --scene`). The seed moves every obstacle by up to 5 cm and
//! turns every box by up to 0.05 rad (`scenarios::jittered`), draws the planner's noise and,
//! for the door, the base's start pose (`--start-jitter`). Each run reports success, every
//! link's smallest clearance and every contact, measured by the bridge on the description's
//! own shapes.

use super::experiment::{results_of, Experiment, ExperimentOutput, FinishedRun, PlannedRun, Size};
use super::runner::{door_config, reach_config, RunResult, RunSpec, RunTask};
use super::stats::{mean_std, median};
use super::table::{mean_pm, num, Table};
use crate::plots::{render, Bar, Panel};
use crate::scenarios;
use pathwise_simbridge::obstacle_monitor::ObstacleReport;
use serde_json::json;
use std::path::Path;

/// The scenes experiment.
pub struct Scenes;

/// The scenes, in the order of the table: (scene, whether it is a door run).
const SCENES: [(&str, bool); 3] = [
    ("table-and-wall", false),
    ("person", false),
    ("cabinet", true),
];

/// Contacts of a run's report that the planner caused
/// ([`ObstacleReport::caused_contacts`]; none without the bridge's report).
fn caused_contacts(r: &RunResult) -> usize {
    serde_json::from_value::<ObstacleReport>(r.report["simbridge"]["obstacles"].clone())
        .map(|o| o.caused_contacts())
        .unwrap_or(0)
}

impl Experiment for Scenes {
    fn name(&self) -> &'static str {
        "scenes"
    }

    fn title(&self) -> &'static str {
        "Whole-body collision: success and clearance of the obstacle scenes"
    }

    fn plan(&self, size: &Size, dir: &Path) -> Vec<PlannedRun> {
        let mut runs = Vec::new();
        for (name, door) in SCENES {
            let scenario = scenarios::load(name).expect("the built-in scenes load");
            let targets = (!door).then(|| {
                let file = dir.join(format!("{name}-targets.toml"));
                let _ = std::fs::create_dir_all(dir);
                // a folder that cannot be written fails each run with its reason
                let _ = std::fs::write(&file, scenarios::targets_toml(&scenario.targets));
                file
            });
            for seed in 1..=size.seeds {
                let mut config = if door { door_config() } else { reach_config() };
                config.planner.seed = seed;
                config.scene.obstacle = scenarios::jittered(&scenario.obstacles, seed);
                let task = if door {
                    RunTask::Door {
                        object: "door".into(),
                        start_jitter: true,
                    }
                } else {
                    RunTask::Reach {
                        targets: targets.clone(),
                    }
                };
                runs.push(PlannedRun {
                    variant: name.into(),
                    seed,
                    spec: RunSpec {
                        dir: dir.join(format!("{name}-seed{seed}")),
                        task,
                        config,
                        seconds: if door {
                            size.door_seconds
                        } else {
                            size.reach_seconds
                        },
                        clock: size.clock,
                    },
                });
            }
        }
        runs
    }

    fn summarise(
        &self,
        size: &Size,
        runs: &[FinishedRun],
        dir: &Path,
    ) -> Result<ExperimentOutput, String> {
        let mut table = Table::new(&[
            "scene",
            "runs",
            "succeeded",
            "runs with a contact",
            "closest approach min (m)",
            "closest approach median (m)",
            "closest link",
            "time to success (s)",
            "planner p50 (Hz)",
        ]);
        let (mut rate_bars, mut clearance_bars) = (Vec::new(), Vec::new());
        for (name, _) in SCENES {
            let res = results_of(runs, name);
            let ok = res.iter().filter(|r| r.success()).count();
            let touched = res.iter().filter(|r| caused_contacts(r) > 0).count();
            let closest: Vec<(f64, String)> = res
                .iter()
                .filter_map(|r| {
                    let o = &r.report["simbridge"]["obstacles"];
                    Some((
                        o["min_clearance_m"].as_f64()?,
                        o["min_clearance_link"].as_str().unwrap_or("").to_string(),
                    ))
                })
                .collect();
            let min = closest
                .iter()
                .min_by(|a, b| a.0.total_cmp(&b.0))
                .cloned()
                .unwrap_or((f64::NAN, String::new()));
            let med = median(&closest.iter().map(|c| c.0).collect::<Vec<_>>());
            let times: Vec<f64> = res
                .iter()
                .filter(|r| r.success())
                .filter_map(|r| r.time_to_success_s())
                .collect();
            let (mt, st) = mean_std(&times);
            let hz = median(&res.iter().map(|r| r.planner_rate_hz()).collect::<Vec<_>>());
            let rate = if res.is_empty() {
                0.0
            } else {
                ok as f64 / res.len() as f64
            };
            rate_bars.push(Bar {
                label: name.into(),
                value: rate,
                error: 0.0,
            });
            clearance_bars.push(Bar {
                label: name.into(),
                value: if med.is_finite() { med } else { 0.0 },
                error: 0.0,
            });
            table.push(vec![
                json!(name),
                json!(res.len()),
                json!(ok),
                json!(touched),
                num(min.0),
                num(med),
                json!(min.1),
                mean_pm(mt, st),
                num(hz),
            ]);
        }
        let figure = dir.join("scenes.png");
        render(
            &figure,
            self.title(),
            &[
                Panel::bars("Success rate over seeds", "scene", "fraction", rate_bars),
                Panel::bars(
                    "Closest approach of any link to any obstacle, median over seeds",
                    "scene",
                    "m",
                    clearance_bars,
                ),
            ],
        )?;
        Ok(ExperimentOutput {
            figure,
            table,
            caption: format!(
                "`sim reach --scene table-and-wall`, `sim reach --scene person` and `sim door \
                 --scene cabinet --start-jitter`, {} seed(s) each (the seed moves every obstacle \
                 by up to {} m and turns every box by up to {} rad, draws the planner's noise \
                 and the door run's start pose), at most {} s (reach) and {} s (door) on the {} \
                 clock; a contact is a link within 1 mm of an obstacle in the bridge's world \
                 (one the run started in and left not counted); success: every target reached \
                 (or the door open) with no contact and no command beyond a limit.",
                size.seeds,
                scenarios::JITTER_M,
                scenarios::JITTER_RAD,
                size.reach_seconds,
                size.door_seconds,
                size.clock.as_str()
            ),
        })
    }
}
