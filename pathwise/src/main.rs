//! `pathwise`: the launcher and tools. `cargo run --release -- <command>`.

mod bench;
mod cli;
mod faults;
mod inspect;
mod plan_tool;
mod report;
mod sim_track;
mod stack;
mod supervisor;

use clap::Parser;
use cli::{Cli, Commands, PlanCommand, RobotCommand, SimCommand};

fn main() {
    tracing_subscriber::fmt()
        .with_env_filter(
            tracing_subscriber::EnvFilter::try_from_default_env()
                .unwrap_or_else(|_| "info".into()),
        )
        .with_writer(std::io::stderr)
        .init();
    let cli = Cli::parse();
    let code = match &cli.command {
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
        Commands::Sim(SimCommand::Track(a)) => exit_of(sim_track::run(a)),
        Commands::Bench(b) => exit_of(bench::run(b)),
    };
    std::process::exit(code);
}

fn exit_of(r: Result<i32, String>) -> i32 {
    r.unwrap_or_else(|e| {
        eprintln!("pathwise: error: {e}");
        2
    })
}
