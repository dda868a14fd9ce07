//! # pathwise-shared
//!
//! Everything the pathwise processes agree on: the zero-copy message contracts
//! ([`messages`]), the service names ([`services`]), the robot model loaded from URDF with its
//! kinematics ([`model`]), the TOML configuration ([`config`]), clocks ([`clock`]), lock-free
//! histograms ([`histogram`]), the real-time process helpers ([`rt`]) and systemd's
//! notification protocol ([`sd_notify`]).

pub mod clock;
pub mod config;
pub mod fault_signals;
pub mod histogram;
pub mod ipc;
pub mod messages;
pub mod model;
pub mod obstacle_sources;
pub mod process;
pub mod rt;
pub mod rt_alloc;
pub mod sd_notify;
pub mod services;

pub use messages::{
    Command, Disturbance, Header, ObstacleState, ObstacleStates, Plan, PlannerStats, RobotState,
    Task, TaskOutcome, TaskState, TaskStatus, TrackerStats, MAX_DOF, MAX_KNOTS,
};
