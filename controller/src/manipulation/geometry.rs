//! Primitive contact geometry for rollouts, in f64 and without allocation: capsules as
//! segments with a radius (boxes: [`super::oriented_box`]). Segment-segment closest points follow
//! Ericson, Real-Time Collision Detection, sec. 5.1.9 (parry's general `query::contact` on the
//! same pair costs 1.4-2.8 us, this about 20 ns).

/// 3-vector helpers.
pub type V3 = [f64; 3];

#[inline]
pub(crate) fn sub(a: V3, b: V3) -> V3 {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}
#[inline]
pub(crate) fn add(a: V3, b: V3) -> V3 {
    [a[0] + b[0], a[1] + b[1], a[2] + b[2]]
}
#[inline]
pub(crate) fn scale(a: V3, s: f64) -> V3 {
    [a[0] * s, a[1] * s, a[2] * s]
}
#[inline]
pub(crate) fn dot(a: V3, b: V3) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}
#[inline]
pub(crate) fn cross(a: V3, b: V3) -> V3 {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}
#[inline]
pub(crate) fn norm(a: V3) -> f64 {
    dot(a, a).sqrt()
}

/// A capsule: the segment `a`-`b` swept by a sphere of `radius`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Capsule {
    /// One end of the core segment.
    pub a: V3,
    /// The other end.
    pub b: V3,
    /// Radius (m).
    pub radius: f64,
}

impl Capsule {
    /// The capsule that best fills a box of full extents `size` centred at `centre` with axes
    /// `axes` (columns of a row-major rotation): along its longest side, the radius half the
    /// larger other side.
    pub fn from_box(centre: V3, axes: &[f64; 9], size: V3) -> Self {
        let long = (0..3)
            .max_by(|&i, &j| size[i].total_cmp(&size[j]))
            .unwrap_or(2);
        let radius = (0..3)
            .filter(|&i| i != long)
            .map(|i| size[i] / 2.0)
            .fold(0.0, f64::max);
        let half = (size[long] / 2.0 - radius).max(0.0);
        let dir = [axes[long], axes[3 + long], axes[6 + long]];
        Self {
            a: sub(centre, scale(dir, half)),
            b: add(centre, scale(dir, half)),
            radius,
        }
    }
}

impl Capsule {
    /// The capsule of a URDF collision shape placed by `f`: boxes along their long side,
    /// capsules and cylinders along their z, spheres as zero-length capsules; `None` for
    /// meshes (not loaded).
    pub fn from_shape(
        f: &crate::kinematic::Frame,
        shape: &pathwise_shared::model::CollisionShape,
    ) -> Option<Self> {
        use pathwise_shared::model::CollisionShape;
        Some(match shape {
            CollisionShape::Box { size } => Self::from_box(f.p, &f.r, [size.x, size.y, size.z]),
            CollisionShape::Capsule { radius, length }
            | CollisionShape::Cylinder { radius, length } => Self {
                a: f.apply(&[0.0, 0.0, -length / 2.0]),
                b: f.apply(&[0.0, 0.0, length / 2.0]),
                radius: *radius,
            },
            CollisionShape::Sphere { radius } => Self {
                a: f.p,
                b: f.p,
                radius: *radius,
            },
            CollisionShape::Mesh { .. } => return None,
        })
    }
}

/// Closest points of the segments p1-q1 and p2-q2: (point on the first, point on the second).
#[inline]
pub fn closest_points_segments(p1: V3, q1: V3, p2: V3, q2: V3) -> (V3, V3) {
    let d1 = sub(q1, p1);
    let d2 = sub(q2, p2);
    let r = sub(p1, p2);
    let a = dot(d1, d1);
    let e = dot(d2, d2);
    let f = dot(d2, r);
    const EPS: f64 = 1e-12;
    let (s, t);
    if a <= EPS && e <= EPS {
        return (p1, p2);
    }
    if a <= EPS {
        s = 0.0;
        t = (f / e).clamp(0.0, 1.0);
    } else {
        let c = dot(d1, r);
        if e <= EPS {
            t = 0.0;
            s = (-c / a).clamp(0.0, 1.0);
        } else {
            let b = dot(d1, d2);
            let denom = a * e - b * b;
            let mut s0 = if denom > EPS {
                ((b * f - c * e) / denom).clamp(0.0, 1.0)
            } else {
                0.0
            };
            let mut t0 = (b * s0 + f) / e;
            if t0 < 0.0 {
                t0 = 0.0;
                s0 = (-c / a).clamp(0.0, 1.0);
            } else if t0 > 1.0 {
                t0 = 1.0;
                s0 = ((b - c) / a).clamp(0.0, 1.0);
            }
            s = s0;
            t = t0;
        }
    }
    (add(p1, scale(d1, s)), add(p2, scale(d2, t)))
}

