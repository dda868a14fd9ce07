//! The paper-faithful rollout model: rapier3d, the simulated world's own engine, simulates the
//! object and its contact with the hand; the hand is one kinematic body posed each step from
//! the arm's analytic kinematics (the robot follows its planned velocities), so rapier solves
//! only the object's joint and the contact (DESIGN.md sec. 6: about 5 us per step instead of
//! 87 for the full multibody robot). Each rollout starts from a fresh copy of a world set to
//! the iteration's start state, with a fresh pipeline (no state leaks between rollouts, so
//! plans do not depend on the thread count; `tests/rapier_plans.rs`).
//!
//! Unlike the reduced model, this one is not allocation-free, and a world kept per worker would not
//! make it so: rapier allocates inside its own step. Nor would it buy speed: rapier's step is
//! 14.3 ms of the rollout stage's 15.6 ms an iteration (`bench rollouts --model rapier`, 20 x 67,
//! both threads' time), the copy of the start world within the rest. Contacts that jam are taken
//! out of rapier's solver and counted as blocked ([`JammedContacts`]). rapier's own stage times
//! are summed per model
//! ([`RapierManipulation::take_stage_times`]) when built with the `rapier-profiler` feature.

use super::hand_colliders::hand_collider_builders;
use super::jammed_contacts::JammedContacts;
use super::rapier_stages::RapierStageTimes;
use super::reduced::{ManipulationState, ReducedManipulation};
use crate::kinematic::Frame;
use crate::model::Dynamics;
use pathwise_shared::config::PathwiseConfig;
use pathwise_shared::model::{ModelError, SerialChain};
use pathwise_simbridge::world::ObjectSim;
use rapier3d::prelude::*;

/// Collision group of the hand.
const HAND: Group = Group::GROUP_1;

/// The rapier rollout model.
pub struct RapierManipulation {
    reduced: ReducedManipulation,
    template: PhysicsWorld,
    work: PhysicsWorld,
    object: ObjectSim,
    hand: RigidBodyHandle,
    hand_colliders: Vec<ColliderHandle>,
    tip_to_hand: Frame,
    key: [f64; 5],
    stages: RapierStageTimes,
    jammed: JammedContacts,
}

impl Clone for RapierManipulation {
    fn clone(&self) -> Self {
        Self {
            reduced: self.reduced.clone(),
            template: copy_world(&self.template),
            work: copy_world(&self.work),
            object: ObjectSim {
                config: self.object.config.clone(),
                colliders: self.object.colliders.clone(),
                collider_parts: self.object.collider_parts.clone(),
                ..self.object
            },
            hand: self.hand,
            hand_colliders: self.hand_colliders.clone(),
            tip_to_hand: self.tip_to_hand,
            key: [f64::NAN; 5],
            stages: RapierStageTimes::default(),
            jammed: JammedContacts::new(self.reduced.object.clone(), self.hand),
        }
    }
}

/// A copy of `w` with fresh pipelines.
fn copy_world(w: &PhysicsWorld) -> PhysicsWorld {
    PhysicsWorld {
        gravity: w.gravity,
        integration_parameters: w.integration_parameters,
        physics_pipeline: PhysicsPipeline::new(),
        collision_pipeline: CollisionPipeline::new(),
        islands: w.islands.clone(),
        broad_phase: w.broad_phase.clone(),
        narrow_phase: w.narrow_phase.clone(),
        bodies: w.bodies.clone(),
        colliders: w.colliders.clone(),
        impulse_joints: w.impulse_joints.clone(),
        multibody_joints: w.multibody_joints.clone(),
        soft_bodies: w.soft_bodies.clone(),
        ccd_solver: CCDSolver::new(),
    }
}

fn pose(f: &Frame) -> Pose {
    let m = nalgebra::Matrix3::new(
        f.r[0], f.r[1], f.r[2], f.r[3], f.r[4], f.r[5], f.r[6], f.r[7], f.r[8],
    );
    // the frame's rotation is orthonormal: the direct conversion, not `from_matrix`'s
    // iterative fit to the nearest rotation (a tenth of the model's time in a profile)
    let q = nalgebra::UnitQuaternion::from_rotation_matrix(
        &nalgebra::Rotation3::from_matrix_unchecked(m),
    );
    Pose::from_parts(
        Vector::new(f.p[0] as f32, f.p[1] as f32, f.p[2] as f32),
        Rotation::from_xyzw(q.i as f32, q.j as f32, q.k as f32, q.w as f32).normalize(),
    )
}

