//! The articulated object as the planner's rollouts see it: a one-DOF joint with inertia,
//! viscous damping, a spring and gravity, its handle as a capsule and its panel as a box, and
//! the grasp frames that move with it.

use super::geometry::{add, cross, dot, scale, sub, Capsule, V3};
use super::oriented_box::OrientedBox;
use crate::kinematic::{sin_cos_after, Frame};
use pathwise_shared::config::{ObjectConfig, ObjectKind};

/// Gravity (m/s^2), along -z.
const GRAVITY: f64 = 9.81;

/// The object's rigid parts at configuration zero (world frame) and its joint.
#[derive(Debug, Clone)]
pub struct ObjectModel {
    /// Revolute or prismatic.
    pub kind: ObjectKind,
    /// Joint origin.
    pub origin: V3,
    /// Unit joint axis (opening is positive about or along it).
    pub axis: V3,
    /// Configuration limits.
    pub limits: [f64; 2],
    /// Moment of inertia about the axis (kg m^2) or mass (kg).
    pub inertia: f64,
    /// Viscous damping.
    pub damping: f64,
    /// Spring towards the lower limit.
    pub spring: f64,
    /// Share of gravity's torque cancelled by a counterbalance.
    pub counterbalance: f64,
    /// The panel's centre of mass at zero.
    pub com: V3,
    /// Panel mass (kg).
    pub mass: f64,
    /// The handle at zero.
    pub handle: Capsule,
    /// The panel at zero.
    pub panel: OrientedBox,
    /// Grasp frame of the finger's tip at zero (z: finger direction, y: hook direction).
    pub grasp: Frame,
    /// Pre-grasp frame at zero.
    pub pre_grasp: Frame,
    /// Target configuration and tolerance.
    pub target: f64,
    /// Success tolerance.
    pub tolerance: f64,
}

/// The object's moving part at one configuration.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ObjectPose {
    /// Configuration (rad or m).
    pub q: f64,
    /// Sine and cosine of a revolute joint's `q` ((0, 1) for a prismatic one).
    pub sin_cos: (f64, f64),
    /// World point at zero -> world point at `q` ([`ObjectModel::motion`]).
    pub motion: Frame,
}

fn unit(v: V3) -> V3 {
    let n = dot(v, v).sqrt();
    scale(v, 1.0 / n)
}

const IDENTITY_AXES: [f64; 9] = [1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0];

impl From<&ObjectConfig> for ObjectModel {
    fn from(c: &ObjectConfig) -> Self {
        let origin = c.joint_position;
        let axis = c.axis();
        let com = add(origin, c.panel_offset);
        let s = c.panel_size;
        let inertia = match c.kind {
            ObjectKind::Prismatic => c.panel_mass,
            ObjectKind::Revolute => {
                // the box's inertia about the parallel axis through its centre, plus m r^2
                let i_c = c.panel_mass / 12.0
                    * ((s[1] * s[1] + s[2] * s[2]) * axis[0] * axis[0]
                        + (s[0] * s[0] + s[2] * s[2]) * axis[1] * axis[1]
                        + (s[0] * s[0] + s[1] * s[1]) * axis[2] * axis[2]);
                let r = c.panel_offset;
                let along = dot(r, axis);
                let perp2 = dot(r, r) - along * along;
                i_c + c.panel_mass * perp2
            }
        };
        let handle_centre = add(origin, c.handle_offset);
        let g_dir = unit(c.grasp_direction);
        let h_dir = unit(c.hook_direction);
        let x = cross(h_dir, g_dir);
        let r = [
            x[0], h_dir[0], g_dir[0], x[1], h_dir[1], g_dir[1], x[2], h_dir[2], g_dir[2],
        ];
        let grasp_p = add(handle_centre, c.grasp_offset);
        Self {
            kind: c.kind,
            origin,
            axis,
            limits: c.limits,
            inertia: inertia.max(1e-6),
            damping: c.damping,
            spring: c.spring,
            counterbalance: c.counterbalance,
            com,
            mass: c.panel_mass,
            handle: Capsule::from_box(handle_centre, &IDENTITY_AXES, c.handle_size),
            panel: OrientedBox {
                centre: com,
                axes: IDENTITY_AXES,
                half: scale(s, 0.5),
            },
            grasp: Frame { r, p: grasp_p },
            pre_grasp: Frame {
                r,
                p: add(grasp_p, c.approach_offset),
            },
            target: c.target,
            tolerance: c.tolerance,
        }
    }
}

