//! # pathwise-simbridge
//!
//! The simulated "real world" of pathwise: the robot as a rapier3d multibody (base joints
//! driven by velocity motors, as the Ridgeback takes `cmd_vel`; arm joints driven by torques on
//! top of ideal gravity compensation, as the Panda's torque interface) and an articulated
//! object and the scene's obstacles, stepped at 1 kHz. [`world`] is the physics; [`bridge`] the process around it; [`obstacle_monitor`] measures the links' clearance from the obstacles, [`self_contact_monitor`] from each other.

pub mod bridge;
pub mod obstacle_monitor;
pub mod self_contact_monitor;
pub mod world;

pub use world::{SimWorld, WorldError};
