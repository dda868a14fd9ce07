//! `pathwise robot inspect` on a description made elsewhere: hyphenated package names, mesh
//! collisions that are not loaded, continuous joints; the tip pose is checked against a pose
//! computed by hand.

use pathwise_tests::test_env;
use std::time::Duration;

const FOREIGN: &str = r#"<?xml version="1.0"?>
<robot name="two-link-arm">
  <link name="base_link">
    <collision><geometry><mesh filename="package://my-robot-description/meshes/base.stl"/></geometry></collision>
  </link>
  <link name="upper"/>
  <link name="fore"><visual><geometry><mesh filename="package://my-robot-description/meshes/fore.dae" scale="1 1 1"/></geometry></visual></link>
  <link name="tool"/>
  <joint name="shoulder" type="continuous">
    <parent link="base_link"/><child link="upper"/>
    <origin xyz="0 0 0.5" rpy="0 0 0"/><axis xyz="0 0 1"/>
  </joint>
  <joint name="elbow" type="revolute">
    <parent link="upper"/><child link="fore"/>
    <origin xyz="0.4 0 0" rpy="0 0 0"/><axis xyz="0 1 0"/>
    <limit lower="-2" upper="2" velocity="3" effort="20"/>
  </joint>
  <joint name="tool_joint" type="fixed">
    <parent link="fore"/><child link="tool"/><origin xyz="0.3 0 0" rpy="0 0 0"/>
  </joint>
</robot>
"#;

#[test]
fn inspects_a_foreign_description_and_computes_its_tip_pose() {
    let env = test_env!("inspect");
    let urdf = env.path("two-link.urdf");
    std::fs::write(&urdf, FOREIGN).unwrap();
    // negative values as they are written (`--q -0.7,-0.4`, no `=`)
    let (a, b) = (-0.7f64, -0.4f64);
    let q = format!("{a},{b}");
    let o = env.run(
        &[
            "robot",
            "inspect",
            urdf.to_str().unwrap(),
            "--tip",
            "tool",
            "--q",
            &q,
            "--json",
        ],
        Duration::from_secs(60),
    );
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(v["chain_joints"], serde_json::json!(["shoulder", "elbow"]));
    assert_eq!(v["mesh_collisions_not_loaded"], 1);
    let joints = v["joints"].as_array().unwrap();
    assert_eq!(joints[0]["type"], "continuous");
    assert_eq!(joints[1]["upper"], 2.0);
    // by hand: shoulder yaw a, elbow pitch b (about y: x' = cos b, z' = -sin b)
    let reach = 0.4 + 0.3 * b.cos();
    let expected = [reach * a.cos(), reach * a.sin(), 0.5 - 0.3 * b.sin()];
    let p = v["tip_pose"]["position"].as_array().unwrap();
    for i in 0..3 {
        assert!(
            (p[i].as_f64().unwrap() - expected[i]).abs() < 1e-12,
            "{p:?} vs {expected:?}"
        );
    }
    // orientation: Rz(a) Ry(b) as a quaternion (x y z w)
    let (ca, sa, cb, sb) = (
        (a / 2.0).cos(),
        (a / 2.0).sin(),
        (b / 2.0).cos(),
        (b / 2.0).sin(),
    );
    let expected_q = [-sa * sb, ca * sb, sa * cb, ca * cb];
    let qv = v["tip_pose"]["quaternion_xyzw"].as_array().unwrap();
    let dot: f64 = (0..4)
        .map(|i| qv[i].as_f64().unwrap() * expected_q[i])
        .sum();
    assert!((dot.abs() - 1.0).abs() < 1e-12, "{qv:?} vs {expected_q:?}");
}