impl ObjectModel {
    /// The motion of the moving part at configuration `q`: world point at zero -> world
    /// point at `q`.
    #[inline]
    pub fn motion(&self, q: f64) -> Frame {
        self.pose(q).motion
    }

    /// The moving part at configuration `q`.
    #[inline]
    pub fn pose(&self, q: f64) -> ObjectPose {
        let sin_cos = match self.kind {
            ObjectKind::Prismatic => (0.0, 1.0),
            ObjectKind::Revolute => q.sin_cos(),
        };
        self.pose_with(q, sin_cos)
    }

    /// The moving part at configuration `q`, near the pose `from`: a revolute joint's sine
    /// and cosine follow from `from`'s by the angle between them (a series for the small
    /// steps of a rollout, no `sin_cos` call; exact to 1e-12 per step).
    #[inline]
    pub fn pose_near(&self, from: &ObjectPose, q: f64) -> ObjectPose {
        let sin_cos = match self.kind {
            ObjectKind::Prismatic => (0.0, 1.0),
            ObjectKind::Revolute => sin_cos_after(from.sin_cos, q - from.q),
        };
        self.pose_with(q, sin_cos)
    }

    #[inline]
    fn pose_with(&self, q: f64, (s, c): (f64, f64)) -> ObjectPose {
        let motion = match self.kind {
            ObjectKind::Prismatic => Frame {
                r: IDENTITY_AXES,
                p: scale(self.axis, q),
            },
            ObjectKind::Revolute => {
                let r = Frame::axis_angle(self.axis, s, c).r;
                // p -> o + R (p - o)
                let ro = Frame { r, p: [0.0; 3] }.apply(&self.origin);
                Frame {
                    r,
                    p: sub(self.origin, ro),
                }
            }
        };
        ObjectPose {
            q,
            sin_cos: (s, c),
            motion,
        }
    }

    /// Velocity of the moving point `p` per unit joint velocity.
    #[inline]
    pub fn point_jacobian(&self, p: V3) -> V3 {
        match self.kind {
            ObjectKind::Prismatic => self.axis,
            ObjectKind::Revolute => cross(self.axis, sub(p, self.origin)),
        }
    }

    /// Generalised force of gravity (less its counterbalanced share) and the spring at `q`,
    /// with `m` the motion at `q`.
    #[inline]
    pub fn passive_force(&self, q: f64, m: &Frame) -> f64 {
        let com = m.apply(&self.com);
        let j = self.point_jacobian(com);
        -(1.0 - self.counterbalance) * self.mass * GRAVITY * j[2]
            - self.spring * (q - self.limits[0])
    }

    /// One step of the free joint (no contact): semi-implicit Euler with implicit damping,
    /// then the limits. Returns the new (q, qdot).
    #[inline]
    pub fn free_step(&self, q: f64, qd: f64, dt: f64) -> (f64, f64) {
        self.free_step_from(&self.pose(q), qd, dt)
    }

    /// [`Self::free_step`] from the pose at the current configuration.
    #[inline]
    pub fn free_step_from(&self, at: &ObjectPose, qd: f64, dt: f64) -> (f64, f64) {
        let (q, m) = (at.q, &at.motion);
        let f = self.passive_force(q, m);
        let qd = (qd + dt * f / self.inertia) / (1.0 + dt * self.damping / self.inertia);
        self.clamp(q + qd * dt, qd)
    }

