//! The hardware behind the bridge: device traits, drivers, and the robot that combines them.

#[cfg(feature = "franka")]
mod franka_arm;
mod interface;
#[cfg(feature = "ros2")]
mod ros2_base;
#[cfg(feature = "ros2")]
pub mod ros2_msgs;
mod royal_panda;

#[cfg(feature = "franka")]
pub use franka_arm::FrankaArm;
pub use interface::{
    ArmDriver, ArmError, ArmReading, BaseDriver, BaseError, HeldBase, ARM_DOF, BASE_DOF,
};
#[cfg(feature = "ros2")]
pub use ros2_base::{Ros2Base, COMMAND_HOLD_NS};
pub use royal_panda::{HardwareError, HardwareInterface, RoyalPandaHardware, StartError};
