//! The command line.

use crate::faults::parse_faults;
use crate::stack::StackOptions;
use clap::{Parser, Subcommand};
use pathwise_shared::clock::ClockMode;
use pathwise_shared::config::PathwiseConfig;
use std::path::PathBuf;

/// pathwise: real-time sampling-based whole-body control for mobile manipulators.
#[derive(Debug, Parser)]
#[command(name = "pathwise", version, about)]
pub struct Cli {
    /// What to do.
    #[command(subcommand)]
    pub command: Commands,
}

/// Top-level commands.
#[derive(Debug, Subcommand)]
pub enum Commands {
    /// Run the simulated stack as separate processes and write a run report.
    #[command(subcommand)]
    Sim(SimCommand),
    /// Give a running stack a task (reach, open, sequence, hold, stop) and follow it.
    Task(crate::task_cmd::TaskArgs),
    /// Health of a running stack: each process, the tracker, the planner, the task.
    Status(crate::status_cmd::StatusArgs),
    /// A running stack in Foxglove, live (WebSocket): the robot and the object in 3D, the
    /// optimal path, states and statistics; optionally recorded to MCAP.
    View(crate::view_cmd::ViewArgs),
    /// The stack on ROS 2: /joint_states, /tf, the planner's path, /diagnostics out, goal
    /// poses in (build with `--features ros2`).
    #[cfg(feature = "ros2")]
    Ros2(crate::ros2::Ros2Args),
    /// Scripted plans for bring-up without the planner.
    #[command(subcommand)]
    Plan(PlanCommand),
    /// Inspect robot descriptions.
    #[command(subcommand)]
    Robot(RobotCommand),
    /// Benchmarks.
    #[command(subcommand)]
    Bench(crate::bench::BenchCommand),
    /// Install the binary, the systemd units and the configuration (robot PC).
    Install(crate::install::InstallArgs),
    /// Summarise a run's MCAP recording (topics, message counts, rates, newest message).
    Replay(ReplayArgs),
    /// Draws a run folder's figures again (PNG: object and cost, planner rate, tracker
    /// lateness, velocity contributions).
    Plot(crate::plots::PlotArgs),
    /// The paper's evaluation on this stack: momentum vs plain MPPI, cost vs rollouts, planner
    /// rate per hand collision shape, success per object, rollout models side by side; PNGs
    /// and tables in one folder.
    Experiments(crate::experiments::ExperimentsArgs),
    /// The simulated robot and world (a stack process).
    #[command(hide = true)]
    Simbridge(pathwise_simbridge::bridge::SimbridgeArgs),
    /// The real robot's bridge (a stack process; also the `hwbridge` binary).
    #[command(hide = true)]
    Hwbridge(pathwise_hwbridge::bridge_loop::HwbridgeArgs),
    /// The 1 kHz tracker (a stack process).
    #[command(hide = true)]
    Lowlevel(pathwise_lowlevel::runner::LowlevelArgs),
    /// The planner (a stack process).
    #[command(hide = true)]
    Controller(pathwise_controller::process::ControllerArgs),
}

/// `pathwise sim ...`
#[derive(Debug, Subcommand)]
pub enum SimCommand {
    /// Bridge, tracker and the plan tool: the joints follow a scripted plan.
    Track(crate::sim_track::SimTrackArgs),
    /// Bridge, tracker and controller: the end effector visits a sequence of target poses
    /// (kinematic mobile manipulator, paper eq. 34).
    Reach(crate::sim_reach::SimReachArgs),
    /// Bridge, tracker and controller: the 10-DOF robot opens an articulated object through
    /// contact (door, shelf_door, dishwasher, microwave, drawer).
    Door(crate::sim_door::SimDoorArgs),
    /// Kill and restart each process many times (realtime clock): every restart serves again,
    /// the others do not grow, no shared memory is left behind.
    Cycles(crate::sim_cycles::SimCyclesArgs),
}

/// `pathwise plan ...`
#[derive(Debug, Subcommand)]
pub enum PlanCommand {
    /// Publish scripted plans over the controller's plan service.
    Publish(crate::plan_tool::PlanPublishArgs),
}

