//! The stack seen from ROS 2: the real processes (simbridge on the realtime clock, tracker,
//! planner) and `pathwise ros2`, and a test node on its own DDS participant that sends a
//! `geometry_msgs/PoseStamped` goal and reads `/joint_states`, `/tf` and `/diagnostics`: the
//! goal is reached in the simulated world, the joint states are the stack's, the transforms
//! compose to the tip pose the model gives for them, the diagnostics say every process is up,
//! and a goal in an unknown frame is refused and counted there, never planned.

use nalgebra::{Isometry3, Quaternion as NQuaternion, Translation3, UnitQuaternion};
use pathwise::ros2::messages::{
    pose_stamped as goal, DiagnosticArray, JointState, PoseStamped, TfMessage,
};
use pathwise_hwbridge::hardware::ros2_node::{node, topic};
use pathwise_shared::config::PathwiseConfig;
use pathwise_shared::ipc;
use pathwise_shared::services::ServiceNames;
use pathwise_shared::RobotState;
use pathwise_tests::test_env;
use std::collections::HashMap;
use std::process::{Child, Stdio};
use std::time::{Duration, Instant};

struct Procs(Vec<Child>);

impl Drop for Procs {
    fn drop(&mut self) {
        for c in self.0.iter_mut().rev() {
            // SAFETY: a pid we spawned and have not reaped.
            unsafe { libc::kill(c.id() as i32, libc::SIGTERM) };
        }
        for c in self.0.iter_mut() {
            let _ = c.wait();
        }
    }
}

