//! # pathwise-lowlevel
//!
//! The 1 kHz tracker (DESIGN.md section 3, paper eq. 23). Each tick it takes the newest state
//! and the newest valid plan, interpolates the velocity reference at the current time, tracks
//! it (PI on torque-controlled joints, pass-through on velocity-controlled ones), clamps to
//! the model's limits and publishes a command. It never waits for the planner: a late plan
//! only means the old one keeps being used, and a dead one means a ramp to zero.
//!
//! [`tracker`] is the allocation-free logic; [`runner`] wires it to iceoryx2 and the clock.

pub mod runner;
pub mod tracker;

pub use tracker::{TickInput, TickOutcome, Tracker, TrackerParams};
