//! A representative start state for manipulation benchmarks and tests: the object partly open
//! and the finger behind the bar, pressing it, found by damped least-squares inverse
//! kinematics of the whole chain (base and arm).

use super::object_model::ObjectModel;
use crate::kinematic::Frame;
use nalgebra::{DVector, Isometry3, Matrix3, Rotation3, UnitQuaternion, Vector3, Vector6};
use pathwise_shared::model::SerialChain;

/// Joint values of `chain` (from `q0`) that put its tip on `target`, within `tol` metres.
pub fn inverse_kinematics(
    chain: &SerialChain,
    q0: &[f64],
    target: &Frame,
    tol: f64,
) -> Option<Vec<f64>> {
    let r = Rotation3::from_matrix_unchecked(Matrix3::from_row_slice(&target.r));
    let goal = Isometry3::from_parts(
        Vector3::new(target.p[0], target.p[1], target.p[2]).into(),
        UnitQuaternion::from_rotation_matrix(&r),
    );
    let mut q = DVector::from_column_slice(q0);
    for _ in 0..2000 {
        let (tip, jac) = chain.jacobian(q.as_slice());
        let dp = goal.translation.vector - tip.translation.vector;
        let dr = (goal.rotation * tip.rotation.inverse()).scaled_axis();
        if dp.norm() < tol && dr.norm() < 10.0 * tol {
            return Some(q.as_slice().to_vec());
        }
        let e = Vector6::new(dp.x, dp.y, dp.z, dr.x, dr.y, dr.z);
        let jt = jac.transpose();
        let a = &jac * &jt + nalgebra::Matrix6::identity() * 1e-3;
        let step = jt * a.lu().solve(&e)?;
        q += step * 0.5;
        for (i, l) in chain.limits.iter().enumerate() {
            q[i] = q[i].clamp(l.lower, l.upper);
        }
    }
    None
}

/// The object at `object_q`, the finger's tip in the gap and pressed against the bar: the
/// chain's joint values, from `q0`.
pub fn in_contact_configuration(
    chain: &SerialChain,
    q0: &[f64],
    object: &ObjectModel,
    object_q: f64,
) -> Option<Vec<f64>> {
    let g = object.grasp_at(object_q);
    // along the grasp frame's x towards the bar until the finger touches it
    let h = &object.handle;
    let centre = [
        (h.a[0] + h.b[0]) / 2.0,
        (h.a[1] + h.b[1]) / 2.0,
        (h.a[2] + h.b[2]) / 2.0,
    ];
    let m = object.motion(object_q);
    let c = m.apply(&centre);
    let x = [g.r[0], g.r[3], g.r[6]];
    let d = (0..3).map(|i| (c[i] - g.p[i]) * x[i]).sum::<f64>();
    let shift = (d.abs() - (h.radius + 0.01)) * d.signum();
    let mut t = g;
    for (i, xi) in x.iter().enumerate() {
        t.p[i] += shift * xi;
    }
    inverse_kinematics(chain, q0, &t, 1e-4)
}
