//! The whole RoyalPanda behind hwbridge: the fake Panda over FCI (`fake_fci`) and a fake
//! Ridgeback on ROS 2 (`fake_ridgeback`, its own DDS participant), with the real hwbridge,
//! tracker and plan tool as processes on the realtime clock. Each test has its own ROS 2
//! topics, so tests running in parallel do not hear each other.

use pathwise_tests::fake_fci::FakeFci;
use pathwise_tests::fake_ridgeback::FakeRidgeback;
use pathwise_tests::{f, test_env, TestEnv};
use std::sync::Arc;

const READY: [f64; 7] = [0.0, -0.785, 0.0, -2.356, 0.0, 1.571, 0.785];
/// Scripted amplitude as a fraction of each joint's velocity limit.
const AMPLITUDE: f64 = 0.15;

/// Unique topics for this test, and a configuration file naming them.
fn ros_config(env: &TestEnv, name: &str) -> (String, String, std::path::PathBuf) {
    let ns = format!("/pwtest{}{name}", std::process::id());
    let (cmd, odom) = (format!("{ns}/cmd_vel"), format!("{ns}/odom"));
    let cfg = env.path("hw.toml");
    std::fs::write(
        &cfg,
        format!(
            "[hardware]\nbase = \"ros2\"\nbase_cmd_vel_topic = \"{cmd}\"\n\
             base_odom_topic = \"{odom}\"\n"
        ),
    )
    .unwrap();
    (cmd, odom, cfg)
}

fn track(env: &TestEnv, arm: &FakeFci, cfg: &std::path::Path, seconds: &str) -> serde_json::Value {
    let cfg = cfg.to_str().unwrap();
    let amplitude = AMPLITUDE.to_string();
    let args = [
        "--seconds",
        seconds,
        "--config",
        cfg,
        "--amplitude",
        &amplitude,
        "--period",
        "4",
    ];
    env.sim_on_hardware("track", &arm.address(), &args, 60)
}

#[test]
fn the_tracker_drives_the_fake_base_over_ros2_and_the_fake_arm_over_fci() {
    let env = test_env!("hw-base");
    let (cmd, odom, cfg) = ros_config(&env, "track");
    let base = FakeRidgeback::start(&cmd, &odom, None, [0.0; 3]);
    let arm = FakeFci::start_with(READY, 250);
    let r = track(&env, &arm, &cfg, "5");
    let b = base.report();
    arm.report().assert_clean(&r["hwbridge"]);
    // 50 Hz of velocity commands over about 5 s
    assert!(b.commands > 150, "{} commands", b.commands);
    // every base joint moved with its scripted sine, in the fake base's world
    let limits = [1.0, 1.0, 1.5]; // base_x, base_y (m/s), base_yaw (rad/s): the URDF
    for k in 0..3 {
        let peak = b.history.iter().map(|h| h.1[k].abs()).fold(0.0, f64::max);
        let scripted = AMPLITUDE * limits[k];
        assert!(
            peak > 0.7 * scripted && peak < 1.3 * scripted,
            "base joint {k}: peak {peak}, scripted {scripted}"
        );
    }
    assert_eq!(r["task"]["tracked"], true, "{}", r["task"]);
    assert_eq!(f(&r, "hwbridge.dropped_base_commands"), 0.0);
    assert_eq!(r["success"], true, "{r}");
    // and the bridge's driver sent zero velocity as it stopped
    let stopped = base.report_once_stopped(std::time::Duration::from_secs(2));
    assert_eq!(stopped.last_command, [0.0; 3]);
}

#[test]
fn a_lost_base_driver_stops_the_bridge_which_exits_for_a_restart() {
    let env = test_env!("hw-base-lost");
    let (cmd, odom, cfg) = ros_config(&env, "lost");
    let base = Arc::new(FakeRidgeback::start(&cmd, &odom, None, [0.0; 3]));
    let arm = FakeFci::start_with(READY, 250);
    let puller = {
        let base = Arc::clone(&base);
        std::thread::spawn(move || {
            std::thread::sleep(std::time::Duration::from_millis(2500));
            base.pull_plug();
        })
    };
    let r = track(&env, &arm, &cfg, "8");
    puller.join().unwrap();
    let lost = r["hwbridge"]["hardware_lost"].as_str().unwrap_or_default();
    assert!(
        lost.contains("no odometry from the base"),
        "{}",
        r["hwbridge"]
    );
    assert_eq!(r["processes"][0]["exit_code"], 1, "{}", r["processes"]);
    // the arm's motion was ended cleanly (no reflex) and the tracker stopped
    assert_eq!(arm.report().reflex, None);
    assert!(arm.report().stop_moves >= 1);
    assert!(f(&r, "lowlevel.safe_stops") >= 1.0, "{}", r["lowlevel"]);
}

