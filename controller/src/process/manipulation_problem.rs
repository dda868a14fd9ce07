//! The whole-body manipulation task (paper section IV-A): the configured object brought to
//! its target through contact, in phases (approach, insert, manipulate), on a manipulation
//! model with a holonomic base.

use super::{ControllerError, JointMap, Problem};
use crate::kinematic::{KinematicManipulator, MAX_ARM_DOF};
use crate::manipulation::{
    BaseFootprint, HandGeometry, ManipulationCost, ManipulationState, ObjectModel, PhaseInputs,
    PhaseSwitch, ReducedManipulation, WristGeometry,
};
use crate::model::{Cost, Dynamics};
use crate::mppi::Mppi;
use pathwise_shared::config::PathwiseConfig;
use pathwise_shared::model::RobotDescription;
use pathwise_shared::{Plan, PlannerStats, RobotState, Task, MAX_DOF};

/// A manipulation model's start state is a [`ManipulationState`].
pub struct ManipulationProblem<D> {
    reduced: ReducedManipulation,
    cost: ManipulationCost,
    phases: PhaseSwitch,
    map: JointMap,
    arm_q: [f64; MAX_ARM_DOF],
    tracking_error: f64,
    _model: std::marker::PhantomData<fn() -> D>,
}

impl ManipulationProblem<ReducedManipulation> {
    /// The reduced-order model of `cfg`'s robot, hand and object (also the state builder of
    /// every manipulation model).
    pub fn reduced_model(
        cfg: &PathwiseConfig,
        desc: &RobotDescription,
        robot: KinematicManipulator,
    ) -> Result<ReducedManipulation, ControllerError> {
        let hand = HandGeometry::from_description(desc, &cfg.kinematic.tip_link)
            .map_err(|e| ControllerError::Input(e.to_string()))?;
        let wrist = if cfg.manipulation.wrist_collision_weight > 0.0 {
            WristGeometry::from_description(
                desc,
                &cfg.kinematic.arm_root,
                &cfg.kinematic.tip_link,
                &hand.link,
            )
        } else {
            None
        };
        Ok(ReducedManipulation {
            wrist,
            robot,
            object: ObjectModel::from(&cfg.sim.object),
            hand,
            base: BaseFootprint::RIDGEBACK,
            base_margin: cfg.manipulation.base_margin_m,
            stall_depth: cfg.manipulation.stall_depth_m,
        })
    }
}

impl<D> ManipulationProblem<D> {
    /// The task of `cfg` with states built by `reduced`.
    pub fn new(cfg: &PathwiseConfig, reduced: &ReducedManipulation, map: JointMap) -> Self {
        let nominal: Vec<f64> = map
            .arm
            .iter()
            .map(|&j| cfg.robot.start_q.get(j).copied().unwrap_or(0.0))
            .collect();
        Self {
            cost: ManipulationCost::new(
                &cfg.manipulation,
                reduced.object.clone(),
                &reduced.robot,
                &nominal,
            ),
            phases: PhaseSwitch::new(&cfg.manipulation),
            reduced: reduced.clone(),
            map,
            arm_q: [0.0; MAX_ARM_DOF],
            tracking_error: 0.0,
            _model: std::marker::PhantomData,
        }
    }
}

impl<D> Problem for ManipulationProblem<D>
where
    D: Dynamics<State = ManipulationState>,
{
    type Model = D;
    type Cost = ManipulationCost;
    const KIND: u32 = Task::MANIPULATE;

    fn joint_map(&self) -> &JointMap {
        &self.map
    }

    fn set_task(&mut self, t: &Task) {
        if t.object_target.is_finite() {
            self.cost.object.target = t.object_target;
        }
    }

    fn start_state(&mut self, s: &RobotState) -> ManipulationState {
        let n = self.reduced.robot.arm_dof();
        let base = self.map.split(&s.q, &mut self.arm_q[..n]);
        let robot = self.reduced.robot.state(base, &self.arm_q[..n]);
        let (q, qd) = if s.n_object > 0 {
            (s.object_q[0], s.object_qdot[0])
        } else {
            (0.0, 0.0)
        };
        self.reduced.state(robot, q, qd)
    }

    fn prepare(&mut self, t: f64, x0: &ManipulationState) -> bool {
        let tracked = self.cost.nearest_tracked_frame(x0.object_q, &x0.robot.ee);
        let across = self.phases.lost_distance_m();
        let hooked = self
            .cost
            .object
            .hook_distance(x0.object_q, &x0.robot.ee.p, across);
        let q = x0.object_q;
        let object = &self.cost.object;
        let tip = &x0.robot.ee;
        let inputs = PhaseInputs {
            tip,
            tracked: &tracked,
            hooked,
            grasp_distance: object.grasp_distance(q, &tip.p),
            object_q: q,
            object_error: (q - object.target).abs(),
            near_target: (q - object.target).abs() < 3.0 * object.tolerance,
            stage_cost: self.cost.stage(x0, &[], 0),
            past_target_in_gap: object.past_target(q)
                && object.grasp_distance(q, &tip.p) < self.phases.seated_distance_m(),
            stays_if_released: object.stays_if_released(q),
        };
        if let Some(p) = self.phases.update(t, &inputs) {
            tracing::info!(
                "controller: phase {} at t = {t:.2} s (object at {:.3})",
                p.as_str(),
                x0.object_q
            );
            self.cost.phase = p;
        }
        let regrip = self.phases.regripping(t);
        if regrip && !self.cost.regrip {
            tracing::info!(
                "controller: re-grip at t = {t:.2} s (object at {:.3})",
                x0.object_q
            );
        }
        self.cost.regrip = regrip;
        self.tracking_error = self.cost.tracking(x0.object_q).errors(&x0.robot.ee).0;
        false
    }

    fn cost(&self) -> &ManipulationCost {
        &self.cost
    }

    fn write_plan(&mut self, mppi: &mut Mppi<D>, _x0: &ManipulationState, plan: &mut Plan) {
        let nu = mppi.input_dim();
        let sol = mppi.solution();
        for k in 0..mppi.steps() {
            let u = &sol[k * nu..(k + 1) * nu];
            let row = &mut plan.u[k];
            *row = [0.0; MAX_DOF];
            for (i, &j) in self.map.base.iter().enumerate() {
                row[j] = u[i];
            }
            for (i, &j) in self.map.arm.iter().enumerate() {
                row[j] = u[3 + i];
            }
        }
    }

    fn fill_stats(&self, _x0: &ManipulationState, stats: &mut PlannerStats) {
        stats.phase = self.cost.phase.code();
        stats.contact_losses = self.phases.contact_losses;
        stats.tracking_error_m = self.tracking_error;
    }
}
