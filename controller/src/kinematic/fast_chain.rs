//! Forward kinematics compiled for rollouts: a serial chain as flat rotation matrices and
//! translations, with the common z-axis revolute joint special-cased (two columns rotate).

use pathwise_shared::model::{JointKind, SerialChain};

/// A rigid transform as a row-major 3x3 rotation and a translation.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Frame {
    /// Rotation, row-major.
    pub r: [f64; 9],
    /// Translation.
    pub p: [f64; 3],
}

impl Frame {
    /// The identity.
    pub const IDENTITY: Frame = Frame {
        r: [1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0],
        p: [0.0; 3],
    };

    /// From an nalgebra isometry.
    pub fn from_isometry(iso: &nalgebra::Isometry3<f64>) -> Self {
        let m = iso.rotation.to_rotation_matrix();
        let m = m.matrix();
        let t = iso.translation.vector;
        Self {
            r: [
                m[(0, 0)],
                m[(0, 1)],
                m[(0, 2)],
                m[(1, 0)],
                m[(1, 1)],
                m[(1, 2)],
                m[(2, 0)],
                m[(2, 1)],
                m[(2, 2)],
            ],
            p: [t.x, t.y, t.z],
        }
    }

    /// A planar pose: (x, y) and yaw about z.
    #[inline]
    pub fn planar(x: f64, y: f64, yaw: f64) -> Self {
        let (s, c) = yaw.sin_cos();
        Self {
            r: [c, -s, 0.0, s, c, 0.0, 0.0, 0.0, 1.0],
            p: [x, y, 0.0],
        }
    }

    /// The point `p` mapped by this frame.
    #[inline]
    pub fn apply(&self, p: &[f64; 3]) -> [f64; 3] {
        let a = &self.r;
        [
            a[0] * p[0] + a[1] * p[1] + a[2] * p[2] + self.p[0],
            a[3] * p[0] + a[4] * p[1] + a[5] * p[2] + self.p[1],
            a[6] * p[0] + a[7] * p[1] + a[8] * p[2] + self.p[2],
        ]
    }

    /// The vector `v` turned by this frame's rotation (no translation).
    #[inline]
    pub fn rotate(&self, v: &[f64; 3]) -> [f64; 3] {
        let a = &self.r;
        [
            a[0] * v[0] + a[1] * v[1] + a[2] * v[2],
            a[3] * v[0] + a[4] * v[1] + a[5] * v[2],
            a[6] * v[0] + a[7] * v[1] + a[8] * v[2],
        ]
    }

    /// The rotation by the angle with sine `s` and cosine `c` about the unit axis `a`
    /// (Rodrigues), no translation.
    #[inline]
    pub fn axis_angle(a: [f64; 3], s: f64, c: f64) -> Frame {
        let v = 1.0 - c;
        Frame {
            r: [
                c + a[0] * a[0] * v,
                a[0] * a[1] * v - a[2] * s,
                a[0] * a[2] * v + a[1] * s,
                a[1] * a[0] * v + a[2] * s,
                c + a[1] * a[1] * v,
                a[1] * a[2] * v - a[0] * s,
                a[2] * a[0] * v - a[1] * s,
                a[2] * a[1] * v + a[0] * s,
                c + a[2] * a[2] * v,
            ],
            p: [0.0; 3],
        }
    }

    /// The inverse of this rigid transform.
    #[inline]
    pub fn inverse_rigid(&self) -> Frame {
        let a = &self.r;
        let r = [a[0], a[3], a[6], a[1], a[4], a[7], a[2], a[5], a[8]];
        let p = self.p;
        Frame {
            r,
            p: [
                -(r[0] * p[0] + r[1] * p[1] + r[2] * p[2]),
                -(r[3] * p[0] + r[4] * p[1] + r[5] * p[2]),
                -(r[6] * p[0] + r[7] * p[1] + r[8] * p[2]),
            ],
        }
    }

