//! Distances between the robot's placed shapes and the obstacles (m; negative: overlap).
//! Capsules by their core segments' closest points; a box standing upright (the base)
//! against an upright box by the rectangles of their footprints (separating axes, then the
//! nearest corner) and the gap of their heights, exact for two such prisms; a segment
//! against a box by [`OrientedBox::segment_distance`].

use super::scene::PlannedObstacle;
use crate::manipulation::geometry::{add, dot, norm, scale, sub, V3};
use crate::manipulation::{closest_points_segments, Capsule, OrientedBox};
use pathwise_shared::config::ObstacleShapeKind;

/// A robot shape placed in the world.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum PlacedShape {
    /// A capsule.
    Capsule(Capsule),
    /// A box whose z axis is the world's (a mobile base's footprint).
    UprightBox(OrientedBox),
}

/// Distance between two capsules.
#[inline]
pub fn capsule_distance(a: &Capsule, b: &Capsule) -> f64 {
    let (p, q) = closest_points_segments(a.a, a.b, b.a, b.b);
    norm(sub(p, q)) - a.radius - b.radius
}

/// Distance between two boxes standing upright (their z axes the world's).
#[inline]
pub fn upright_boxes_distance(a: &OrientedBox, b: &OrientedBox) -> f64 {
    let dz = (a.centre[2] - b.centre[2]).abs() - a.half[2] - b.half[2];
    let dxy = footprints_distance(a, b);
    match (dxy > 0.0, dz > 0.0) {
        (true, true) => (dxy * dxy + dz * dz).sqrt(),
        (true, false) => dxy,
        (false, true) => dz,
        // overlapping: the shallower way out
        (false, false) => dxy.max(dz),
    }
}

/// The x and y axes of an upright box's footprint.
#[inline]
fn footprint_axes(b: &OrientedBox) -> [[f64; 2]; 2] {
    [[b.axes[0], b.axes[3]], [b.axes[1], b.axes[4]]]
}

/// Distance of 2-D point `p` from the footprint of `b`.
#[inline]
fn point_footprint_distance(p: [f64; 2], b: &OrientedBox) -> f64 {
    let [ax, ay] = footprint_axes(b);
    let d = [p[0] - b.centre[0], p[1] - b.centre[1]];
    let lx = (d[0] * ax[0] + d[1] * ax[1]).abs() - b.half[0];
    let ly = (d[0] * ay[0] + d[1] * ay[1]).abs() - b.half[1];
    (lx.max(0.0).powi(2) + ly.max(0.0).powi(2)).sqrt()
}

/// Distance between the footprints (rectangles) of two upright boxes: when a separating
/// axis exists, the nearest corner of one to the other (two convex polygons are nearest at
/// a vertex of one); otherwise minus the smallest overlap along the four axes.
#[inline]
fn footprints_distance(a: &OrientedBox, b: &OrientedBox) -> f64 {
    let (fa, fb) = (footprint_axes(a), footprint_axes(b));
    let d = [b.centre[0] - a.centre[0], b.centre[1] - a.centre[1]];
    let radius = |axes: &[[f64; 2]; 2], half: &V3, u: &[f64; 2]| {
        half[0] * (axes[0][0] * u[0] + axes[0][1] * u[1]).abs()
            + half[1] * (axes[1][0] * u[0] + axes[1][1] * u[1]).abs()
    };
    let mut separation = f64::NEG_INFINITY;
    for u in fa.iter().chain(&fb) {
        let s =
            (d[0] * u[0] + d[1] * u[1]).abs() - radius(&fa, &a.half, u) - radius(&fb, &b.half, u);
        separation = separation.max(s);
    }
    if separation <= 0.0 {
        return separation;
    }
    let corners = |x: &OrientedBox, axes: &[[f64; 2]; 2]| {
        [(-1.0, -1.0), (1.0, -1.0), (1.0, 1.0), (-1.0, 1.0)].map(|(sx, sy)| {
            [
                x.centre[0] + sx * x.half[0] * axes[0][0] + sy * x.half[1] * axes[1][0],
                x.centre[1] + sx * x.half[0] * axes[0][1] + sy * x.half[1] * axes[1][1],
            ]
        })
    };
    let mut best = f64::INFINITY;
    for p in corners(a, &fa) {
        best = best.min(point_footprint_distance(p, b));
    }
    for p in corners(b, &fb) {
        best = best.min(point_footprint_distance(p, a));
    }
    best
}

impl PlacedShape {
    /// The centre of a sphere that holds the shape (its radius is the part's
    /// [`super::BodyPart::bound`]).
    #[inline]
    pub fn centre(&self) -> V3 {
        match self {
            Self::Capsule(c) => scale(add(c.a, c.b), 0.5),
            Self::UprightBox(b) => b.centre,
        }
    }
}

/// True when spheres at `a` and `b` with radii summing to `radii` are more than `gap` apart
/// (no square root).
#[inline]
fn spheres_apart(a: V3, b: V3, radii: f64, gap: f64) -> bool {
    let d = sub(a, b);
    let reach = gap + radii;
    reach < 0.0 || dot(d, d) > reach * reach
}

