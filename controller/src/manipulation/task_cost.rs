//! The manipulation task's cost (paper section IV-A) in three phases: approach (track the
//! pre-grasp frame beside the handle), insert (track the grasp frame, the finger behind the
//! bar), manipulate (light tracking of the grasp frame as it moves with the object, and the
//! object's configuration error).

use super::object_model::ObjectModel;
use super::reduced::ManipulationState;
use crate::collision::WholeBodyClearance;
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
    /// Manipulation re-grips: it tracks under the reaching weights
    /// ([`super::PhaseSwitch::regripping`]).
    pub regrip: bool,
    /// The object (grasp frames, target).
    pub object: ObjectModel,
    /// A reach (or hold) goal for the tip in the world: while set, the cost tracks it under
    /// the reaching weights with the collision indicator, and has no object term.
    pub goal: Option<Frame>,
    /// Every link's clearance from the scene's obstacles and from the other links (none:
    /// not checked).
    pub collision: Option<WholeBodyClearance>,
    cfg: ManipulationConfig,
    joint_limits: JointLimitCost,
    reach: ReachCost,
    lower: [f64; MAX_ARM_DOF],
    upper: [f64; MAX_ARM_DOF],
    nominal: [f64; MAX_ARM_DOF],
    n: usize,
}

impl ManipulationCost {
    /// Weights from `cfg`, joint limits from `robot`; the posture term pulls towards the arm's
    /// joints in `nominal` (missing entries: the middle of the joint's range).
    pub fn new(
        cfg: &ManipulationConfig,
        object: ObjectModel,
        robot: &KinematicManipulator,
        nominal: &[f64],
    ) -> Self {
        let mut nom = [0.0; MAX_ARM_DOF];
        for (i, l) in robot.limits.iter().enumerate() {
            let middle = if l.lower.is_finite() && l.upper.is_finite() {
                (l.lower + l.upper) / 2.0
            } else {
                0.0
            };
            nom[i] = nominal.get(i).copied().unwrap_or(middle);
        }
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
            regrip: false,
            object,
            goal: None,
            collision: None,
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
            nominal: nom,
            n: robot.arm_dof(),
        }
    }

    /// The frame the tip tracks in the current phase, with the object at `q`.
    #[inline]
    pub fn tracked_frame(&self, q: f64) -> Frame {
        self.tracked_frame_moved(&self.object.motion(q))
    }

    /// The frame the tip tracks in the current phase, the object moved by `m`
    /// ([`ObjectModel::motion`]).
    #[inline]
    fn tracked_frame_moved(&self, m: &Frame) -> Frame {
        if let Some(g) = self.goal {
            return g;
        }
        match self.phase {
            Phase::Approach => m.mul(&self.object.pre_grasp),
            Phase::Insert | Phase::Manipulate => m.mul(&self.object.grasp),
        }
    }

    /// The tracking term of the current phase (eq. 25) for the frame `target`.
    #[inline]
    fn tracking_of(&self, target: Frame) -> Se3Tracking {
        let (w_lin, w_ang) = match self.phase {
            _ if self.goal.is_some() => (self.cfg.reach_w_lin, self.cfg.reach_w_ang),
            Phase::Approach | Phase::Insert => (self.cfg.reach_w_lin, self.cfg.reach_w_ang),
            Phase::Manipulate if self.regrip => (self.cfg.reach_w_lin, self.cfg.reach_w_ang),
            Phase::Manipulate => (self.cfg.manip_w_lin, self.cfg.manip_w_ang),
        };
        Se3Tracking {
            target,
            w_lin,
            w_ang,
        }
    }
}

/// (position error, rotation angle to `t`, rotation angle to `t` turned half about its z).
#[inline]
fn errors_either_roll(t: &Frame, f: &Frame) -> (f64, f64, f64) {
    let dp =
        ((f.p[0] - t.p[0]).powi(2) + (f.p[1] - t.p[1]).powi(2) + (f.p[2] - t.p[2]).powi(2)).sqrt();
    // column-wise inner products: trace(R*^T R) = c0 + c1 + c2; turned: -c0 - c1 + c2
    let col = |j: usize| t.r[j] * f.r[j] + t.r[3 + j] * f.r[3 + j] + t.r[6 + j] * f.r[6 + j];
    let (c0, c1, c2) = (col(0), col(1), col(2));
    let angle = crate::costs::rotation_angle_from_trace;
    (dp, angle(c0 + c1 + c2), angle(-c0 - c1 + c2))
}

impl ManipulationCost {
    /// Tracking (eq. 25) of the current phase's frame, with the hook pointing either way
    /// along the bar (the frame or the frame turned half about the finger): whichever the
    /// tip is nearer to.
    #[inline]
    pub fn tracking_cost(&self, q: f64, tip: &Frame) -> f64 {
        self.tracking_cost_of(self.tracked_frame(q), tip)
    }

