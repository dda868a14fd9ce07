use super::*;

/// A judge with the tip at (0.5, 0, 0.8) pointing along the world's axes, the mount at
/// (0.3, 0, 0.45) and the base at (x, 0, yaw).
struct Judge {
    base: [f64; 3],
}

impl TaskJudge for Judge {
    fn serves(&self) -> u32 {
        0b1111
    }
    fn check_task(&self, t: &Task) -> Result<(), String> {
        match t.object() {
            Some("drawer") | None => Ok(()),
            Some(other) => Err(format!("object '{other}' is unknown")),
        }
    }
    fn tip_and_mount(&mut self, _s: &RobotState) -> (Frame, [f64; 3]) {
        let mut f = Frame::IDENTITY;
        f.p = [0.5, 0.0, 0.8];
        (f, [0.3, 0.0, 0.45])
    }
    fn base_pose(&mut self, _s: &RobotState) -> [f64; 3] {
        self.base
    }
    fn vertical_reach(&self) -> f64 {
        1.2
    }
}

fn state(stamp_ns: i64) -> RobotState {
    RobotState {
        header: Header::new(1, 7, stamp_ns),
        n_dof: 2,
        ..RobotState::default()
    }
}

fn reach(id: u64, p: [f64; 3]) -> Task {
    Task {
        header: Header::new(id, 42, 0),
        task_id: id,
        kind: Task::REACH,
        target_position: p,
        ..Task::default()
    }
}

fn server() -> TaskServer {
    TaskServer::new(&TaskConfig::default(), 0b1111, 9)
}

#[test]
fn a_reach_is_accepted_then_reached_within_the_tolerances() {
    let mut srv = server();
    let mut j = Judge { base: [0.0; 3] };
    srv.receive(&reach(1, [0.8, 0.1, 0.6]));
    assert!(matches!(
        srv.accept_pending(&mut j, &state(1_000)),
        TaskAction::NewGoal(_)
    ));
    assert_eq!(srv.status().current.state(), TaskState::Active);
    assert!(srv.planning());
    let far = TaskProgress {
        position_error_m: 0.1,
        ..TaskProgress::default()
    };
    srv.judge(2_000, &far, &state(2_000));
    assert_eq!(srv.status().current.state(), TaskState::Active);
    let near = TaskProgress {
        position_error_m: 0.01,
        orientation_error_rad: 0.01,
        ..TaskProgress::default()
    };
    srv.judge(3_000, &near, &state(3_000));
    assert_eq!(srv.status().current.state(), TaskState::Reached);
    // a reached reach keeps its goal
    assert!(srv.planning());
}

#[test]
fn a_second_task_supersedes_the_first_and_repeats_of_the_first_are_ignored() {
    let mut srv = server();
    let mut j = Judge { base: [0.0; 3] };
    srv.receive(&reach(1, [0.8, 0.1, 0.6]));
    srv.accept_pending(&mut j, &state(1));
    srv.receive(&reach(2, [0.8, -0.1, 0.6]));
    srv.accept_pending(&mut j, &state(2));
    let st = srv.status();
    assert!(st.current.is(42, 2));
    assert!(st.other.is(42, 1));
    assert_eq!(st.other.state(), TaskState::Superseded);
    // the first task's sender republishes it: nothing changes
    srv.receive(&reach(1, [0.8, 0.1, 0.6]));
    assert_eq!(srv.accept_pending(&mut j, &state(3)), TaskAction::None);
    assert!(srv.status().current.is(42, 2));
}

#[test]
fn bad_values_are_rejected_and_the_task_in_force_goes_on() {
    let mut srv = server();
    let mut j = Judge { base: [0.0; 3] };
    srv.receive(&reach(1, [0.8, 0.1, 0.6]));
    srv.accept_pending(&mut j, &state(1));
    let cases: Vec<(Task, &str)> = vec![
        (reach(2, [f64::NAN, 0.0, 0.5]), "position[0]"),
        (
            Task {
                target_quaternion: [0.0, 0.0, 0.0, 2.0],
                ..reach(3, [0.8, 0.0, 0.5])
            },
            "unit quaternion",
        ),
        (
            Task {
                frame: 7,
                ..reach(4, [0.8, 0.0, 0.5])
            },
            "frame 7",
        ),
        (reach(5, [10.0, 0.0, 0.5]), "task.max_distance_m"),
        (reach(6, [0.8, 0.0, 3.0]), "reach"),
        (
            Task {
                kind: 9,
                ..reach(7, [0.8, 0.0, 0.5])
            },
            "kind 9",
        ),
        (
            Task {
                timeout_s: -1.0,
                ..reach(8, [0.8, 0.0, 0.5])
            },
            "timeout",
        ),
    ];
    for (t, word) in cases {
        srv.receive(&t);
        assert_eq!(srv.accept_pending(&mut j, &state(5)), TaskAction::None);
        let st = srv.status();
        assert!(st.other.is(42, t.task_id), "{word}");
        assert!(
            st.other.text().contains(word),
            "{word}: {}",
            st.other.text()
        );
        assert!(
            matches!(
                st.other.state(),
                TaskState::Rejected | TaskState::Unreachable
            ),
            "{word}"
        );
        assert!(st.current.is(42, 1), "{word}: the task in force goes on");
    }
    let mut open = Task {
        header: Header::new(9, 42, 0),
        task_id: 9,
        kind: Task::MANIPULATE,
        ..Task::default()
    };
    assert!(open.set_object("fridge"));
    srv.receive(&open);
    srv.accept_pending(&mut j, &state(6));
    assert_eq!(srv.status().other.state(), TaskState::Rejected);
    assert!(srv.status().other.text().contains("fridge"));
}

