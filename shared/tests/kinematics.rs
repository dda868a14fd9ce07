//! Forward kinematics and Jacobians of URDF chains, against hand-computed poses, an
//! independent modified-DH implementation and the independent `k` rigid-body library.

use nalgebra::{Isometry3, Matrix4, Vector3};
use pathwise_shared::model::{RobotDescription, SerialChain, ROYAL_PANDA_URDF};

fn panda() -> SerialChain {
    SerialChain::new(
        &RobotDescription::royal_panda(),
        Some("panda_link0"),
        "panda_link8",
    )
    .unwrap()
}

/// Craig's modified DH: T = RotX(alpha) TransX(a) RotZ(theta) TransZ(d), flange d = 0.107.
fn dh_flange(q: &[f64]) -> Matrix4<f64> {
    let hp = std::f64::consts::FRAC_PI_2;
    let dh = [
        (0.0, 0.333, 0.0),
        (0.0, 0.0, -hp),
        (0.0, 0.316, hp),
        (0.0825, 0.0, hp),
        (-0.0825, 0.384, -hp),
        (0.0, 0.0, hp),
        (0.088, 0.0, hp),
    ];
    let mut t = Matrix4::<f64>::identity();
    for (i, (a, d, alpha)) in dh.iter().enumerate() {
        let (sa, ca) = f64::sin_cos(*alpha);
        let (st, ct) = f64::sin_cos(q[i]);
        #[rustfmt::skip]
        let m = Matrix4::new(
            ct, -st, 0.0, *a,
            st * ca, ct * ca, -sa, -sa * d,
            st * sa, ct * sa, ca, ca * d,
            0.0, 0.0, 0.0, 1.0,
        );
        t *= m;
    }
    #[rustfmt::skip]
    let flange = Matrix4::new(
        1.0, 0.0, 0.0, 0.0,
        0.0, 1.0, 0.0, 0.0,
        0.0, 0.0, 1.0, 0.107,
        0.0, 0.0, 0.0, 1.0,
    );
    t * flange
}

fn configs() -> Vec<Vec<f64>> {
    let mut out = vec![
        vec![0.0; 7],
        vec![0.0, -0.785, 0.0, -2.356, 0.0, 1.571, 0.785],
    ];
    // deterministic pseudo-random configurations within the limits
    let mut s: u64 = 12345;
    for _ in 0..50 {
        out.push(
            panda()
                .limits
                .iter()
                .map(|l| {
                    s = s
                        .wrapping_mul(6364136223846793005)
                        .wrapping_add(1442695040888963407);
                    let u = (s >> 11) as f64 / (1u64 << 53) as f64;
                    l.lower + u * (l.upper - l.lower)
                })
                .collect(),
        );
    }
    out
}

#[test]
fn panda_flange_at_zero_is_the_published_pose() {
    let t = panda().forward_kinematics(&[0.0; 7]);
    // Franka: flange at (0.088, 0, 0.926), pointing down (rotation pi about x).
    assert!((t.translation.vector - Vector3::new(0.088, 0.0, 0.926)).norm() < 1e-12);
    let r = t.rotation.to_rotation_matrix();
    let expected = nalgebra::Matrix3::new(1.0, 0.0, 0.0, 0.0, -1.0, 0.0, 0.0, 0.0, -1.0);
    assert!((r.matrix() - expected).norm() < 1e-12);
}

#[test]
fn panda_matches_modified_dh_everywhere() {
    let chain = panda();
    for q in configs() {
        let ours = chain.forward_kinematics(&q).to_homogeneous();
        let dh = dh_flange(&q);
        assert!((ours - dh).norm() < 1e-9, "q = {q:?}: {ours} vs {dh}");
    }
}

