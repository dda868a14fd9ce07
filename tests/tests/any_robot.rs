//! Arms no code of pathwise was written for, from the URDFs their vendors' ROS packages
//! publish (`tests/fixtures/robots`: a Universal Robots UR5 with a `world` root, hyphenated
//! joint names and `package://` meshes; a Kinova Jaco j2s6s200 with continuous joints and a
//! two-finger gripper; a Rethink Baxter, whose left arm has 7 joints and primitive collision
//! shapes). Each loads, `pathwise robot init` gives a configuration that validates, and
//! `pathwise sim reach --urdf` reaches targets inside the arm's workspace and reports those
//! outside it as unreachable, on a fixed stand and on a generated base, in the kinematic and
//! the dynamic world.

use pathwise_shared::config::PathwiseConfig;
use pathwise_tests::{f, test_env, TestEnv};
use std::time::Duration;

fn fixture(path: &str) -> String {
    format!("{}/fixtures/robots/{path}", env!("CARGO_MANIFEST_DIR"))
}

/// (URDF, tool link, arm joints).
const ARMS: [(&str, &str, usize); 3] = [
    ("ur5/ur5_robot.urdf", "tool0", 6),
    ("kinova_j2s6s200/kinova.urdf", "j2s6s200_end_effector", 6),
    ("baxter/baxter.urdf", "left_gripper", 7),
];

fn write_targets(env: &TestEnv, targets: &[([f64; 3], f64)]) -> String {
    let mut text = String::new();
    for (p, yaw) in targets {
        text += &format!(
            "[[target]]\nposition = [{}, {}, {}]\nrpy = [3.14159, 0.0, {yaw}]\n",
            p[0], p[1], p[2]
        );
    }
    let path = env.path("targets.toml");
    std::fs::write(&path, text).unwrap();
    path.to_str().unwrap().to_string()
}

/// Runs `sim reach --urdf` and checks every target against `reachable` (reached within the
/// task's tolerances) or not (reported unreachable), and that no joint left its limits.
fn reach(
    name: &str,
    urdf: &str,
    extra: &[&str],
    targets: &[([f64; 3], f64)],
    reachable: &[bool],
) -> serde_json::Value {
    let env = test_env!(name);
    let targets_file = write_targets(&env, targets);
    let urdf = fixture(urdf);
    let mut args = vec!["reach", "--urdf", &urdf, "--targets", &targets_file];
    args.extend_from_slice(extra);
    let (out, r) = env.sim(&args, 240);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(
        out.status.success(),
        "sim reach {extra:?} failed:\n{stderr}"
    );
    let results = r["task"]["targets"].as_array().unwrap();
    assert_eq!(results.len(), reachable.len());
    for (i, (t, ok)) in results.iter().zip(reachable).enumerate() {
        if *ok {
            assert_eq!(t["reached"], true, "{name}: target {i}: {t}");
            assert!(f(t, "position_error_m") < 0.025, "{name}: target {i}: {t}");
        } else {
            assert_eq!(t["unreachable"], true, "{name}: target {i}: {t}");
            assert_eq!(t["reached"], false, "{name}: target {i}: {t}");
        }
    }
    assert!(f(&r, "lowlevel.max_velocity_ratio") <= 1.0, "{name}");
    assert_eq!(f(&r, "lowlevel.rejected_plans"), 0.0, "{name}");
    assert_eq!(r["ipc"]["leftover_services"], serde_json::json!([]));
    // the configuration the run used is written beside its report, complete
    let written = std::fs::read_dir(&env.dir)
        .unwrap()
        .filter_map(|e| e.ok())
        .map(|e| e.path().join("robot.toml"))
        .find(|p| p.exists())
        .or_else(|| Some(env.path("robot.toml")).filter(|p| p.exists()))
        .expect("robot.toml beside the report");
    PathwiseConfig::load(Some(&written)).unwrap();
    r
}