impl RapierManipulation {
    /// The object of `cfg` and the hand of its robot in a rapier world stepping at the
    /// planner's dt with one solver iteration; `reduced` supplies the robot's kinematics.
    pub fn new(reduced: &ReducedManipulation, cfg: &PathwiseConfig) -> Result<Self, ModelError> {
        let desc = cfg.robot_description()?;
        let mut w = PhysicsWorld::new();
        w.gravity = Vector::new(0.0, 0.0, -9.81);
        w.integration_parameters.dt = cfg.planner.dt as f32;
        w.integration_parameters.num_solver_iterations = 1;
        let object = ObjectSim::build(&mut w, &cfg.sim.object);
        let hand_link = reduced.hand.link.clone();
        let tip_from_hand = SerialChain::new(&desc, Some(&hand_link), &cfg.robot.tip_link)?
            .forward_kinematics(&[])
            .inverse();
        let hand = w.insert_body(RigidBodyBuilder::kinematic_position_based().can_sleep(false));
        let mut hand_colliders = Vec::new();
        let groups = InteractionGroups::new(HAND, Group::GROUP_2, InteractionTestMode::And);
        let collisions = &desc
            .link(&hand_link)
            .expect("the hand link exists")
            .collisions;
        for b in hand_collider_builders(collisions, cfg.manipulation.hand_shape) {
            let c = b
                .friction(cfg.sim.hand_friction as f32)
                .friction_combine_rule(CoefficientCombineRule::Min)
                .collision_groups(groups)
                .active_hooks(ActiveHooks::MODIFY_SOLVER_CONTACTS)
                .active_collision_types(
                    ActiveCollisionTypes::default() | ActiveCollisionTypes::KINEMATIC_FIXED,
                );
            hand_colliders.push(w.insert_collider(c, Some(hand)));
        }
        // one step with the hand far away registers every body and collider with the
        // pipeline's islands and broad phase (a world that never stepped ignores them)
        if let Some(b) = w.bodies.get_mut(hand) {
            let away = Pose::from_translation(Vector::new(0.0, 0.0, -10.0));
            b.set_position(away, true);
            b.set_next_kinematic_position(away);
        }
        w.step();
        let work = copy_world(&w);
        Ok(Self {
            reduced: reduced.clone(),
            template: w,
            work,
            object,
            hand,
            hand_colliders,
            tip_to_hand: Frame::from_isometry(&tip_from_hand),
            key: [f64::NAN; 5],
            stages: RapierStageTimes::default(),
            jammed: JammedContacts::new(reduced.object.clone(), hand),
        })
    }

    /// rapier's stage times summed over the world steps since the last call (timed with the
    /// `rapier-profiler` feature only), and restarts the sums.
    pub fn take_stage_times(&mut self) -> RapierStageTimes {
        std::mem::take(&mut self.stages)
    }

    /// Sets the template world to the start state `s`.
    fn set_start(&mut self, s: &ManipulationState) {
        let w = &mut self.template;
        if let Some((mb, link_id)) = w.multibody_joints.get_mut(self.object.joint) {
            // a new multibody has a free root until its kinematics are computed once
            mb.forward_kinematics(&w.bodies, true);
            let now = mb
                .link(link_id)
                .map(|l| l.joint().coords())
                .unwrap_or_default();
            let cur = match self.object.config.kind {
                pathwise_shared::config::ObjectKind::Revolute => now[3],
                pathwise_shared::config::ObjectKind::Prismatic => now[0],
            };
            mb.apply_displacements(&[s.object_q as f32 - cur]);
            mb.generalized_velocity_mut()[0] = s.object_qd as f32;
            mb.forward_kinematics(&w.bodies, true);
            mb.update_rigid_bodies(&mut w.bodies, false);
        }
        let hand_pose = pose(&s.robot.ee.mul(&self.tip_to_hand));
        if let Some(b) = w.bodies.get_mut(self.hand) {
            b.set_position(hand_pose, true);
            b.set_next_kinematic_position(hand_pose);
        }
        // settle the broad and narrow phase on the new poses without integrating
        w.detect_collisions(&(), &());
        self.key = [
            s.object_q,
            s.object_qd,
            s.robot.ee.p[0],
            s.robot.ee.p[1],
            s.robot.ee.p[2],
        ];
    }
}

impl Dynamics for RapierManipulation {
    type State = ManipulationState;

    fn input_dim(&self) -> usize {
        self.reduced.robot.input_dim()
    }

    fn step(&mut self, s: &mut ManipulationState, u: &[f64], dt: f64) {
        if s.step == 0 {
            let key = [
                s.object_q,
                s.object_qd,
                s.robot.ee.p[0],
                s.robot.ee.p[1],
                s.robot.ee.p[2],
            ];
            if key != self.key {
                self.set_start(s);
            }
            self.work = copy_world(&self.template);
        }
        self.reduced.robot.step(&mut s.robot, u, dt);
        let w = &mut self.work;
        let hand_pose = pose(&s.robot.ee.mul(&self.tip_to_hand));
        if let Some(b) = w.bodies.get_mut(self.hand) {
            b.set_next_kinematic_position(hand_pose);
        }
        w.wake_up(self.hand, true);
        self.object.apply_passive_forces(w);
        w.step_with_events(&self.jammed, &());
        let jammed = self.jammed.take_deepest();
        self.stages.add_step(&w.physics_pipeline.counters);
        let (q, qd) = self.object.read(w);
        let mut deepest = f64::NEG_INFINITY;
        for h in &self.hand_colliders {
            for pair in w.narrow_phase.contact_pairs_with(*h) {
                for m in pair.manifolds() {
                    for p in &m.points {
                        deepest = deepest.max(-p.dist as f64);
                    }
                }
            }
        }
        let at_limit =
            q <= self.reduced.object.limits[0] + 1e-3 || q >= self.reduced.object.limits[1] - 1e-3;
        s.set_object(&self.reduced.object, q, qd);
        s.contact_depth = deepest;
        s.blocked = if at_limit {
            deepest.max(0.0)
        } else {
            (deepest - 0.005).max(jammed)
        };
        s.step += 1;
        s.base_collision = self.reduced.base_collision(s);
        s.wrist_collision = self.reduced.wrist_collision(s);
    }
}
