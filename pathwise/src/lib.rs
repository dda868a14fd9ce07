//! # pathwise (launcher)
//!
//! The `pathwise` command: runs the stack as separate OS processes (each role is this same
//! binary with a hidden role subcommand, so `cargo run` builds everything at once), writes run
//! reports, publishes scripted plans, inspects robot descriptions, benchmarks.

pub mod bench;
pub mod bench_live;
pub mod cli;
pub mod experiments;
pub mod faults;
pub mod inspect;
pub mod install;
pub mod plan_tool;
pub mod planner_task;
pub mod plots;
pub mod recording;
pub mod report;
pub mod robot_init;
#[cfg(feature = "ros2")]
pub mod ros2;
pub mod scenarios;
pub mod scene;
pub mod sim_cycles;
pub mod sim_door;
pub mod sim_reach;
pub mod sim_track;
pub mod stack;
pub mod status_cmd;
pub mod supervisor;
pub mod task_client;
pub mod task_cmd;
pub mod trace;
pub mod view_cmd;

use clap::Parser;
use cli::{Cli, Commands, PlanCommand, RobotCommand, SimCommand};

/// The whole command line: parses `std::env::args`, runs, exits with the command's code.
pub fn main_entry() -> ! {
    pathwise_shared::process::init_logging();
    let cli = Cli::parse();
    let code = match &cli.command {
        Commands::Hwbridge(a) => match pathwise_hwbridge::bridge_loop::run(a) {
            Ok(s) if s.hardware_lost.is_some() => 1,
            Ok(_) => 0,
            Err(e) => {
                eprintln!("hwbridge: error: {e}");
                e.exit_code()
            }
        },
        Commands::Simbridge(a) => match pathwise_simbridge::bridge::run(a) {
            Ok(_) => 0,
            Err(e) => {
                eprintln!("simbridge: error: {e}");
                e.exit_code()
            }
        },
        Commands::Lowlevel(a) => match pathwise_lowlevel::runner::run(a) {
            Ok(_) => 0,
            Err(e) => {
                eprintln!("lowlevel: error: {e}");
                e.exit_code()
            }
        },
        Commands::Plan(PlanCommand::Publish(a)) => match plan_tool::run(a) {
            Ok(_) => 0,
            Err(e) => {
                eprintln!("plan publish: error: {e}");
                2
            }
        },
        Commands::Robot(RobotCommand::Inspect(a)) => match inspect::run(a) {
            Ok(()) => 0,
            Err(e) => {
                eprintln!("robot inspect: error: {e}");
                2
            }
        },
        Commands::Robot(RobotCommand::Init(a)) => match robot_init::run(a) {
            Ok(()) => 0,
            Err(e) => {
                eprintln!("robot init: error: {e}");
                2
            }
        },
        Commands::Sim(SimCommand::Track(a)) => exit_of(sim_track::run(a)),
        Commands::Sim(SimCommand::Reach(a)) => exit_of(sim_reach::run(a)),
        Commands::Sim(SimCommand::Door(a)) => exit_of(sim_door::run(a)),
        Commands::Sim(SimCommand::Cycles(a)) => exit_of(sim_cycles::run(a)),
        Commands::Install(a) => exit_of(install::run(a)),
        Commands::Task(a) => match task_cmd::run(a) {
            Ok(c) => c,
            Err(e) => {
                eprintln!("task: error: {e}");
                2
            }
        },
        #[cfg(feature = "ros2")]
        Commands::Ros2(a) => match ros2::run(a) {
            Ok(c) => c,
            Err(e) => {
                eprintln!("ros2: error: {e}");
                2
            }
        },
        Commands::Status(a) => match status_cmd::run(a) {
            Ok(c) => c,
            Err(e) => {
                eprintln!("status: error: {e}");
                2
            }
        },
        Commands::View(a) => match view_cmd::run(a) {
            Ok(c) => c,
            Err(e) => {
                eprintln!("view: error: {e}");
                2
            }
        },
        Commands::Plot(a) => exit_of(plots::plot_command(a)),
        Commands::Experiments(a) => exit_of(experiments::run(a)),
        Commands::Replay(a) => match recording::summarise(&a.file) {
            Ok(v) => {
                println!("{}", serde_json::to_string_pretty(&v).expect("serialises"));
                0
            }
            Err(e) => {
                eprintln!("replay: error: {e}");
                2
            }
        },
        Commands::Controller(a) => match pathwise_controller::process::run(a) {
            Ok(_) => 0,
            Err(e) => {
                eprintln!("controller: error: {e}");
                e.exit_code()
            }
        },
        Commands::Bench(b) => exit_of(bench::run(b)),
    };
    pathwise_shared::process::finish_tracing();
    std::process::exit(code);
}

fn exit_of(r: Result<i32, String>) -> i32 {
    r.unwrap_or_else(|e| {
        eprintln!("pathwise: error: {e}");
        2
    })
}
