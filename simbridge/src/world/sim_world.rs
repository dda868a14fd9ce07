use super::{ObjectSim, ObstaclesSim, RobotSim};
use pathwise_shared::config::PathwiseConfig;
use pathwise_shared::model::{ModelError, RobotDescription, SerialChain};
use pathwise_shared::{RobotState, MAX_DOF};
use rapier3d::prelude::*;

/// Why the world could not be built.
#[derive(Debug, thiserror::Error)]
pub enum WorldError {
    /// The robot description or chain is unusable.
    #[error(transparent)]
    Model(#[from] ModelError),
    /// The configuration does not fit the robot.
    #[error("{0}")]
    Mismatch(String),
}

/// The simulated world: robot, object, and the physics that couples them.
pub struct SimWorld {
    /// The rapier world.
    pub physics: PhysicsWorld,
    /// The robot.
    pub robot: RobotSim,
    /// The articulated object.
    pub object: ObjectSim,
    /// The scene's obstacles.
    pub obstacles: ObstaclesSim,
    /// Controlled chain (for kinematic queries).
    pub chain: SerialChain,
    dof: usize,
    effort: [f64; MAX_DOF],
    model_damping: Vec<f32>,
    holding: bool,
    push: Option<Push>,
    steps: u64,
    dt: f64,
}

/// An external force on the hand for a number of steps.
#[derive(Debug, Clone, Copy)]
struct Push {
    force: Vector,
    steps_left: u64,
    body: RigidBodyHandle,
    /// The body's forces are reset by the joint torques each step (re-add every step).
    reset_each_step: bool,
    applied: bool,
}

impl SimWorld {
    /// Builds the world described by `cfg`.
    pub fn new(cfg: &PathwiseConfig) -> Result<Self, WorldError> {
        let desc: RobotDescription = cfg.robot_description()?;
        let chain = cfg.robot_chain(&desc)?;
        if chain.dof() > MAX_DOF {
            return Err(WorldError::Mismatch(format!(
                "the chain has {} joints, at most {MAX_DOF} are supported",
                chain.dof()
            )));
        }
        if cfg.robot.start_q.len() != chain.dof() {
            return Err(WorldError::Mismatch(format!(
                "robot.start_q has {} entries, the chain {} joints",
                cfg.robot.start_q.len(),
                chain.dof()
            )));
        }
        let mut physics = PhysicsWorld::new();
        physics.gravity = Vector::new(0.0, 0.0, -9.81);
        physics.integration_parameters.dt = cfg.sim.dt as f32;
        // the hand is everything from `manipulation.hand_link` on (finger and hook); a robot
        // without one has its last link with collision shapes take the hand's friction
        let hand_link = if cfg.manipulation.hand_link.is_empty() {
            chain
                .elements
                .iter()
                .rev()
                .find(|e| {
                    desc.link(&e.child)
                        .is_some_and(|l| !l.collisions.is_empty())
                })
                .map(|e| e.child.clone())
                .unwrap_or_else(|| chain.tip.clone())
        } else {
            cfg.manipulation.hand_link.clone()
        };
        let robot = RobotSim::build(
            &mut physics,
            &desc,
            &chain,
            &cfg.robot.velocity_joints,
            &hand_link,
            cfg.sim.hand_friction as f32,
            &cfg.robot.start_q,
        );
        robot.set_arm_armature(&mut physics, cfg.sim.arm_armature as f32);
        let object = ObjectSim::build(&mut physics, &cfg.sim.object);
        let obstacles = ObstaclesSim::build(&mut physics, &cfg.scene);
        let model_damping = chain
            .joint_names
            .iter()
            .map(|n| desc.joint(n).map(|j| j.damping as f32).unwrap_or(0.0))
            .collect();
        Ok(Self {
            model_damping,
            holding: false,
            push: None,
            dof: chain.dof(),
            physics,
            robot,
            object,
            obstacles,
            chain,
            effort: [0.0; MAX_DOF],
            steps: 0,
            dt: cfg.sim.dt,
        })
    }

    /// Number of robot joints.
    pub fn dof(&self) -> usize {
        self.dof
    }

