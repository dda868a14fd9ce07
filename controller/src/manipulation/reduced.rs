//! The reduced-order whole-body manipulation model: the robot under its joint velocity
//! tracking (it follows the planned velocities exactly), the object's own one-DOF dynamics
//! (inertia, damping, spring, gravity, limits), and contact between the hand's capsules and
//! the handle and panel, resolved by moving the object so the hand does not penetrate it (a
//! velocity-tracked arm is far stiffer than a door). About 0.3 us per step; rapier's world
//! (`RapierManipulation`) stays the ground truth it is validated against.

use super::geometry::{capsule_capsule, dot, norm, ContactPoint, OrientedBox, V3};
use super::hand::{HandGeometry, MAX_HAND_CAPSULES};
use super::object_model::ObjectModel;
use super::wrist::WristGeometry;
use super::Capsule;
use crate::kinematic::{Frame, KinematicManipulator, KinematicState};
use crate::model::Dynamics;

/// The rolled-out state of a manipulation model.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ManipulationState {
    /// Robot: base pose, arm joints, tip frame.
    pub robot: KinematicState,
    /// Object configuration (rad or m).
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
/// on its edge. A real contact that steep jams: it counts as blocked.
const WEDGE_COS: f64 = 0.2;

/// Contacts a step can meet: per hand capsule, the handle, the panel at both ends and at the
/// core's nearest point.
const MAX_CONTACTS: usize = 4 * MAX_HAND_CAPSULES;

