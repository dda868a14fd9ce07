//! Oriented boxes for rollouts (the object's panel, obstacles' boxes), in f64 and without
//! allocation: sphere contacts, signed distance, and the nearest point of a segment.

use super::geometry::{add, dot, norm, scale, sub, Capsule, ContactPoint, V3};

/// A segment in a box's frame ([`OrientedBox::segment_in_box`]).
struct SegmentInBox {
    /// The first end.
    la: V3,
    /// From the first end to the second.
    ld: V3,
    /// Signed distance of the first end.
    da: f64,
    /// Signed distance of the second end.
    db: f64,
    /// (da + db - |ld|) / 2: no point of the segment is nearer (the distance changes at
    /// most as fast as the point moves).
    lower_bound: f64,
}

/// The signed distance of a point from its key [`OrientedBox::distance_order_local`].
#[inline]
fn distance_of_order(order: f64) -> f64 {
    if order > 0.0 {
        order.sqrt()
    } else {
        order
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
        self.sphere_contact_sided_local(p, self.in_box_axes(sub(p, self.centre)), radius, side)
    }

    /// [`Self::sphere_contact_sided`] of the sphere at `p`, `local` in the box's frame.
    #[inline]
    fn sphere_contact_sided_local(&self, p: V3, local: V3, radius: f64, side: f64) -> ContactPoint {
        if !self.behind_within_outline(local, side) {
            return self.sphere_contact_local(p, local, radius);
        }
        let thin = self.thinnest_axis();
        ContactPoint {
            depth: radius + self.half[thin] - side * local[thin],
            normal: scale(self.axis(thin), -side),
            point: p,
        }
    }

    /// The contacts of the capsule `c` with a panel worked from its `side`: those
    /// [`Self::sphere_contact_sided`] gives for its two end spheres and, where
    /// [`Self::nearest_interior_point`] finds a point between them, for the sphere there
    /// (the capsule across the panel's edge), with the ends put into the box's frame once. An
    /// end sphere clear of the box (and not behind the panel, where a hand that came through
    /// is pushed back out) is a gap: its depth only, the normal zero.
    #[inline]
    pub fn capsule_contacts_sided(&self, c: &Capsule, side: f64, mut f: impl FnMut(ContactPoint)) {
        let la = self.in_box_axes(sub(c.a, self.centre));
        let lb = self.in_box_axes(sub(c.b, self.centre));
        let s = self.segment_of_local(la, lb);
        f(self.end_contact_sided(c.a, la, s.da, c.radius, side));
        f(self.end_contact_sided(c.b, lb, s.db, c.radius, side));
        if let Some(t) = self.interior_nearest(&s, c.radius) {
            let p = add(c.a, scale(sub(c.b, c.a), t));
            f(self.sphere_contact_sided_local(p, add(la, scale(s.ld, t)), c.radius, side));
        }
    }

    /// [`Self::sphere_contact_sided_local`] of the sphere at `p` (`local` in the box's frame,
    /// `distance` its signed distance), a gap answered by its depth alone.
    #[inline]
    fn end_contact_sided(
        &self,
        p: V3,
        local: V3,
        distance: f64,
        radius: f64,
        side: f64,
    ) -> ContactPoint {
        if distance >= radius && !self.behind_within_outline(local, side) {
            return ContactPoint {
                depth: radius - distance,
                normal: [0.0; 3],
                point: p,
            };
        }
        self.sphere_contact_sided_local(p, local, radius, side)
    }

    /// Whether `local` (in the box's frame) lies within the panel's outline and not in front
    /// of its `side`'s face: where [`Self::sphere_contact_sided`] pushes out through that face.
    #[inline]
    fn behind_within_outline(&self, local: V3, side: f64) -> bool {
        let thin = self.thinnest_axis();
        let within = (0..3).all(|i| i == thin || local[i].abs() <= self.half[i]);
        within && side * local[thin] <= self.half[thin]
    }

    /// Axis `i` of the box (a column of `axes`).
    #[inline]
    fn axis(&self, i: usize) -> V3 {
        [self.axes[i], self.axes[3 + i], self.axes[6 + i]]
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
        let h = &self.half;
        if h[0] <= h[1] && h[0] <= h[2] {
            0
        } else if h[1] <= h[2] {
            1
        } else {
            2
        }
    }

    /// Signed distance of `p` from the box (negative inside: minus the depth below the
    /// nearest face). Convex in `p`.
    #[inline]
    pub fn signed_distance(&self, p: V3) -> f64 {
        self.signed_distance_local(self.in_box_axes(sub(p, self.centre)))
    }

    /// How deep a sphere at `p` with `radius` reaches into the box (m; 0: clear): the radius
    /// less [`Self::signed_distance`], at least 0. A sphere clear of the box by more than a
    /// rounding's worth is answered without the square root (the wrist's ends, checked every
    /// rollout step, are mostly clear).
    #[inline]
    pub fn sphere_depth(&self, p: V3, radius: f64) -> f64 {
        let order = self.distance_order_local(self.in_box_axes(sub(p, self.centre)));
        if order > 0.0 {
            if order > radius * radius * (1.0 + 1e-12) {
                return 0.0;
            }
            (radius - order.sqrt()).max(0.0)
        } else {
            (radius - order).max(0.0)
        }
    }

    /// `v` (a world vector) in the box's axes.
    #[inline]
    fn in_box_axes(&self, v: V3) -> V3 {
        let a = &self.axes;
        [
            v[0] * a[0] + v[1] * a[3] + v[2] * a[6],
            v[0] * a[1] + v[1] * a[4] + v[2] * a[7],
            v[0] * a[2] + v[1] * a[5] + v[2] * a[8],
        ]
    }

    /// [`Self::signed_distance`] of a point given in the box's frame.
    #[inline]
    fn signed_distance_local(&self, l: V3) -> f64 {
        distance_of_order(self.distance_order_local(l))
    }

    /// The point of the segment `a`-`b` nearest the box when it lies between the ends and
    /// is nearer than both (the segment across an edge or a corner of the box), with the
    /// segment swept by `radius` possibly touching there; `None` otherwise. The distance is
    /// convex along a segment: where its slope at an end already says that end is nearest
    /// ([`Self::minimum_at_an_end`]) there is nothing to search; otherwise a golden-section
    /// search of it in the box's frame, ten evaluations, to 1.3 % of the length (about
    /// 1.3 mm along the hand's finger).
    #[inline]
    pub fn nearest_interior_point(&self, a: V3, b: V3, radius: f64) -> Option<V3> {
        self.interior_nearest(&self.segment_in_box(a, b), radius)
            .map(|t| add(a, scale(sub(b, a), t)))
    }

    /// [`Self::nearest_interior_point`] of the segment `s`, as its parameter t in (0, 1).
    #[inline]
    fn interior_nearest(&self, s: &SegmentInBox, radius: f64) -> Option<f64> {
        if s.lower_bound > radius || self.minimum_at_an_end(s) {
            return None;
        }
        let (t, d) = self.golden_section(s);
        (d < s.da.min(s.db) - 1e-4 && d < radius).then_some(t)
    }

    /// Smallest signed distance of the segment `a`-`b` from the box (negative inside):
    /// the distance is convex along a segment, so the nearer end where a slope at an end
    /// says it is nearest ([`Self::minimum_at_an_end`]), else a golden-section search of it
    /// in the box's frame (ten evaluations, to 0.5 % of the length) with both ends. The
    /// distance changes at most as fast as the point moves, so (d(a) + d(b) - |b - a|) / 2
    /// bounds it from below: a segment whose bound exceeds `skip_beyond` is answered by it
    /// without the search.
    #[inline]
    pub fn segment_distance(&self, a: V3, b: V3, skip_beyond: f64) -> f64 {
        let s = self.segment_in_box(a, b);
        if s.lower_bound > skip_beyond {
            return s.lower_bound;
        }
        let ends = s.da.min(s.db);
        if self.minimum_at_an_end(&s) {
            return ends;
        }
        self.golden_section(&s).1.min(ends)
    }

    /// The segment `a`-`b` in the box's frame.
    #[inline]
    fn segment_in_box(&self, a: V3, b: V3) -> SegmentInBox {
        self.segment_of_local(
            self.in_box_axes(sub(a, self.centre)),
            self.in_box_axes(sub(b, self.centre)),
        )
    }

    /// The segment between `la` and `lb` (in the box's frame).
    #[inline]
    fn segment_of_local(&self, la: V3, lb: V3) -> SegmentInBox {
        let ld = sub(lb, la);
        let (da, db) = (
            self.signed_distance_local(la),
            self.signed_distance_local(lb),
        );
        SegmentInBox {
            la,
            ld,
            da,
            db,
            lower_bound: (da + db - norm(ld)) / 2.0,
        }
    }

    /// Whether the box's signed distance along the segment is smallest at one of its ends:
    /// the distance is convex, so it lies above its tangent at each end — a slope at `a`
    /// that does not fall along the segment, or one at `b` that does not rise towards it,
    /// makes that end the nearest point.
    #[inline]
    fn minimum_at_an_end(&self, s: &SegmentInBox) -> bool {
        dot(self.distance_slope_local(s.la), s.ld) >= 0.0
            || dot(self.distance_slope_local(add(s.la, s.ld)), s.ld) <= 0.0
    }

    /// A direction of steepest increase of the signed distance at `l` (the box's frame; a
    /// subgradient up to a positive factor): outside, from the nearest point of the box;
    /// inside, the normal of the nearest face.
    #[inline]
    fn distance_slope_local(&self, l: V3) -> V3 {
        let mut out = [0.0; 3];
        let mut outside = false;
        let (mut nearest, mut face) = (f64::NEG_INFINITY, 0);
        for i in 0..3 {
            let e = l[i].abs() - self.half[i];
            if e > 0.0 {
                out[i] = e.copysign(l[i]);
                outside = true;
            }
            if e > nearest {
                (nearest, face) = (e, i);
            }
        }
        if !outside {
            out[face] = 1f64.copysign(l[face]);
        }
        out
    }

    /// The minimum of the box's signed distance along the segment `s`, t in [0, 1], by a
    /// golden-section search of ten evaluations: (t, distance). The search compares
    /// [`Self::distance_order_local`], which orders points as their distances do without a
    /// square root; only the distance found takes one.
    #[inline]
    fn golden_section(&self, s: &SegmentInBox) -> (f64, f64) {
        const INV_PHI: f64 = 0.618_033_988_749_895;
        let at = |t: f64| add(s.la, scale(s.ld, t));
        let (mut lo, mut hi) = (0.0, 1.0);
        let mut t1 = hi - INV_PHI * (hi - lo);
        let mut t2 = lo + INV_PHI * (hi - lo);
        let mut f1 = self.distance_order_local(at(t1));
        let mut f2 = self.distance_order_local(at(t2));
        for _ in 0..8 {
            if f1 < f2 {
                hi = t2;
                (t2, f2) = (t1, f1);
                t1 = hi - INV_PHI * (hi - lo);
                f1 = self.distance_order_local(at(t1));
            } else {
                lo = t1;
                (t1, f1) = (t2, f2);
                t2 = lo + INV_PHI * (hi - lo);
                f2 = self.distance_order_local(at(t2));
            }
        }
        let (t, order) = if f1 < f2 { (t1, f1) } else { (t2, f2) };
        (t, distance_of_order(order))
    }

    /// A key that orders points (in the box's frame) as their signed distances do: outside,
    /// the squared distance; inside, the (negative) signed distance itself.
    #[inline]
    fn distance_order_local(&self, l: V3) -> f64 {
        // without a branch per axis (a golden-section search evaluates this ten times)
        let e = [0, 1, 2].map(|i| l[i].abs() - self.half[i]);
        let o = [0, 1, 2].map(|i| e[i].max(0.0));
        let out = o[0] * o[0] + o[1] * o[1] + o[2] * o[2];
        if out > 0.0 {
            out
        } else {
            e[0].max(e[1]).max(e[2])
        }
    }

    /// Contact of a sphere at `p` with `radius` against the box.
    #[inline]
    pub fn sphere_contact(&self, p: V3, radius: f64) -> ContactPoint {
        self.sphere_contact_local(p, self.in_box_axes(sub(p, self.centre)), radius)
    }

    /// [`Self::sphere_contact`] of the sphere at `p`, `local` in the box's frame.
    #[inline]
    fn sphere_contact_local(&self, p: V3, local: V3, radius: f64) -> ContactPoint {
        let inside = (0..3).all(|i| local[i].abs() <= self.half[i]);
        if inside {
            // the face nearest to the point: the object moves along its inward normal
            let (i, depth) = (0..3)
                .map(|i| (i, self.half[i] - local[i].abs()))
                .min_by(|a, b| a.1.total_cmp(&b.1))
                .expect("three axes");
            let n = scale(self.axis(i), -local[i].signum());
            return ContactPoint {
                depth: radius + depth,
                normal: n,
                point: p,
            };
        }
        let mut c = self.centre;
        for i in 0..3 {
            c = add(
                c,
                scale(self.axis(i), local[i].clamp(-self.half[i], self.half[i])),
            );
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
    fn a_spheres_depth_is_its_radius_less_the_signed_distance_or_zero() {
        let b = OrientedBox {
            centre: [0.1, -0.2, 0.3],
            axes: crate::kinematic::Frame::axis_angle([0.6, 0.0, 0.8], 0.3f64.sin(), 0.3f64.cos())
                .r,
            half: [0.01, 0.3, 0.4],
        };
        let mut touching = 0;
        for k in 0..20_000 {
            let t = k as f64 * 0.618_033_988_749_895;
            let p = [
                0.1 + 0.6 * (t * 1.3).sin(),
                -0.2 + 0.6 * (t * 2.1).cos(),
                0.3 + 0.6 * (t * 0.7).sin(),
            ];
            let r = 0.02 + 0.1 * (t * 5.0).sin().abs();
            let want = (r - b.signed_distance(p)).max(0.0);
            let got = b.sphere_depth(p, r);
            assert_eq!(
                got.to_bits(),
                want.to_bits(),
                "{p:?} r {r}: {got} vs {want}"
            );
            touching += usize::from(got > 0.0);
        }
        assert!(touching > 200 && touching < 19_000, "{touching} touching");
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
    fn a_segments_distance_from_a_box_is_its_nearest_point_whether_searched_or_read_at_an_end() {
        let b = OrientedBox {
            centre: [0.1, -0.2, 0.3],
            axes: crate::kinematic::Frame::axis_angle([0.0, 0.6, 0.8], 0.4f64.sin(), 0.4f64.cos())
                .r,
            half: [0.01, 0.35, 0.45],
        };
        let mut uniform = crate::kinematic::uniform_samples(7);
        let mut point = || [0, 1, 2].map(|_| 0.1 + 1.2 * (uniform() - 0.5));
        for _ in 0..2000 {
            let (p, q) = (point(), point());
            let dense = (0..=4000)
                .map(|i| b.signed_distance(add(p, scale(sub(q, p), i as f64 / 4000.0))))
                .fold(f64::INFINITY, f64::min);
            let got = b.segment_distance(p, q, f64::INFINITY);
            // the samples miss the nearest point by up to half their spacing (the distance
            // is 1-Lipschitz); the golden-section search finds it to 0.5 % of the length
            let len = norm(sub(q, p));
            let (below, above) = (len / 8000.0 + 1e-12, 0.005 * len + 1e-12);
            assert!(
                got >= dense - below && got <= dense + above,
                "{got} vs {dense}"
            );
        }
    }

    #[test]
    fn a_capsules_contacts_are_its_end_spheres_and_a_gap_keeps_only_its_depth() {
        let b = OrientedBox {
            centre: [0.1, -0.2, 0.3],
            axes: [0.0, 1.0, 0.0, -1.0, 0.0, 0.0, 0.0, 0.0, 1.0],
            half: [0.35, 0.008, 0.45],
        };
        let mut uniform = crate::kinematic::uniform_samples(11);
        let mut point = || [0, 1, 2].map(|i| b.centre[i] + 1.2 * (uniform() - 0.5));
        let mut touching = 0;
        for k in 0..4000 {
            let (a, e) = (point(), point());
            let c = Capsule {
                a,
                b: add(a, scale(sub(e, a), 0.1)),
                radius: 0.01 + 0.04 * (k % 5) as f64,
            };
            let side = if k % 2 == 0 { 1.0 } else { -1.0 };
            let mut got = Vec::new();
            b.capsule_contacts_sided(&c, side, |p| got.push(p));
            for (g, end) in got.iter().zip([c.a, c.b]) {
                let want = b.sphere_contact_sided(end, c.radius, side);
                assert!((g.depth - want.depth).abs() < 1e-12, "{g:?} vs {want:?}");
                if want.depth > 0.0 {
                    touching += 1;
                    assert_eq!((g.normal, g.point), (want.normal, want.point));
                }
            }
            let between = b.nearest_interior_point(c.a, c.b, c.radius);
            assert_eq!(got.len(), 2 + usize::from(between.is_some()));
        }
        assert!(touching > 100, "{touching} touching ends");
    }
}
