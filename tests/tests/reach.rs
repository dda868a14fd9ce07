//! The planner in the loop: controller, tracker and bridge as separate processes on the
//! simulated clock; the end effector of the kinematic mobile manipulator visits six targets
//! around the robot (ahead, right, behind, left), each within 2 cm and 0.05 rad.

use pathwise_tests::{f, test_env};

#[test]
fn the_end_effector_visits_targets_all_around_the_robot() {
    let env = test_env!("reach");
    let (out, r) = env.sim(&["reach", "--seconds", "90"], 400);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "sim reach failed:\n{stderr}");
    assert_eq!(r["command"], "sim reach");
    assert_eq!(r["success"], true);
    let targets = r["task"]["targets"].as_array().unwrap();
    assert!(targets.len() >= 5);
    for (i, t) in targets.iter().enumerate() {
        assert_eq!(t["reached"], true, "target {i}: {t}");
        assert!(f(t, "position_error_m") < 0.02, "target {i}");
        assert!(f(t, "orientation_error_rad") < 0.05, "target {i}");
        assert!(f(t, "time_s") > 0.0);
    }
    // one target is behind the robot: it had to turn around
    assert!(targets
        .iter()
        .any(|t| t["position"][0].as_f64().unwrap() < -0.5));
    assert!(f(&r, "lowlevel.max_velocity_ratio") <= 1.0);
    assert_eq!(f(&r, "lowlevel.rejected_plans"), 0.0);
    assert!(f(&r, "planner.iterations") > 100.0);
    assert_eq!(f(&r, "planner.rollouts"), 200.0);
    assert_eq!(r["ipc"]["leftover_services"], serde_json::json!([]));
    for p in r["processes"].as_array().unwrap() {
        assert_eq!(p["exit_code"], 0, "{p}");
    }
}

#[test]
fn a_target_out_of_reach_is_reported_not_chased() {
    let env = test_env!("unreachable");
    let targets = env.path("targets.toml");
    std::fs::write(
        &targets,
        "[[target]]\nposition = [0.7, 0.0, 3.0]\nrpy = [3.14159, 0.0, 0.0]\n\
         [[target]]\nposition = [0.75, 0.2, 0.55]\nrpy = [3.14159, 0.0, 0.0]\n",
    )
    .unwrap();
    let (out, r) = env.sim(
        &[
            "reach",
            "--targets",
            targets.to_str().unwrap(),
            "--seconds",
            "40",
        ],
        200,
    );
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let t = r["task"]["targets"].as_array().unwrap();
    assert_eq!(t[0]["unreachable"], true);
    assert_eq!(t[0]["reached"], false);
    assert_eq!(t[1]["reached"], true, "the next target is still served");
    assert!(
        f(&r, "task.sequence_done_s") < 30.0,
        "not chased until a timeout"
    );
}

#[test]
fn a_bare_arm_urdf_made_elsewhere_reaches_on_a_generated_base() {
    let env = test_env!("barearm");
    let fixtures = concat!(env!("CARGO_MANIFEST_DIR"), "/fixtures");
    let base = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../config/kinematic.toml"
    ))
    .unwrap();
    let cfg = base.replacen(
        "[robot]\n",
        &format!("[robot]\nurdf = \"{fixtures}/panda_arm.urdf\"\n"),
        1,
    );
    let cfg_path = env.path("bare_arm.toml");
    std::fs::write(&cfg_path, cfg).unwrap();
    let targets = env.path("targets.toml");
    std::fs::write(
        &targets,
        "[[target]]\nposition = [0.75, 0.2, 0.55]\nrpy = [3.14159, 0.0, 0.0]\n\
         [[target]]\nposition = [1.6, -0.6, 0.8]\nrpy = [3.14159, 0.0, -0.5]\n",
    )
    .unwrap();
    let (out, r) = env.sim(
        &[
            "reach",
            "--config",
            cfg_path.to_str().unwrap(),
            "--targets",
            targets.to_str().unwrap(),
            "--seconds",
            "40",
        ],
        200,
    );
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    for t in r["task"]["targets"].as_array().unwrap() {
        assert_eq!(t["reached"], true, "{t}");
    }
}
