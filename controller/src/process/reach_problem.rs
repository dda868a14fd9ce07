//! The target-reaching task (paper eq. 34, Fig. 3) on the kinematic model: an arm on a
//! differential or holonomic base, or on a fixed stand.

use super::{JointMap, Problem, TaskJudge, TaskProgress};
use crate::collision::{ObstacleFreshness, WholeBodyClearance};
use crate::kinematic::Frame;
use crate::kinematic::{KinematicManipulator, KinematicState, MAX_ARM_DOF};
use crate::mppi::Mppi;
use crate::reach::ReachTaskCost;
use pathwise_shared::config::{BaseKind, PathwiseConfig};
use pathwise_shared::model::{ModelError, RobotDescription};
use pathwise_shared::{ObstacleStates, Plan, PlannerStats, RobotState, Task, MAX_DOF, MAX_KNOTS};

/// Reaching the task's target pose.
pub struct ReachProblem {
    model: KinematicManipulator,
    cost: ReachTaskCost,
    map: JointMap,
    reach_limit: f64,
    target: [f64; 3],
    thetas: [f64; MAX_KNOTS + 1],
    arm_q: [f64; MAX_ARM_DOF],
}

impl ReachProblem {
    /// The reaching cost of `cfg` on `model`, with the whole-body clearance of the links of
    /// `desc` when `[collision]` asks for it.
    pub fn new(
        cfg: &PathwiseConfig,
        desc: &RobotDescription,
        model: KinematicManipulator,
        map: JointMap,
    ) -> Result<Self, ModelError> {
        let mut cost = ReachTaskCost::new(&cfg.reach, &model);
        cost.collision = whole_body_clearance(cfg, desc, &model, &map)?;
        let reach_limit = arm_reach(&model);
        Ok(Self {
            model,
            cost,
            map,
            reach_limit,
            target: [0.0; 3],
            thetas: [0.0; MAX_KNOTS + 1],
            arm_q: [0.0; MAX_ARM_DOF],
        })
    }
}

/// The whole-body clearance term `cfg.collision` asks for, from the arm's start joints in
/// `robot.start_q`; what it keeps clear is logged.
pub(super) fn whole_body_clearance(
    cfg: &PathwiseConfig,
    desc: &RobotDescription,
    model: &KinematicManipulator,
    map: &JointMap,
) -> Result<Option<WholeBodyClearance>, ModelError> {
    let start: Vec<f64> = map
        .arm
        .iter()
        .map(|&j| cfg.robot.start_q.get(j).copied().unwrap_or(0.0))
        .collect();
    let c = WholeBodyClearance::from_config(cfg, desc, model, &start)?;
    if let Some(census) = c.as_ref().and_then(|c| c.census) {
        tracing::info!(
            "controller: self-collision: {} of {} pairs of shapes kept ({} adjacent, {} never within {} m, {} always overlapping, {} overlapping at the start)",
            census.kept,
            census.candidates,
            census.adjacent,
            census.never,
            cfg.collision.self_margin_m,
            census.always,
            census.at_start
        );
    }
    if let Some(body) = c.as_ref().map(|c| &c.body) {
        if !body.links_without_primitives.is_empty() {
            tracing::warn!(
                "controller: links with mesh collision shapes only are not kept clear: {:?}",
                body.links_without_primitives
            );
        }
    }
    Ok(c)
}

/// An upper bound of the arm's reach from its mount: the sum of its joint offsets.
pub(super) fn arm_reach(model: &KinematicManipulator) -> f64 {
    model.reach_bound()
}

impl Problem for ReachProblem {
    type Model = KinematicManipulator;
    type Cost = ReachTaskCost;

    fn joint_map(&self) -> &JointMap {
        &self.map
    }

    fn set_task(&mut self, t: &Task) {
        self.cost.set_target(t.target_position, t.target_quaternion);
        self.target = t.target_position;
    }

    fn start_state(&mut self, s: &RobotState) -> KinematicState {
        let n = self.model.arm_dof();
        let base = self.map.split(&s.q, &mut self.arm_q[..n]);
        self.model.state(base, &self.arm_q[..n])
    }