#[test]
fn a_base_frame_target_is_resolved_with_the_base_pose_at_acceptance() {
    let mut srv = server();
    let yaw = std::f64::consts::FRAC_PI_2;
    let mut j = Judge {
        base: [0.2, 0.0, yaw],
    };
    let t = Task {
        frame: Task::FRAME_BASE,
        ..reach(1, [0.5, 0.0, 0.6])
    };
    srv.receive(&t);
    let TaskAction::NewGoal(r) = srv.accept_pending(&mut j, &state(1)) else {
        panic!("accepted");
    };
    assert!((r.target_position[0] - 0.2).abs() < 1e-12);
    assert!((r.target_position[1] - 0.5).abs() < 1e-12);
    assert_eq!(r.frame, Task::FRAME_WORLD);
    // identity in the base frame is a quarter turn about z in the world
    let q = r.target_quaternion;
    assert!((q[2] - (yaw / 2.0).sin()).abs() < 1e-12 && (q[3] - (yaw / 2.0).cos()).abs() < 1e-12);
}

#[test]
fn a_stop_ends_the_plans_and_is_reached_at_rest() {
    let mut srv = server();
    let mut j = Judge { base: [0.0; 3] };
    srv.receive(&reach(1, [0.8, 0.1, 0.6]));
    srv.accept_pending(&mut j, &state(1));
    let stop = Task {
        kind: Task::STOP,
        ..reach(2, [0.0; 3])
    };
    srv.receive(&stop);
    assert_eq!(srv.accept_pending(&mut j, &state(2)), TaskAction::EndPlans);
    assert!(!srv.planning());
    assert_eq!(srv.status().other.state(), TaskState::Stopped);
    let mut moving = state(3);
    moving.qdot[0] = 0.2;
    srv.judge(3, &TaskProgress::default(), &moving);
    assert_eq!(srv.status().current.state(), TaskState::Active);
    srv.judge(4, &TaskProgress::default(), &state(4));
    assert_eq!(srv.status().current.state(), TaskState::Reached);
}

#[test]
fn a_task_past_its_time_limit_fails_and_ends_the_plans() {
    let mut srv = server();
    let mut j = Judge { base: [0.0; 3] };
    let t = Task {
        timeout_s: 1.0,
        ..reach(1, [0.8, 0.1, 0.6])
    };
    srv.receive(&t);
    srv.accept_pending(&mut j, &state(0));
    let far = TaskProgress {
        position_error_m: 0.3,
        ..TaskProgress::default()
    };
    assert_eq!(srv.judge(500_000_000, &far, &state(0)), TaskAction::None);
    assert_eq!(
        srv.judge(1_100_000_000, &far, &state(0)),
        TaskAction::EndPlans
    );
    assert_eq!(srv.status().current.state(), TaskState::Failed);
    assert!(!srv.planning());
    assert!(srv.status().current.text().contains("within 1 s"));
}

#[test]
fn an_object_counts_as_opened_after_its_hold_time_within_tolerance() {
    let mut srv = server();
    let mut j = Judge { base: [0.0; 3] };
    let t = Task {
        header: Header::new(1, 42, 0),
        task_id: 1,
        kind: Task::MANIPULATE,
        ..Task::default()
    };
    srv.receive(&t);
    srv.accept_pending(&mut j, &state(0));
    let p = TaskProgress {
        object_q: 0.49,
        object_target: 0.5,
        object_tolerance: 0.02,
        ..TaskProgress::default()
    };
    srv.judge(0, &p, &state(0));
    srv.judge(400_000_000, &p, &state(0));
    assert_eq!(srv.status().current.state(), TaskState::Active);
    srv.judge(500_000_000, &p, &state(0));
    assert_eq!(srv.status().current.state(), TaskState::Reached);
}
