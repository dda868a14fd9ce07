//! `hwbridge`: the real RoyalPanda as a standalone process.

use clap::Parser;

#[derive(Parser)]
#[command(
    name = "hwbridge",
    about = "pathwise bridge to the real robot (Panda over FCI)"
)]
struct Cli {
    #[command(flatten)]
    args: pathwise_hwbridge::bridge_loop::HwbridgeArgs,
}

/// Small blocks recycled per thread: the 1 kHz loop never reaches malloc after warm-up.
#[global_allocator]
static ALLOCATOR: pathwise_shared::rt_alloc::RtAllocator<std::alloc::System> =
    pathwise_shared::rt_alloc::RtAllocator::new(std::alloc::System);

fn main() {
    pathwise_shared::process::init_logging();
    let cli = Cli::parse();
    let code = match pathwise_hwbridge::bridge_loop::run(&cli.args) {
        Ok(summary) if summary.hardware_lost.is_some() => 1,
        Ok(_) => 0,
        Err(e) => {
            eprintln!("hwbridge: error: {e}");
            e.exit_code()
        }
    };
    pathwise_shared::process::finish_tracing();
    std::process::exit(code);
}