    /// self * other.
    #[inline]
    pub fn mul(&self, o: &Frame) -> Frame {
        let a = &self.r;
        let b = &o.r;
        let mut r = [0.0; 9];
        for i in 0..3 {
            for j in 0..3 {
                r[i * 3 + j] = a[i * 3] * b[j] + a[i * 3 + 1] * b[3 + j] + a[i * 3 + 2] * b[6 + j];
            }
        }
        let p = [
            a[0] * o.p[0] + a[1] * o.p[1] + a[2] * o.p[2] + self.p[0],
            a[3] * o.p[0] + a[4] * o.p[1] + a[5] * o.p[2] + self.p[1],
            a[6] * o.p[0] + a[7] * o.p[1] + a[8] * o.p[2] + self.p[2],
        ];
        Frame { r, p }
    }
}

#[derive(Debug, Clone, Copy)]
enum Motion {
    Fixed,
    RevoluteZ(usize),
    Revolute(usize, [f64; 3]),
    Prismatic(usize, [f64; 3]),
}

/// A joint origin: a general frame, or one whose rotation is a signed permutation (the
/// +-90 degree twists of modified-DH arms such as the Panda), applied by moving columns.
#[derive(Debug, Clone, Copy)]
enum Origin {
    General(Frame),
    /// New column j = sign_j * old column src_j; then the translation.
    Permuted([(usize, f64); 3], [f64; 3]),
}

impl Origin {
    fn new(f: Frame) -> Self {
        let unit = |v: f64| v.abs() < 1e-12 || (v.abs() - 1.0).abs() < 1e-12;
        if !f.r.iter().all(|v| unit(*v)) {
            return Self::General(f);
        }
        let mut perm = [(0, 0.0); 3];
        for (j, slot) in perm.iter_mut().enumerate() {
            match (0..3).find(|k| f.r[k * 3 + j].abs() > 0.5) {
                Some(k) => *slot = (k, f.r[k * 3 + j].signum()),
                None => return Self::General(f),
            }
        }
        Self::Permuted(perm, f.p)
    }

    /// t * self.
    #[inline(always)]
    fn apply_to(&self, t: &Frame) -> Frame {
        match self {
            Self::General(f) => t.mul(f),
            Self::Permuted(perm, p) => {
                let mut out = Frame {
                    r: [0.0; 9],
                    p: t.apply(p),
                };
                for (j, &(k, sign)) in perm.iter().enumerate() {
                    for row in 0..3 {
                        out.r[row * 3 + j] = sign * t.r[row * 3 + k];
                    }
                }
                out
            }
        }
    }
}

/// A [`SerialChain`] compiled for fast forward kinematics of its tip: fixed joints are folded
/// into the next joint's origin (or a trailing tool transform), so the work per evaluation is
/// one frame product (a column shuffle for signed-permutation twists) and one joint motion per
/// actuated joint.
#[derive(Debug, Clone)]
pub struct FastChain {
    elements: Vec<(Origin, Motion)>,
    tail: Frame,
    dof: usize,
}

impl FastChain {
    /// Compiles `chain`, with `prefix` (e.g. the arm's mount on its base) folded in front.
    pub fn with_prefix(chain: &SerialChain, prefix: &Frame) -> Self {
        let mut pending = *prefix;
        let mut elements = Vec::new();
        for (origin, motion) in Self::raw(chain) {
            let o = pending.mul(&origin);
            if matches!(motion, Motion::Fixed) {
                pending = o;
            } else {
                elements.push((Origin::new(o), motion));
                pending = Frame::IDENTITY;
            }
        }
        Self {
            elements,
            tail: pending,
            dof: chain.dof(),
        }
    }

    /// Compiles `chain`.
    pub fn new(chain: &SerialChain) -> Self {
        Self::with_prefix(chain, &Frame::IDENTITY)
    }

    fn raw(chain: &SerialChain) -> Vec<(Frame, Motion)> {
        chain
            .elements
            .iter()
            .map(|e| {
                let a = e.axis.into_inner();
                let axis = [a.x, a.y, a.z];
                let m = match (e.kind, e.dof) {
                    (JointKind::Revolute | JointKind::Continuous, Some(i)) => {
                        if (a.z - 1.0).abs() < 1e-12 {
                            Motion::RevoluteZ(i)
                        } else {
                            Motion::Revolute(i, axis)
                        }
                    }
                    (JointKind::Prismatic, Some(i)) => Motion::Prismatic(i, axis),
                    _ => Motion::Fixed,
                };
                (Frame::from_isometry(&e.origin), m)
            })
            .collect()
    }