/// A contact between a hand shape and an object shape.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ContactPoint {
    /// Penetration depth (m); negative is a gap.
    pub depth: f64,
    /// Unit direction in which the object must move to separate (from the hand into it);
    /// zero for a gap that [`super::OrientedBox::capsule_contacts_sided`] answers by its depth
    /// alone.
    pub normal: V3,
    /// Contact point on the object.
    pub point: V3,
}

/// [`capsule_capsule`], a gap answered by its depth alone (the normal zero), as the reduced
/// model's contacts are: no division where the capsules do not touch, which in a rollout is
/// most of the time.
#[inline]
pub(crate) fn capsule_capsule_or_gap(hand: &Capsule, object: &Capsule) -> ContactPoint {
    capsule_contact(hand, object, false)
}

/// Capsule-capsule contact.
#[inline]
pub fn capsule_capsule(hand: &Capsule, object: &Capsule) -> ContactPoint {
    capsule_contact(hand, object, true)
}

/// The contact of the two capsules at their segments' closest points; a gap's normal only
/// when `gap_normal`.
#[inline]
fn capsule_contact(hand: &Capsule, object: &Capsule, gap_normal: bool) -> ContactPoint {
    let (ph, po) = closest_points_segments(hand.a, hand.b, object.a, object.b);
    let d = sub(po, ph);
    let dist = norm(d);
    let depth = hand.radius + object.radius - dist;
    let normal = if !gap_normal && depth <= 0.0 {
        [0.0; 3]
    } else if dist > 1e-9 {
        scale(d, 1.0 / dist)
    } else {
        [1.0, 0.0, 0.0]
    };
    ContactPoint {
        depth,
        normal,
        point: po,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn crossing_segments_meet_at_their_crossing() {
        let (a, b) = closest_points_segments(
            [-1.0, 0.0, 0.0],
            [1.0, 0.0, 0.0],
            [0.0, -1.0, 0.5],
            [0.0, 1.0, 0.5],
        );
        assert!(norm(sub(a, [0.0, 0.0, 0.0])) < 1e-12);
        assert!(norm(sub(b, [0.0, 0.0, 0.5])) < 1e-12);
    }

    #[test]
    fn parallel_and_end_cases() {
        // parallel, overlapping: any pair at distance 1
        let (a, b) =
            closest_points_segments([0.0; 3], [1.0, 0.0, 0.0], [0.5, 1.0, 0.0], [2.0, 1.0, 0.0]);
        assert!((norm(sub(a, b)) - 1.0).abs() < 1e-12);
        // end to end
        let (a, b) =
            closest_points_segments([0.0; 3], [1.0, 0.0, 0.0], [2.0, 0.0, 0.0], [3.0, 0.0, 0.0]);
        assert_eq!((a, b), ([1.0, 0.0, 0.0], [2.0, 0.0, 0.0]));
    }

    #[test]
    fn capsule_penetration_and_normal() {
        let h = Capsule {
            a: [0.0, -1.0, 0.0],
            b: [0.0, 1.0, 0.0],
            radius: 0.01,
        };
        let o = Capsule {
            a: [0.015, 0.0, -1.0],
            b: [0.015, 0.0, 1.0],
            radius: 0.01,
        };
        let c = capsule_capsule(&h, &o);
        assert!((c.depth - 0.005).abs() < 1e-12);
        assert!((c.normal[0] - 1.0).abs() < 1e-12);
    }

    #[test]
    fn a_box_becomes_the_capsule_along_its_long_side() {
        let axes = [1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0];
        let c = Capsule::from_box([0.0, 0.0, 0.06], &axes, [0.02, 0.02, 0.12]);
        assert_eq!(c.radius, 0.01);
        assert!((c.a[2] - 0.01).abs() < 1e-12 && (c.b[2] - 0.11).abs() < 1e-12);
    }
}
