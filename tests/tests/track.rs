//! The real binaries as separate processes on the simulated clock: the simulated joints follow
//! a scripted plan, and when the plan tool is killed the tracker ramps every joint to rest,
//! never exceeding a limit.

use pathwise_tests::{f, test_env};

#[test]
fn joints_track_a_scripted_plan_and_come_to_rest_when_it_dies() {
    let env = test_env!("track");
    let (out, r) = env.sim(
        &["track", "--seconds", "5", "--fault", "kill-controller@3s"],
        120,
    );
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "sim track failed:\n{stderr}");
    assert_eq!(r["command"], "sim track");
    assert_eq!(r["success"], true);
    assert!(f(&r, "sim_seconds") >= 5.0);

    // tracking: every joint's RMS velocity error within the stated tolerance
    let task = &r["task"];
    let rms = task["rms_velocity_error"].as_array().unwrap();
    let tol = task["rms_tolerance"].as_array().unwrap();
    assert_eq!(rms.len(), 10);
    for (j, (e, t)) in rms.iter().zip(tol).enumerate() {
        assert!(
            e.as_f64().unwrap() <= t.as_f64().unwrap(),
            "joint {j}: rms {e} > {t}"
        );
    }
    assert!(f(task, "samples") > 500.0);

    // the dead plan: the tracker notices at the plan's age limit, its commands reach zero
    // within the ramp (never decelerating beyond a joint's limit: 0.15 m/s at 2 m/s^2 on the
    // base is 75 ms), and the measured joints, behind the compliant PI loop (paper eq. 23:
    // low gains on purpose), are below 0.01 rad/s within 0.2 s more
    let stale = f(task, "safe_stop_after_plan_stop_s");
    assert!(
        stale <= f(task, "plan_max_age_s") + 0.03,
        "safe stop after {stale} s"
    );
    let zero = f(task, "zero_command_after_safe_stop_s");
    assert!(zero <= 0.075 + 0.002, "commands zero after {zero} s");
    let rest = f(task, "at_rest_after_safe_stop_s");
    assert!(
        rest <= 0.075 + 0.2,
        "joints at rest {rest} s after the safe stop"
    );
    assert!(f(&r, "lowlevel.safe_stops") >= 1.0);

    // safety: no command above a limit, no measured velocity above a limit, no position limit
    assert!(f(&r, "lowlevel.max_velocity_ratio") <= 1.0);
    assert!(f(&r, "simbridge.max_measured_velocity_ratio") <= 1.0);
    assert_eq!(f(&r, "simbridge.max_position_limit_violation"), 0.0);
    assert_eq!(f(&r, "lowlevel.rejected_plans"), 0.0);

    // no shared memory left behind by the run's processes
    assert_eq!(r["ipc"]["leftover_services"], serde_json::json!([]));

    // processes: bridge and tracker stopped cleanly, the plan tool was killed by the fault
    for p in r["processes"].as_array().unwrap() {
        match p["name"].as_str().unwrap() {
            "controller" => assert_eq!(p["killed_by_fault"], true),
            name => assert_eq!(p["exit_code"], 0, "{name} exit code"),
        }
    }
}

#[test]
fn when_the_tracker_dies_the_bridge_watchdog_brings_the_robot_to_rest() {
    let env = test_env!("trackerdies");
    let (out, r) = env.sim(
        &["track", "--seconds", "3", "--fault", "kill-lowlevel@1.5s"],
        120,
    );
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert_eq!(r["success"], true);
    // commands expire after 5 ms of the clock; the arm is damped, the base stopped
    assert!(f(&r, "simbridge.watchdog_stops") >= 1.0);
    let rest = f(&r["task"], "at_rest_after_tracker_kill_s");
    assert!(rest <= 0.6, "at rest {rest} s after the tracker died");
    assert!(f(&r, "simbridge.max_measured_velocity_ratio") <= 1.0);
    assert_eq!(f(&r, "simbridge.max_position_limit_violation"), 0.0);
    let lowlevel = r["processes"]
        .as_array()
        .unwrap()
        .iter()
        .find(|p| p["name"] == "lowlevel")
        .unwrap();
    assert_eq!(lowlevel["killed_by_fault"], true);
}
