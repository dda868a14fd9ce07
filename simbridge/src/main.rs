//! `simbridge`: the simulated robot and world as a standalone process (the launcher runs the
//! same code as `pathwise simbridge`).

use clap::Parser;

#[derive(Parser)]
#[command(
    name = "simbridge",
    about = "pathwise simulated robot and world (rapier3d)"
)]
struct Cli {
    #[command(flatten)]
    args: pathwise_simbridge::bridge::SimbridgeArgs,
}

/// Small blocks recycled per thread: the 1 kHz loop never reaches malloc after warm-up.
#[global_allocator]
static ALLOCATOR: pathwise_shared::rt_alloc::RtAllocator<std::alloc::System> =
    pathwise_shared::rt_alloc::RtAllocator::new(std::alloc::System);

fn main() {
    pathwise_shared::process::init_logging();
    let cli = Cli::parse();
    if let Err(e) = pathwise_simbridge::bridge::run(&cli.args) {
        eprintln!("simbridge: error: {e}");
        std::process::exit(e.exit_code());
    }
}
