//! The wrist as the planner's rollouts see it: the collision shapes of the links next to the
//! hand (the link the last arm joint moves, and the link before it), placed from the tip frame
//! and the last joint's angle, so that a plan does not press the wrist into the object's panel
//! (the sim's arm collides with it; the hand alone is not the whole story near a door's edge).

use super::geometry::Capsule;
use super::hand::MAX_HAND_CAPSULES;
use crate::kinematic::Frame;
use pathwise_shared::model::{JointKind, RobotDescription, SerialChain};

/// Wrist capsules: those rigid with the tip, and those of the link before the last joint.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WristGeometry {
    /// Capsules in the tip frame (the last joint's child link and everything fixed to it,
    /// the hand itself excluded).
    pub rigid: [Capsule; MAX_HAND_CAPSULES],
    /// Number of `rigid`.
    pub n_rigid: usize,
    /// Capsules of the link before the last joint, in that link's frame.
    pub before: [Capsule; MAX_HAND_CAPSULES],
    /// Number of `before`.
    pub n_before: usize,
    /// Tip frame -> the last joint's frame (after its rotation).
    tip_to_joint: Frame,
    /// The ends of `before` in the tip frame as functions of the last joint's angle q:
    /// cos(q) A + sin(q) B + C, as [A, B, C] per end.
    before_in_tip: [[[[f64; 3]; 3]; 2]; MAX_HAND_CAPSULES],
    /// Radius of a sphere about the tip holding every capsule at any angle of the last
    /// joint (m).
    reach: f64,
}

impl WristGeometry {
    /// From the chain `arm_root` -> `tip` of `desc`: the shapes of those of `wrist_links`
    /// (`manipulation.wrist_links`) that are rigid with the tip or the link before the last
    /// joint; `hand_link` (whose shapes the hand model has) is left out. `None` when the last
    /// joint is not a revolute joint about z or no wrist link has shapes.
    pub fn from_description(
        desc: &RobotDescription,
        arm_root: &str,
        tip: &str,
        hand_link: &str,
        wrist_links: &[String],
    ) -> Option<Self> {
        let chain = SerialChain::new(desc, Some(arm_root), tip).ok()?;
        let last = chain.elements.iter().rposition(|e| e.dof.is_some())?;
        let e = &chain.elements[last];
        let z = e.axis.into_inner();
        if !matches!(e.kind, JointKind::Revolute | JointKind::Continuous)
            || (z.z - 1.0).abs() > 1e-9
        {
            return None;
        }
        let empty = Capsule {
            a: [0.0; 3],
            b: [0.0; 3],
            radius: 0.0,
        };
        let mut w = WristGeometry {
            rigid: [empty; MAX_HAND_CAPSULES],
            n_rigid: 0,
            before: [empty; MAX_HAND_CAPSULES],
            n_before: 0,
            tip_to_joint: Frame::IDENTITY,
            before_in_tip: [[[[0.0; 3]; 3]; 2]; MAX_HAND_CAPSULES],
            reach: 0.0,
        };
        // joint frame (after rotation) -> tip
        let mut joint_to_tip = nalgebra::Isometry3::identity();
        for el in &chain.elements[last + 1..] {
            joint_to_tip *= el.origin;
        }
        let tip_to_joint = joint_to_tip.inverse();
        w.tip_to_joint = Frame::from_isometry(&tip_to_joint);
        // links rigid with the tip: the last joint's child and the fixed links after it
        let mut to_link = nalgebra::Isometry3::identity(); // joint frame -> link frame
        for (k, el) in chain.elements[last..].iter().enumerate() {
            if k > 0 {
                to_link *= el.origin;
            }
            if el.child == hand_link {
                break;
            }
            if !wrist_links.contains(&el.child) {
                continue;
            }
            let Some(link) = desc.link(&el.child) else {
                continue;
            };
            for (origin, shape) in &link.collisions {
                let f = Frame::from_isometry(&(tip_to_joint * to_link * origin));
                if let Some(c) = Capsule::from_shape(&f, shape) {
                    if w.n_rigid < MAX_HAND_CAPSULES {
                        w.rigid[w.n_rigid] = c;
                        w.n_rigid += 1;
                    }
                }
            }
        }
        // the link before the last joint
        let before = if last == 0 {
            arm_root.to_string()
        } else {
            chain.elements[last - 1].child.clone()
        };
        if let Some(link) = desc.link(&before).filter(|_| wrist_links.contains(&before)) {
            for (origin, shape) in &link.collisions {
                if let Some(c) = Capsule::from_shape(&Frame::from_isometry(origin), shape) {
                    if w.n_before < MAX_HAND_CAPSULES {
                        w.before[w.n_before] = c;
                        w.n_before += 1;
                    }
                }
            }
        }
        // the reach: the rigid capsules' farthest points from the tip; a point of the link
        // before the joint stays at its distance from the joint's origin as the joint turns,
        // so it is at most that plus the joint's distance from the tip
        let len = |p: [f64; 3]| (p[0] * p[0] + p[1] * p[1] + p[2] * p[2]).sqrt();
        w.reach = w.rigid[..w.n_rigid]
            .iter()
            .map(|c| len(c.a).max(len(c.b)) + c.radius)
            .fold(0.0, f64::max);
        let origin_inv = Frame::from_isometry(&e.origin.inverse());
        let joint = len(w.tip_to_joint.p);
        for i in 0..w.n_before {
            let c = w.before[i];
            // the ends in the last joint's frame before its rotation
            let ends = [origin_inv.apply(&c.a), origin_inv.apply(&c.b)];
            w.before_in_tip[i] = ends.map(|y| w.end_in_tip(y));
            w.reach = w
                .reach
                .max(joint + len(ends[0]).max(len(ends[1])) + c.radius);
        }
        (w.n_rigid + w.n_before > 0).then_some(w)
    }