    /// `q` within the limits; the velocity is zeroed at a limit it pushes against.
    #[inline]
    pub fn clamp(&self, q: f64, qd: f64) -> (f64, f64) {
        if q < self.limits[0] {
            (self.limits[0], qd.max(0.0))
        } else if q > self.limits[1] {
            (self.limits[1], qd.min(0.0))
        } else {
            (q, qd)
        }
    }

    /// The grasp frame at configuration `q`.
    #[inline]
    pub fn grasp_at(&self, q: f64) -> Frame {
        self.motion(q).mul(&self.grasp)
    }

    /// The pre-grasp frame at configuration `q`.
    #[inline]
    pub fn pre_grasp_at(&self, q: f64) -> Frame {
        self.motion(q).mul(&self.pre_grasp)
    }

    /// The tip's distance from the grasp point with the object at `q` (m).
    pub fn grasp_distance(&self, q: f64, tip: &[f64; 3]) -> f64 {
        let d = sub(*tip, self.grasp_at(q).p);
        dot(d, d).sqrt()
    }

    /// Whether a finger tip at `tip` hooks the handle with the object at `q`: past the bar's
    /// centreline along the finger (the bar between the tip and the hand), within the bar's
    /// length along it, and within `across` (m) of the grasp point across the gap. A finger
    /// pulling the bar rests against it, about the gap's half width off the grasp point, so
    /// the distance to the grasp point alone does not tell a hooked finger from a lost one.
    pub fn hooks(&self, q: f64, tip: &[f64; 3], across: f64) -> bool {
        self.hook_distance(q, tip, across).is_some()
    }

    /// The tip's distance from the grasp point when it hooks the handle ([`Self::hooks`]);
    /// `None` when it does not.
    pub fn hook_distance(&self, q: f64, tip: &[f64; 3], across: f64) -> Option<f64> {
        let g = self.grasp_at(q);
        let d = sub(*tip, g.p);
        // the grasp frame's columns: x across the gap, y along the bar (hook), z the finger
        let along = |j: usize| d[0] * g.r[j] + d[1] * g.r[3 + j] + d[2] * g.r[6 + j];
        let (a, b) = (self.handle.a, self.handle.b);
        let bar = sub(b, a);
        let half_length = 0.5 * dot(bar, bar).sqrt() + self.handle.radius;
        // how far past the bar's centre the grasp point lies along the finger (at zero)
        let centre = scale(add(a, b), 0.5);
        let finger = [self.grasp.r[2], self.grasp.r[5], self.grasp.r[8]];
        let depth = dot(sub(self.grasp.p, centre), finger);
        (along(2) > -depth && along(1).abs() < half_length && along(0).abs() < across)
            .then(|| dot(d, d).sqrt())
    }

    /// Whether the object, let go at `q`, stays there: no spring or weight torque (under
    /// 0.1 N m or N) to move it.
    pub fn stays_if_released(&self, q: f64) -> bool {
        self.passive_force(q, &self.motion(q)).abs() < 0.1
    }

    /// Past the target by more than the tolerance, on the far side from the lower limit
    /// (where the objects start: closed): flung or pulled too far.
    pub fn past_target(&self, q: f64) -> bool {
        (q - self.target) * (self.target - self.limits[0]).signum() > self.tolerance
    }