/// `pathwise robot ...`
#[derive(Debug, Subcommand)]
pub enum RobotCommand {
    /// Actuated joints and the tip pose of a URDF at a configuration.
    Inspect(crate::inspect::InspectArgs),
    /// The complete configuration the defaults give for a URDF, every key commented.
    Init(crate::robot_init::RobotInitArgs),
}

/// Flags every `sim` command takes.
#[derive(Debug, Clone, clap::Args)]
pub struct SimCommon {
    /// Run report (JSON); default runs/<stamp>/report.json.
    #[arg(long)]
    pub report: Option<PathBuf>,
    /// Configuration file (TOML) for every process.
    #[arg(long)]
    pub config: Option<PathBuf>,
    /// Clock: sim (lock-step simulated time, load-independent) or realtime.
    #[arg(long, default_value = "sim")]
    pub clock: ClockMode,
    /// Service prefix; default unique per run.
    #[arg(long)]
    pub prefix: Option<String>,
    /// Faults to inject: comma-separated EVENT@TIME in simulated seconds, e.g.
    /// kill-controller@5s,restart@7s. Events: kill-controller, stop-controller,
    /// cont-controller, kill-lowlevel, kill-simbridge, restart, corrupt-plan (the controller
    /// publishes corrupt plans for one second).
    #[arg(long)]
    pub fault: Option<String>,
    /// Wall-clock limit of the run (s).
    #[arg(long, default_value_t = 600.0)]
    pub wall_limit: f64,
    /// Write a Chrome/Perfetto trace (JSON) of every process's spans — planner stages, tracker
    /// ticks, physics steps — to this file (one track per process; open in ui.perfetto.dev).
    #[arg(long)]
    pub trace: Option<PathBuf>,
    /// Serve the run live over the Foxglove WebSocket protocol (the recording's channels: the
    /// robot and the object in 3D, the optimal path, states and statistics) at HOST:PORT;
    /// without a value 127.0.0.1:8765. Port 0 picks a free one (printed at start).
    #[arg(long, value_name = "ADDRESS", num_args = 0..=1, default_missing_value = crate::scene::DEFAULT_ADDRESS)]
    pub live: Option<String>,
}

impl SimCommon {
    /// Resolves the flags into stack options.
    pub fn stack_options(
        &self,
        _cfg: &PathwiseConfig,
        seconds: f64,
        name: &str,
    ) -> Result<StackOptions, String> {
        if !(seconds > 0.0 && seconds.is_finite()) {
            return Err(format!("--seconds = {seconds}, allowed: > 0"));
        }
        let faults = match &self.fault {
            Some(f) => parse_faults(f)?,
            None => Vec::new(),
        };
        let stamp = std::time::SystemTime::now()
            .duration_since(std::time::UNIX_EPOCH)
            .map(|d| d.as_millis())
            .unwrap_or(0);
        let run_dir = match &self.report {
            Some(r) => r
                .parent()
                .filter(|p| !p.as_os_str().is_empty())
                .map(|p| p.join(format!("{name}-{}", std::process::id())))
                .unwrap_or_else(|| PathBuf::from(format!("{name}-{}", std::process::id()))),
            None => PathBuf::from("runs").join(format!("{stamp}-{name}")),
        };
        Ok(StackOptions {
            prefix: self
                .prefix
                .clone()
                .unwrap_or_else(|| format!("pathwise-{}-{}", std::process::id(), stamp % 100_000)),
            config: self.config.clone(),
            clock: self.clock,
            seconds,
            run_dir,
            faults,
            wall_limit_s: self.wall_limit,
            bridge_extra: Vec::new(),
            trace: self.trace.clone(),
            hardware_arm: None,
            live: self.live.clone(),
        })
    }

    /// Where the report goes.
    pub fn report_path(&self, run_dir: &std::path::Path) -> PathBuf {
        self.report
            .clone()
            .unwrap_or_else(|| run_dir.join("report.json"))
    }
}

/// Arguments of `pathwise replay`.
#[derive(Debug, Clone, clap::Args)]
pub struct ReplayArgs {
    /// The recording (`recording.mcap` of a run folder; the report's `artifacts.recording`).
    pub file: std::path::PathBuf,
}