    /// One physics step with the given per-joint velocity and effort commands.
    pub fn step(&mut self, velocity: &[f64], effort: &[f64]) {
        self.robot.apply(&mut self.physics, velocity, effort);
        for (e, (j, f)) in self
            .effort
            .iter_mut()
            .zip(self.robot.joints.iter().zip(effort))
        {
            *e = if j.velocity_commanded {
                0.0
            } else {
                j.limits.clamp_effort(*f)
            };
        }
        self.object.apply_passive_forces(&mut self.physics);
        self.apply_push();
        self.steps += 1;
        self.obstacles
            .move_to(&mut self.physics, self.steps as f64 * self.dt);
        self.physics.step();
    }

    /// Pushes the hand with `force` (N, world frame) for `steps` physics steps.
    pub fn push_hand(&mut self, force: [f64; 3], steps: u64) {
        let Some(body) = self
            .robot
            .hand_colliders
            .first()
            .and_then(|c| self.physics.colliders.get(*c))
            .and_then(|c| c.parent())
        else {
            return;
        };
        self.end_push();
        let reset_each_step = self
            .robot
            .joints
            .iter()
            .any(|j| j.child == body || j.parent == body);
        self.push = Some(Push {
            force: Vector::new(force[0] as f32, force[1] as f32, force[2] as f32),
            steps_left: steps,
            body,
            reset_each_step,
            applied: false,
        });
    }

    fn apply_push(&mut self) {
        let Some(p) = self.push.as_mut() else {
            return;
        };
        if p.steps_left == 0 {
            self.end_push();
            return;
        }
        p.steps_left -= 1;
        if p.reset_each_step || !p.applied {
            if let Some(b) = self.physics.bodies.get_mut(p.body) {
                b.add_force(p.force, true);
            }
            p.applied = true;
        }
    }

    fn end_push(&mut self) {
        if let Some(p) = self.push.take() {
            if p.applied && !p.reset_each_step {
                if let Some(b) = self.physics.bodies.get_mut(p.body) {
                    b.add_force(-p.force, true);
                }
            }
        }
    }

    /// Watchdog hold: `Some(d)` damps the torque-commanded joints to rest (and the caller
    /// commands zero velocity and effort), `None` releases it.
    pub fn set_hold(&mut self, damping: Option<f64>) {
        if self.holding == damping.is_some() {
            return;
        }
        self.holding = damping.is_some();
        self.robot.set_hold_damping(
            &mut self.physics,
            &self.model_damping,
            damping.map(|d| d as f32),
        );
    }

    /// True when any hand collider touches any object collider.
    pub fn hand_in_contact(&self) -> bool {
        self.robot.hand_colliders.iter().any(|h| {
            self.object.colliders.iter().any(|o| {
                self.physics
                    .contact_pair(*h, *o)
                    .is_some_and(|p| p.has_any_active_contact())
            })
        })
    }

    /// Marks in `touching` every robot link touching each part of the object:
    /// entry `link * parts + part`, `link` indexing [`RobotSim::contact_links`] and `part`
    /// [`ObjectSim::collider_parts`] (`parts` its length); `touching` holds every pair.
    pub fn links_touching_object(&self, touching: &mut [bool]) {
        let parts = self.object.colliders.len();
        for (c, link) in self.robot.colliders.iter().zip(&self.robot.collider_link) {
            for (part, o) in self.object.colliders.iter().enumerate() {
                // touching: a contact point at or inside the surface, or pressed on in the last
                // step (an active contact may be a speculative one, up to the prediction
                // distance away)
                let touches = self.physics.contact_pair(*c, *o).is_some_and(|p| {
                    p.manifolds().iter().any(|m| {
                        m.points
                            .iter()
                            .any(|pt| pt.dist <= 0.0 || pt.data.impulse > 0.0)
                    })
                });
                if touches {
                    touching[link * parts + part] = true;
                }
            }
        }
    }

    /// Writes the measured state (everything but the header and wall time) into `s`.
    pub fn read_state(&self, s: &mut RobotState) {
        s.n_dof = self.dof as u32;
        self.robot.read(&self.physics, &mut s.q, &mut s.qdot);
        s.effort = self.effort;
        let (oq, oqd) = self.object.read(&self.physics);
        s.n_object = 1;
        s.object_q[0] = oq;
        s.object_qdot[0] = oqd;
        s.contact = u32::from(self.hand_in_contact());
    }
}
