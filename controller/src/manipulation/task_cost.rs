//! The manipulation task's cost (paper section IV-A) in three phases: approach (track the
//! pre-grasp frame beside the handle), insert (track the grasp frame, the finger behind the
//! bar), manipulate (light tracking of the grasp frame as it moves with the object, and the
//! object's configuration error).

use super::object_model::ObjectModel;
use super::reduced::ManipulationState;
use crate::costs::{JointLimitCost, ReachCost, Se3Tracking};
use crate::kinematic::{Frame, KinematicManipulator, MAX_ARM_DOF};
use crate::model::Cost;
use pathwise_shared::config::ManipulationConfig;

/// Phase of the manipulation task.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Phase {
    /// Reaching: to the pre-grasp frame, beside the handle, touching nothing.
    #[default]
    Approach,
    /// Reaching: sliding the finger into the gap behind the bar, touching nothing.
    Insert,
    /// Manipulation: moving the object to its target through the contact.
    Manipulate,
}

impl Phase {
    /// Wire code (`PlannerStats::phase`).
    pub fn code(self) -> u32 {
        match self {
            Self::Approach => 1,
            Self::Insert => 2,
            Self::Manipulate => 3,
        }
    }

    /// Name.
    pub fn as_str(self) -> &'static str {
        match self {
            Self::Approach => "approach",
            Self::Insert => "insert",
            Self::Manipulate => "manipulate",
        }
    }
}

/// The stage cost of the manipulation task over a manipulation model's states.
#[derive(Debug, Clone)]
pub struct ManipulationCost {
    /// Current phase.
    pub phase: Phase,
    /// The object (grasp frames, target).
    pub object: ObjectModel,
    cfg: ManipulationConfig,
    joint_limits: JointLimitCost,
    reach: ReachCost,
    lower: [f64; MAX_ARM_DOF],
    upper: [f64; MAX_ARM_DOF],
    n: usize,
}

impl ManipulationCost {
    /// Weights from `cfg`, joint limits from `robot`.
    pub fn new(
        cfg: &ManipulationConfig,
        object: ObjectModel,
        robot: &KinematicManipulator,
    ) -> Self {
        let mut lower = [f64::NEG_INFINITY; MAX_ARM_DOF];
        let mut upper = [f64::INFINITY; MAX_ARM_DOF];
        for (i, l) in robot.limits.iter().enumerate() {
            // tightened by the margin, never past the middle of the range
            let m = cfg.joint_limit_margin.min((l.upper - l.lower) / 2.0);
            lower[i] = l.lower + m;
            upper[i] = l.upper - m;
        }
        Self {
            phase: Phase::Approach,
            object,
            joint_limits: JointLimitCost {
                constant: cfg.joint_limit_constant,
                quadratic: cfg.joint_limit_quadratic,
            },
            reach: ReachCost {
                r_max: cfg.r_max,
                constant: cfg.reach_constant,
                quadratic: cfg.reach_quadratic,
            },
            cfg: cfg.clone(),
            lower,
            upper,
            n: robot.arm_dof(),
        }
    }

    /// The frame the tip tracks in the current phase, with the object at `q`.
    #[inline]
    pub fn tracked_frame(&self, q: f64) -> Frame {
        match self.phase {
            Phase::Approach => self.object.pre_grasp_at(q),
            Phase::Insert | Phase::Manipulate => self.object.grasp_at(q),
        }
    }

    /// The tracking term of the current phase (eq. 25).
    #[inline]
    pub fn tracking(&self, q: f64) -> Se3Tracking {
        let (w_lin, w_ang) = match self.phase {
            Phase::Approach | Phase::Insert => (self.cfg.reach_w_lin, self.cfg.reach_w_ang),
            Phase::Manipulate => (self.cfg.manip_w_lin, self.cfg.manip_w_ang),
        };
        Se3Tracking {
            target: self.tracked_frame(q),
            w_lin,
            w_ang,
        }
    }
}

impl ManipulationCost {
    /// The reach term's lower bound: the tip closer than `r_min` to the arm's mount.
    #[inline]
    fn too_close(&self, mount: &[f64; 3], ee: &Frame) -> f64 {
        let r = ((ee.p[0] - mount[0]).powi(2)
            + (ee.p[1] - mount[1]).powi(2)
            + (ee.p[2] - mount[2]).powi(2))
        .sqrt();
        if r < self.cfg.r_min {
            self.cfg.reach_constant + self.cfg.reach_quadratic * (self.cfg.r_min - r).powi(2)
        } else {
            0.0
        }
    }
}

impl Cost<ManipulationState> for ManipulationCost {
    #[inline]
    fn stage(&self, x: &ManipulationState, _u: &[f64], _i: usize) -> f64 {
        let n = self.n;
        let r = &x.robot;
        let mut c = self.tracking(x.object_q).cost(&r.ee)
            + self
                .joint_limits
                .cost(&r.q[..n], &self.lower[..n], &self.upper[..n])
            + self.reach.cost(&r.mount, &r.ee)
            + self.too_close(&r.mount, &r.ee)
            + self.cfg.blocked_weight * x.blocked;
        if x.base_collision > 0.0 {
            // graded, so that the samples learn which way is out
            c += self.cfg.base_collision_weight * (0.05 + x.base_collision);
        }
        match self.phase {
            // collision avoidance while reaching (eq. 26): the hand touches nothing
            Phase::Approach | Phase::Insert => {
                if x.contact_depth > 0.0 {
                    c += self.cfg.contact_weight;
                }
            }
            // object configuration error (eq. 29)
            Phase::Manipulate => {
                let e = (x.object_q - self.object.target).abs();
                c += self.cfg.object_weight * e * (e + self.cfg.object_linear);
            }
        }
        c
    }
}