    fn prepare(&mut self, _t: f64, _x0: &KinematicState) -> bool {
        false
    }

    fn set_obstacles(&mut self, obstacles: Option<&ObstacleStates>, t: f64) -> ObstacleFreshness {
        match self.cost.collision.as_mut() {
            Some(c) => c.take_obstacles(obstacles, t),
            None => ObstacleFreshness::NoneReceived,
        }
    }

    fn collision_at<'a>(
        &'a self,
        x0: &'a KinematicState,
    ) -> Option<(&'a WholeBodyClearance, &'a KinematicState)> {
        self.cost.collision.as_ref().map(|c| (c, x0))
    }

    fn cost(&self) -> &ReachTaskCost {
        &self.cost
    }

    fn write_plan(
        &mut self,
        mppi: &mut Mppi<KinematicManipulator>,
        x0: &KinematicState,
        plan: &mut Plan,
    ) {
        // joint-space plan: a differential base's (v, omega) at each knot's predicted heading
        // (eq. 34), a holonomic base's world velocities as they are
        let thetas = &mut self.thetas;
        thetas[0] = x0.base[2];
        mppi.rollout_solution(x0, |i, x, _| thetas[i + 1] = x.base[2]);
        let nu = mppi.input_dim();
        let sol = mppi.solution();
        let kind = self.model.base();
        let nb = kind.inputs();
        for k in 0..mppi.steps() {
            let u = &sol[k * nu..(k + 1) * nu];
            let row = &mut plan.u[k];
            *row = [0.0; MAX_DOF];
            if let Some(b) = self.map.base {
                let (x, y, w) = match kind {
                    BaseKind::Differential => {
                        let (s, c) = thetas[k].sin_cos();
                        (u[0] * c, u[0] * s, u[1])
                    }
                    BaseKind::Holonomic => (u[0], u[1], u[2]),
                    // a fixed stand on a description with a base: the base stands still
                    BaseKind::Fixed => (0.0, 0.0, 0.0),
                };
                row[b[0]] = x;
                row[b[1]] = y;
                row[b[2]] = w;
            }
            for (i, &j) in self.map.arm.iter().enumerate() {
                row[j] = u[nb + i];
            }
        }
    }

    fn progress(&self, x0: &KinematicState) -> TaskProgress {
        let (dp, da) = self.cost.tracking.errors(&x0.ee);
        TaskProgress {
            position_error_m: dp,
            orientation_error_rad: da,
            object_q: f64::NAN,
            object_target: f64::NAN,
            object_tolerance: 0.0,
            phase: 0,
        }
    }

    fn fill_stats(&self, x0: &KinematicState, stats: &mut PlannerStats) {
        // a mobile base brings the arm to the target, a fixed stand does not
        let d = if self.model.base() == BaseKind::Fixed {
            (0..3)
                .map(|i| (self.target[i] - x0.mount[i]).powi(2))
                .sum::<f64>()
                .sqrt()
        } else {
            (self.target[2] - x0.mount[2]).abs()
        };
        stats.unreachable = u32::from(d > self.reach_limit);
        stats.tracking_error_m = self.cost.tracking.errors(&x0.ee).0;
    }
}

impl TaskJudge for ReachProblem {
    fn serves(&self) -> u32 {
        (1 << Task::HOLD) | (1 << Task::REACH) | (1 << Task::STOP)
    }

    fn check_task(&self, t: &Task) -> Result<(), String> {
        if t.kind == Task::MANIPULATE {
            return Err(
                "this controller runs the reaching task (controller --task reach) and \
                        manipulates no object"
                    .into(),
            );
        }
        Ok(())
    }

    fn tip_and_mount(&mut self, s: &RobotState) -> (Frame, [f64; 3]) {
        let x = self.start_state(s);
        (x.ee, x.mount)
    }

    fn base_pose(&mut self, s: &RobotState) -> [f64; 3] {
        let n = self.model.arm_dof();
        self.map.split(&s.q, &mut self.arm_q[..n])
    }

    fn vertical_reach(&self) -> f64 {
        self.reach_limit
    }

    fn on_fixed_stand(&self) -> bool {
        self.model.base() == BaseKind::Fixed
    }
}