#[test]
fn robot_init_gives_a_configuration_that_validates_for_every_arm_base_and_world() {
    let env = test_env!("robotinit");
    for (urdf, tip, arm_dof) in ARMS {
        for base in ["fixed", "holonomic", "differential"] {
            for world in ["physics", "kinematic"] {
                let out_file = env.path("robot.toml");
                let path = fixture(urdf);
                let out = env.run(
                    &[
                        "robot",
                        "init",
                        &path,
                        "--tip",
                        tip,
                        "--base",
                        base,
                        "--world",
                        world,
                        "--output",
                        out_file.to_str().unwrap(),
                    ],
                    Duration::from_secs(30),
                );
                let ctx = format!("{urdf} {base} {world}");
                assert!(
                    out.status.success(),
                    "{ctx}: {}",
                    String::from_utf8_lossy(&out.stderr)
                );
                let text = std::fs::read_to_string(&out_file).unwrap();
                // every key has its documentation above it
                let lines: Vec<&str> = text.lines().collect();
                for (i, l) in lines.iter().enumerate() {
                    if l.contains(" = ") && !l.starts_with('#') {
                        assert!(lines[i - 1].starts_with('#'), "{ctx}: no comment above {l}");
                    }
                }
                let cfg = PathwiseConfig::load(Some(&out_file)).unwrap();
                let layout = cfg.robot_layout(&out_file).unwrap();
                let n_base = if base == "fixed" { 0 } else { 3 };
                assert_eq!(layout.arm.dof(), arm_dof, "{ctx}");
                assert_eq!(layout.chain.dof(), arm_dof + n_base, "{ctx}");
                assert_eq!(layout.chain.tip, tip, "{ctx}");
                let inputs = cfg.robot.base.inputs() + arm_dof;
                cfg.planner.validate(&out_file, inputs).unwrap();
                assert_eq!(cfg.planner.sigma.len(), inputs, "{ctx}");
                assert_eq!(cfg.robot.start_q.len(), arm_dof + n_base, "{ctx}");
                assert!(layout.chain.within_limits(&cfg.robot.start_q), "{ctx}");
                let velocity = if world == "kinematic" {
                    arm_dof + n_base
                } else {
                    n_base
                };
                assert_eq!(cfg.robot.velocity_joints.len(), velocity, "{ctx}");
                assert_eq!(cfg.tracker.kp.len(), arm_dof + n_base - velocity, "{ctx}");
                // each arm joint's input is bounded by its URDF velocity limit
                for (i, l) in layout.arm.limits.iter().enumerate() {
                    let hi = cfg.planner.input_max[cfg.robot.base.inputs() + i];
                    assert!(hi > 0.0 && hi <= l.velocity, "{ctx}: input {i}");
                }
            }
        }
    }
}

/// Inside a UR5's reach from its base, and one 1.8 m away.
const STAND_TARGETS: [([f64; 3], f64); 4] = [
    ([0.45, 0.2, 0.3], 0.0),
    ([0.3, -0.4, 0.2], -1.0),
    ([1.8, 0.0, 0.5], 0.0),
    ([-0.2, 0.45, 0.45], 2.0),
];

#[test]
fn a_ur5_on_a_fixed_stand_reaches_in_the_kinematic_world_and_reports_the_far_target() {
    reach(
        "ur5stand",
        "ur5/ur5_robot.urdf",
        &["--tip", "tool0", "--base", "fixed"],
        &STAND_TARGETS,
        &[true, true, false, true],
    );
}

/// Around a mobile base at the origin facing +x: in front, to the left, behind; clear of the
/// physics world's door (hinge 1.3 m ahead).
const MOBILE_TARGETS: [([f64; 3], f64); 3] = [
    ([0.6, 0.3, 0.6], 0.0),
    ([0.2, 1.2, 0.7], 1.6),
    ([-0.9, 0.3, 0.6], 3.0),
];

#[test]
fn a_kinova_arm_on_a_generated_differential_base_reaches_in_the_kinematic_world() {
    reach(
        "kinovabase",
        "kinova_j2s6s200/kinova.urdf",
        &[],
        &MOBILE_TARGETS,
        &[true, true, true],
    );
}

#[test]
fn baxters_left_arm_on_a_fixed_stand_reaches_in_the_dynamic_world() {
    let r = reach(
        "baxterstand",
        "baxter/baxter.urdf",
        &[
            "--tip",
            "left_gripper",
            "--base",
            "fixed",
            "--world",
            "physics",
        ],
        &[
            ([0.7, 0.5, 0.2], 0.0),
            ([0.6, 0.8, 0.0], 0.8),
            ([2.5, 0.0, 0.0], 0.0),
        ],
        &[true, true, false],
    );
    assert_eq!(f(&r, "simbridge.max_position_limit_violation"), 0.0);
    assert!(f(&r, "simbridge.max_measured_velocity_ratio") <= 1.0);
}

#[test]
fn a_ur5_on_a_generated_holonomic_base_reaches_in_the_dynamic_world() {
    let r = reach(
        "ur5base",
        "ur5/ur5_robot.urdf",
        &[
            "--tip",
            "tool0",
            "--base",
            "holonomic",
            "--world",
            "physics",
        ],
        &MOBILE_TARGETS,
        &[true, true, true],
    );
    assert_eq!(f(&r, "simbridge.max_position_limit_violation"), 0.0);
    assert!(f(&r, "simbridge.max_measured_velocity_ratio") <= 1.0);
}

