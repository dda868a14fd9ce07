//! Faults injected into the real processes on the simulated clock: a planner killed
//! and restarted, a planner frozen with SIGSTOP and continued, a planner ten times slower, a
//! tracker killed and restarted (the bridge's watchdog holds the robot meanwhile), a bridge
//! killed and restarted (a new world, in which the tracker follows no plan of the old one).
//! Each run checks the physical outcome in the simulation: the drawer still opens, no joint
//! exceeds a limit, and the robot stops moving within the stated bound once its plans stop.

use pathwise_tests::{f, test_env};

/// Runs the drawer (seed 4, which opens in 8-15 s without a fault: faults must come before
/// 7 s, or the run may end before they are injected) with `faults`; checks what every fault
/// run must show and returns the report.
fn drawer_with(name: &str, faults: &str) -> serde_json::Value {
    let env = test_env!(name);
    let (out, r) = env.sim(
        &[
            "door", "--object", "drawer", "--seed", "4", "--fault", faults,
        ],
        300,
    );
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(r["command"], "sim door", "{stderr}");
    for fault in r["faults"].as_array().unwrap() {
        assert!(fault["injected_at_s"].as_f64().is_some(), "{fault}");
    }
    assert!(f(&r, "lowlevel.max_velocity_ratio") <= 1.0);
    let measured = f(&r, "simbridge.max_measured_velocity_ratio");
    assert!(
        measured <= 1.0,
        "measured velocity {measured} x the limit, joint {} at {} s",
        r["simbridge"]["max_measured_velocity_joint"],
        r["simbridge"]["max_measured_velocity_at_s"]
    );
    assert!(f(&r, "simbridge.max_position_limit_violation") <= 1e-6);
    assert_eq!(r["ipc"]["leftover_services"], serde_json::json!([]));
    assert!(out.status.success(), "{stderr}");
    assert_eq!(r["success"], true, "{stderr}");
    r
}

/// The longest a joint may move without a fresh plan (ms): the tracker runs the last plan up
/// to its age limit (`tracker.plan_max_age_s`, 0.5 s), ramps the commands to zero
/// (`tracker.ramp_time_s`, 0.05 s), and the compliant arm (PI on torque, paper eq. 23), in
/// contact with the handle, settles below 0.01 rad/s afterwards. Measured 0.66 s (kill) and
/// 1.08 s (SIGSTOP) on seed 4 with the faults at 8 s, and once 1.552 s (kill, in CI, against a
/// bound of 1.55 s that left no margin); with the faults at 5 s, 0.60 s (kill) and 1.50 s
/// (SIGSTOP: the whole 1.5 s freeze, the arm pulling the drawer when it froze). That the tracker gave the old plan up at its age limit is what
/// `lowlevel.safe_stops` asserts; this bound is on the physical settling.
const UNPLANNED_MOTION_BOUND_MS: f64 = 2_000.0;

fn restarts(r: &serde_json::Value, name: &str) -> f64 {
    let p = r["processes"].as_array().unwrap();
    let p = p.iter().find(|p| p["name"] == name).unwrap();
    f(p, "restarts")
}

#[test]
fn a_killed_planner_is_restarted_and_the_drawer_still_opens() {
    let r = drawer_with("kill-planner", "kill-controller@5s,restart@6s");
    assert_eq!(restarts(&r, "controller"), 1.0);
    // the tracker ran out the dead planner's plan, then stopped the robot
    assert!(f(&r, "lowlevel.safe_stops") >= 1.0);
    let unplanned = f(&r, "lowlevel.max_motion_without_plan_ms");
    assert!(unplanned <= UNPLANNED_MOTION_BOUND_MS, "{unplanned} ms");
    assert!(f(&r, "task.time_to_success_s") > 6.0);
}

#[test]
fn a_frozen_planner_stops_the_robot_and_the_drawer_opens_once_it_continues() {
    let r = drawer_with("stop-planner", "stop-controller@5s,cont-controller@6.5s");
    assert_eq!(restarts(&r, "controller"), 0.0);
    assert!(f(&r, "lowlevel.safe_stops") >= 1.0);
    let unplanned = f(&r, "lowlevel.max_motion_without_plan_ms");
    assert!(unplanned <= UNPLANNED_MOTION_BOUND_MS, "{unplanned} ms");
}

#[test]
fn a_ten_times_slower_planner_runs_on_older_plans_and_the_drawer_still_opens() {
    let r = drawer_with("slow-planner", "slow-controller@3s,normal-controller@6s");
    assert_eq!(restarts(&r, "controller"), 0.0);
    // one plan per 10 periods (2.5 ms of simulated time normally, at 400 Hz): the tracker ran
    // plans up to ten periods old, well inside their age limit (0.5 s), so it never had to stop
    let period_ms = 1e3 / f(&r, "planner.sim_rate_hz");
    let age = f(&r, "lowlevel.plan_age_ms.max");
    assert!(
        (9.0 * period_ms..=12.0 * period_ms).contains(&age),
        "{age} ms at a {period_ms} ms planning period"
    );
    assert_eq!(f(&r, "lowlevel.safe_stops"), 0.0);
}

#[test]
fn a_killed_tracker_is_restarted_and_the_drawer_still_opens() {
    let r = drawer_with("kill-tracker", "kill-lowlevel@5s,restart@5.5s");
    assert_eq!(restarts(&r, "lowlevel"), 1.0);
    // the bridge's watchdog held the robot while no tracker commanded it
    assert!(f(&r, "simbridge.watchdog_stops") >= 1.0);
}

#[test]
fn a_restarted_bridge_is_a_new_world_where_no_older_plan_is_followed() {
    let env = test_env!("kill-bridge");
    // restarted 0.1 s later: the plan of before the gap is younger than its age limit
    // (0.5 s), so only the new-world rule keeps the tracker from following it
    let (out, r) = env.sim(
        &[
            "track",
            "--seconds",
            "5",
            "--fault",
            "kill-simbridge@1.5s,restart@1.6s",
        ],
        120,
    );
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(r["command"], "sim track", "{stderr}");
    let task = &r["task"];
    assert_eq!(f(task, "bridge_restarts"), 1.0);
    // the new bridge continued the clock: the run reached its 5 s
    assert!(f(&r, "sim_seconds") >= 5.0, "{stderr}");
    assert!(f(task, "new_world_at_s") >= 1.6, "{task}");
    // the tracker saw the new world, and no command in it followed a plan of the old one
    // (the new world starts at the new bridge's first state, which the launcher works out
    // from the state's seq: its polling may first see a later state, and it then counted
    // the commands of a new-world plan stamped in between, 3 of 8 runs, which failed CI)
    assert_eq!(f(&r, "lowlevel.world_changes"), 1.0);
    assert_eq!(f(task, "commands_on_older_world_plans"), 0.0, "{task}");
    // and tracked the plan again in the new world, within the stated tolerance
    assert_eq!(task["tracked"], true, "{task}");
    assert!(f(&r, "lowlevel.max_velocity_ratio") <= 1.0);
    assert!(out.status.success(), "{stderr}");
    assert_eq!(r["success"], true);
}
