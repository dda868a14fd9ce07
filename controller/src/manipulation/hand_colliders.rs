//! The hand's colliders in the rapier rollout model, in one of four representations
//! ([`HandShapeKind`], paper Table I / Fig. 8): the description's primitives (the hook as two
//! boxes), capsules, the convex hull of the hand's mesh, or the mesh itself. The mesh is every
//! box's surface tessellated into `MESH_QUADS` x `MESH_QUADS` quads a face (192 triangles a
//! box), as a coarse CAD export would give it; shapes other than boxes keep their primitive in the
//! mesh and hull forms (the RoyalPanda's hook is two boxes).

use super::geometry::Capsule;
use crate::kinematic::Frame;
use nalgebra::{Isometry3, Point3};
use pathwise_shared::config::HandShapeKind;
use pathwise_shared::model::CollisionShape;
use pathwise_simbridge::world::{builder_rotation_fix, shape_collider};
use rapier3d::prelude::*;

/// Quads per box face edge in the mesh form.
pub const MESH_QUADS: usize = 4;

fn pose_of(origin: &Isometry3<f64>) -> Pose {
    let t = origin.translation.vector;
    let q = origin.rotation;
    Pose::from_parts(
        Vector::new(t.x as f32, t.y as f32, t.z as f32),
        Rotation::from_xyzw(q.i as f32, q.j as f32, q.k as f32, q.w as f32).normalize(),
    )
}

fn point(origin: &Isometry3<f64>, x: f64, y: f64, z: f64) -> Vector {
    let p = origin * Point3::new(x, y, z);
    Vector::new(p.x as f32, p.y as f32, p.z as f32)
}

/// The surface of a box of full extents `size` placed by `origin`, as triangles: vertices are
/// appended to `vertices`, faces (outward, counter-clockwise) to `indices`.
pub fn tessellate_box(
    origin: &Isometry3<f64>,
    size: [f64; 3],
    quads: usize,
    vertices: &mut Vec<Vector>,
    indices: &mut Vec<[u32; 3]>,
) {
    let h = [size[0] / 2.0, size[1] / 2.0, size[2] / 2.0];
    // each face: the axis it faces along, its sign, and the two in-face axes (right-handed)
    for (axis, sign) in [
        (0, 1.0),
        (0, -1.0),
        (1, 1.0),
        (1, -1.0),
        (2, 1.0),
        (2, -1.0),
    ] {
        let (u, v) = if sign > 0.0 {
            ((axis + 1) % 3, (axis + 2) % 3)
        } else {
            ((axis + 2) % 3, (axis + 1) % 3)
        };
        let base = vertices.len() as u32;
        for i in 0..=quads {
            for j in 0..=quads {
                let mut c = [0.0; 3];
                c[axis] = sign * h[axis];
                c[u] = -h[u] + 2.0 * h[u] * i as f64 / quads as f64;
                c[v] = -h[v] + 2.0 * h[v] * j as f64 / quads as f64;
                vertices.push(point(origin, c[0], c[1], c[2]));
            }
        }
        let at = |i: usize, j: usize| base + (i * (quads + 1) + j) as u32;
        for i in 0..quads {
            for j in 0..quads {
                indices.push([at(i, j), at(i + 1, j), at(i + 1, j + 1)]);
                indices.push([at(i, j), at(i + 1, j + 1), at(i, j + 1)]);
            }
        }
    }
}