    /// Actuated joints.
    pub fn dof(&self) -> usize {
        self.dof
    }

    /// Tip frame: `base * FK(q)`. No allocation.
    #[inline]
    pub fn forward(&self, base: &Frame, q: &[f64]) -> Frame {
        let mut sc = [(0.0, 1.0); 16];
        for (slot, qi) in sc.iter_mut().zip(q) {
            *slot = qi.sin_cos();
        }
        self.forward_sin_cos(base, q, &sc)
    }

    /// As [`Self::forward`], with the sines and cosines of the joint values given (rollouts
    /// update them incrementally instead of calling `sin_cos` per joint and step).
    #[inline]
    pub fn forward_sin_cos(&self, base: &Frame, q: &[f64], sc: &[(f64, f64)]) -> Frame {
        let mut t = *base;
        for (origin, motion) in &self.elements {
            advance(&mut t, origin, *motion, q, sc);
        }
        t.mul(&self.tail)
    }

    /// Calls `f(0, base)`, then `f(k + 1, frame)` with the frame of each actuated joint
    /// k's child link (`base * FK` up to it), in order; returns the tip frame. No allocation.
    #[inline]
    pub fn for_each_joint_frame(
        &self,
        base: &Frame,
        q: &[f64],
        sc: &[(f64, f64)],
        mut f: impl FnMut(usize, &Frame),
    ) -> Frame {
        let mut t = *base;
        f(0, &t);
        for (k, (origin, motion)) in self.elements.iter().enumerate() {
            advance(&mut t, origin, *motion, q, sc);
            f(k + 1, &t);
        }
        t.mul(&self.tail)
    }
}

/// `t` moved through one element: its origin, then its joint's motion.
#[inline(always)]
fn advance(t: &mut Frame, origin: &Origin, motion: Motion, q: &[f64], sc: &[(f64, f64)]) {
    if let (Origin::Permuted(perm, p), Motion::RevoluteZ(i)) = (origin, motion) {
        // the Panda's every joint: the twist's column shuffle and the rotation in one pass,
        // the same products as the two steps below without the frame between them
        let (s, c) = sc[i];
        let col = |(k, sign): (usize, f64)| [sign * t.r[k], sign * t.r[3 + k], sign * t.r[6 + k]];
        let (x, y, z) = (col(perm[0]), col(perm[1]), col(perm[2]));
        t.p = t.apply(p);
        for row in 0..3 {
            t.r[row * 3] = x[row] * c + y[row] * s;
            t.r[row * 3 + 1] = -x[row] * s + y[row] * c;
            t.r[row * 3 + 2] = z[row];
        }
        return;
    }
    *t = origin.apply_to(t);
    match motion {
        Motion::Fixed => {}
        Motion::RevoluteZ(i) => {
            let (s, c) = sc[i];
            for row in 0..3 {
                let x = t.r[row * 3];
                let y = t.r[row * 3 + 1];
                t.r[row * 3] = x * c + y * s;
                t.r[row * 3 + 1] = -x * s + y * c;
            }
        }
        Motion::Revolute(i, a) => {
            let (s, c) = sc[i];
            *t = t.mul(&Frame::axis_angle(a, s, c));
        }
        Motion::Prismatic(i, a) => {
            for row in 0..3 {
                t.p[row] +=
                    (t.r[row * 3] * a[0] + t.r[row * 3 + 1] * a[1] + t.r[row * 3 + 2] * a[2])
                        * q[i];
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use pathwise_shared::model::RobotDescription;

    #[test]
    fn matches_the_reference_chain() {
        let desc = RobotDescription::royal_panda();
        let chain = SerialChain::new(&desc, None, "hand_tip").unwrap();
        let fast = FastChain::new(&chain);
        let q = [0.3, -0.2, 1.1, 0.1, -0.5, 0.2, -1.9, 0.3, 1.4, 0.6];
        let want = Frame::from_isometry(&chain.forward_kinematics(&q));
        let got = fast.forward(&Frame::IDENTITY, &q);
        for i in 0..9 {
            assert!((got.r[i] - want.r[i]).abs() < 1e-12);
        }
        for i in 0..3 {
            assert!((got.p[i] - want.p[i]).abs() < 1e-12);
        }
    }
}
