//! The target-reaching task's cost: SE(3) tracking (eq. 25), joint limits (eq. 27), arm reach
//! (eq. 28), the end effector's obstacle spheres (eq. 26) and every link's clearance from the
//! scene and from itself ([`WholeBodyClearance`]), over the kinematic model's states.

use crate::collision::WholeBodyClearance;
use crate::costs::{JointLimitCost, ObstacleCost, ReachCost, Se3Tracking};
use crate::kinematic::{Frame, KinematicManipulator, KinematicState, MAX_ARM_DOF};
use crate::model::Cost;
use pathwise_shared::config::ReachConfig;

/// The reaching cost of one target.
#[derive(Debug, Clone)]
pub struct ReachTaskCost {
    /// Tracking of the current target.
    pub tracking: Se3Tracking,
    joint_limits: JointLimitCost,
    reach: ReachCost,
    obstacles: ObstacleCost,
    /// Every link's clearance from the scene's obstacles and from the other links (none:
    /// not checked).
    pub collision: Option<WholeBodyClearance>,
    lower: [f64; MAX_ARM_DOF],
    upper: [f64; MAX_ARM_DOF],
    n: usize,
}

impl ReachTaskCost {
    /// Weights from `cfg`, limits from `model`, target at the identity until set.
    pub fn new(cfg: &ReachConfig, model: &KinematicManipulator) -> Self {
        let mut lower = [f64::NEG_INFINITY; MAX_ARM_DOF];
        let mut upper = [f64::INFINITY; MAX_ARM_DOF];
        for (i, l) in model.limits.iter().enumerate() {
            lower[i] = l.lower;
            upper[i] = l.upper;
        }
        Self {
            tracking: Se3Tracking {
                target: Frame::IDENTITY,
                w_lin: cfg.w_lin,
                w_ang: cfg.w_ang,
            },
            joint_limits: JointLimitCost {
                constant: cfg.joint_limit_constant,
                quadratic: cfg.joint_limit_quadratic,
            },
            reach: ReachCost {
                r_max: cfg.r_max,
                constant: cfg.reach_constant,
                quadratic: cfg.reach_quadratic,
            },
            obstacles: ObstacleCost {
                weight: cfg.obstacle_weight,
                spheres: cfg.obstacles.clone(),
            },
            collision: None,
            lower,
            upper,
            n: model.arm_dof(),
        }
    }

    /// Sets the target from a position and a unit quaternion (x, y, z, w).
    pub fn set_target(&mut self, position: [f64; 3], quaternion: [f64; 4]) {
        let q = nalgebra::UnitQuaternion::from_quaternion(nalgebra::Quaternion::new(
            quaternion[3],
            quaternion[0],
            quaternion[1],
            quaternion[2],
        ));
        let iso = nalgebra::Isometry3::from_parts(position.into(), q);
        self.tracking.target = Frame::from_isometry(&iso);
    }
}

impl Cost<KinematicState> for ReachTaskCost {
    #[inline]
    fn stage(&self, x: &KinematicState, _u: &[f64], i: usize) -> f64 {
        let n = self.n;
        let clearance = match &self.collision {
            Some(c) => c.cost(x, i),
            None => 0.0,
        };
        self.tracking.cost(&x.ee)
            + self
                .joint_limits
                .cost(&x.q[..n], &self.lower[..n], &self.upper[..n])
            + self.reach.cost(&x.mount, &x.ee)
            + if self.obstacles.spheres.is_empty() {
                0.0
            } else {
                self.obstacles.cost(&x.ee.p)
            }
            + clearance
    }
}
