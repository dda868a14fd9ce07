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
    let address = arm.address();
    let (out, r) = env.sim(
        &[
            "track",
            "--clock",
            "realtime",
            "--seconds",
            seconds,
            "--hwbridge",
            &address,
            "--config",
            cfg.to_str().unwrap(),
            "--amplitude",
            &AMPLITUDE.to_string(),
            "--period",
            "4",
        ],
        60,
    );
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(r["command"], "sim track", "{stderr}");
    r
}

#[test]
fn the_tracker_drives_the_fake_base_over_ros2_and_the_fake_arm_over_fci() {
    let env = test_env!("hw-base");
    let (cmd, odom, cfg) = ros_config(&env, "track");
    let base = FakeRidgeback::start(&cmd, &odom, None, [0.0; 3]);
    let arm = FakeFci::start_with(READY, 250);
    let r = track(&env, &arm, &cfg, "5");
    let b = base.report();
    let a = arm.report();
    assert_eq!(a.reflex, None, "{}", r["hwbridge"]);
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
    assert_eq!(base.report().last_command, [0.0; 3]);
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