/// The reaching task's configuration (`config/kinematic.toml`) for the real robot: the arm
/// commanded by torque (hwbridge drives the Panda), the base over ROS 2 on `cmd`/`odom`.
fn reach_config(env: &TestEnv, cmd: &str, odom: &str, mocap: Option<&str>) -> std::path::PathBuf {
    let kinematic = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../config/kinematic.toml"
    ))
    .unwrap();
    // keep every section but [robot] and [tracker] (velocity-commanded arm, no PI gains)
    let kept: Vec<&str> = kinematic
        .split("\n[")
        .filter(|s| !s.starts_with("robot]") && !s.starts_with("tracker]"))
        .collect();
    let text = format!(
        "[robot]\nvelocity_joints = [\"base_x\", \"base_y\", \"base_yaw\"]\n\n[{}\n\n\
         [hardware]\nbase = \"ros2\"\nbase_cmd_vel_topic = \"{cmd}\"\nbase_odom_topic = \"{odom}\"\n{}",
        kept[1..].join("\n["),
        mocap
            .map(|m| format!("base_mocap_topic = \"{m}\"\n"))
            .unwrap_or_default()
    );
    let cfg = env.path("reach-hw.toml");
    std::fs::write(&cfg, text).unwrap();
    cfg
}

/// Runs `sim reach` through hwbridge against the fakes with `targets`, each allowed
/// `target_timeout` seconds (60 for them all); returns the report.
fn reach(
    env: &TestEnv,
    arm: &FakeFci,
    cfg: &std::path::Path,
    targets: &str,
    target_timeout: &str,
) -> serde_json::Value {
    let file = env.path("targets.toml");
    std::fs::write(&file, targets).unwrap();
    let (cfg, file) = (cfg.to_str().unwrap(), file.to_str().unwrap());
    let args = [
        "--config",
        cfg,
        "--targets",
        file,
        "--seconds",
        "60",
        "--target-timeout",
        target_timeout,
    ];
    let r = env.sim_on_hardware("reach", &arm.address(), &args, 120);
    arm.report().assert_clean(&r["hwbridge"]);
    r
}

#[test]
fn with_motion_capture_the_base_is_where_the_capture_sees_it_not_where_odometry_began() {
    let env = test_env!("hw-mocap");
    let ns = format!("/pwtest{}mocap", std::process::id());
    let (cmd, odom, mocap) = (
        format!("{ns}/cmd_vel"),
        format!("{ns}/odom"),
        format!("{ns}/pose"),
    );
    let cfg = reach_config(&env, &cmd, &odom, Some(&mocap));
    // the base really stands 0.8 m behind the origin; its odometry starts at zero there
    let base = FakeRidgeback::start(&cmd, &odom, Some(&mocap), [-0.8, 0.0, 0.0]);
    let arm = FakeFci::start_with(READY, 250);
    let target = [1.2, 0.0, 0.6];
    let r = reach(
        &env,
        &arm,
        &cfg,
        &format!("[[target]]\nposition = {target:?}\nrpy = [3.14159, 0.0, 0.0]\n"),
        // the 2 m drive's last centimetres and hundredths of a radian come slowly (cost
        // falling exponentially): 11.5-16.8 s on an idle machine, over 25 s beside another
        // stack on two cores
        "55",
    );
    assert_eq!(f(&r, "task.reached"), 1.0, "{}", r["task"]);
    // ground truth from the fake: the base drove to the arm's reach of the target (the
    // planner stands about 1.0 m off it, measured); trusting odometry it would have stopped
    // short: 1.58 m off, measured with the capture left out of the configuration
    let p = base.report().history.last().unwrap().0;
    let d = (target[0] - p[0]).hypot(target[1] - p[1]);
    assert!(d < 1.4, "base at {p:?}, {d:.2} m from the target");
}

#[test]
fn the_planner_reaches_two_targets_through_hwbridge_with_the_fake_robot() {
    let env = test_env!("hw-reach");
    let ns = format!("/pwtest{}reach", std::process::id());
    let (cmd, odom) = (format!("{ns}/cmd_vel"), format!("{ns}/odom"));
    let cfg = reach_config(&env, &cmd, &odom, None);
    let base = FakeRidgeback::start(&cmd, &odom, None, [0.0; 3]);
    let arm = FakeFci::start_with(READY, 250);
    // in front of the robot, then ahead of it (the base has to drive there)
    let r = reach(
        &env,
        &arm,
        &cfg,
        "[[target]]\nposition = [0.75, 0.20, 0.55]\nrpy = [3.14159, 0.0, 0.0]\n\n\
         [[target]]\nposition = [1.60, 0.60, 0.80]\nrpy = [3.14159, 0.0, 0.5]\n",
        "25",
    );
    // both targets reached: the second one only with the base driven over ROS 2
    assert_eq!(f(&r, "task.reached"), 2.0, "{}", r["task"]);
    let (x, y, _) = {
        let h = base.report().history;
        let p = h.last().unwrap().0;
        (p[0], p[1], p[2])
    };
    assert!(x.hypot(y) > 0.2, "the base moved {x:.2}, {y:.2}");
    assert_eq!(r["success"], true, "{}", r["task"]);
}