/// The colliders of a hand whose link has `collisions` (origin in the link frame, shape), in
/// the representation `kind`, positioned in the link frame.
pub fn hand_collider_builders(
    collisions: &[(Isometry3<f64>, CollisionShape)],
    kind: HandShapeKind,
) -> Vec<ColliderBuilder> {
    let primitive = |origin: &Isometry3<f64>, shape: &CollisionShape| {
        shape_collider(shape).map(|b| b.position(pose_of(origin) * builder_rotation_fix(shape)))
    };
    let mut out = Vec::new();
    let (mut vertices, mut indices) = (Vec::new(), Vec::new());
    for (origin, shape) in collisions {
        match (kind, shape) {
            (HandShapeKind::Boxes, _) => out.extend(primitive(origin, shape)),
            (HandShapeKind::Capsules, _) => {
                if let Some(c) = Capsule::from_shape(&Frame::from_isometry(origin), shape) {
                    let v = |p: [f64; 3]| Vector::new(p[0] as f32, p[1] as f32, p[2] as f32);
                    out.push(ColliderBuilder::capsule_from_endpoints(
                        v(c.a),
                        v(c.b),
                        c.radius as f32,
                    ));
                }
            }
            (HandShapeKind::Hull | HandShapeKind::Mesh, CollisionShape::Box { size }) => {
                tessellate_box(
                    origin,
                    [size.x, size.y, size.z],
                    MESH_QUADS,
                    &mut vertices,
                    &mut indices,
                );
            }
            (HandShapeKind::Hull | HandShapeKind::Mesh, _) => out.extend(primitive(origin, shape)),
        }
    }
    if !vertices.is_empty() {
        let b = match kind {
            HandShapeKind::Hull => ColliderBuilder::convex_hull(&vertices),
            // the mesh's triangles as they are; a degenerate mesh falls back to its hull
            _ => ColliderBuilder::trimesh(vertices.clone(), indices)
                .ok()
                .or_else(|| ColliderBuilder::convex_hull(&vertices)),
        };
        out.extend(b);
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::Vector3;

    fn hook() -> Vec<(Isometry3<f64>, CollisionShape)> {
        // the RoyalPanda's finger and hook (robots/royal_panda.urdf)
        vec![
            (
                Isometry3::translation(0.0, 0.0, 0.06),
                CollisionShape::Box {
                    size: Vector3::new(0.02, 0.02, 0.12),
                },
            ),
            (
                Isometry3::translation(0.0, 0.025, 0.11),
                CollisionShape::Box {
                    size: Vector3::new(0.02, 0.05, 0.02),
                },
            ),
        ]
    }

    fn volume(b: &ColliderBuilder) -> f32 {
        b.shape.mass_properties(1.0).mass()
    }

    #[test]
    fn every_representation_builds_with_the_volume_it_should_have() {
        let boxes = hand_collider_builders(&hook(), HandShapeKind::Boxes);
        let capsules = hand_collider_builders(&hook(), HandShapeKind::Capsules);
        let hull = hand_collider_builders(&hook(), HandShapeKind::Hull);
        let mesh = hand_collider_builders(&hook(), HandShapeKind::Mesh);
        assert_eq!(
            (boxes.len(), capsules.len(), hull.len(), mesh.len()),
            (2, 2, 1, 1)
        );
        let v_boxes: f32 = boxes.iter().map(volume).sum();
        assert!((v_boxes - (0.02 * 0.02 * 0.12 + 0.02 * 0.05 * 0.02)).abs() < 1e-7);
        // the hull fills the gap under the hook: more volume than the boxes
        assert!(
            volume(&hull[0]) > 1.3 * v_boxes,
            "{} vs {v_boxes}",
            volume(&hull[0])
        );
        let tri = mesh[0].shape.as_trimesh().expect("a triangle mesh");
        assert_eq!(tri.indices().len(), 2 * 6 * 2 * MESH_QUADS * MESH_QUADS);
    }

    #[test]
    fn a_tessellated_box_is_closed_and_faces_outwards() {
        let (mut v, mut i) = (Vec::new(), Vec::new());
        tessellate_box(&Isometry3::identity(), [1.0, 2.0, 3.0], 2, &mut v, &mut i);
        assert_eq!(i.len(), 6 * 2 * 4);
        // the divergence theorem: sum of (centroid . normal * area) = 3 x volume for a closed,
        // outward surface
        let mut flux = 0.0f32;
        for t in &i {
            let (a, b, c) = (v[t[0] as usize], v[t[1] as usize], v[t[2] as usize]);
            let n = (b - a).cross(c - a) * 0.5;
            flux += ((a + b + c) / 3.0).dot(n);
        }
        assert!((flux - 3.0 * 6.0).abs() < 1e-4, "flux {flux}");
    }
}
