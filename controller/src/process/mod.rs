//! The controller process: newest state and task in, whole optimal input sequences out.
//!
//! Simulated clock: one iteration per planning period of simulated time (the bridge holds the
//! clock for it, see `simbridge --planner-gate`), from the state at the period's start. Real
//! time: iterations back to back on the newest state.

mod control_loop;
mod joint_map;
mod manipulation_problem;
mod reach_problem;
mod task_server;

pub use control_loop::{control_loop, Problem};
pub use joint_map::JointMap;
pub use manipulation_problem::ManipulationProblem;
pub use reach_problem::ReachProblem;
pub use task_server::{frame_quaternion, TaskAction, TaskJudge, TaskProgress, TaskServer};

use crate::kinematic::KinematicManipulator;
use crate::model::Dynamics;
use crate::mppi::{Mppi, MppiParams};
use pathwise_shared::config::{BaseKind, ConfigError, ManipulationModelKind};
use pathwise_shared::process::{ProcessArgs, ProcessSetup};

/// Which task the controller serves.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum, Default)]
pub enum TaskKind {
    /// End-effector target reaching with the kinematic model (paper eq. 34, `sim reach`).
    Reach,
    /// Whole-body manipulation of the configured object (`sim door`).
    #[default]
    Manipulation,
}

/// Command-line arguments of the controller process.
#[derive(Debug, Clone, clap::Args)]
pub struct ControllerArgs {
    /// Prefix, configuration, clock, statistics file.
    #[command(flatten)]
    pub process: ProcessArgs,
    /// The task served; tasks of the other kind are ignored (with a warning).
    #[arg(long, value_enum, default_value_t = TaskKind::Manipulation)]
    pub task: TaskKind,
}

/// Why the controller could not run.
#[derive(Debug, thiserror::Error)]
pub enum ControllerError {
    /// Bad configuration or model (exit code 2).
    #[error("{0}")]
    Input(String),
    /// Shared memory, or another planner runs (exit code 1).
    #[error("{0}")]
    Ipc(String),
}

impl ControllerError {
    /// Process exit code.
    pub fn exit_code(&self) -> i32 {
        match self {
            Self::Input(_) => 2,
            Self::Ipc(_) => 1,
        }
    }
}

impl From<ConfigError> for ControllerError {
    fn from(e: ConfigError) -> Self {
        Self::Input(e.to_string())
    }
}

/// Final statistics.
#[derive(Debug, Clone, Default, serde::Serialize, serde::Deserialize)]
pub struct ControllerSummary {
    /// Iterations run.
    pub iterations: u64,
    /// Wall time per iteration (ms): p50, p99, max.
    pub iteration_ms: [f64; 3],
    /// Iterations per wall second at the median iteration time.
    pub rate_hz_p50: f64,
    /// Rollouts per iteration (the median under `planner.iteration_budget_ms`).
    pub rollouts: usize,
    /// Horizon steps.
    pub horizon_steps: usize,
    /// Threads.
    pub threads: usize,
    /// Median stage times (us): shift, rollout, weights, update, filter.
    pub stage_us_p50: [f64; 5],
    /// The rollout model.
    #[serde(default)]
    pub model: String,
    /// Obstacle states refused ([`pathwise_shared::ObstacleStates::check`]).
    #[serde(default)]
    pub obstacles_rejected: u64,
    /// Merged obstacle states that left obstacles out: the bridge's and the external
    /// source's together more than a message holds.
    #[serde(default)]
    pub obstacles_full_merges: u64,
    /// Most obstacles one merged state left out.
    #[serde(default)]
    pub obstacles_most_dropped: u64,
    /// Plans made while the newest obstacle state was older than
    /// `collision.obstacle_max_age_s` (kept, with a growing margin).
    #[serde(default)]
    pub obstacles_stale_plans: u64,
    /// Plans that started with a link touching an obstacle or another link (the planner's
    /// own shapes).
    #[serde(default)]
    pub plans_in_contact: u64,
}

impl ControllerSummary {
    /// From per-iteration wall times (ms), stage times (us) and rollout counts.
    pub fn from_samples(
        times_ms: &[f64],
        stage: &[[f64; 5]],
        rollouts: &[usize],
        p: &MppiParams,
        steps: usize,
    ) -> Self {
        let mut sorted = times_ms.to_vec();
        sorted.sort_by(f64::total_cmp);
        let pick = |q: f64| {
            sorted
                .get(((sorted.len() as f64 * q) as usize).min(sorted.len().saturating_sub(1)))
                .copied()
                .unwrap_or(0.0)
        };
        let mut stage_p50 = [0.0; 5];
        for (s, slot) in stage_p50.iter_mut().enumerate() {
            let mut v: Vec<f64> = stage.iter().map(|x| x[s]).collect();
            v.sort_by(f64::total_cmp);
            *slot = v.get(v.len() / 2).copied().unwrap_or(0.0);
        }
        let p50 = pick(0.5);
        let mut ks = rollouts.to_vec();
        ks.sort_unstable();
        Self {
            iterations: times_ms.len() as u64,
            iteration_ms: [p50, pick(0.99), sorted.last().copied().unwrap_or(0.0)],
            rate_hz_p50: if p50 > 0.0 { 1e3 / p50 } else { 0.0 },
            rollouts: ks.get(ks.len() / 2).copied().unwrap_or(p.rollouts),
            horizon_steps: steps,
            threads: p.threads,
            stage_us_p50: stage_p50,
            model: String::new(),
            obstacles_rejected: 0,
            obstacles_full_merges: 0,
            obstacles_most_dropped: 0,
            obstacles_stale_plans: 0,
            plans_in_contact: 0,
        }
    }
}

