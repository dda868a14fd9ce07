//! What every experiment has: a name, the runs it needs at a given size, and how it turns
//! their results into a figure and a table.

use super::runner::{RunResult, RunSpec, RunTask};
use super::table::Table;
use pathwise_shared::config::PathwiseConfig;
use std::path::{Path, PathBuf};

/// How big the experiments are.
#[derive(Debug, Clone)]
pub struct Size {
    /// Seeds per variant (1..=seeds).
    pub seeds: u64,
    /// Simulated seconds of a reach run.
    pub reach_seconds: f64,
    /// The reach targets (TOML); `None`: the six built-in ones.
    pub reach_targets: Option<PathBuf>,
    /// Simulated seconds of a door run.
    pub door_seconds: f64,
    /// Simulated seconds of a run of the shapes experiment (in contact, the triangle-mesh
    /// hand plans at a tenth of the rate of the others or less).
    pub shapes_seconds: f64,
    /// Seeds of the shapes experiment.
    pub shapes_seeds: u64,
    /// Rollout counts of the rollouts experiment.
    pub rollouts: Vec<usize>,
    /// Objects of the success experiment.
    pub objects: Vec<String>,
    /// Object of the momentum and models experiments.
    pub manipulation_object: String,
    /// The clock of every run: the simulated one (the bridge waits for each plan, planning
    /// costs no simulated time) or the realtime one (the planner's rate is what the machine
    /// gives it, as on the robot).
    pub clock: pathwise_shared::clock::ClockMode,
    /// The rollout model of the success experiment's runs.
    pub model: pathwise_shared::config::ManipulationModelKind,
    /// Plans per simulated second of the success experiment's runs on the simulated clock
    /// (`kinematic.sim_rate_hz`; none: the configuration's).
    pub sim_rate_hz: Option<f64>,
    /// Rollouts the rapier model of the success experiment's runs steps in one world
    /// (`manipulation.rapier_batch`; none: the configuration's).
    pub rapier_batch: Option<usize>,
}

impl Size {
    /// The time axis of a figure over the runs' time: simulated seconds on the simulated
    /// clock, seconds of the machine's clock on the realtime clock (both from the run's first
    /// state, [`crate::plots::RunSeries`]).
    pub fn time_axis(&self) -> &'static str {
        match self.clock {
            pathwise_shared::clock::ClockMode::Sim => "t (s, simulated)",
            pathwise_shared::clock::ClockMode::Realtime => "t (s, realtime clock)",
        }
    }
}

/// One run an experiment needs: its variant (what the summary groups by) and seed.
#[derive(Debug, Clone)]
pub struct PlannedRun {
    /// Variant key, e.g. "momentum/reach".
    pub variant: String,
    /// Seed.
    pub seed: u64,
    /// The run.
    pub spec: RunSpec,
}

/// A finished run: what was planned and what it left (or why it left nothing).
pub struct FinishedRun {
    /// The plan.
    pub planned: PlannedRun,
    /// The result.
    pub result: Result<RunResult, String>,
}

impl FinishedRun {
    /// The result, when the run wrote a report.
    pub fn ok(&self) -> Option<&RunResult> {
        self.result.as_ref().ok()
    }
}

/// An experiment's output: its figure and its table.
pub struct ExperimentOutput {
    /// The PNG.
    pub figure: PathBuf,
    /// The table.
    pub table: Table,
    /// A sentence on what was run and how to read it.
    pub caption: String,
}

/// One experiment.
pub trait Experiment {
    /// Command-line name.
    fn name(&self) -> &'static str;
    /// Heading of its section.
    fn title(&self) -> &'static str;
    /// The runs it needs; each run's folder is under `dir`.
    fn plan(&self, size: &Size, dir: &Path) -> Vec<PlannedRun>;
    /// Its figure (written into `dir`) and table from the finished runs.
    fn summarise(
        &self,
        size: &Size,
        runs: &[FinishedRun],
        dir: &Path,
    ) -> Result<ExperimentOutput, String>;
}

/// The finished runs of `variant`.
pub fn of_variant<'a>(runs: &'a [FinishedRun], variant: &str) -> Vec<&'a FinishedRun> {
    runs.iter()
        .filter(|r| r.planned.variant == variant)
        .collect()
}

/// The results (with reports) of `variant`.
pub fn results_of<'a>(runs: &'a [FinishedRun], variant: &str) -> Vec<&'a RunResult> {
    of_variant(runs, variant)
        .into_iter()
        .filter_map(|r| r.ok())
        .collect()
}

/// One run per seed (1..=`size.seeds`) of `variant`: `task` with `config` and the seed, for
/// `seconds`, each in the folder `dir/<folder>-seed<k>`.
pub fn seeded_runs(
    size: &Size,
    dir: &Path,
    variant: &str,
    folder: &str,
    task: &RunTask,
    config: &PathwiseConfig,
    seconds: f64,
) -> Vec<PlannedRun> {
    (1..=size.seeds)
        .map(|seed| {
            let mut config = config.clone();
            config.planner.seed = seed;
            PlannedRun {
                variant: variant.into(),
                seed,
                spec: RunSpec {
                    dir: dir.join(format!("{folder}-seed{seed}")),
                    task: task.clone(),
                    config,
                    seconds,
                    clock: size.clock,
                },
            }
        })
        .collect()
}
