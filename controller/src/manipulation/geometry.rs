//! Primitive contact geometry for rollouts, in f64 and without allocation: capsules as
//! segments with a radius, boxes as oriented boxes. Segment-segment closest points follow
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
    /// Unit direction in which the object must move to separate (from the hand into it).
    pub normal: V3,
    /// Contact point on the object.
    pub point: V3,
}

/// Capsule-capsule contact.
#[inline]
pub fn capsule_capsule(hand: &Capsule, object: &Capsule) -> ContactPoint {
    let (ph, po) = closest_points_segments(hand.a, hand.b, object.a, object.b);
    let d = sub(po, ph);
    let dist = norm(d);
    let normal = if dist > 1e-9 {
        scale(d, 1.0 / dist)
    } else {
        [1.0, 0.0, 0.0]
    };
    ContactPoint {
        depth: hand.radius + object.radius - dist,
        normal,
        point: po,
    }
}

/// An oriented box.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct OrientedBox {
    /// Centre.
    pub centre: V3,
    /// Axes (columns of a row-major rotation).
    pub axes: [f64; 9],
    /// Half extents.
    pub half: V3,
}

impl OrientedBox {
    /// Contact of a sphere at `p` with `radius` against a panel worked from its `side` (+1 or
    /// -1 along the box's thinnest axis): a centre within the panel's outline and not in
    /// front of that side's face is pushed out through that face, however deep — not through
    /// the nearest face. A sample moves the hand up to about 1.5 cm per step and nothing stops
    /// the velocity-tracked hand in the reduced model, so a hand pressing a closed door sinks
    /// into its 1.6 cm panel and comes out behind it: the nearest face (the back, or the edge)
    /// then said the hand had pushed the door open from behind, and the planner opened a
    /// closed shelf door in its rollouts by pressing on its front (while the real door,
    /// rightly, did not move). Elsewhere as [`Self::sphere_contact`].
    #[inline]
    pub fn sphere_contact_sided(&self, p: V3, radius: f64, side: f64) -> ContactPoint {
        let d = sub(p, self.centre);
        let ax = |i: usize| [self.axes[i], self.axes[3 + i], self.axes[6 + i]];
        let local = self.in_box_axes(d);
        let thin = self.thinnest_axis();
        let within = (0..3).all(|i| i == thin || local[i].abs() <= self.half[i]);
        if !within || side * local[thin] > self.half[thin] {
            return self.sphere_contact(p, radius);
        }
        ContactPoint {
            depth: radius + self.half[thin] - side * local[thin],
            normal: scale(ax(thin), -side),
            point: p,
        }
    }

    /// The side (+1 or -1 along the thinnest axis) of the box's mid-plane that `p` is on.
    #[inline]
    pub fn side_of(&self, p: V3) -> f64 {
        let t = self.thinnest_axis();
        let axis = [self.axes[t], self.axes[3 + t], self.axes[6 + t]];
        if dot(sub(p, self.centre), axis) >= 0.0 {
            1.0
        } else {
            -1.0
        }
    }

    #[inline]
    fn thinnest_axis(&self) -> usize {
        (0..3)
            .min_by(|&a, &b| self.half[a].total_cmp(&self.half[b]))
            .expect("three axes")
    }

    /// Signed distance of `p` from the box (negative inside: minus the depth below the
    /// nearest face). Convex in `p`.
    #[inline]
    pub fn signed_distance(&self, p: V3) -> f64 {
        self.signed_distance_local(self.in_box_axes(sub(p, self.centre)))
    }

    /// `v` (a world vector) in the box's axes.
    #[inline]
    fn in_box_axes(&self, v: V3) -> V3 {
        [0, 1, 2].map(|i| dot(v, [self.axes[i], self.axes[3 + i], self.axes[6 + i]]))
    }

    /// [`Self::signed_distance`] of a point given in the box's frame.
    #[inline]
    fn signed_distance_local(&self, l: V3) -> f64 {
        let mut out = 0.0;
        let mut inside = f64::NEG_INFINITY;
        for i in 0..3 {
            let e = l[i].abs() - self.half[i];
            if e > 0.0 {
                out += e * e;
            }
            inside = inside.max(e);
        }
        if out > 0.0 {
            out.sqrt()
        } else {
            inside
        }
    }

