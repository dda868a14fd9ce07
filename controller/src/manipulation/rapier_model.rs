//! The paper-faithful rollout model: rapier3d, the simulated world's own engine, simulates the
//! object and its contact with the hand; the hand is one kinematic body posed each step from
//! the arm's analytic kinematics (the robot follows its planned velocities), so rapier solves
//! only the object's joint and the contact (DESIGN.md sec. 6: about 5 us per step instead of
//! 87 for the full multibody robot). Each rollout starts from a fresh copy of a world set to
//! the iteration's start state, with a fresh pipeline (no state leaks between rollouts, so
//! plans do not depend on the thread count; `tests/rapier_plans.rs`).
//!
//! With `manipulation.rapier_batch` above 1 the rollouts of a batch ([`Dynamics::step_batch`])
//! share one world, a copy of the object and the hand per rollout ([`RolloutWorld`]), stepped
//! together by one rapier step, so a step's fixed work (its stage machine, the island and
//! broad-phase passes, the solver's set-up) is paid once per batch. The solver partitions the
//! rollouts into batches the same way for any thread count, and each batch starts from a
//! fresh copy of the start world, so plans do not depend on the thread count either.
//!
//! rapier allocates inside its own step, so this model allocates in every iteration, and a
//! world kept per worker would not change that; what it frees, the planner's threads get back
//! from their own free lists ([`pathwise_shared::rt_alloc`]), so after warm-up an iteration
//! never reaches the system allocator (`tests/no_alloc_rapier.rs`). Contacts that jam are taken out of
//! rapier's solver and counted as blocked ([`JammedContacts`]). rapier's own stage times are
//! summed per model ([`RapierManipulation::take_stage_times`]) when built with the
//! `rapier-profiler` feature.

use super::rapier_stages::RapierStageTimes;
use super::reduced::{ManipulationState, ReducedManipulation};
use super::rollout_world::{copy_world, RolloutWorld};
use crate::kinematic::Frame;
use crate::model::Dynamics;
use pathwise_shared::config::{PathwiseConfig, MAX_RAPIER_BATCH};
use pathwise_shared::model::{ModelError, RobotDescription, SerialChain};

/// The rapier rollout model.
pub struct RapierManipulation {
    reduced: ReducedManipulation,
    cfg: PathwiseConfig,
    /// One copy: [`Dynamics::step`].
    single: RolloutWorld,
    /// `manipulation.rapier_batch` copies, above 1: [`Dynamics::step_batch`].
    batch: Option<RolloutWorld>,
    tip_to_hand: Frame,
    stages: RapierStageTimes,
}

impl Clone for RapierManipulation {
    fn clone(&self) -> Self {
        let desc = self
            .cfg
            .robot_description()
            .expect("the description loaded when the model was made");
        Self::build(&self.reduced, &self.cfg, &desc, self.tip_to_hand)
    }
}

fn start_key(s: &ManipulationState) -> [f64; 5] {
    [
        s.object_q,
        s.object_qd,
        s.robot.ee.p[0],
        s.robot.ee.p[1],
        s.robot.ee.p[2],
    ]
}

impl RapierManipulation {
    /// The object of `cfg` and the hand of its robot in rapier worlds stepping at the
    /// planner's dt with one solver iteration, `manipulation.rapier_batch` rollouts to a
    /// world; `reduced` supplies the robot's kinematics.
    pub fn new(reduced: &ReducedManipulation, cfg: &PathwiseConfig) -> Result<Self, ModelError> {
        let desc = cfg.robot_description()?;
        let tip_from_hand = SerialChain::new(&desc, Some(&reduced.hand.link), &cfg.robot.tip_link)?
            .forward_kinematics(&[])
            .inverse();
        Ok(Self::build(
            reduced,
            cfg,
            &desc,
            Frame::from_isometry(&tip_from_hand),
        ))
    }