#[test]
fn a_ros2_goal_is_reached_and_joint_states_tf_and_diagnostics_agree_with_the_stack() {
    let env = test_env!("ros2");
    let ns = format!("/pwtest_{}", std::process::id());
    let spawn = |args: &[&str], log: &str| {
        let file = std::fs::File::create(env.path(log)).unwrap();
        env.command(args)
            .stdout(Stdio::null())
            .stderr(file)
            .spawn()
            .unwrap()
    };
    let mut procs = Procs(Vec::new());
    procs
        .0
        .push(spawn(&["simbridge", "--clock", "realtime"], "bridge.log"));
    procs
        .0
        .push(spawn(&["lowlevel", "--clock", "realtime"], "lowlevel.log"));
    procs.0.push(spawn(
        &["controller", "--clock", "realtime"],
        "controller.log",
    ));
    procs
        .0
        .push(spawn(&["ros2", "--namespace", &ns], "ros2.log"));

    let (_ctx, mut ros) = node("pathwise_test_client").unwrap();
    let t = |name: &str| format!("{ns}/{name}");
    let js_t = topic(
        &mut ros,
        &t("joint_states"),
        "sensor_msgs",
        "JointState",
        false,
    )
    .unwrap();
    let tf_t = topic(&mut ros, &t("tf"), "tf2_msgs", "TFMessage", false).unwrap();
    let diag_t = topic(
        &mut ros,
        &t("diagnostics"),
        "diagnostic_msgs",
        "DiagnosticArray",
        false,
    )
    .unwrap();
    let goal_t = topic(
        &mut ros,
        &t("goal_pose"),
        "geometry_msgs",
        "PoseStamped",
        true,
    )
    .unwrap();
    let js_sub = ros.create_subscription::<JointState>(&js_t, None).unwrap();
    let tf_sub = ros.create_subscription::<TfMessage>(&tf_t, None).unwrap();
    let diag_sub = ros
        .create_subscription::<DiagnosticArray>(&diag_t, None)
        .unwrap();
    let goal_pub = ros.create_publisher::<PoseStamped>(&goal_t, None).unwrap();

    let cfg = PathwiseConfig::default();
    let desc = cfg.robot_description().unwrap();
    let chain = cfg.robot_chain(&desc).unwrap();
    let iox = ipc::node("ros2-test").unwrap();
    let state_sub =
        ipc::latest_subscriber::<RobotState>(&iox, &ServiceNames::new(&env.prefix).state())
            .unwrap();

    // discovery: joint states arrive
    let until = Instant::now() + Duration::from_secs(60);
    let mut joint_states = None;
    while joint_states.is_none() {
        assert!(
            Instant::now() < until,
            "no /joint_states from pathwise ros2"
        );
        if let Ok(Some((m, _))) = js_sub.take() {
            joint_states = Some(m);
        }
        std::thread::sleep(Duration::from_millis(10));
    }
    let js = joint_states.unwrap();
    assert_eq!(js.name, chain.joint_names);

    // a goal ahead of the hand, pointing down, as RViz's goal tool sends it (in the world)
    let target = [0.8, 0.2, 0.7];
    let down = UnitQuaternion::from_euler_angles(std::f64::consts::PI, 0.0, 0.0);
    let q = [down.i, down.j, down.k, down.w];
    let mut diag_latest: HashMap<String, (u8, String, HashMap<String, String>)> = HashMap::new();
    let read_diag = |into: &mut HashMap<String, (u8, String, HashMap<String, String>)>| {
        while let Ok(Some((m, _))) = diag_sub.take() {
            for s in m.status {
                let values = s.values.into_iter().map(|kv| (kv.key, kv.value)).collect();
                into.insert(s.name, (s.level, s.message, values));
            }
        }
    };
    let until = Instant::now() + Duration::from_secs(90);
    let mut last_goal = Instant::now() - Duration::from_secs(10);
    let mut sent = 0;
    loop {
        assert!(
            Instant::now() < until,
            "the goal was not reached: {:?}",
            diag_latest.get("pathwise: task")
        );
        // until the controller has it (a goal published before discovery completes is lost)
        let task_kind = diag_latest
            .get("pathwise: task")
            .map(|(_, m, _)| m.clone())
            .unwrap_or_default();
        if !task_kind.starts_with("reach") && last_goal.elapsed() > Duration::from_secs(2) {
            goal_pub.publish(goal("world", target, q)).unwrap();
            last_goal = Instant::now();
            sent += 1;
        }
        read_diag(&mut diag_latest);
        if task_kind == "reach reached" {
            break;
        }
        std::thread::sleep(Duration::from_millis(50));
    }
    assert!(sent >= 1);
    for p in ["bridge", "lowlevel", "controller"] {
        let (level, msg, _) = &diag_latest[&format!("pathwise: {p}")];
        assert_eq!(*level, 0, "{p}: {msg}");
    }
    // the world's hand is at the goal
    let s = ipc::take_latest(&state_sub).expect("a state");
    let tip = chain.forward_kinematics(&s.q[..chain.dof()]);
    let dp = (tip.translation.vector - nalgebra::Vector3::from(target)).norm();
    assert!(dp < 0.03, "hand {dp:.3} m from the goal");

    // joint states and transforms of one instant agree with the stack and the model
    std::thread::sleep(Duration::from_millis(300));
    let mut js = None;
    while let Ok(Some((m, _))) = js_sub.take() {
        js = Some(m);
    }
    let js = js.expect("joint states keep coming");
    let s = ipc::take_latest(&state_sub).expect("a state");
    for (i, (p, q)) in js.position.iter().zip(s.q()).enumerate() {
        assert!(
            (p - q).abs() < 0.01,
            "joint {i}: /joint_states {p} vs the stack's {q}"
        );
    }
    let mut tf: HashMap<String, (String, Isometry3<f64>)> = HashMap::new();
    while let Ok(Some((m, _))) = tf_sub.take() {
        if m.transforms.first().map(|t| t.header.stamp) != Some(js.header.stamp) {
            continue;
        }
        for t in m.transforms {
            let (p, r) = (t.transform.translation, t.transform.rotation);
            let iso = Isometry3::from_parts(
                Translation3::new(p.x, p.y, p.z),
                UnitQuaternion::from_quaternion(NQuaternion::new(r.w, r.x, r.y, r.z)),
            );
            tf.insert(t.child_frame_id, (t.header.frame_id, iso));
        }
    }
    assert!(!tf.is_empty(), "no /tf of the joint states' instant");
    for l in &desc.links {
        if l.name != chain.root {
            assert!(tf.contains_key(&l.name), "link {} has no transform", l.name);
        }
    }
    let mut frame = chain.tip.clone();
    let mut pose = Isometry3::identity();
    while frame != chain.root {
        let (parent, t) = tf[&frame].clone();
        pose = t * pose;
        frame = parent;
    }
    let fk = chain.forward_kinematics(&js.position);
    assert!(
        (pose.translation.vector - fk.translation.vector).norm() < 1e-6
            && pose.rotation.angle_to(&fk.rotation) < 1e-6,
        "the tf tree's tip {pose} vs the model's {fk}"
    );

    // a goal in a frame the stack does not know: refused, counted, never planned
    goal_pub.publish(goal("odom", [0.5, 0.0, 0.6], q)).unwrap();
    let until = Instant::now() + Duration::from_secs(20);
    loop {
        read_diag(&mut diag_latest);
        let refused = diag_latest
            .get("pathwise: ros2 goals")
            .and_then(|(_, _, v)| v.get("refused").cloned())
            .unwrap_or_default();
        if refused == "1" {
            break;
        }
        assert!(
            Instant::now() < until,
            "the odom goal was not counted as refused"
        );
        std::thread::sleep(Duration::from_millis(50));
    }
    let (_, _, goals) = &diag_latest["pathwise: ros2 goals"];
    assert!(goals["last_refusal"].contains("'odom'"), "{goals:?}");
    let (_, msg, _) = &diag_latest["pathwise: task"];
    assert_eq!(msg, "reach reached", "the refused goal changed the task");
}
