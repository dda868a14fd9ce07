//! The MPPI solver with the paper's adaptations.

mod filter;
mod noise;
mod shift;
mod solver;
mod weights;

pub use filter::SavitzkyGolay;
pub use noise::RolloutNoise;
pub use pathwise_shared::config::{MppiParams, ParamsError};
pub use shift::shift_sequence;
pub use solver::{IterationStats, Mppi, StageTimes};
pub use weights::{adaptive_weights, momentum_update};
