//! Whole-body manipulation in the multi-process simulation: controller, tracker and bridge as
//! separate processes on the simulated clock; the robot opens an articulated object through
//! contact (finger behind the handle's bar), and finds the handle again when a push knocks
//! it off. Outcomes are read from the simulated world (object configuration, velocities).

use pathwise_tests::{f, test_env};

fn phases(r: &serde_json::Value) -> Vec<String> {
    r["task"]["phases"]
        .as_array()
        .unwrap()
        .iter()
        .map(|p| p["phase"].as_str().unwrap().to_string())
        .collect()
}

fn common_checks(r: &serde_json::Value) {
    assert!(f(r, "lowlevel.max_velocity_ratio") <= 1.0);
    assert!(f(r, "simbridge.max_position_limit_violation") <= 1e-6);
    assert_eq!(f(r, "lowlevel.rejected_plans"), 0.0);
    assert_eq!(r["ipc"]["leftover_services"], serde_json::json!([]));
    for p in r["processes"].as_array().unwrap() {
        assert_eq!(p["exit_code"], 0, "{p}");
    }
    assert_eq!(r["planner"]["model"], "reduced");
    assert_eq!(f(r, "planner.rollouts"), 20.0);
    assert_eq!(f(r, "planner.horizon_steps"), 67.0);
    // on the simulated clock the world asks for no real-time priority
    assert_eq!(r["simbridge"]["sched"], "other");
}

#[test]
fn the_drawer_is_pulled_open_by_its_handle() {
    let env = test_env!("drawer");
    let (out, r) = env.sim(&["door", "--object", "drawer", "--seed", "4"], 300);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(r["command"], "sim door", "{stderr}");
    common_checks(&r);
    assert!(
        out.status.success(),
        "sim door --object drawer failed:\n{stderr}"
    );
    assert_eq!(r["success"], true);
    assert!((f(&r, "task.object_final") - 0.5).abs() <= 0.02);
    assert!(f(&r, "task.time_to_success_s") <= 60.0);
    // reached, slid in, then pulled
    let p = phases(&r);
    assert_eq!(&p[..3], ["approach", "insert", "manipulate"], "{p:?}");
    // by its handle, in the world: the hand touched the bar (1.6 s of the 6 s pull in one
    // run; between touches the drawer slides on with the hand a few mm behind the bar)
    let touched = &r["simbridge"]["link_contact_s"];
    assert!(f(touched, "panda_hand.handle") >= 0.2, "{touched}");
}

/// `sim door --object NAME --seed S` succeeded: the object within its tolerance of the target
/// inside 60 s simulated, every limit kept, reached, slid in, then pulled.
fn opens(object: &str, seed: &str) {
    let env = test_env!(object);
    let (out, r) = env.sim(&["door", "--object", object, "--seed", seed], 300);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(r["command"], "sim door", "{stderr}");
    common_checks(&r);
    assert!(
        out.status.success(),
        "sim door --object {object} failed:\n{stderr}"
    );
    assert_eq!(r["success"], true);
    let tolerance = f(&r, "task.tolerance");
    assert!((f(&r, "task.object_final") - f(&r, "task.object_target")).abs() <= tolerance);
    assert!(f(&r, "task.time_to_success_s") <= 60.0);
    // the object moved through the contact only: it has no drive of its own
    assert!(phases(&r).iter().any(|p| p == "manipulate"));
}

#[test]
fn the_door_swings_open_by_hooking_its_handle() {
    // 9 of 10 jittered seeds in `pathwise experiments success`, 11 of 12 runs of this seed
    // without the jitter (README)
    opens("door", "2");
}

#[test]
#[ignore = "about 40 s of wall time; run with --ignored"]
fn the_microwave_door_swings_open() {
    opens("microwave", "2");
}

#[test]
#[ignore = "about 40 s of wall time; run with --ignored"]
fn the_shelf_door_swings_open() {
    opens("shelf_door", "2");
}

#[test]
#[ignore = "about 45 s of wall time; run with --ignored"]
fn the_dishwasher_flap_is_pulled_down() {
    opens("dishwasher", "2");
}

#[test]
fn a_push_knocks_the_hand_off_the_handle_and_the_planner_takes_it_again() {
    let env = test_env!("disturb");
    let (out, r) = env.sim(
        &["door", "--object", "drawer", "--seed", "2", "--disturb"],
        300,
    );
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(r["command"], "sim door", "{stderr}");
    common_checks(&r);
    let d = &r["task"]["disturbance"];
    assert_eq!(d["knocked_off"], true, "{d}");
    assert!(f(d, "max_tip_distance_m") > 0.08);
    assert!(
        d["regrasp_s"].as_f64().is_some(),
        "never took the handle again: {d}"
    );
    assert!(f(&r, "simbridge.pushes") >= 1.0);
    assert!(out.status.success(), "{stderr}");
    assert_eq!(r["success"], true);
}

#[test]
fn a_second_of_corrupt_plans_is_rejected_and_the_drawer_still_opens() {
    let env = test_env!("corrupt");
    let (out, r) = env.sim(
        &[
            "door",
            "--object",
            "drawer",
            "--seed",
            "4",
            "--fault",
            "corrupt-plan@4s",
        ],
        300,
    );
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(r["command"], "sim door", "{stderr}");
    assert_eq!(r["faults"][0]["kind"], "corrupt-plan");
    assert!(r["faults"][0]["injected_at_s"].as_f64().is_some());
    // one second of plans at the planning rate, every one rejected, none actuated: the
    // velocity commands stayed within the limits
    let rejected = f(&r, "lowlevel.rejected_plans");
    let rate = f(&r, "planner.sim_rate_hz");
    assert!(
        (0.9 * rate..=1.1 * rate).contains(&rejected),
        "rejected {rejected} at {rate} Hz"
    );
    // counted per reason: the controller cycles NaN, too many joints, a far-future time base
    let by_reason = &r["lowlevel"]["rejections"];
    for reason in [
        "NaN or Inf",
        "wrong dimension",
        "time base out of tolerance",
    ] {
        assert!(f(by_reason, reason) >= 0.25 * rate, "{reason}: {by_reason}");
    }
    assert!(f(&r, "lowlevel.max_velocity_ratio") <= 1.0);
    assert!(out.status.success(), "{stderr}");
    assert_eq!(r["success"], true);
}
