//! An obstacle only ROS 2 knows about, avoided in the simulated world: a test node publishes
//! a body's pose (`geometry_msgs/PoseStamped`, as motion capture or a perception node would)
//! where the second of two reach targets lies; `pathwise ros2 --obstacles FILE` tracks it and
//! publishes it for the planner on `<prefix>/external_obstacles`, and the planner, merging it
//! with the bridge's (empty) scene, keeps the hand out of it: the first target is reached,
//! the second is not, the hand held off it by more than the body's radius.

use pathwise_tests::fake_mocap::FakeMocap;
use pathwise_tests::{f, test_env};
use std::process::{Child, Stdio};

const KINEMATIC_TOML: &str = include_str!("../../config/kinematic.toml");

/// The second target's position, and the tracked sphere's centre.
const HIDDEN: [f64; 3] = [0.75, 0.2, 0.55];
/// The sphere's radius (m).
const RADIUS: f64 = 0.15;

struct Kill(Child);

impl Drop for Kill {
    fn drop(&mut self) {
        // SAFETY: a pid we spawned and have not reaped.
        unsafe { libc::kill(self.0.id() as i32, libc::SIGTERM) };
        let _ = self.0.wait();
    }
}

#[test]
fn a_body_seen_only_on_ros2_keeps_the_hand_off_the_target_inside_it() {
    let env = test_env!("ros2-obstacles");
    let topic = format!("/pwtest{}ros2obstacles/ball/pose", std::process::id());
    let _mocap = FakeMocap::start_path(&topic, |_| HIDDEN);
    let obstacles = env.path("ros2_obstacles.toml");
    std::fs::write(
        &obstacles,
        format!(
            "[[obstacle]]\nname = \"ball\"\nshape = \"sphere\"\nradius = {RADIUS}\n\
             position = [0.0, 0.0, 0.0]\nmocap_topic = \"{topic}\"\n"
        ),
    )
    .unwrap();
    let cfg = env.path("kinematic.toml");
    std::fs::write(&cfg, KINEMATIC_TOML).unwrap();
    let targets = env.path("targets.toml");
    std::fs::write(
        &targets,
        format!(
            "[[target]]\nposition = [0.6, -0.4, 0.5]\nrpy = [3.141592653589793, 0.0, 0.0]\n\n\
             [[target]]\nposition = {HIDDEN:?}\nrpy = [3.141592653589793, 0.0, 0.0]\n"
        ),
    )
    .unwrap();
    let ns = format!("/pwtest_obstacles_{}", std::process::id());
    let log = std::fs::File::create(env.path("ros2.log")).unwrap();
    let _ros2 = Kill(
        env.command(&[
            "ros2",
            "--namespace",
            &ns,
            "--config",
            cfg.to_str().unwrap(),
            "--obstacles",
            obstacles.to_str().unwrap(),
        ])
        .stdout(Stdio::null())
        .stderr(log)
        .spawn()
        .unwrap(),
    );
    let (_, r) = env.sim(
        &[
            "reach",
            "--targets",
            targets.to_str().unwrap(),
            "--target-timeout",
            "8",
            "--config",
            cfg.to_str().unwrap(),
        ],
        300,
    );
    let ros2_log = std::fs::read_to_string(env.path("ros2.log")).unwrap_or_default();
    let t = &r["task"]["targets"];
    assert_eq!(t[0]["reached"], true, "{}\n{ros2_log}", r["task"]);
    assert_eq!(t[1]["reached"], false, "{}\n{ros2_log}", r["task"]);
    let off = t[1]["position_error_m"].as_f64().unwrap();
    assert!(
        off > RADIUS,
        "the hand {off} m from the ball's centre\n{ros2_log}"
    );
    assert_eq!(f(&r, "planner.obstacles_rejected"), 0.0);
    assert_eq!(f(&r, "planner.obstacles_full_merges"), 0.0);
    // the log says what pathwise does, in plain text, not every DDS socket and match
    assert!(
        ros2_log.contains("ros2: obstacles for the planner"),
        "{ros2_log}"
    );
    assert!(
        !ros2_log.contains("rustdds") && !ros2_log.contains('\u{1b}'),
        "{ros2_log}"
    );
}