fn input_err(e: impl std::fmt::Display) -> ControllerError {
    ControllerError::Input(e.to_string())
}

/// Runs the controller until SIGINT/SIGTERM.
pub fn run(args: &ControllerArgs) -> Result<ControllerSummary, ControllerError> {
    let setup = args.process.setup()?;
    let desc = setup.config.robot_description().map_err(input_err)?;
    let map = JointMap::new(&setup.config, &desc, &setup.file)?;
    let summary = match args.task {
        TaskKind::Reach => {
            let model = KinematicManipulator::new(&desc, &setup.config.robot).map_err(input_err)?;
            let problem =
                ReachProblem::new(&setup.config, &desc, model.clone(), map).map_err(input_err)?;
            serve(&setup, model, problem, "kinematic")?
        }
        TaskKind::Manipulation => {
            if setup.config.robot.base != BaseKind::Holonomic || map.base.is_none() {
                return Err(ControllerError::Input(format!(
                    "{}: robot.base = \"{}\", allowed for the manipulation task: \"holonomic\" \
                     (the door, drawer and flap tasks move the base with the arm)",
                    setup.file.display(),
                    setup.config.robot.base.as_str()
                )));
            }
            let robot = KinematicManipulator::new(&desc, &setup.config.robot).map_err(input_err)?;
            let reduced = ManipulationProblem::reduced_model(&setup.config, &desc, robot)?;
            match setup.config.manipulation.model {
                ManipulationModelKind::Reduced => {
                    let problem = ManipulationProblem::new(&setup.config, &desc, &reduced, map)
                        .map_err(input_err)?;
                    serve(&setup, reduced, problem, "reduced")?
                }
                ManipulationModelKind::Rapier => {
                    let rapier =
                        crate::manipulation::RapierManipulation::new(&reduced, &setup.config)
                            .map_err(input_err)?;
                    let problem = ManipulationProblem::new(&setup.config, &desc, &reduced, map)
                        .map_err(input_err)?;
                    serve(&setup, rapier, problem, "rapier")?
                }
            }
        }
    };
    if let Some(p) = &args.process.stats {
        let _ = std::fs::write(
            p,
            serde_json::to_string_pretty(&summary).expect("serialises"),
        );
    }
    Ok(summary)
}

fn serve<D, P>(
    setup: &ProcessSetup,
    model: D,
    mut problem: P,
    model_name: &str,
) -> Result<ControllerSummary, ControllerError>
where
    D: Dynamics + Clone + 'static,
    P: Problem<Model = D> + Send,
{
    let cfg = &setup.config;
    cfg.planner.validate(&setup.file, model.input_dim())?;
    let params = cfg.planner.clone();
    let n_joints = problem.joint_map().n;
    let mut mppi = Mppi::new(params.clone(), move || model.clone());
    let period_ns = (1e9 / cfg.kinematic.sim_rate_hz).round() as i64;
    let rollouts = if params.iteration_budget_ms > 0.0 {
        format!(
            "{}..={} rollouts in {} ms",
            params.rollouts, params.max_rollouts, params.iteration_budget_ms
        )
    } else {
        format!("{} rollouts", params.rollouts)
    };
    tracing::info!(
        "controller: MPPI {rollouts} x {} steps of {} s, {} threads, model {model_name}, {} clock (prefix '{}')",
        params.steps(),
        params.dt,
        params.threads,
        setup.clock.as_str(),
        setup.names.prefix()
    );
    let (names, clock) = (&setup.names, setup.clock);
    let mut summary = mppi.with_pool(move |mppi| {
        control_loop(
            mppi,
            &mut problem,
            n_joints,
            names,
            clock,
            period_ns,
            &cfg.task,
        )
    })?;
    summary.model = model_name.to_string();
    tracing::info!(
        "controller: {} iterations, p50 {:.2} ms ({:.0} Hz)",
        summary.iterations,
        summary.iteration_ms[0],
        summary.rate_hz_p50
    );
    Ok(summary)
}