    /// The point of the segment `a`-`b` nearest the box when it lies between the ends and
    /// is nearer than both (the segment across an edge or a corner of the box), with the
    /// segment swept by `radius` possibly touching there; `None` otherwise. The distance is
    /// convex along a segment: a golden-section search of it in the box's frame, ten
    /// evaluations, to 1.3 % of the length (about 1.3 mm along the hand's finger).
    #[inline]
    pub fn nearest_interior_point(&self, a: V3, b: V3, radius: f64) -> Option<V3> {
        let (at, da, db, bound) = self.segment_in_box(a, b);
        if bound > radius {
            return None;
        }
        let (t, d) = self.golden_section(at);
        (d < da.min(db) - 1e-4 && d < radius).then(|| add(a, scale(sub(b, a), t)))
    }

    /// Smallest signed distance of the segment `a`-`b` from the box (negative inside):
    /// the distance is convex along a segment, so a golden-section search of it in the
    /// box's frame (ten evaluations, to 0.5 % of the length) with both ends. The distance
    /// changes at most as fast as the point moves, so (d(a) + d(b) - |b - a|) / 2 bounds it
    /// from below: a segment whose bound exceeds `skip_beyond` is answered by it without the
    /// search.
    #[inline]
    pub fn segment_distance(&self, a: V3, b: V3, skip_beyond: f64) -> f64 {
        let (at, da, db, bound) = self.segment_in_box(a, b);
        if bound > skip_beyond {
            return bound;
        }
        self.golden_section(at).1.min(da).min(db)
    }

    /// The segment `a`-`b` in the box's frame: its point at `t` in [0, 1], the signed
    /// distances of its ends, and the lower bound (d(a) + d(b) - |b - a|) / 2 of its
    /// distance (the distance changes at most as fast as the point moves: 1-Lipschitz).
    #[inline]
    fn segment_in_box(&self, a: V3, b: V3) -> (impl Fn(f64) -> V3, f64, f64, f64) {
        let la = self.in_box_axes(sub(a, self.centre));
        let ld = self.in_box_axes(sub(b, a));
        let at = move |t: f64| [la[0] + t * ld[0], la[1] + t * ld[1], la[2] + t * ld[2]];
        let (da, db) = (
            self.signed_distance_local(la),
            self.signed_distance_local(at(1.0)),
        );
        (at, da, db, (da + db - norm(ld)) / 2.0)
    }

    /// The minimum of the box's signed distance along the segment `at(t)`, t in [0, 1] (in
    /// the box's frame), by a golden-section search of ten evaluations: (t, distance).
    #[inline]
    fn golden_section(&self, at: impl Fn(f64) -> V3) -> (f64, f64) {
        const INV_PHI: f64 = 0.618_033_988_749_895;
        let (mut lo, mut hi) = (0.0, 1.0);
        let mut t1 = hi - INV_PHI * (hi - lo);
        let mut t2 = lo + INV_PHI * (hi - lo);
        let mut f1 = self.signed_distance_local(at(t1));
        let mut f2 = self.signed_distance_local(at(t2));
        for _ in 0..8 {
            if f1 < f2 {
                hi = t2;
                (t2, f2) = (t1, f1);
                t1 = hi - INV_PHI * (hi - lo);
                f1 = self.signed_distance_local(at(t1));
            } else {
                lo = t1;
                (t1, f1) = (t2, f2);
                t2 = lo + INV_PHI * (hi - lo);
                f2 = self.signed_distance_local(at(t2));
            }
        }
        if f1 < f2 {
            (t1, f1)
        } else {
            (t2, f2)
        }
    }

