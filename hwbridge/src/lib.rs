//! # pathwise-hwbridge
//!
//! The real robot behind the same contract as simbridge: it publishes [`RobotState`] at the
//! arm's 1 kHz and applies the tracker's [`Command`]s to the hardware, after its own checks
//! (a command older than `hardware.command_timeout_s` is never sent; torques and velocities
//! are clamped to the model's limits and the torque rate to `hardware.torque_rate_limit`).
//! [`hardware`] holds the device traits and drivers; [`bridge_loop`] the process around them;
//! [`cycle`] one cycle of it; [`command_gate`] the allocation-free checks between the loop
//! and the hardware; [`obstacle_feed`] the obstacles it publishes for the planner (configured,
//! or from motion capture).
//!
//! [`RobotState`]: pathwise_shared::RobotState
//! [`Command`]: pathwise_shared::Command

pub mod bridge_loop;
pub mod command_gate;
pub mod cycle;
pub mod hardware;
pub mod obstacle_feed;
