//! hwbridge against a fake Panda speaking FCI v5 on loopback (`pathwise_tests::fake_fci`):
//! the real hwbridge, tracker and plan tool, on the realtime clock. The fake is the physical
//! world here: it integrates the torques it receives and takes a reflex on anything the real
//! robot would refuse (torque or velocity limits, torque steps above 1000 Nm/s, missing
//! commands).
//!
//! The fake takes its communication reflex after [`MISSED_COMMANDS`] cycles here, not after
//! the real robot's few: these shared machines stall whole processes for 30-100 ms at times
//! (measured by the fake's own 1 kHz thread under SCHED_FIFO), which would stop a real
//! Panda too and says nothing about the code under test.

use pathwise_tests::fake_fci::{FakeFci, VELOCITY_LIMIT};
use pathwise_tests::{f, test_env};
use std::sync::Arc;

/// The Panda's "ready" pose, where the default configuration starts the arm.
const READY: [f64; 7] = [0.0, -0.785, 0.0, -2.356, 0.0, 1.571, 0.785];
/// The arm's joints in the model (after base_x, base_y, base_yaw).
const ARM_JOINTS: &str = "3,4,5,6,7,8,9";
/// The scripted amplitude, as a fraction of each joint's velocity limit.
const AMPLITUDE: f64 = 0.15;
/// Cycles without a command before the fake's communication reflex (see the header).
const MISSED_COMMANDS: u32 = 250;

fn track_on(
    fake: &FakeFci,
    env: &pathwise_tests::TestEnv,
    seconds: &str,
    faults: &str,
    period: &str,
) -> serde_json::Value {
    env.sim_on_hardware(
        "track",
        &fake.address(),
        &[
            "--fault",
            faults,
            "--seconds",
            seconds,
            "--joints",
            ARM_JOINTS,
            "--amplitude",
            &AMPLITUDE.to_string(),
            "--period",
            period,
        ],
        60,
    )
}

#[test]
fn the_tracker_drives_a_fake_panda_over_fci_through_hwbridge() {
    let env = test_env!("hw-track");
    let fake = FakeFci::start_with(READY, MISSED_COMMANDS);
    let r = track_on(&fake, &env, "4", "", "2");
    let arm = fake.report();
    arm.assert_clean(&r["hwbridge"]);
    assert_eq!(arm.connects.last(), Some(&5), "{:?}", arm.connects);
    assert_eq!(arm.moves, 1);
    assert!(arm.commands > 3000, "{} commands in 4 s", arm.commands);
    // every arm joint moved with the scripted sine, in the fake's world
    for j in 0..7 {
        let peak = arm
            .dq_history
            .iter()
            .map(|d| d[j].abs())
            .fold(0.0, f64::max);
        let scripted = AMPLITUDE * VELOCITY_LIMIT[j];
        assert!(
            peak > 0.7 * scripted && peak < 1.3 * scripted,
            "joint {j}: peak {peak} rad/s, scripted {scripted}"
        );
    }
    // and the stack saw it track within tolerance, nothing clamped, motion ended at exit
    assert_eq!(r["task"]["tracked"], true, "{}", r["task"]);
    assert_eq!(f(&r, "hwbridge.clamped_values"), 0.0);
    assert!(f(&r, "hwbridge.cycles") > 3000.0);
    assert_eq!(r["success"], true, "{r}");
    assert!(fake.report().stop_moves >= 1, "the bridge ended the motion");
}

