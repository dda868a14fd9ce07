//! Regression: with `kinematic.sim_rate_hz = 400` (a 2.5 ms planning period, the world
//! stepping 1 ms) the bridge held the simulated clock at 2 ms, one step short of the time the
//! next plan was due, while the controller waited for a state at 2.5 ms or later: every period
//! waited out the bridge's 2 s patience, and a run simulated 1.4 s in 600 s of wall time. The
//! bridge now runs on to the first state at or past the due time, and the controller sets its
//! due times on a grid of periods, so the rate averages out to the configured one.

use pathwise_tests::{f, test_env};

#[test]
fn a_planning_period_that_is_not_a_multiple_of_the_step_keeps_the_clock_in_lock_step() {
    let env = test_env!("period400");
    let config = env.path("rate400.toml");
    std::fs::write(&config, "[kinematic]\nsim_rate_hz = 400.0\n").unwrap();
    let config = config.to_str().expect("utf-8 path");
    let seconds = 2.0;
    let (out, r) = env.sim(
        &[
            "door",
            "--object",
            "drawer",
            "--seconds",
            "2",
            "--config",
            config,
        ],
        120,
    );
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(r["command"], "sim door", "{stderr}");
    assert_eq!(r["timed_out"], false, "{stderr}");
    assert!(f(&r, "sim_seconds") >= seconds - 0.01, "{stderr}");
    assert_eq!(f(&r, "planner.sim_rate_hz"), 400.0);
    assert_eq!(f(&r, "simbridge.planner_missed_periods"), 0.0, "{stderr}");
    // one plan per period of simulated time: 800 in 2 s, less the start
    let plans = f(&r, "planner.iterations");
    assert!(
        (0.9 * 400.0 * seconds..=1.05 * 400.0 * seconds).contains(&plans),
        "{plans} plans in {seconds} s at 400 Hz"
    );
}