    /// [`Self::tracking_cost`] of the tracked frame `target`.
    #[inline]
    fn tracking_cost_of(&self, target: Frame, tip: &Frame) -> f64 {
        let t = self.tracking_of(target);
        if self.goal.is_some() {
            // a goal's orientation is the operator's, not a hook's that may point either way
            return t.cost(tip);
        }
        let (dp, a, b) = errors_either_roll(&t.target, tip);
        let a = a.min(b);
        t.w_lin * dp * dp + t.w_ang * a * a
    }

    /// The current phase's frame at object configuration `q`, turned the way (hook along the
    /// bar either way) nearer to `tip`.
    pub fn nearest_tracked_frame(&self, q: f64, tip: &Frame) -> Frame {
        let t = self.tracked_frame(q);
        if self.goal.is_some() {
            return t;
        }
        let (_, a, b) = errors_either_roll(&t, tip);
        if a <= b {
            t
        } else {
            let mut f = t;
            for row in 0..3 {
                f.r[row * 3] = -f.r[row * 3];
                f.r[row * 3 + 1] = -f.r[row * 3 + 1];
            }
            f
        }
    }

    /// Posture: squared distance of the arm's joints from the nominal configuration.
    #[inline]
    fn posture(&self, q: &[f64]) -> f64 {
        if self.cfg.posture_weight == 0.0 {
            return 0.0;
        }
        let d: f64 = q
            .iter()
            .zip(&self.nominal)
            .map(|(q, n)| (q - n) * (q - n))
            .sum();
        self.cfg.posture_weight * d
    }

    /// Reach beyond the comfortable one while manipulating, the tip `r` from the arm's
    /// mount: quadratic, no constant.
    #[inline]
    fn stretched(&self, r: f64) -> f64 {
        let over = r - self.cfg.reach_comfort_m;
        if over > 0.0 {
            self.cfg.reach_comfort_weight * over * over
        } else {
            0.0
        }
    }

    /// The reach term's lower bound: the tip `r` from the arm's mount, closer than `r_min`.
    #[inline]
    fn too_close(&self, r: f64) -> f64 {
        if r < self.cfg.r_min {
            self.cfg.reach_constant + self.cfg.reach_quadratic * (self.cfg.r_min - r).powi(2)
        } else {
            0.0
        }
    }
}

/// The tip's distance from the arm's mount (m).
#[inline]
fn reach_of(mount: &[f64; 3], ee: &Frame) -> f64 {
    ((ee.p[0] - mount[0]).powi(2) + (ee.p[1] - mount[1]).powi(2) + (ee.p[2] - mount[2]).powi(2))
        .sqrt()
}

impl Cost<ManipulationState> for ManipulationCost {
    #[inline]
    fn stage(&self, x: &ManipulationState, _u: &[f64], i: usize) -> f64 {
        let n = self.n;
        let r = &x.robot;
        let clearance = match &self.collision {
            Some(c) => c.cost(r, i),
            None => 0.0,
        };
        let reach = reach_of(&r.mount, &r.ee);
        let m = &x.object_motion;
        let tracked = self.tracked_frame_moved(m);
        let mut c = self.tracking_cost_of(tracked, &r.ee)
            + self
                .joint_limits
                .cost(&r.q[..n], &self.lower[..n], &self.upper[..n])
            + self.reach.cost_at(reach)
            + self.too_close(reach)
            + self.posture(&r.q[..n])
            + self.cfg.blocked_weight * x.blocked
            + clearance;
        if x.wrist_collision > 0.0 {
            c += self.cfg.wrist_collision_weight * (0.05 + x.wrist_collision);
        }
        if x.base_collision > 0.0 {
            // graded, so that the samples learn which way is out
            c += self.cfg.base_collision_weight * (0.05 + x.base_collision);
        }
        match self.phase {
            // a reach goal: the hand touches nothing on its way (eq. 26)
            _ if self.goal.is_some() => {
                if x.contact_depth > 0.0 {
                    c += self.cfg.contact_weight;
                }
            }
            // collision avoidance while reaching (eq. 26): the hand touches nothing
            Phase::Approach => {
                if x.contact_depth > 0.0 {
                    c += self.cfg.contact_weight;
                }
            }
            Phase::Insert => {
                if x.contact_depth > 0.0 {
                    c += self.cfg.insert_contact_weight;
                }
            }
            // object configuration error (eq. 29), and the finger kept in the gap (a barrier
            // beyond the free withdrawal)
            Phase::Manipulate => {
                if self.cfg.manip_withdrawal_weight > 0.0 {
                    // the grasp frame where the object is: the frame tracked in this phase
                    let g = tracked;
                    let out = -(0..3)
                        .map(|i| (r.ee.p[i] - g.p[i]) * g.r[i * 3 + 2])
                        .sum::<f64>()
                        - self.cfg.manip_withdrawal_free_m;
                    if out > 0.0 {
                        c += self.cfg.manip_withdrawal_weight * out * out;
                    }
                }
                c += self.stretched(reach);
                let e = (x.object_q - self.object.target).abs();
                c += self.cfg.object_weight * e * (e + self.cfg.object_linear);
            }
        }
        c
    }
}
