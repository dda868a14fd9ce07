//! # pathwise-controller
//!
//! The stochastic planner of the paper (sections III-IV): [`mppi`] is the solver, generic over
//! a [`model::Dynamics`] and a [`model::Cost`]; [`costs`] holds the paper's cost terms
//! (eq. 25-29) as units; [`kinematic`] the mobile manipulator of the target-reaching task
//! (eq. 34); [`collision`] the whole-body clearance from obstacles and from the robot itself.

pub mod collision;
pub mod costs;
pub mod kinematic;
pub mod manipulation;
pub mod model;
pub mod mppi;
pub mod process;
pub mod reach;