    /// The point `y` of the last joint's frame before its rotation, in the tip frame at
    /// joint angle q: tip_to_joint Rz(-q) y = cos(q) A + sin(q) B + C, with
    /// Rz(-q) y = cos(q) (y0, y1, 0) + sin(q) (y1, -y0, 0) + (0, 0, y2).
    fn end_in_tip(&self, y: [f64; 3]) -> [[f64; 3]; 3] {
        let t = &self.tip_to_joint;
        let c = t.rotate(&[0.0, 0.0, y[2]]);
        [
            t.rotate(&[y[0], y[1], 0.0]),
            t.rotate(&[y[1], -y[0], 0.0]),
            [c[0] + t.p[0], c[1] + t.p[1], c[2] + t.p[2]],
        ]
    }

    /// Radius of a sphere about the tip holding every capsule at any angle of the last
    /// joint (m): a broad phase for what the wrist can touch.
    pub fn reach(&self) -> f64 {
        self.reach
    }

    /// Calls `f` with every wrist capsule placed for tip frame `tip` and the last joint's
    /// angle with sine and cosine `(s, c)`.
    #[inline]
    pub fn placed(&self, tip: &Frame, (s, c): (f64, f64), mut f: impl FnMut(Capsule)) {
        for k in &self.rigid[..self.n_rigid] {
            f(Capsule {
                a: tip.apply(&k.a),
                b: tip.apply(&k.b),
                radius: k.radius,
            });
        }
        let at = |[a, b, k]: [[f64; 3]; 3]| {
            tip.apply(&[
                c * a[0] + s * b[0] + k[0],
                c * a[1] + s * b[1] + k[1],
                c * a[2] + s * b[2] + k[2],
            ])
        };
        for (i, [a, b]) in self.before_in_tip[..self.n_before].iter().enumerate() {
            f(Capsule {
                a: at(*a),
                b: at(*b),
                radius: self.before[i].radius,
            });
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_wrist_capsules_sit_where_the_full_kinematics_put_them() {
        let desc = RobotDescription::royal_panda();
        let links = ["panda_link7".to_string(), "panda_link6".to_string()];
        let w =
            WristGeometry::from_description(&desc, "panda_link0", "hand_tip", "panda_hand", &links)
                .unwrap();
        assert_eq!(
            (w.n_rigid, w.n_before),
            (1, 1),
            "link 7 rigid with the tip, link 6 before it"
        );
        let q = [0.3, -0.5, 0.2, -2.0, 0.4, 1.8, -0.7];
        let arm = SerialChain::new(&desc, Some("panda_link0"), "hand_tip").unwrap();
        let tip = Frame::from_isometry(&arm.forward_kinematics(&q));
        let l6 = SerialChain::new(&desc, Some("panda_link0"), "panda_link6").unwrap();
        let link6 = Frame::from_isometry(&l6.forward_kinematics(&q[..6]));
        let want = link6.apply(&w.before[0].a);
        let mut got = Vec::new();
        w.placed(&tip, q[6].sin_cos(), |c| got.push(c));
        for i in 0..3 {
            assert!(
                (got[1].a[i] - want[i]).abs() < 1e-9,
                "{:?} vs {want:?}",
                got[1].a
            );
        }
        // every capsule within its reach of the tip, at any angle of the last joint
        for k in 0..16 {
            let a = k as f64 * 0.4 - 3.0;
            w.placed(&tip, a.sin_cos(), |c| {
                for p in [c.a, c.b] {
                    let d = (0..3)
                        .map(|i| (p[i] - tip.p[i]).powi(2))
                        .sum::<f64>()
                        .sqrt();
                    assert!(
                        d + c.radius <= w.reach() + 1e-12,
                        "{d} + {} > {}",
                        c.radius,
                        w.reach()
                    );
                }
            });
        }
    }
}