/// Distance of `shape` (held by a sphere of radius `bound`) from obstacle `o` with its
/// centre at `centre`. Beyond `skip_beyond` a lower bound above `skip_beyond` may be
/// returned instead (infinity when the bounding spheres are that far apart, a few
/// operations: most pairs of a scene are far apart).
#[inline]
pub fn obstacle_distance(
    shape: &PlacedShape,
    bound: f64,
    o: &PlannedObstacle,
    centre: V3,
    skip_beyond: f64,
) -> f64 {
    if spheres_apart(
        shape.centre(),
        centre,
        bound + o.bounding_radius(),
        skip_beyond,
    ) {
        return f64::INFINITY;
    }
    match (shape, o.shape) {
        (PlacedShape::Capsule(c), ObstacleShapeKind::Box) => {
            o.oriented_box(centre)
                .segment_distance(c.a, c.b, skip_beyond + c.radius)
                - c.radius
        }
        (PlacedShape::Capsule(c), ObstacleShapeKind::Sphere) => {
            let (p, _) = closest_points_segments(c.a, c.b, centre, centre);
            norm(sub(p, centre)) - c.radius - o.half[0]
        }
        (PlacedShape::Capsule(c), ObstacleShapeKind::Capsule) => {
            let (bottom, top) = upright_segment(o, centre);
            capsule_distance(
                c,
                &Capsule {
                    a: bottom,
                    b: top,
                    radius: o.half[0],
                },
            )
        }
        (PlacedShape::UprightBox(b), ObstacleShapeKind::Box) => {
            upright_boxes_distance(b, &o.oriented_box(centre))
        }
        (PlacedShape::UprightBox(b), ObstacleShapeKind::Sphere) => {
            b.signed_distance(centre) - o.half[0]
        }
        (PlacedShape::UprightBox(b), ObstacleShapeKind::Capsule) => {
            let (bottom, top) = upright_segment(o, centre);
            b.segment_distance(bottom, top, skip_beyond + o.half[0]) - o.half[0]
        }
    }
}

/// The core segment of an upright capsule obstacle.
#[inline]
fn upright_segment(o: &PlannedObstacle, centre: V3) -> (V3, V3) {
    let h = o.half[2] - o.half[0];
    (
        [centre[0], centre[1], centre[2] - h],
        [centre[0], centre[1], centre[2] + h],
    )
}

/// Distance between two of the robot's own shapes, held by spheres whose radii sum to
/// `bounds`. Beyond `skip_beyond` a lower bound above `skip_beyond` may be returned instead.
#[inline]
pub fn shape_distance(a: &PlacedShape, b: &PlacedShape, bounds: f64, skip_beyond: f64) -> f64 {
    if spheres_apart(a.centre(), b.centre(), bounds, skip_beyond) {
        return f64::INFINITY;
    }
    match (a, b) {
        (PlacedShape::Capsule(x), PlacedShape::Capsule(y)) => capsule_distance(x, y),
        (PlacedShape::UprightBox(x), PlacedShape::Capsule(c))
        | (PlacedShape::Capsule(c), PlacedShape::UprightBox(x)) => {
            x.segment_distance(c.a, c.b, skip_beyond + c.radius) - c.radius
        }
        (PlacedShape::UprightBox(x), PlacedShape::UprightBox(y)) => upright_boxes_distance(x, y),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn upright(centre: V3, half: V3, yaw: f64) -> OrientedBox {
        let (s, c) = yaw.sin_cos();
        OrientedBox {
            centre,
            axes: [c, -s, 0.0, s, c, 0.0, 0.0, 0.0, 1.0],
            half,
        }
    }

    #[test]
    fn upright_boxes_apart_across_and_overlapping() {
        let a = upright([0.0; 3], [0.5, 0.5, 0.5], 0.0);
        // side by side, 0.2 m apart
        let b = upright([1.2, 0.0, 0.0], [0.5, 0.5, 0.5], 0.0);
        assert!((upright_boxes_distance(&a, &b) - 0.2).abs() < 1e-12);
        // turned 45 degrees: its corner 0.2 m from a's face
        let r = 0.5 * std::f64::consts::SQRT_2;
        let b = upright(
            [0.5 + 0.2 + r, 0.0, 0.0],
            [0.5, 0.5, 0.5],
            std::f64::consts::FRAC_PI_4,
        );
        assert!((upright_boxes_distance(&a, &b) - 0.2).abs() < 1e-9);
        // a corner to corner, diagonally, and 0.3 m higher
        let b = upright([1.3, 1.4, 1.3], [0.5, 0.5, 0.5], 0.0);
        let want = (0.3f64 * 0.3 + 0.4 * 0.4 + 0.3 * 0.3).sqrt();
        assert!((upright_boxes_distance(&a, &b) - want).abs() < 1e-12);
        // a plus sign: no corner inside the other, yet they overlap
        let long = upright([0.0; 3], [1.0, 0.1, 0.5], 0.0);
        let cross = upright([0.0; 3], [0.1, 1.0, 0.5], 0.0);
        assert!(upright_boxes_distance(&long, &cross) < 0.0);
    }
}
