//! The reduced-order whole-body manipulation model: the robot under its joint velocity
//! tracking (it follows the planned velocities exactly), the object's own one-DOF dynamics
//! (inertia, damping, spring, gravity, limits), and contact between the hand's capsules and
//! the handle and panel, resolved by moving the object so the hand does not penetrate it (a
//! velocity-tracked arm is far stiffer than a door). Contacts are measured in the object's
//! frame at configuration zero, where its parts stand still, and the object's pose at the
//! state's configuration is kept in the state for the collision terms and the cost
//! (`pathwise bench rollouts --model reduced` times it); rapier's world
//! (`RapierManipulation`) stays the ground truth it is validated against.

use super::geometry::{capsule_capsule_or_gap, dot, norm, ContactPoint, V3};
use super::hand::{HandGeometry, MAX_HAND_CAPSULES};
use super::object_model::{ObjectModel, ObjectPose};
use super::oriented_box::OrientedBox;
use super::wrist::WristGeometry;
use super::Capsule;
use crate::kinematic::{Frame, KinematicManipulator, KinematicState, MAX_ARM_DOF};
use crate::model::Dynamics;

/// The rolled-out state of a manipulation model.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ManipulationState {
    /// Robot: base pose, arm joints, tip frame.
    pub robot: KinematicState,
    /// Object configuration (rad or m); set it with [`Self::set_object`], which keeps the
    /// object's pose with it.
    pub object_q: f64,
    /// Object velocity.
    pub object_qd: f64,
    /// Penetration the object could not give way to in the last step (m): the hand pushes
    /// against a limit or presses where the object cannot move.
    pub blocked: f64,
    /// Deepest hand-object contact in the last step (m; negative: the smallest gap).
    pub contact_depth: f64,
    /// How deep the panel reaches into the base's footprint (m; 0: clear).
    pub base_collision: f64,
    /// How deep the wrist's links reach into the object's panel (m; 0: clear).
    pub wrist_collision: f64,
    /// Steps rolled out from the start state (0: the start state itself).
    pub step: u32,
    /// The side of the panel (+1 or -1 along its thinnest axis, in the panel's own frame) the
    /// hand's tip was on in the start state: it cannot pass through the panel in a rollout.
    pub hand_side: f64,
    /// Sine and cosine of `object_q` (revolute), kept with it.
    pub(crate) object_sin_cos: (f64, f64),
    /// The object's motion at `object_q` ([`ObjectModel::motion`]), kept with it: the step,
    /// the collision terms and the cost share one.
    pub(crate) object_motion: Frame,
}

impl ManipulationState {
    /// Sets the object's configuration and velocity, and its pose with them.
    pub fn set_object(&mut self, object: &ObjectModel, q: f64, qd: f64) {
        self.set_object_pose(&object.pose(q), qd);
    }

    #[inline]
    pub(crate) fn set_object_pose(&mut self, pose: &ObjectPose, qd: f64) {
        self.object_q = pose.q;
        self.object_qd = qd;
        self.object_sin_cos = pose.sin_cos;
        self.object_motion = pose.motion;
    }

    /// The object's pose at `object_q`.
    #[inline]
    pub fn object_pose(&self) -> ObjectPose {
        ObjectPose {
            q: self.object_q,
            sin_cos: self.object_sin_cos,
            motion: self.object_motion,
        }
    }
}

/// The base's footprint: a box in the base frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BaseFootprint {
    /// Centre in the base frame.
    pub centre: V3,
    /// Half extents.
    pub half: V3,
}

impl BaseFootprint {
    /// The RoyalPanda's Ridgeback: 0.95 x 0.90 x 0.5 m.
    pub const RIDGEBACK: BaseFootprint = BaseFootprint {
        centre: [0.0, 0.0, 0.25],
        half: [0.475, 0.45, 0.25],
    };
}

