//! The hardware behind the bridge: device traits, drivers, and the robot that combines them.

#[cfg(feature = "franka")]
mod franka_arm;
mod interface;
mod royal_panda;

#[cfg(feature = "franka")]
pub use franka_arm::FrankaArm;
pub use interface::{
    ArmDriver, ArmError, ArmReading, BaseDriver, BaseError, HeldBase, ARM_DOF, BASE_DOF,
};
pub use royal_panda::{HardwareError, HardwareInterface, RoyalPandaHardware, StartError};