#[test]
fn the_dynamic_world_and_the_tracker_follow_another_arms_description() {
    let env = test_env!("baxtertrack");
    let cfg = env.path("baxter.toml");
    let urdf = fixture("baxter/baxter.urdf");
    let out = env.run(
        &[
            "robot",
            "init",
            &urdf,
            "--tip",
            "left_gripper",
            "--base",
            "fixed",
            "--output",
            cfg.to_str().unwrap(),
        ],
        Duration::from_secs(30),
    );
    assert!(out.status.success());
    let (out, r) = env.sim(&["track", "--config", cfg.to_str().unwrap()], 120);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "{stderr}");
    // the multibody of Baxter's left arm, under the derived gains, tracks the plans
    let joints = r["task"]["joints"].as_array().unwrap();
    assert_eq!(joints.len(), 7);
    assert_eq!(joints[0], "left_s0");
    assert_eq!(r["task"]["tracked"], true, "{}", r["task"]);
    assert_eq!(f(&r, "task.max_position_limit_violation"), 0.0);
    assert!(f(&r, "lowlevel.max_velocity_ratio") <= 1.0);
}

fn refused(env: &TestEnv, args: &[&str], needles: &[&str]) {
    let out = env.run(args, Duration::from_secs(60));
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{args:?}: {stderr}");
    for n in needles {
        assert!(stderr.contains(n), "{args:?}: '{n}' not in: {stderr}");
    }
}

#[test]
fn a_description_the_model_cannot_drive_is_refused_with_the_file_the_joint_and_what_is_allowed() {
    let env = test_env!("badrobot");
    let ur5 = fixture("ur5/ur5_robot.urdf");
    // a tip that is not a link
    refused(
        &env,
        &["robot", "init", &ur5, "--tip", "tool9"],
        &["ur5_robot.urdf", "tool9", "robot.tip_link", "tool0"],
    );
    let link = |name: &str| {
        format!(
            "<link name=\"{name}\"><inertial><mass value=\"1\"/><inertia ixx=\"0.01\" ixy=\"0\" \
             ixz=\"0\" iyy=\"0.01\" iyz=\"0\" izz=\"0.01\"/></inertial></link>"
        )
    };
    let urdf = |joints: &str, links: &[&str]| {
        let body: String = links.iter().map(|l| link(l)).collect();
        format!("<robot name=\"bad\">{body}{joints}</robot>")
    };
    let write = |name: &str, text: String| {
        let p = env.path(name);
        std::fs::write(&p, text).unwrap();
        p.to_str().unwrap().to_string()
    };
    let revolute = "<joint name=\"j1\" type=\"revolute\"><parent link=\"a\"/><child link=\"b\"/>\
                    <axis xyz=\"0 0 1\"/><limit lower=\"-1\" upper=\"1\" velocity=\"1\" effort=\"10\"/></joint>";
    // a floating joint between the root and the tool
    let floating = write(
        "floating.urdf",
        urdf(
            &format!(
                "<joint name=\"free-flyer\" type=\"floating\"><parent link=\"root\"/><child link=\"a\"/></joint>{revolute}"
            ),
            &["root", "a", "b"],
        ),
    );
    refused(
        &env,
        &["robot", "init", &floating, "--tip", "b", "--base", "fixed"],
        &["floating.urdf", "'free-flyer'", "floating", "allowed"],
    );
    // a continuous joint without a velocity limit
    let unlimited = write(
        "unlimited.urdf",
        urdf(
            &format!(
                "{revolute}<joint name=\"wrist\" type=\"continuous\"><parent link=\"b\"/><child link=\"c\"/><axis xyz=\"0 0 1\"/></joint>"
            ),
            &["a", "b", "c"],
        ),
    );
    refused(
        &env,
        &["robot", "init", &unlimited, "--tip", "c", "--base", "fixed"],
        &["unlimited.urdf", "'wrist'", "limit.velocity", "allowed"],
    );
    // a torque-driven joint without an effort limit, in the dynamic world
    let no_effort = write(
        "no_effort.urdf",
        urdf(
            "<joint name=\"j1\" type=\"revolute\"><parent link=\"a\"/><child link=\"b\"/>\
             <axis xyz=\"0 0 1\"/><limit lower=\"-1\" upper=\"1\" velocity=\"1\" effort=\"0\"/></joint>",
            &["a", "b"],
        ),
    );
    refused(
        &env,
        &["robot", "init", &no_effort, "--tip", "b", "--base", "fixed"],
        &["no_effort.urdf", "'j1'", "limit.effort", "allowed"],
    );
    // two roots: no path from the root to the tool
    let forest = write("forest.urdf", urdf(revolute, &["a", "b", "stray"]));
    refused(
        &env,
        &["robot", "init", &forest, "--tip", "b", "--base", "fixed"],
        &["forest.urdf", "root"],
    );
    // a fixed stand for a description that carries its own planar base
    refused(
        &env,
        &["sim", "reach", "--base", "fixed", "--prefix", &env.prefix],
        &["robot.base", "fixed", "base_x"],
    );
    // an unknown base kind
    refused(
        &env,
        &["robot", "init", &ur5, "--base", "wheeled"],
        &["wheeled", "fixed, holonomic, differential"],
    );
}
