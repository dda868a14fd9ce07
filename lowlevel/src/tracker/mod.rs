//! The tracker's allocation-free logic: interpolation, plan gate, safety ramp, PI and clamps.

mod clamp;
mod interpolation;
mod plan_gate;
mod velocity_tracker;

pub use clamp::{clamp_velocity_to_position_limits, slew};
pub use interpolation::{interpolate, Interpolated};
pub use plan_gate::PlanGate;
pub use velocity_tracker::{TickInput, TickOutcome, Tracker, TrackerParams};

#[cfg(test)]
mod tests;
