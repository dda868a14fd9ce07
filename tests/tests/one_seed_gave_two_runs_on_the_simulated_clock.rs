//! Regression: two runs of one seed on the simulated clock parted within 0.1 s simulated
//! (the same door opened at 26.7, 32.8 and 19.8 s). In lock-step the bridge publishes a state
//! to the planner and the tracker at once and holds the clock until the plan of that state is
//! out, and whether the tracker answered the state with the old plan or with the new one was
//! the scheduler's choice. Each state now names the plan it is answered with (the newest the
//! bridge had when it published it), and the tracker waits for that one.
//!
//! With the world the same to the bit, the report still parted (the drawer's final opening
//! 0.49837690591812134 against 0.49841004610061646, success at 7.663 against 7.668 s): the
//! launcher judged the run from the newest state at each of its polls, so a launcher held up
//! by the scheduler skipped states and saw the drawer at its target a step or more late. It
//! now takes every state in order. The two stacks here run at the same time on the machine's
//! cores, so each is scheduled differently.

use pathwise_tests::{f, test_env};

#[test]
fn two_runs_of_one_seed_open_the_drawer_alike_to_the_last_bit() {
    let runs: Vec<serde_json::Value> = std::thread::scope(|scope| {
        let handles: Vec<_> = (0..2)
            .map(|i| {
                scope.spawn(move || {
                    let env = test_env!(&format!("sameseed{i}"));
                    let (out, r) = env.sim(
                        &[
                            "door",
                            "--object",
                            "drawer",
                            "--seed",
                            "2",
                            "--start-jitter",
                        ],
                        300,
                    );
                    let stderr = String::from_utf8_lossy(&out.stderr);
                    assert_eq!(r["command"], "sim door", "{stderr}");
                    assert_eq!(r["success"], true, "run {i}: {stderr}");
                    r
                })
            })
            .collect();
        handles.into_iter().map(|h| h.join().unwrap()).collect()
    });
    for r in &runs {
        assert_eq!(f(r, "lowlevel.named_plans_missed"), 0.0);
        assert_eq!(f(r, "simbridge.planner_missed_periods"), 0.0);
    }
    for key in [
        "task.object_final",
        "task.time_to_success_s",
        "task.contact_losses",
        "sim_seconds",
    ] {
        let (a, b) = (f(&runs[0], key), f(&runs[1], key));
        assert_eq!(a.to_bits(), b.to_bits(), "{key}: {a} and {b}");
    }
}
