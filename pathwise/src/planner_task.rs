//! What the planner-driven `sim` commands (`sim reach`, `sim door`) share: the launcher's own
//! task and statistics ports, the robot's chain for measuring the outcome, the bridge's
//! planner gate, the controller's command line, and the teardown that reads its summary.

use crate::stack::{StackOptions, StackOutcome};
use crate::task_client::TaskClient;
use iceoryx2::prelude::Node;
use pathwise_controller::process::ControllerSummary;
use pathwise_shared::config::PathwiseConfig;
use pathwise_shared::ipc::{self, Ipc, LatestSubscriber};
use pathwise_shared::model::SerialChain;
use pathwise_shared::services::ServiceNames;
use pathwise_shared::PlannerStats;
use std::path::PathBuf;

/// The launcher's side of a planner-driven run.
pub struct PlannerTask {
    /// The launcher's node (keep it until the run is over, then give it to [`finish`]).
    pub node: Node<Ipc>,
    /// Tasks for the controller and its answers, as `pathwise task` sends and follows them.
    pub tasks: TaskClient,
    /// The controller's statistics.
    pub stats_sub: LatestSubscriber<PlannerStats>,
    /// The tracker's chain (root to tip) of `cfg`'s robot.
    pub chain: SerialChain,
    /// Where the controller writes its summary.
    pub controller_stats: PathBuf,
}

impl PlannerTask {
    /// Opens the ports under `opts.prefix` (node `node_name`) and gates the bridge's clock on
    /// one plan per `cfg.kinematic.sim_rate_hz` period.
    pub fn open(
        cfg: &PathwiseConfig,
        opts: &mut StackOptions,
        node_name: &str,
    ) -> Result<Self, String> {
        let err = |e: &dyn std::fmt::Display| e.to_string();
        let desc = cfg.robot_description().map_err(|e| err(&e))?;
        let chain = cfg.robot_chain(&desc).map_err(|e| err(&e))?;
        let names = ServiceNames::new(&opts.prefix);
        let node = ipc::node(node_name).map_err(|e| err(&e))?;
        let tasks = TaskClient::open(&node, &names)?;
        let stats_sub = ipc::latest_subscriber::<PlannerStats>(&node, &names.planner_stats())
            .map_err(|e| err(&e))?;
        opts.bridge_extra = vec![
            "--planner-gate".into(),
            (1.0 / cfg.kinematic.sim_rate_hz).to_string(),
        ];
        let controller_stats = opts.run_dir.join("controller.json");
        let _ = std::fs::remove_file(&controller_stats);
        Ok(Self {
            node,
            tasks,
            stats_sub,
            chain,
            controller_stats,
        })
    }
}

/// The controller's command line for `task` (`reach` or `manipulation`), writing its summary
/// to `controller_stats`.
pub fn controller_args(task: &str, controller_stats: &std::path::Path) -> Vec<String> {
    vec![
        "controller".into(),
        "--task".into(),
        task.into(),
        "--stats".into(),
        controller_stats.display().to_string(),
    ]
}

/// After the run, with the observer (and its ports) dropped: closes the launcher's node, then
/// records the run's services still present, and reads the controller's summary.
pub fn finish(
    node: Node<Ipc>,
    controller_stats: &std::path::Path,
    opts: &StackOptions,
    outcome: &mut StackOutcome,
) -> Option<ControllerSummary> {
    drop(node);
    outcome.leftover_services = ipc::services_under(&format!("{}/", opts.prefix));
    std::fs::read_to_string(controller_stats)
        .ok()
        .and_then(|t| serde_json::from_str(&t).ok())
}