/// The reduced-order model.
#[derive(Debug, Clone)]
pub struct ReducedManipulation {
    /// The robot's kinematics (holonomic base + arm).
    pub robot: KinematicManipulator,
    /// The object.
    pub object: ObjectModel,
    /// The hand's capsules in the tip frame.
    pub hand: HandGeometry,
    /// The base's footprint.
    pub base: BaseFootprint,
    /// Safety margin kept between the panel and the base (m). Default 0.05.
    pub base_margin: f64,
    /// The wrist's links (none: not checked).
    pub wrist: Option<WristGeometry>,
    /// A step that would press the hand deeper than this into what the object cannot give
    /// way to, and deeper than before, leaves the robot where it was: the arm stalls (m; 0:
    /// the hand passes through). Default 0.002 (`manipulation.stall_depth_m`).
    pub stall_depth: f64,
}

/// A contact moves the object only when its normal is within about 78 degrees of the contact
/// point's path (normal . J >= this fraction of |J|). A normal nearly across the path — a
/// hand sphere against the panel's edge face, a finger pressing along the bar — would need
/// the object to swing a long way for a little depth (depth / (n . J)): with the old bound
/// (n . J < 0.001) the model moved a closed shelf door by up to a radian in one step for 7 mm
/// on its edge. A real contact that steep jams: it counts as blocked ([`jams`]).
const WEDGE_COS: f64 = 0.2;

/// Whether a contact whose normal's share of its point's path `j` is `n_dot_j` (n . J) jams:
/// its normal lies nearly across the path ([`WEDGE_COS`]). The reduced model's contacts and
/// the rapier model's (`JammedContacts`) follow this one rule.
#[inline]
pub(crate) fn jams(n_dot_j: f64, j: V3) -> bool {
    n_dot_j.abs() < WEDGE_COS * norm(j).max(1e-3)
}

/// Contacts a step can meet: per hand capsule, the handle, the panel at both ends and at the
/// core's nearest point.
const MAX_CONTACTS: usize = 4 * MAX_HAND_CAPSULES;

/// What [`ReducedManipulation::resolve_contacts`] found.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ResolvedContacts {
    /// The object out of the hand.
    pub pose: ObjectPose,
    /// Whether a contact moved it.
    pub pushed: bool,
    /// Penetration left that no move of the object clears (m).
    pub blocked: f64,
    /// Deepest contact before the object moved (m; negative: the smallest gap).
    pub deepest: f64,
}

/// Points of the panel's mid-plane checked against the base: corners and edge midpoints.
const PANEL_SAMPLES: [(f64, f64); 8] = [
    (-1.0, -1.0),
    (1.0, -1.0),
    (1.0, 1.0),
    (-1.0, 1.0),
    (0.0, -1.0),
    (1.0, 0.0),
    (0.0, 1.0),
    (-1.0, 0.0),
];

impl ReducedManipulation {
    /// A state at the robot state `robot` and the object at `q`, `qd`.
    pub fn state(&self, robot: KinematicState, q: f64, qd: f64) -> ManipulationState {
        let pose = self.object.pose(q);
        let mut s = ManipulationState {
            robot,
            object_q: q,
            object_qd: qd,
            blocked: 0.0,
            contact_depth: f64::NEG_INFINITY,
            base_collision: 0.0,
            wrist_collision: 0.0,
            step: 0,
            hand_side: self.panel_at(&pose.motion).side_of(robot.ee.p),
            object_sin_cos: pose.sin_cos,
            object_motion: pose.motion,
        };
        s.blocked = self
            .resolve_contacts(&s.robot.ee, s.hand_side, &pose, q)
            .blocked;
        s.base_collision = self.base_collision(&s);
        s.wrist_collision = self.wrist_collision(&s);
        s
    }

    /// Contact points of the hand at tip frame `tip` against the object at motion `m`, the
    /// hand on the panel's `hand_side` ([`ManipulationState::hand_side`]), in the world: as
    /// [`Self::object_contacts`] finds them.
    pub fn contacts(
        &self,
        tip: &Frame,
        m: &Frame,
        hand_side: f64,
        mut f: impl FnMut(ContactPoint),
    ) {
        self.object_contacts(&m.inverse_rigid().mul(tip), hand_side, |c| {
            f(ContactPoint {
                depth: c.depth,
                normal: m.rotate(&c.normal),
                point: m.apply(&c.point),
            })
        });
    }