    /// Success: within the tolerance of the target.
    pub fn at_target(&self, q: f64) -> bool {
        (q - self.target).abs() <= self.tolerance
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use pathwise_shared::config::object_catalogue;

    #[test]
    fn the_door_swings_towards_the_robot_and_its_grasp_moves_with_it() {
        let door = ObjectModel::from(&object_catalogue(None).unwrap()[0]);
        let g0 = door.grasp_at(0.0);
        let g1 = door.grasp_at(1.0);
        assert!(
            g1.p[0] < g0.p[0],
            "opening pulls the handle towards the robot"
        );
        // rigid motion: the distance to the hinge axis is kept
        let r = |p: V3| ((p[0] - door.origin[0]).powi(2) + (p[1] - door.origin[1]).powi(2)).sqrt();
        assert!((r(g0.p) - r(g1.p)).abs() < 1e-12);
        // the finger points across the bar, towards the hinge
        assert!((g0.r[5] + 1.0).abs() < 1e-12);
    }

    #[test]
    fn every_catalogue_object_opens_towards_the_robot() {
        for c in object_catalogue(None).unwrap() {
            let o = ObjectModel::from(&c);
            let h0 = o.grasp_at(0.0).p;
            let h1 = o.grasp_at(0.3).p;
            assert!(h1[0] < h0[0], "{}: the handle moves towards -x", c.name);
        }
    }

    #[test]
    fn a_finger_resting_on_the_bar_hooks_it_and_one_out_of_the_gap_does_not() {
        let cat = object_catalogue(None).unwrap();
        for c in &cat {
            let o = ObjectModel::from(c);
            let q = 0.4 * (o.limits[0] + o.limits[1]);
            let g = o.grasp_at(q);
            // a point at (x across the gap, y along the bar, z along the finger) of the grasp
            let at = |x: f64, y: f64, z: f64| {
                let mut p = g.p;
                for (i, p) in p.iter_mut().enumerate() {
                    *p += x * g.r[i * 3] + y * g.r[i * 3 + 1] + z * g.r[i * 3 + 2];
                }
                p
            };
            let name = &c.name;
            assert!(o.hooks(q, &at(0.0, 0.0, 0.0), 0.08), "{name}: at the grasp");
            assert!(o.hooks(q, &at(0.035, 0.0, 0.0), 0.08), "{name}: on the bar");
            assert!(o.hooks(q, &at(-0.035, 0.1, 0.0), 0.08), "{name}: along it");
            assert!(
                !o.hooks(q, &at(0.0, 0.0, -0.05), 0.08),
                "{name}: out of the gap"
            );
            assert!(
                !o.hooks(q, &at(0.0, 0.2, 0.0), 0.08),
                "{name}: past its end"
            );
            assert!(!o.hooks(q, &at(0.1, 0.0, 0.0), 0.08), "{name}: off across");
        }
    }

    #[test]
    fn a_counterbalanced_flap_stays_closed_and_a_door_coasts_to_rest() {
        let cat = object_catalogue(None).unwrap();
        let flap = ObjectModel::from(cat.iter().find(|c| c.name == "dishwasher").unwrap());
        let (mut q, mut qd) = (0.05, 0.0);
        for _ in 0..2000 {
            (q, qd) = flap.free_step(q, qd, 0.01);
        }
        assert!(q < 0.01, "the counterbalance beats gravity: q = {q}");
        let door = ObjectModel::from(&cat[0]);
        let (mut q, mut qd) = (0.5, 1.0);
        for _ in 0..2000 {
            (q, qd) = door.free_step(q, qd, 0.01);
        }
        assert!(qd.abs() < 1e-6 && q > 0.5 && q < 1.7);
    }

    #[test]
    fn only_an_object_beyond_its_target_and_tolerance_is_past_it() {
        for c in object_catalogue(None).unwrap() {
            let m = ObjectModel::from(&c);
            let beyond = m.target + 1.5 * m.tolerance;
            assert!(m.past_target(beyond), "{}", c.name);
            assert!(!m.past_target(m.target + 0.5 * m.tolerance), "{}", c.name);
            assert!(!m.past_target(m.limits[0]), "{}", c.name);
            // only the counterbalanced flap moves by itself when let go
            let stays = m.stays_if_released(m.target);
            assert_eq!(stays, c.name != "dishwasher", "{}", c.name);
        }
    }
}