    fn build(
        reduced: &ReducedManipulation,
        cfg: &PathwiseConfig,
        desc: &RobotDescription,
        tip_to_hand: Frame,
    ) -> Self {
        let world = |n| RolloutWorld::new(cfg, desc, &reduced.hand.link, &reduced.object, n);
        let copies = cfg.manipulation.rapier_batch.clamp(1, MAX_RAPIER_BATCH);
        Self {
            reduced: reduced.clone(),
            cfg: cfg.clone(),
            single: world(1),
            batch: (copies > 1).then(|| world(copies)),
            tip_to_hand,
            stages: RapierStageTimes::default(),
        }
    }

    /// rapier's stage times summed over the world steps since the last call (timed with the
    /// `rapier-profiler` feature only), and restarts the sums.
    pub fn take_stage_times(&mut self) -> RapierStageTimes {
        std::mem::take(&mut self.stages)
    }

    /// Advances the states `xs` (the first `xs.len()` copies of `rw`) by one step, state `c`
    /// under the input `u[c * stride..][..input_dim]`.
    fn step_copies(
        &mut self,
        batched: bool,
        xs: &mut [ManipulationState],
        u: &[f64],
        stride: usize,
        dt: f64,
    ) {
        let Self {
            reduced,
            single,
            batch,
            tip_to_hand,
            stages,
            ..
        } = self;
        let rw = match (batched, batch) {
            (true, Some(b)) => b,
            _ => single,
        };
        if xs[0].step == 0 {
            let key = start_key(&xs[0]);
            if key != rw.key {
                // every copy of the template at the start state (every rollout of an
                // iteration starts from the same one)
                let s = &xs[0];
                let hand = s.robot.ee.mul(tip_to_hand);
                for copy in &rw.copies {
                    copy.object.set(&mut rw.template, s.object_q, s.object_qd);
                    copy.place_hand(&mut rw.template, copy.hand_pose(&hand));
                }
                // settle the broad and narrow phase on the new poses without integrating
                rw.template.detect_collisions(&(), &());
                rw.key = key;
            }
            rw.work = copy_world(&rw.template);
        }
        let nu = reduced.robot.input_dim();
        let w = &mut rw.work;
        for (c, (s, copy)) in xs.iter_mut().zip(&rw.copies).enumerate() {
            reduced
                .robot
                .step(&mut s.robot, &u[c * stride..c * stride + nu], dt);
            copy.move_hand(w, copy.hand_pose(&s.robot.ee.mul(tip_to_hand)));
            copy.object.apply_passive_forces(w);
        }
        // copies past `xs` (of a last, partial batch) step along, unread
        w.step_with_events(&rw.jammed, &());
        stages.add_step(&w.physics_pipeline.counters);
        let limits = reduced.object.limits;
        for (c, (s, copy)) in xs.iter_mut().zip(&rw.copies).enumerate() {
            let jammed = rw.jammed.take_deepest(c);
            let (q, qd) = copy.object.read(w);
            let deepest = copy.deepest_contact(w);
            let at_limit = q <= limits[0] + 1e-3 || q >= limits[1] - 1e-3;
            s.set_object(&reduced.object, q, qd);
            s.contact_depth = deepest;
            s.blocked = if at_limit {
                deepest.max(0.0)
            } else {
                (deepest - 0.005).max(jammed)
            };
            s.step += 1;
            s.base_collision = reduced.base_collision(s);
            s.wrist_collision = reduced.wrist_collision(s);
        }
    }
}

impl Dynamics for RapierManipulation {
    type State = ManipulationState;

    fn input_dim(&self) -> usize {
        self.reduced.robot.input_dim()
    }

    fn batch_size(&self) -> usize {
        self.batch.as_ref().map_or(1, |b| b.copies.len())
    }

    fn step(&mut self, s: &mut ManipulationState, u: &[f64], dt: f64) {
        self.step_copies(false, std::slice::from_mut(s), u, 0, dt);
    }

    fn step_batch(&mut self, xs: &mut [ManipulationState], u: &[f64], stride: usize, dt: f64) {
        self.step_copies(true, xs, u, stride, dt);
    }
}
