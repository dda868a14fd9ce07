//! The hardware behind the bridge: device traits, drivers, and the robot that combines them.

#[cfg(feature = "franka")]
mod franka_arm;
mod interface;
#[cfg(feature = "ros2")]
mod ros2_base;
#[cfg(feature = "ros2")]
pub mod ros2_msgs;
#[cfg(feature = "ros2")]
pub mod ros2_node;
#[cfg(feature = "ros2")]
mod ros2_object;
#[cfg(feature = "ros2")]
mod ros2_poses;
mod royal_panda;

#[cfg(feature = "franka")]
pub use franka_arm::FrankaArm;
pub use interface::{
    ArmDriver, ArmError, ArmReading, BaseDriver, BaseError, HeldBase, ObjectSource, ARM_DOF,
    BASE_DOF,
};
#[cfg(feature = "ros2")]
pub use ros2_base::{Ros2Base, COMMAND_HOLD_NS};
#[cfg(feature = "ros2")]
pub use ros2_object::Ros2Object;
#[cfg(feature = "ros2")]
pub use ros2_poses::Ros2Poses;
pub use royal_panda::{HardwareError, HardwareInterface, RoyalPandaHardware, StartError};