    /// Contact points of the hand at tip frame `tip` (in the object's frame at zero, where
    /// the handle and panel stand still) with the object, the hand on the panel's
    /// `hand_side`: calls `f` for each hand capsule's contact with the handle and, against the
    /// panel, each sphere of its ends and its point nearest the panel when that lies between
    /// them. Points and normals are in the object's frame at zero: a contact's depth and its
    /// normal's share of the point's path (n . J) are the same there as in the world, the
    /// object's motion being a rotation about its axis or a shift along it.
    #[inline]
    fn object_contacts(&self, tip: &Frame, hand_side: f64, mut f: impl FnMut(ContactPoint)) {
        let (handle, panel) = (&self.object.handle, &self.object.panel);
        for c in &self.hand.capsules[..self.hand.n] {
            let c = Capsule {
                a: tip.apply(&c.a),
                b: tip.apply(&c.b),
                radius: c.radius,
            };
            f(capsule_capsule_or_gap(&c, handle));
            // the ends, and the capsule across the panel's edge: the finger wedged between
            // the bar and the edge, its ends clear of the panel
            panel.capsule_contacts_sided(&c, hand_side, &mut f);
        }
    }

    /// The object moved out of the hand at tip frame `tip` (on the panel's `hand_side`),
    /// from configuration `q` near the pose `from`: up to two Gauss-Seidel passes over the
    /// contacts, linearised (after the object has moved by dq, contact i is d_i - a_i dq
    /// deep, a_i = n_i . J_i), each contact moving the object just enough to clear what is
    /// left of it; a pass that moves nothing ends it (another would find the same contacts).
    /// What no move clears (a steep contact, a limit, the bar pinched between two parts of
    /// the hand pushing opposite ways) is the residual after the last pass: `blocked`.
    pub fn resolve_contacts(
        &self,
        tip: &Frame,
        hand_side: f64,
        from: &ObjectPose,
        q: f64,
    ) -> ResolvedContacts {
        let object = &self.object;
        let mut out = ResolvedContacts {
            pose: object.pose_near(from, q),
            pushed: false,
            blocked: 0.0,
            deepest: f64::NEG_INFINITY,
        };
        for pass in 0..2 {
            let tip_in_object = out.pose.motion.inverse_rigid().mul(tip);
            let q = out.pose.q;
            let mut dq_total = 0.0;
            let mut seen = [(0.0, 0.0); MAX_CONTACTS];
            let mut n_seen = 0;
            self.object_contacts(&tip_in_object, hand_side, |c| {
                if pass == 0 {
                    out.deepest = out.deepest.max(c.depth);
                }
                if c.depth <= 0.0 {
                    return;
                }
                let j = object.point_jacobian(c.point);
                let a = dot(c.normal, j);
                if n_seen < MAX_CONTACTS {
                    seen[n_seen] = (c.depth, a);
                    n_seen += 1;
                }
                let left = c.depth - a * dq_total;
                if jams(a, j) || left <= 0.0 {
                    return;
                }
                let want = (q + dq_total + left / a).clamp(object.limits[0], object.limits[1]);
                dq_total = want - q;
            });
            out.blocked = seen[..n_seen]
                .iter()
                .map(|(d, a)| d - a * dq_total)
                .fold(0.0, f64::max);
            if dq_total == 0.0 {
                break;
            }
            out.pushed = true;
            out.pose = object.pose_near(&out.pose, q + dq_total);
        }
        out
    }

    /// The object's panel at motion `m` ([`ObjectModel::motion`]).
    #[inline]
    pub fn panel_at(&self, m: &Frame) -> OrientedBox {
        let p = &self.object.panel;
        OrientedBox {
            centre: m.apply(&p.centre),
            axes: m
                .mul(&Frame {
                    r: p.axes,
                    p: [0.0; 3],
                })
                .r,
            half: p.half,
        }
    }