#[test]
fn jacobian_matches_finite_differences() {
    let desc = RobotDescription::royal_panda();
    let chain = SerialChain::new(&desc, None, "hand_tip").unwrap();
    assert_eq!(chain.dof(), 10);
    let q = [0.3, -0.2, 0.7, 0.1, -0.5, 0.2, -1.9, 0.3, 1.4, 0.6];
    let (t0, jac) = chain.jacobian(&q);
    let h = 1e-6;
    for i in 0..10 {
        let mut qp = q;
        qp[i] += h;
        let t1 = chain.forward_kinematics(&qp);
        let dp = (t1.translation.vector - t0.translation.vector) / h;
        let dr = (t1.rotation * t0.rotation.inverse()).scaled_axis() / h;
        assert!(
            (dp - jac.fixed_view::<3, 1>(0, i)).norm() < 1e-5,
            "linear col {i}"
        );
        assert!(
            (dr - jac.fixed_view::<3, 1>(3, i)).norm() < 1e-5,
            "angular col {i}"
        );
    }
}

#[test]
fn base_joints_move_the_whole_arm() {
    let desc = RobotDescription::royal_panda();
    let chain = SerialChain::new(&desc, None, "panda_link0").unwrap();
    let t = chain.forward_kinematics(&[1.0, 2.0, std::f64::consts::FRAC_PI_2]);
    // mount (0.295, 0.005, 0.445) rotated by +90 deg about z, then shifted by (1, 2)
    assert!((t.translation.vector - Vector3::new(1.0 - 0.005, 2.0 + 0.295, 0.445)).norm() < 1e-12);
}

fn k_pose(urdf_path: &std::path::Path, tip: &str, q: &[f64]) -> Isometry3<f64> {
    let chain = k::Chain::<f64>::from_urdf_file(urdf_path).unwrap();
    let end = chain.find_link(tip).expect("tip link in k");
    let serial = k::SerialChain::from_end(end);
    serial.set_joint_positions_unchecked(q);
    let t = serial.end_transform();
    let tr = t.translation.vector;
    let r = t.rotation;
    Isometry3::from_parts(
        nalgebra::Translation3::new(tr.x, tr.y, tr.z),
        nalgebra::UnitQuaternion::from_quaternion(nalgebra::Quaternion::new(r.w, r.i, r.j, r.k)),
    )
}

#[test]
fn whole_royal_panda_matches_the_k_library() {
    let dir = std::env::temp_dir().join(format!("pathwise-k-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("royal_panda.urdf");
    std::fs::write(&path, ROYAL_PANDA_URDF).unwrap();
    let desc = RobotDescription::royal_panda();
    let chain = SerialChain::new(&desc, None, "hand_tip").unwrap();
    for arm in configs() {
        let mut q = vec![0.4, -1.1, 2.5];
        q.extend(arm);
        let ours = chain.forward_kinematics(&q);
        let theirs = k_pose(&path, "hand_tip", &q);
        let dp = (ours.translation.vector - theirs.translation.vector).norm();
        let dr = ours.rotation.angle_to(&theirs.rotation);
        assert!(dp < 1e-9 && dr < 1e-9, "q = {q:?}: dp {dp}, dr {dr}");
    }
    std::fs::remove_dir_all(dir).ok();
}

#[test]
fn a_bare_arm_on_the_generated_planar_base_matches_the_royal_panda() {
    let arm = RobotDescription::from_urdf_file(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../tests/fixtures/panda_arm.urdf"
    ))
    .unwrap();
    let mount = Isometry3::translation(0.295, 0.005, 0.445);
    let mobile = arm.on_planar_base(mount).unwrap();
    let generated = SerialChain::new(&mobile, None, "hand_tip").unwrap();
    let reference = SerialChain::new(&RobotDescription::royal_panda(), None, "hand_tip").unwrap();
    assert_eq!(generated.joint_names, reference.joint_names);
    for arm_q in configs() {
        let mut q = vec![-0.7, 1.3, -2.0];
        q.extend(arm_q);
        let a = generated.forward_kinematics(&q);
        let b = reference.forward_kinematics(&q);
        assert!((a.translation.vector - b.translation.vector).norm() < 1e-12);
        assert!(a.rotation.angle_to(&b.rotation) < 1e-9);
    }
    // a second base on top is refused, naming the clash
    let err = mobile.on_planar_base(mount).unwrap_err().to_string();
    assert!(err.contains("clashes"), "{err}");
}
