//! `pathwise experiments`: the paper's evaluation regenerated on our stack.

mod command;
mod experiment;
mod models;
mod momentum;
mod rollouts;
mod runner;
mod scenes;
mod shapes;
mod stats;
mod success;
mod table;

pub use command::{all, run, ExperimentsArgs};
pub use experiment::{Experiment, ExperimentOutput, FinishedRun, PlannedRun, Size};
pub use runner::{RunResult, RunSpec, RunTask};
pub use stats::median;
pub use table::Table;
