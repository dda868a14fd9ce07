//! nalgebra (f64, our model) to rapier's glam (f32) conversions.

use nalgebra::{Isometry3, Vector3};
use rapier3d::math::{Pose, Rotation, Vector};

/// An f64 isometry as a rapier pose.
pub fn pose(iso: &Isometry3<f64>) -> Pose {
    let t = iso.translation.vector;
    let q = iso.rotation.quaternion();
    Pose::from_parts(
        Vector::new(t.x as f32, t.y as f32, t.z as f32),
        Rotation::from_xyzw(q.i as f32, q.j as f32, q.k as f32, q.w as f32).normalize(),
    )
}

/// An f64 vector as a rapier vector.
pub fn vector(v: &Vector3<f64>) -> Vector {
    Vector::new(v.x as f32, v.y as f32, v.z as f32)
}

/// The rotation taking rapier's joint axis (local X) onto `axis`.
pub fn x_to(axis: &Vector3<f64>) -> Rotation {
    Rotation::from_rotation_arc(Vector::X, vector(&axis.normalize()))
}