    /// Contact of a sphere at `p` with `radius` against the box.
    #[inline]
    pub fn sphere_contact(&self, p: V3, radius: f64) -> ContactPoint {
        let d = sub(p, self.centre);
        let ax = |i: usize| [self.axes[i], self.axes[3 + i], self.axes[6 + i]];
        let local = self.in_box_axes(d);
        let inside = (0..3).all(|i| local[i].abs() <= self.half[i]);
        if inside {
            // the face nearest to the point: the object moves along its inward normal
            let (i, depth) = (0..3)
                .map(|i| (i, self.half[i] - local[i].abs()))
                .min_by(|a, b| a.1.total_cmp(&b.1))
                .expect("three axes");
            let n = scale(ax(i), -local[i].signum());
            return ContactPoint {
                depth: radius + depth,
                normal: n,
                point: p,
            };
        }
        let mut c = self.centre;
        for i in 0..3 {
            c = add(c, scale(ax(i), local[i].clamp(-self.half[i], self.half[i])));
        }
        let v = sub(c, p);
        let dist = norm(v);
        ContactPoint {
            depth: radius - dist,
            normal: scale(v, 1.0 / dist.max(1e-12)),
            point: c,
        }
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
    fn box_inside_and_outside() {
        let b = OrientedBox {
            centre: [0.0; 3],
            axes: [1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0],
            half: [0.01, 0.5, 0.5],
        };
        // 2 cm in front of the -x face with radius 1 cm: 1 cm gap, object pushed +x
        let c = b.sphere_contact([-0.03, 0.0, 0.0], 0.01);
        assert!((c.depth + 0.01).abs() < 1e-12);
        assert!((c.normal[0] - 1.0).abs() < 1e-12);
        // inside, nearer the -x face: object moves +x
        let c = b.sphere_contact([-0.005, 0.1, 0.0], 0.01);
        assert!((c.depth - 0.015).abs() < 1e-12);
        assert!((c.normal[0] - 1.0).abs() < 1e-12);
    }

    #[test]
    fn a_hand_sphere_sunk_into_or_through_a_thin_panel_is_pushed_out_of_its_front() {
        let b = OrientedBox {
            centre: [0.0; 3],
            axes: [1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0],
            half: [0.008, 0.15, 0.45],
        };
        // 3 mm past the middle, coming from the -x side
        let p = [0.003, 0.0, 0.0];
        let nearest = b.sphere_contact(p, 0.01);
        assert!(nearest.normal[0] < 0.0, "the nearest face is the back one");
        let c = b.sphere_contact_sided(p, 0.01, -1.0);
        assert!(
            (c.normal[0] - 1.0).abs() < 1e-12,
            "object pushed away from the hand"
        );
        assert!((c.depth - (0.01 + 0.011)).abs() < 1e-12);
        // near the panel's edge the nearest face would be the edge's, across the door's path
        let c = b.sphere_contact_sided([-0.004, 0.148, 0.0], 0.01, -1.0);
        assert!((c.normal[0] - 1.0).abs() < 1e-12 && (c.depth - 0.014).abs() < 1e-12);
        // come out behind it: still pushed from the front, 4 cm deep
        let c = b.sphere_contact_sided([0.022, 0.0, 0.0], 0.01, -1.0);
        assert!((c.normal[0] - 1.0).abs() < 1e-12 && (c.depth - 0.04).abs() < 1e-12);
        // in front of it, or beside its outline: as without a side
        for p in [[-0.03, 0.0, 0.0], [0.02, 0.2, 0.0]] {
            assert_eq!(
                b.sphere_contact_sided(p, 0.01, -1.0),
                b.sphere_contact(p, 0.01)
            );
        }
    }

    #[test]
    fn a_finger_lying_across_a_panels_edge_touches_it_between_its_ends() {
        let b = OrientedBox {
            centre: [0.0; 3],
            axes: [1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0],
            half: [0.01, 0.35, 0.45],
        };
        // a segment at 45 degrees past the edge's corner (-0.01, 0.35), 8 mm from it: its
        // middle is nearest, its ends 2 cm in front of the face and beside the edge
        let off = 0.008 / 2f64.sqrt();
        let (a, e) = (
            [-0.03 - off, 0.33 + off, 0.0],
            [0.01 - off, 0.37 + off, 0.0],
        );
        assert!(b.signed_distance(a) > 0.019 && b.signed_distance(e) > 0.019);
        let p = b.nearest_interior_point(a, e, 0.01).unwrap();
        assert!((b.signed_distance(p) - 0.008).abs() < 1e-4, "{p:?}");
        assert!(b.sphere_contact(p, 0.01).depth > 0.0);
        // the same segment through the corner region: inside the box there
        let p = b
            .nearest_interior_point(
                [-0.03 + off, 0.33 - off, 0.0],
                [0.01 + off, 0.37 - off, 0.0],
                0.01,
            )
            .unwrap();
        assert!(b.signed_distance(p) < 0.0, "{p:?}");
        // the ends nearest (parallel to the face), or too far to touch: nothing to add
        assert!(b
            .nearest_interior_point([-0.02, 0.0, 0.0], [-0.02, 0.1, 0.0], 0.01)
            .is_none());
        assert!(b
            .nearest_interior_point([-0.2, 0.31, 0.0], [-0.2, 0.39, 0.0], 0.01)
            .is_none());
        // inside the box: negative, minus the depth below the nearest face
        assert!((b.signed_distance([0.004, 0.0, 0.0]) + 0.006).abs() < 1e-12);
    }

    #[test]
    fn a_box_becomes_the_capsule_along_its_long_side() {
        let axes = [1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0];
        let c = Capsule::from_box([0.0, 0.0, 0.06], &axes, [0.02, 0.02, 0.12]);
        assert_eq!(c.radius, 0.01);
        assert!((c.a[2] - 0.01).abs() < 1e-12 && (c.b[2] - 0.11).abs() < 1e-12);
    }
}
