//! The whole-body manipulation task (paper section IV-A): the configured object brought to
//! its target through contact, in phases (approach, insert, manipulate), on a manipulation
//! model with a holonomic base.

use super::{ControllerError, JointMap, Problem, TaskJudge, TaskProgress};
use crate::collision::{ObstacleFreshness, WholeBodyClearance};
use crate::kinematic::Frame;
use crate::kinematic::{KinematicManipulator, KinematicState, MAX_ARM_DOF};
use crate::manipulation::{
    BaseFootprint, HandGeometry, ManipulationCost, ManipulationState, ObjectModel, PhaseInputs,
    PhaseSwitch, ReducedManipulation, WristGeometry,
};
use crate::model::{Cost, Dynamics};
use crate::mppi::Mppi;
use pathwise_shared::config::{ManipulationConfig, PathwiseConfig};
use pathwise_shared::model::{ModelError, RobotDescription};
use pathwise_shared::{ObstacleStates, Plan, PlannerStats, RobotState, Task, MAX_DOF};

/// A manipulation model's start state is a [`ManipulationState`].
pub struct ManipulationProblem<D> {
    reduced: ReducedManipulation,
    cost: ManipulationCost,
    phases: PhaseSwitch,
    map: JointMap,
    arm_q: [f64; MAX_ARM_DOF],
    tracking_error: f64,
    orientation_error: f64,
    phase_cfg: ManipulationConfig,
    object_name: String,
    object_tolerance: f64,
    reach_limit: f64,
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
        let hand =
            HandGeometry::from_description(desc, &cfg.robot.tip_link, &cfg.manipulation.hand_link)
                .map_err(|e| ControllerError::Input(e.to_string()))?;
        let wrist = if cfg.manipulation.wrist_collision_weight > 0.0 {
            WristGeometry::from_description(
                desc,
                &cfg.robot.arm_root,
                &cfg.robot.tip_link,
                &hand.link,
                &cfg.manipulation.wrist_links,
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
    /// The task of `cfg` with states built by `reduced`, with the whole-body clearance of
    /// the links of `desc` when `[collision]` asks for it.
    pub fn new(
        cfg: &PathwiseConfig,
        desc: &RobotDescription,
        reduced: &ReducedManipulation,
        map: JointMap,
    ) -> Result<Self, ModelError> {
        let nominal: Vec<f64> = map
            .arm
            .iter()
            .map(|&j| cfg.robot.start_q.get(j).copied().unwrap_or(0.0))
            .collect();
        let mut cost = ManipulationCost::new(
            &cfg.manipulation,
            reduced.object.clone(),
            &reduced.robot,
            &nominal,
        );
        cost.collision =
            super::reach_problem::whole_body_clearance(cfg, desc, &reduced.robot, &map)?;
        Ok(Self {
            cost,
            phases: PhaseSwitch::new(&cfg.manipulation),
            reach_limit: super::reach_problem::arm_reach(&reduced.robot),
            reduced: reduced.clone(),
            map,
            arm_q: [0.0; MAX_ARM_DOF],
            tracking_error: 0.0,
            orientation_error: 0.0,
            phase_cfg: cfg.manipulation.clone(),
            object_name: cfg.sim.object.name.clone(),
            object_tolerance: cfg.sim.object.tolerance,
            _model: std::marker::PhantomData,
        })
    }
}

impl<D> Problem for ManipulationProblem<D>
where
    D: Dynamics<State = ManipulationState>,
{
    type Model = D;
    type Cost = ManipulationCost;

    fn joint_map(&self) -> &JointMap {
        &self.map
    }

    fn set_task(&mut self, t: &Task) {
        match t.kind {
            Task::MANIPULATE => {
                if t.object_target.is_finite() {
                    self.cost.object.target = t.object_target;
                }
                self.cost.goal = None;
                // the phases begin anew; a finger already hooked on the bar manipulates at once
                self.phases = PhaseSwitch::new(&self.phase_cfg);
                self.cost.phase = Default::default();
                self.cost.regrip = false;
            }
            _ => {
                let [x, y, z, w] = t.target_quaternion;
                let q = nalgebra::UnitQuaternion::from_quaternion(nalgebra::Quaternion::new(
                    w, x, y, z,
                ));
                let p = t.target_position;
                let iso = nalgebra::Isometry3::from_parts(p.into(), q);
                self.cost.goal = Some(Frame::from_isometry(&iso));
                self.cost.regrip = false;
            }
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

    fn set_obstacles(&mut self, obstacles: Option<&ObstacleStates>, t: f64) -> ObstacleFreshness {
        match self.cost.collision.as_mut() {
            Some(c) => c.take_obstacles(obstacles, t),
            None => ObstacleFreshness::NoneReceived,
        }
    }

    fn collision_at<'a>(
        &'a self,
        x0: &'a ManipulationState,
    ) -> Option<(&'a WholeBodyClearance, &'a KinematicState)> {
        self.cost.collision.as_ref().map(|c| (c, &x0.robot))
    }

    fn prepare(&mut self, t: f64, x0: &ManipulationState) -> bool {
        if let Some(g) = &self.cost.goal {
            let tracking = crate::costs::Se3Tracking {
                target: *g,
                w_lin: 1.0,
                w_ang: 1.0,
            };
            (self.tracking_error, self.orientation_error) = tracking.errors(&x0.robot.ee);
            return false;
        }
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
        let tracking = crate::costs::Se3Tracking {
            target: tracked,
            w_lin: 1.0,
            w_ang: 1.0,
        };
        (self.tracking_error, self.orientation_error) = tracking.errors(&x0.robot.ee);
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
            for (i, &j) in self.map.base.iter().flatten().enumerate() {
                row[j] = u[i];
            }
            for (i, &j) in self.map.arm.iter().enumerate() {
                row[j] = u[3 + i];
            }
        }
    }

    fn progress(&self, x0: &ManipulationState) -> TaskProgress {
        TaskProgress {
            position_error_m: self.tracking_error,
            orientation_error_rad: self.orientation_error,
            object_q: x0.object_q,
            object_target: self.cost.object.target,
            object_tolerance: self.object_tolerance,
            phase: if self.cost.goal.is_some() {
                0
            } else {
                self.cost.phase.code()
            },
        }
    }

    fn fill_stats(&self, _x0: &ManipulationState, stats: &mut PlannerStats) {
        stats.phase = if self.cost.goal.is_some() {
            0
        } else {
            self.cost.phase.code()
        };
        stats.contact_losses = self.phases.contact_losses;
        stats.tracking_error_m = self.tracking_error;
    }
}

impl<D> TaskJudge for ManipulationProblem<D> {
    fn serves(&self) -> u32 {
        (1 << Task::HOLD) | (1 << Task::REACH) | (1 << Task::MANIPULATE) | (1 << Task::STOP)
    }

    fn check_task(&self, t: &Task) -> Result<(), String> {
        if t.kind != Task::MANIPULATE {
            return Ok(());
        }
        if let Some(name) = t.object() {
            if name != self.object_name {
                return Err(format!(
                    "object '{name}' is not the one this controller manipulates: '{}' (sim.object in its configuration)",
                    self.object_name
                ));
            }
        } else if t.object_name[0] != 0 {
            return Err("object name is not UTF-8".into());
        }
        let [lo, hi] = self.cost.object.limits;
        if t.object_target.is_finite() && !(lo..=hi).contains(&t.object_target) {
            return Err(format!(
                "object target = {}, allowed: {lo} ..= {hi} (the limits of '{}')",
                t.object_target, self.object_name
            ));
        }
        Ok(())
    }

    fn tip_and_mount(&mut self, s: &RobotState) -> (Frame, [f64; 3]) {
        let n = self.reduced.robot.arm_dof();
        let base = self.map.split(&s.q, &mut self.arm_q[..n]);
        let r = self.reduced.robot.state(base, &self.arm_q[..n]);
        (r.ee, r.mount)
    }

    fn base_pose(&mut self, s: &RobotState) -> [f64; 3] {
        let n = self.reduced.robot.arm_dof();
        self.map.split(&s.q, &mut self.arm_q[..n])
    }

    fn vertical_reach(&self) -> f64 {
        self.reach_limit
    }
}