/// What [`ReducedManipulation::resolve_contacts`] found.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ResolvedContacts {
    /// The object's configuration out of the hand.
    pub q: f64,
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
        let mut s = ManipulationState {
            robot,
            object_q: q,
            object_qd: qd,
            blocked: 0.0,
            contact_depth: f64::NEG_INFINITY,
            base_collision: 0.0,
            wrist_collision: 0.0,
            step: 0,
            hand_side: self.panel_at(&self.object.motion(q)).side_of(robot.ee.p),
        };
        s.blocked = self.resolve_contacts(&s, q).blocked;
        s.base_collision = self.base_collision(&s);
        s.wrist_collision = self.wrist_collision(&s);
        s
    }

    /// Contact points of the hand at tip frame `tip` against the object at motion `m`, the
    /// hand on the panel's `hand_side` ([`ManipulationState::hand_side`]): calls `f` for each
    /// hand capsule's contact with the handle and, against the panel, each sphere of the
    /// hand's capsule ends and the capsule's point nearest the panel when it lies between
    /// them.
    #[inline]
    pub fn contacts(
        &self,
        tip: &Frame,
        m: &Frame,
        hand_side: f64,
        mut f: impl FnMut(ContactPoint),
    ) {
        let mut placed = [Capsule {
            a: [0.0; 3],
            b: [0.0; 3],
            radius: 0.0,
        }; MAX_HAND_CAPSULES];
        self.hand.placed(tip, &mut placed);
        let h = &self.object.handle;
        let handle = Capsule {
            a: m.apply(&h.a),
            b: m.apply(&h.b),
            radius: h.radius,
        };
        let panel = self.panel_at(m);
        for c in &placed[..self.hand.n] {
            f(capsule_capsule(c, &handle));
            f(panel.sphere_contact_sided(c.a, c.radius, hand_side));
            f(panel.sphere_contact_sided(c.b, c.radius, hand_side));
            // the capsule across the panel's edge: the finger wedged between the bar and the
            // edge, its ends clear of the panel
            if let Some(p) = panel.nearest_interior_point(c.a, c.b, c.radius) {
                f(panel.sphere_contact_sided(p, c.radius, hand_side));
            }
        }
    }

    /// The object moved out of the hand at `s.robot`'s tip, from configuration `q`: two
    /// Gauss-Seidel passes over the contacts, linearised (after the object has moved by dq,
    /// contact i is d_i - a_i dq deep, a_i = n_i . J_i), each contact moving the object just
    /// enough to clear what is left of it. What no move clears (a steep contact, a limit, the
    /// bar pinched between two parts of the hand pushing opposite ways) is the residual after
    /// the last pass: `blocked`.
    pub fn resolve_contacts(&self, s: &ManipulationState, mut q: f64) -> ResolvedContacts {
        let mut out = ResolvedContacts {
            q,
            pushed: false,
            blocked: 0.0,
            deepest: f64::NEG_INFINITY,
        };
        for pass in 0..2 {
            let m = self.object.motion(q);
            let object = &self.object;
            let mut dq_total = 0.0;
            let mut seen = [(0.0, 0.0); MAX_CONTACTS];
            let mut n_seen = 0;
            self.contacts(&s.robot.ee, &m, s.hand_side, |c| {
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
                if a.abs() < WEDGE_COS * norm(j).max(1e-3) || left <= 0.0 {
                    return;
                }
                let want = (q + dq_total + left / a).clamp(object.limits[0], object.limits[1]);
                dq_total = want - q;
            });
            if dq_total != 0.0 {
                out.pushed = true;
                q += dq_total;
            }
            out.blocked = seen[..n_seen]
                .iter()
                .map(|(d, a)| d - a * dq_total)
                .fold(0.0, f64::max);
        }
        out.q = q;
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

    /// How deep the wrist's capsules (their end spheres) reach into the panel (m; 0: clear).
    pub fn wrist_collision(&self, s: &ManipulationState) -> f64 {
        let Some(w) = &self.wrist else {
            return 0.0;
        };
        let m = self.object.motion(s.object_q);
        let panel = self.panel_at(&m);
        let q_last = s.robot.q[self.robot.arm_dof().saturating_sub(1)];
        let mut worst: f64 = 0.0;
        w.placed(&s.robot.ee, q_last, |c| {
            worst = worst
                .max(panel.sphere_contact(c.a, c.radius).depth)
                .max(panel.sphere_contact(c.b, c.radius).depth);
        });
        worst
    }

    /// How deep the panel reaches into the base's footprint plus margin (m; 0: clear).
    pub fn base_collision(&self, s: &ManipulationState) -> f64 {
        let m = self.object.motion(s.object_q);
        let p = &self.object.panel;
        let (sy, cy) = s.robot.base[2].sin_cos();
        let mut worst: f64 = 0.0;
        for (u, v) in PANEL_SAMPLES {
            // the panel's mid-plane spans its two larger extents (y and z at zero)
            let local = [
                p.centre[0],
                p.centre[1] + u * p.half[1],
                p.centre[2] + v * p.half[2],
            ];
            let w = m.apply(&local);
            // into the base frame
            let dx = w[0] - s.robot.base[0];
            let dy = w[1] - s.robot.base[1];
            let b = [cy * dx + sy * dy, -sy * dx + cy * dy, w[2]];
            let mut inside = f64::INFINITY;
            for i in 0..3 {
                inside = inside
                    .min(self.base.half[i] + self.base_margin - (b[i] - self.base.centre[i]).abs());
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
        let (q0, qd0) = (s.object_q, s.object_qd);
        let (q_free, qd_free) = self.object.free_step(q0, qd0, dt);
        let mut r = self.resolve_contacts(s, q_free);
        if self.stall_depth > 0.0 && r.blocked > self.stall_depth && r.blocked > s.blocked {
            // the hand pressed deeper into what cannot give way: the arm stalls there
            s.robot = before;
            r = self.resolve_contacts(s, q_free);
        }
        s.object_q = r.q;
        s.object_qd = if r.pushed { (r.q - q0) / dt } else { qd_free };
        s.blocked = r.blocked;
        s.contact_depth = r.deepest;
        s.base_collision = self.base_collision(s);
        s.wrist_collision = self.wrist_collision(s);
        s.step += 1;
    }
}
