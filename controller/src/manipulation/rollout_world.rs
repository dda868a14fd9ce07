//! The rapier rollout model's world: `copies` copies of the simulated world's object (its
//! multibody, [`ObjectSim`]) and of the kinematic hand, one per rollout of a batch, stepped
//! together by one rapier step.
//!
//! The copies stand far apart along the object's joint axis, so no copy's hand can reach
//! another copy's object in a horizon, and a point's path per unit joint velocity (the axis
//! for a slide, the axis cross the point's arm for a hinge) is the same in every copy. Each
//! copy is built as the simulated world builds its object, in the same order, so a world of
//! one copy, which stands at the object's own place, is the world of the simulated object and
//! the hand alone.

use super::hand_colliders::hand_collider_builders;
use super::jammed_contacts::JammedContacts;
use super::object_model::ObjectModel;
use crate::kinematic::Frame;
use pathwise_shared::config::{ObjectKind, PathwiseConfig, MAX_RAPIER_BATCH};
use pathwise_shared::model::RobotDescription;
use pathwise_simbridge::world::ObjectSim;
use rapier3d::prelude::*;

/// Collision group of the hand.
const HAND: Group = Group::GROUP_1;

/// Below its copy's object, where a hand waits before the first start state.
const AWAY_M: f64 = -10.0;

/// One rollout's object and hand in a [`RolloutWorld`].
pub(crate) struct ObjectCopy {
    /// The object, as the simulated world builds it, moved by `offset`.
    pub object: ObjectSim,
    /// The hand's kinematic body.
    pub hand: RigidBodyHandle,
    /// The hand's colliders.
    pub hand_colliders: Vec<ColliderHandle>,
    /// Where the copy stands from the object's own place (m, along the joint axis).
    pub offset: [f64; 3],
}

/// The copies in a rapier world: the world set to the start state (`template`), the one a
/// batch steps (`work`), and the hook that takes the copies' jammed contacts out.
pub(crate) struct RolloutWorld {
    /// The world set to the start state, copied into `work` for every batch.
    pub template: PhysicsWorld,
    /// The world a batch steps.
    pub work: PhysicsWorld,
    /// The copies, in rollout order within a batch.
    pub copies: Vec<ObjectCopy>,
    /// Their jammed contacts.
    pub jammed: JammedContacts,
    /// The start state the template was set to: object q, qd and the tip's position.
    pub key: [f64; 5],
}

/// A copy of `w` with fresh pipelines: no pipeline state leaks from one batch into the next.
pub(crate) fn copy_world(w: &PhysicsWorld) -> PhysicsWorld {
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

/// The rapier pose of a frame.
pub(crate) fn pose(f: &Frame) -> Pose {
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

impl RolloutWorld {
    /// `copies` copies of `cfg`'s object (`object`, its model) and of the hand of `desc`'s
    /// link `hand_link`, in a world stepping at the planner's dt with one solver iteration.
    pub fn new(
        cfg: &PathwiseConfig,
        desc: &RobotDescription,
        hand_link: &str,
        object: &ObjectModel,
        copies: usize,
    ) -> Self {
        assert!((1..=MAX_RAPIER_BATCH).contains(&copies), "{copies} copies");
        let oc = &cfg.sim.object;
        let mut w = PhysicsWorld::new();
        w.gravity = Vector::new(0.0, 0.0, -9.81);
        w.integration_parameters.dt = cfg.planner.dt as f32;
        w.integration_parameters.num_solver_iterations = 1;
        // the copies' spacing: twice the moving part's reach from the joint, plus its travel
        // and 2 m of the hand's in a horizon
        let reach = oc
            .parts()
            .iter()
            .map(|p| {
                let r: f64 = p.offset.iter().map(|x| x * x).sum::<f64>().sqrt();
                r + p.size.iter().map(|x| x * x).sum::<f64>().sqrt() / 2.0
            })
            .fold(0.0, f64::max);
        let travel = match oc.kind {
            ObjectKind::Prismatic => oc.limits[1] - oc.limits[0],
            ObjectKind::Revolute => 0.0,
        };
        let spacing = 2.0 * reach + travel + 2.0;
        let axis = oc.axis();
        let collisions = &desc
            .link(hand_link)
            .expect("the hand link exists")
            .collisions;
        let groups = InteractionGroups::new(HAND, Group::GROUP_2, InteractionTestMode::And);
        let mut out = Vec::with_capacity(copies);
        for c in 0..copies {
            let along = (c as f64 - (copies - 1) as f64 / 2.0) * spacing;
            let offset = axis.map(|a| a * along);
            let mut placed = oc.clone();
            for (p, o) in placed.joint_position.iter_mut().zip(offset) {
                *p += o;
            }
            let object = ObjectSim::build(&mut w, &placed);
            let hand = w.insert_body(RigidBodyBuilder::kinematic_position_based().can_sleep(false));
            let mut hand_colliders = Vec::new();
            for b in hand_collider_builders(collisions, cfg.manipulation.hand_shape) {
                let collider = b
                    .friction(cfg.sim.hand_friction as f32)
                    .friction_combine_rule(CoefficientCombineRule::Min)
                    .collision_groups(groups)
                    .active_hooks(ActiveHooks::MODIFY_SOLVER_CONTACTS)
                    .active_collision_types(
                        ActiveCollisionTypes::default() | ActiveCollisionTypes::KINEMATIC_FIXED,
                    );
                hand_colliders.push(w.insert_collider(collider, Some(hand)));
            }
            out.push(ObjectCopy {
                object,
                hand,
                hand_colliders,
                offset,
            });
        }
        // one step with the hands far away registers every body and collider with the
        // pipeline's islands and broad phase (a world that never stepped ignores them)
        for copy in &out {
            let o = copy.offset;
            let away = Pose::from_translation(Vector::new(
                o[0] as f32,
                o[1] as f32,
                (o[2] + AWAY_M) as f32,
            ));
            copy.place_hand(&mut w, away);
        }
        w.step();
        let work = copy_world(&w);
        let jammed = JammedContacts::new(
            object.clone(),
            out.iter().map(|c| (c.hand, c.offset)).collect(),
        );
        Self {
            template: w,
            work,
            copies: out,
            jammed,
            key: [f64::NAN; 5],
        }
    }
}

impl ObjectCopy {
    /// The hand's pose in this copy for the world hand frame `hand`.
    pub fn hand_pose(&self, hand: &Frame) -> Pose {
        let mut f = *hand;
        for (p, o) in f.p.iter_mut().zip(self.offset) {
            // (a copy at the object's place keeps the frame's bits, -0 included)
            if o != 0.0 {
                *p += o;
            }
        }
        pose(&f)
    }

    /// Places this copy's hand at `p` in `w` (a start state: no motion into it).
    pub fn place_hand(&self, w: &mut PhysicsWorld, p: Pose) {
        if let Some(b) = w.bodies.get_mut(self.hand) {
            b.set_position(p, true);
            b.set_next_kinematic_position(p);
        }
    }

    /// Moves this copy's hand to `p` over the next step of `w`.
    pub fn move_hand(&self, w: &mut PhysicsWorld, p: Pose) {
        if let Some(b) = w.bodies.get_mut(self.hand) {
            b.set_next_kinematic_position(p);
        }
        w.wake_up(self.hand, true);
    }

    /// The deepest penetration of this copy's hand in `w` (m; negative: the nearest
    /// contact's gap; -infinity: no contact within rapier's prediction distance).
    pub fn deepest_contact(&self, w: &PhysicsWorld) -> f64 {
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
        deepest
    }
}
