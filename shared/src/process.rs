//! What every stack process shares on its command line, and its logging.

use crate::clock::ClockMode;
use crate::config::{config_path, ConfigError, PathwiseConfig};
use crate::services::{ServiceNames, DEFAULT_PREFIX};
use std::path::PathBuf;

/// The flags every stack process takes (`simbridge`, `lowlevel`, `controller`).
#[derive(Debug, Clone, clap::Args)]
pub struct ProcessArgs {
    /// Service prefix (isolates stacks from each other).
    #[arg(long, default_value = DEFAULT_PREFIX, env = "PATHWISE_PREFIX")]
    pub prefix: String,
    /// Configuration file (TOML); defaults apply to everything it leaves out.
    #[arg(long)]
    pub config: Option<PathBuf>,
    /// Clock to follow: sim (the bridge's simulated time, lock-step) or realtime.
    #[arg(long)]
    pub clock: Option<ClockMode>,
    /// Write the final statistics as JSON to this file at exit.
    #[arg(long)]
    pub stats: Option<PathBuf>,
}

/// A process's resolved start-up inputs.
pub struct ProcessSetup {
    /// The validated configuration.
    pub config: PathwiseConfig,
    /// The configuration file's name for messages (`<defaults>` when none).
    pub file: PathBuf,
    /// The clock: the flag, else the configuration's.
    pub clock: ClockMode,
    /// The stack's service names.
    pub names: ServiceNames,
}

impl ProcessArgs {
    /// Loads and validates the configuration (`--config`, else `$PATHWISE_CONFIG`, else the
    /// defaults) and resolves the clock and service names.
    pub fn setup(&self) -> Result<ProcessSetup, ConfigError> {
        let path = config_path(self.config.clone());
        let config = PathwiseConfig::load(path.as_deref())?;
        Ok(ProcessSetup {
            clock: self.clock.unwrap_or(config.sim.clock),
            file: path.unwrap_or_else(|| PathBuf::from("<defaults>")),
            names: ServiceNames::new(&self.prefix),
            config,
        })
    }
}

/// Environment variable naming a Chrome/Perfetto trace file to write (`sim ... --trace`).
pub const TRACE_ENV: &str = "PATHWISE_TRACE";

/// The log filter without `RUST_LOG`: pathwise's own information, and only warnings from the
/// DDS stack under `pathwise ros2` and the base bridge (RustDDS and ros2-client report every
/// socket, discovery match and topic at info, some thirty lines a node).
pub const DEFAULT_LOG_FILTER: &str = "info,rustdds=warn,ros2_client=warn";

static TRACE_GUARD: std::sync::Mutex<Option<tracing_chrome::FlushGuard>> =
    std::sync::Mutex::new(None);

/// Logs to stderr, filtered by `RUST_LOG` (default [`DEFAULT_LOG_FILTER`]), coloured only on
/// a terminal (a journal or a log file gets plain text). With `$PATHWISE_TRACE` set, also
/// records every span (planner stages, tracker ticks, physics steps) into that file in the
/// Chrome trace format (opens in Perfetto or chrome://tracing); call [`finish_tracing`] before
/// exiting. Tracing allocates per span: it is a diagnostic mode, not for the robot.
pub fn init_logging() {
    // read the process's start time now, not first in a real-time loop
    let _ = crate::clock::process_started_ns();
    use tracing_subscriber::layer::SubscriberExt;
    use tracing_subscriber::util::SubscriberInitExt;
    use tracing_subscriber::Layer;
    let filter = tracing_subscriber::EnvFilter::try_from_default_env()
        .unwrap_or_else(|_| DEFAULT_LOG_FILTER.into());
    let fmt = tracing_subscriber::fmt::layer()
        .with_writer(std::io::stderr)
        .with_ansi(std::io::IsTerminal::is_terminal(&std::io::stderr()))
        .with_filter(filter);
    let chrome = std::env::var_os(TRACE_ENV).map(|path| {
        let (layer, guard) = tracing_chrome::ChromeLayerBuilder::new()
            .file(PathBuf::from(path))
            .include_args(false)
            .build();
        *TRACE_GUARD.lock().unwrap_or_else(|e| e.into_inner()) = Some(guard);
        layer.with_filter(tracing_subscriber::filter::LevelFilter::TRACE)
    });
    tracing_subscriber::registry().with(fmt).with(chrome).init();
}

/// Flushes and closes the trace file, if one is being written (before `std::process::exit`,
/// which runs no destructors).
pub fn finish_tracing() {
    drop(TRACE_GUARD.lock().unwrap_or_else(|e| e.into_inner()).take());
}
