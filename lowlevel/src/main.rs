//! `lowlevel`: the 1 kHz tracker as a standalone process (for systemd; the launcher runs the
//! same code as `pathwise lowlevel`).

use clap::Parser;

#[derive(Parser)]
#[command(
    name = "lowlevel",
    about = "pathwise 1 kHz interpolating PI velocity tracker"
)]
struct Cli {
    #[command(flatten)]
    args: pathwise_lowlevel::runner::LowlevelArgs,
}

/// Small blocks recycled per thread: the 1 kHz loop never reaches malloc after warm-up.
#[global_allocator]
static ALLOCATOR: pathwise_shared::rt_alloc::RtAllocator<std::alloc::System> =
    pathwise_shared::rt_alloc::RtAllocator::new(std::alloc::System);

fn main() {
    pathwise_shared::process::init_logging();
    let cli = Cli::parse();
    if let Err(e) = pathwise_lowlevel::runner::run(&cli.args) {
        eprintln!("lowlevel: error: {e}");
        std::process::exit(e.exit_code());
    }
}