    /// How deep the wrist's capsules (their end spheres) reach into the panel (m; 0: clear),
    /// measured in the object's frame at zero; nothing to measure when the panel is farther
    /// from the tip than the wrist reaches.
    pub fn wrist_collision(&self, s: &ManipulationState) -> f64 {
        let Some(w) = &self.wrist else {
            return 0.0;
        };
        let panel = &self.object.panel;
        let tip = s.object_motion.inverse_rigid().mul(&s.robot.ee);
        if panel.signed_distance(tip.p) >= w.reach() {
            return 0.0;
        }
        let last = self.robot.arm_dof().saturating_sub(1);
        let mut worst: f64 = 0.0;
        w.placed(&tip, s.robot.sin_cos[last], |c| {
            worst = worst
                .max(panel.sphere_depth(c.a, c.radius))
                .max(panel.sphere_depth(c.b, c.radius));
        });
        worst
    }

    /// How deep the panel reaches into the base's footprint plus margin (m; 0: clear);
    /// nothing to measure when the panel's bounding sphere is clear of the footprint's
    /// bounding cylinder.
    pub fn base_collision(&self, s: &ManipulationState) -> f64 {
        let m = &s.object_motion;
        let p = &self.object.panel;
        let (sy, cy) = s.robot.sin_cos[MAX_ARM_DOF];
        let (half, margin, c) = (&self.base.half, self.base_margin, &self.base.centre);
        // broad phase, in the plane
        let pc = m.apply(&p.centre);
        let bc = [
            s.robot.base[0] + cy * c[0] - sy * c[1],
            s.robot.base[1] + sy * c[0] + cy * c[1],
        ];
        let base_r = ((half[0] + margin).powi(2) + (half[1] + margin).powi(2)).sqrt();
        let reach = base_r + norm(p.half);
        if (pc[0] - bc[0]).powi(2) + (pc[1] - bc[1]).powi(2) > reach * reach {
            return 0.0;
        }
        // the panel's mid-plane (it spans its two larger extents, y and z at zero) in the
        // base frame: its centre and half axes, then the samples as their sums
        let to_base = |w: V3| {
            let (dx, dy) = (w[0] - s.robot.base[0], w[1] - s.robot.base[1]);
            [
                cy * dx + sy * dy - c[0],
                -sy * dx + cy * dy - c[1],
                w[2] - c[2],
            ]
        };
        let turn = |v: V3| [cy * v[0] + sy * v[1], -sy * v[0] + cy * v[1], v[2]];
        let centre = to_base(pc);
        let (r, h) = (&m.r, &p.half);
        let along_y = turn([r[1] * h[1], r[4] * h[1], r[7] * h[1]]);
        let along_z = turn([r[2] * h[2], r[5] * h[2], r[8] * h[2]]);
        let mut worst: f64 = 0.0;
        for (u, v) in PANEL_SAMPLES {
            let mut inside = f64::INFINITY;
            for i in 0..3 {
                let b = centre[i] + u * along_y[i] + v * along_z[i];
                inside = inside.min(half[i] + margin - b.abs());
            }
            worst = worst.max(inside);
        }
        worst
    }
}

impl Dynamics for ReducedManipulation {
    type State = ManipulationState;

    fn input_dim(&self) -> usize {
        self.robot.input_dim()
    }

    #[inline]
    fn step(&mut self, s: &mut ManipulationState, u: &[f64], dt: f64) {
        let before = s.robot;
        self.robot.step(&mut s.robot, u, dt);
        let from = s.object_pose();
        let (q_free, qd_free) = self.object.free_step_from(&from, s.object_qd, dt);
        let mut r = self.resolve_contacts(&s.robot.ee, s.hand_side, &from, q_free);
        if self.stall_depth > 0.0 && r.blocked > self.stall_depth && r.blocked > s.blocked {
            // the hand pressed deeper into what cannot give way: the arm stalls there
            s.robot = before;
            r = self.resolve_contacts(&s.robot.ee, s.hand_side, &from, q_free);
        }
        let qd = if r.pushed {
            (r.pose.q - from.q) / dt
        } else {
            qd_free
        };
        s.set_object_pose(&r.pose, qd);
        s.blocked = r.blocked;
        s.contact_depth = r.deepest;
        s.base_collision = self.base_collision(s);
        s.wrist_collision = self.wrist_collision(s);
        s.step += 1;
    }
}
