use super::{KinematicWorld, SimWorld, WorldError};
use pathwise_shared::config::{PathwiseConfig, SimModel};
use pathwise_shared::model::SerialChain;
use pathwise_shared::RobotState;

/// The world the bridge steps: rapier physics or the kinematic model.
pub enum AnyWorld {
    /// rapier3d.
    Physics(Box<SimWorld>),
    /// Kinematic.
    Kinematic(Box<KinematicWorld>),
}

impl AnyWorld {
    /// The world `cfg.sim.model` names.
    pub fn new(cfg: &PathwiseConfig) -> Result<Self, WorldError> {
        Ok(match cfg.sim.model {
            SimModel::Physics => Self::Physics(Box::new(SimWorld::new(cfg)?)),
            SimModel::Kinematic => Self::Kinematic(Box::new(KinematicWorld::new(cfg)?)),
        })
    }
    /// Joints.
    pub fn dof(&self) -> usize {
        match self {
            Self::Physics(w) => w.dof(),
            Self::Kinematic(w) => w.dof(),
        }
    }
    /// The controlled chain.
    pub fn chain(&self) -> &SerialChain {
        match self {
            Self::Physics(w) => &w.chain,
            Self::Kinematic(w) => &w.chain,
        }
    }
    /// One step.
    pub fn step(&mut self, velocity: &[f64], effort: &[f64]) {
        match self {
            Self::Physics(w) => w.step(velocity, effort),
            Self::Kinematic(w) => w.step(velocity),
        }
    }
    /// Watchdog hold of the torque-commanded joints (see [`SimWorld::set_hold`]); the
    /// kinematic world has none (zero velocity already holds it).
    pub fn set_hold(&mut self, damping: Option<f64>) {
        if let Self::Physics(w) = self {
            w.set_hold(damping);
        }
    }
    /// Pushes the hand (physics world only; the kinematic world follows its commands
    /// exactly).
    pub fn push_hand(&mut self, force: [f64; 3], steps: u64) {
        if let Self::Physics(w) = self {
            w.push_hand(force, steps);
        }
    }
    /// The robot's links that have colliders (none in the kinematic world).
    pub fn contact_links(&self) -> &[String] {
        match self {
            Self::Physics(w) => &w.robot.contact_links,
            Self::Kinematic(_) => &[],
        }
    }
    /// The object's parts that have colliders (none in the kinematic world).
    pub fn object_parts(&self) -> &[&'static str] {
        match self {
            Self::Physics(w) => &w.object.collider_parts,
            Self::Kinematic(_) => &[],
        }
    }
    /// Marks which links of [`Self::contact_links`] touch which parts of
    /// [`Self::object_parts`] (see [`SimWorld::links_touching_object`]).
    pub fn links_touching_object(&self, touching: &mut [bool]) {
        if let Self::Physics(w) = self {
            w.links_touching_object(touching);
        }
    }
    /// The measured state.
    pub fn read_state(&self, s: &mut RobotState) {
        match self {
            Self::Physics(w) => w.read_state(s),
            Self::Kinematic(w) => w.read_state(s),
        }
    }
}
