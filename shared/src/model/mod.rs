//! The robot model: a URDF description converted into typed joints and links, serial
//! kinematic chains with forward kinematics and Jacobians (nalgebra, f64), and the limits that
//! every process enforces.

mod chain;
mod description;
mod error;
mod layout;
mod urdf_writer;

pub use chain::{joint_motion, ChainElement, SerialChain};
pub use description::{
    resolve_package_uri, CollisionShape, JointKind, JointLimits, JointSpec, LinkSpec,
    RobotDescription,
};
pub use error::ModelError;
pub use layout::{planar_base_indices, planar_base_joints};

/// The RoyalPanda description shipped with pathwise (holonomic base, Franka Panda, hook finger).
pub const ROYAL_PANDA_URDF: &str = include_str!("../../robots/royal_panda.urdf");