#[test]
fn pulling_the_fake_panda_s_plug_stops_the_tracker_and_the_bridge_exits_for_a_restart() {
    let env = test_env!("hw-unplug");
    let fake = Arc::new(FakeFci::start_with(READY, MISSED_COMMANDS));
    let puller = {
        let fake = Arc::clone(&fake);
        std::thread::spawn(move || {
            std::thread::sleep(std::time::Duration::from_millis(2500));
            fake.pull_plug();
        })
    };
    let r = track_on(&fake, &env, "8", "", "2");
    puller.join().unwrap();
    let arm = fake.report();
    arm.assert_clean(&r["hwbridge"]);
    // the bridge lost the arm (no state within libfranka's 1 s receive timeout), stopped
    // and exited 1, so that systemd's Restart=on-failure brings it back
    let lost = r["hwbridge"]["hardware_lost"].as_str().unwrap_or_default();
    assert!(lost.contains("no state from the arm"), "{}", r["hwbridge"]);
    let bridge = &r["processes"][0];
    assert_eq!(bridge["name"], "hwbridge");
    assert_eq!(bridge["exit_code"], 1, "{bridge}");
    // the tracker saw the state go stale and stopped without waiting for the bridge
    assert!(f(&r, "lowlevel.safe_stops") >= 1.0, "{}", r["lowlevel"]);
    assert_eq!(r["success"], false);
}

#[test]
fn a_killed_tracker_leaves_the_fake_panda_held_by_the_bridge_and_at_rest() {
    let env = test_env!("hw-kill-tracker");
    let fake = FakeFci::start_with(READY, MISSED_COMMANDS);
    // a period of 8 s: at the kill every joint moves near its peak scripted velocity
    let r = track_on(&fake, &env, "4", "kill-lowlevel@2s", "8");
    // the bridge kept commanding the hold: no communication reflex, the arm damped to rest
    let arm = fake.report();
    arm.assert_clean(&r["hwbridge"]);
    assert!(f(&r, "hwbridge.watchdog_stops") >= 1.0, "{}", r["hwbridge"]);
    let at_rest = f(&r, "task.at_rest_after_tracker_kill_s");
    eprintln!("DEBUG at rest {at_rest}");
    assert!(at_rest > 0.05 && at_rest <= 0.6, "{at_rest} s");
    let last = arm.dq_history.last().unwrap();
    assert!(last.iter().all(|v| v.abs() < 0.01), "{last:?}");
    assert_eq!(r["processes"][0]["exit_code"], 0, "{}", r["processes"]);
}

#[test]
fn a_bridge_that_cannot_reach_its_arm_says_where_and_exits_1_for_systemd_to_retry() {
    let env = test_env!("hw-unreachable");
    // a loopback port where nothing listens
    let port = std::net::TcpListener::bind("127.0.0.1:0")
        .unwrap()
        .local_addr()
        .unwrap()
        .port();
    let address = format!("127.0.0.1:{port}");
    let o = env.run(
        &[
            "hwbridge",
            "--arm-address",
            &address,
            "--prefix",
            &env.prefix,
        ],
        std::time::Duration::from_secs(30),
    );
    assert_eq!(o.status.code(), Some(1));
    let e = String::from_utf8_lossy(&o.stderr);
    assert!(
        e.contains(&format!("cannot start the arm at '{address}'")) && e.contains("refused"),
        "{e}"
    );
}

#[test]
fn hwbridge_refuses_the_simulated_clock_and_bad_hardware_settings() {
    let env = test_env!("hw-badinput");
    let o = env.run(
        &["hwbridge", "--clock", "sim", "--prefix", &env.prefix],
        std::time::Duration::from_secs(30),
    );
    assert_eq!(o.status.code(), Some(2));
    let e = String::from_utf8_lossy(&o.stderr);
    assert!(e.contains("--clock") && e.contains("realtime"), "{e}");
    let cfg = env.path("hw.toml");
    std::fs::write(&cfg, "[hardware]\ncommand_timeout_s = 5.0\n").unwrap();
    let o = env.run(
        &[
            "hwbridge",
            "--config",
            cfg.to_str().unwrap(),
            "--prefix",
            &env.prefix,
        ],
        std::time::Duration::from_secs(30),
    );
    assert_eq!(o.status.code(), Some(2));
    let e = String::from_utf8_lossy(&o.stderr);
    assert!(
        e.contains("hw.toml") && e.contains("hardware.command_timeout_s") && e.contains("5.0"),
        "{e}"
    );
}
