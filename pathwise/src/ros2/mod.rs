//! The stack on ROS 2 (feature `ros2`): joint states, transforms, the planner's path and
//! diagnostics out, goal poses in; see [`bridge`].

pub mod bridge;
pub mod messages;
pub mod obstacles;

pub use bridge::{goal_to_task, run, Ros2Args};
