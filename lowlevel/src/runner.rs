//! The tracker process: iceoryx2 ports, the clock, the real-time loop and its reporter thread.

mod counters;
mod process;

pub use counters::{rejection_name, LoopCounters, Percentiles, TrackerSummary};
pub use process::{run, LowlevelArgs, LowlevelError, TrackerLoop};
