//! Whole-body manipulation of articulated objects (paper section IV-A): the object and hand
//! models, the rollout models (reduced-order and rapier), the phased cost.

mod contact_start;
pub(crate) mod geometry;
mod hand;
mod hand_colliders;
mod jammed_contacts;
mod object_model;
mod oriented_box;
mod phase_switch;
mod rapier_model;
mod rapier_stages;
mod reduced;
mod rollout_world;
mod task_cost;
mod wrist;

pub use contact_start::{in_contact_configuration, inverse_kinematics};
pub use geometry::{capsule_capsule, closest_points_segments, Capsule, ContactPoint};
pub use hand::{HandGeometry, MAX_HAND_CAPSULES};
pub use hand_colliders::{hand_collider_builders, tessellate_box, MESH_QUADS};
pub use object_model::{ObjectModel, ObjectPose};
pub use oriented_box::OrientedBox;
pub use phase_switch::{PhaseInputs, PhaseSwitch, StallDetector};
pub use rapier_model::RapierManipulation;
pub use rapier_stages::{RapierStageTimes, RAPIER_STAGES};
pub use reduced::{BaseFootprint, ManipulationState, ReducedManipulation, ResolvedContacts};
pub use task_cost::{ManipulationCost, Phase};
pub use wrist::WristGeometry;
