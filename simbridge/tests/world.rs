//! The rapier world behaves like the robot it stands for: it starts where it is told, the base
//! follows velocity commands, the arm answers torques and holds still without them (gravity
//! compensated), and the door swings on its hinge when pushed.

use pathwise_shared::config::PathwiseConfig;
use pathwise_shared::RobotState;
use pathwise_simbridge::SimWorld;

fn world() -> (PathwiseConfig, SimWorld) {
    let cfg = PathwiseConfig::default();
    let w = SimWorld::new(&cfg).unwrap();
    (cfg, w)
}

fn state(w: &SimWorld) -> RobotState {
    let mut s = RobotState::default();
    w.read_state(&mut s);
    s
}

#[test]
fn starts_at_the_configured_pose() {
    let (cfg, w) = world();
    let s = state(&w);
    for (i, q) in cfg.robot.start_q.iter().enumerate() {
        assert!((s.q[i] - q).abs() < 1e-5, "joint {i}: {} vs {q}", s.q[i]);
    }
    assert_eq!(s.object_q[0], 0.0);
    assert_eq!(s.contact, 0);
}

#[test]
fn the_base_follows_velocity_commands() {
    let (cfg, mut w) = world();
    let mut v = [0.0; 10];
    v[0] = 0.1;
    v[1] = -0.05;
    for _ in 0..1000 {
        w.step(&v, &[0.0; 10]);
    }
    let s = state(&w);
    assert!(
        (s.qdot[0] - 0.1).abs() < 1e-3,
        "base x velocity {}",
        s.qdot[0]
    );
    assert!((s.q[0] - 0.1).abs() < 0.01, "base x {}", s.q[0]);
    assert!((s.q[1] + 0.05).abs() < 0.01, "base y {}", s.q[1]);
    let _ = cfg;
}

#[test]
fn the_arm_is_gravity_compensated() {
    let (cfg, mut w) = world();
    for _ in 0..1000 {
        w.step(&[0.0; 10], &[0.0; 10]);
    }
    let s = state(&w);
    for i in 0..10 {
        assert!(
            (s.q[i] - cfg.robot.start_q[i]).abs() < 1e-4,
            "joint {i} drifted to {} without torque",
            s.q[i]
        );
    }
}

#[test]
fn a_joint_torque_accelerates_that_joint_the_right_way() {
    let (_, mut w) = world();
    let mut tau = [0.0; 10];
    tau[3] = 2.0; // Panda joint 1, positive about its axis
    for _ in 0..100 {
        w.step(&[0.0; 10], &tau);
    }
    let s = state(&w);
    assert!(s.qdot[3] > 0.05, "joint 1 velocity {}", s.qdot[3]);
    assert!(s.qdot[4].abs() < s.qdot[3], "other joints move less");
}

#[test]
fn the_base_turns_at_the_commanded_rate() {
    let (_, mut w) = world();
    let mut v = [0.0; 10];
    v[2] = 0.2;
    for _ in 0..1000 {
        w.step(&v, &[0.0; 10]);
    }
    let s = state(&w);
    assert!((s.qdot[2] - 0.2).abs() < 2e-3, "yaw rate {}", s.qdot[2]);
    assert!((s.q[2] - 0.2).abs() < 0.01, "yaw {}", s.q[2]);
}