#[test]
fn the_door_angle_comes_from_motion_capture_of_its_handle() {
    let env = test_env!("hw-door-mocap");
    let topic = format!("/pwtest{}door/handle/pose", std::process::id());
    let cfg = env.path("door.toml");
    std::fs::write(
        &cfg,
        format!("[hardware]\nobject_mocap_topic = \"{topic}\"\n"),
    )
    .unwrap();
    // the default object (the door): opened to 0.6 rad over 1 s, then held there
    let _mocap = pathwise_tests::fake_mocap::FakeMocap::start(
        &topic,
        pathwise_shared::config::ObjectConfig::default(),
        |t| 0.6 * t.min(1.0),
    );
    let arm = FakeFci::start_with(READY, 250);
    let args = [
        "--seconds",
        "3",
        "--config",
        cfg.to_str().unwrap(),
        "--joints",
        "3,4,5,6,7,8,9",
    ];
    let r = env.sim_on_hardware("track", &arm.address(), &args, 60);
    let door = f(&r, "hwbridge.object_final");
    assert!((door - 0.6).abs() < 1e-6, "door at {door} rad");
    assert!(
        f(&r, "hwbridge.stale_object_states") < 100.0,
        "{}",
        r["hwbridge"]
    );
    assert_eq!(r["success"], true, "{}", r["hwbridge"]);
}

#[test]
fn a_person_from_motion_capture_is_published_as_a_moving_obstacle_beside_a_table() {
    let env = test_env!("hw-obstacles");
    let topic = format!("/pwtest{}obstacles/person/pose", std::process::id());
    let cfg = env.path("obstacles.toml");
    std::fs::write(
        &cfg,
        format!(
            "[[scene.obstacle]]\nname = \"table\"\nsize = [0.8, 1.2, 0.72]\n\
             position = [2.0, 0.0, 0.36]\n\n\
             [[scene.obstacle]]\nname = \"person\"\nshape = \"capsule\"\nradius = 0.15\n\
             height = 1.8\nposition = [1.5, 0.0, 0.9]\nmocap_topic = \"{topic}\"\n"
        ),
    )
    .unwrap();
    // walking along y at 0.5 m/s, 1.5 m in front of the robot
    let _mocap =
        pathwise_tests::fake_mocap::FakeMocap::start_path(&topic, |t| [1.5, -1.0 + 0.5 * t, 0.9]);
    let arm = FakeFci::start_with(READY, 250);
    let args = [
        "--seconds",
        "3",
        "--config",
        cfg.to_str().unwrap(),
        "--joints",
        "3,4,5,6,7,8,9",
    ];
    let r = env.sim_on_hardware("track", &arm.address(), &args, 60);
    let hw = &r["hwbridge"];
    // every tenth cycle of the bridge (which runs on the realtime clock: how many cycles
    // 3 s holds depends on the machine's load, 2072 seen on a loaded one)
    let (messages, cycles) = (
        f(&r, "hwbridge.obstacle_messages"),
        f(&r, "hwbridge.cycles"),
    );
    assert!(cycles > 1000.0, "{hw}");
    assert_eq!(messages, (cycles / 10.0).ceil(), "{hw}");
    let obstacles = hw["obstacles"].as_array().unwrap();
    let table = &obstacles[0];
    assert_eq!(table["name"], "table");
    assert_eq!(table["published"], true);
    assert_eq!(table["position"], serde_json::json!([2.0, 0.0, 0.36]));
    let person = &obstacles[1];
    assert_eq!(person["tracked"], true, "{person}");
    assert_eq!(person["published"], true, "{person}");
    let p: Vec<f64> = serde_json::from_value(person["position"].clone()).unwrap();
    let v: Vec<f64> = serde_json::from_value(person["velocity"].clone()).unwrap();
    // where the capture saw it (carried back at most a poll period along its velocity)
    assert!(
        (p[0] - 1.5).abs() < 1e-9 && (p[2] - 0.9).abs() < 1e-9,
        "{person}"
    );
    assert!(p[1] > -1.0 && p[1] < 2.0, "{person}");
    // the filtered velocity of its poses
    assert!(v[0].abs() < 0.02 && v[2].abs() < 0.02, "{person}");
    assert!((v[1] - 0.5).abs() < 0.1, "{person}");
    assert_eq!(r["success"], true, "{hw}");
}
