//! Every `sim` run writes an MCAP recording; `pathwise replay` reads it back through the
//! MCAP reader: every topic present, JSON messages of the right shape, rates that fit the run.

use pathwise_tests::{f, test_env};
use std::time::Duration;

#[test]
fn a_run_s_recording_reads_back_with_every_topic() {
    let env = test_env!("recording");
    let (out, r) = env.sim(&["track", "--seconds", "2"], 120);
    assert_eq!(
        r["success"],
        true,
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let file = r["artifacts"]["recording"].as_str().unwrap().to_string();
    assert!(f(&r, "artifacts.recording_messages") > 100.0);
    let o = env.run(&["replay", &file], Duration::from_secs(60));
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    let topics = &v["topics"];
    for t in ["/robot_state", "/plan", "/command", "/tracker_stats"] {
        assert!(f(&topics[t], "messages") >= 1.0, "{t}: {}", topics[t]);
    }
    // states and commands at 200 Hz of the clock, plans at 20 Hz
    for t in ["/robot_state", "/command"] {
        let rate = f(&topics[t], "rate_hz");
        assert!((150.0..=205.0).contains(&rate), "{t}: {rate} Hz");
    }
    let plan_rate = f(&topics["/plan"], "rate_hz");
    assert!((15.0..=25.0).contains(&plan_rate), "{plan_rate} Hz");
    // shapes: 10 joints; a plan is its whole sequence of knots
    let state = &topics["/robot_state"]["newest"];
    assert_eq!(state["q"].as_array().unwrap().len(), 10);
    let plan = &topics["/plan"]["newest"];
    let u = plan["u"].as_array().unwrap();
    assert!(u.len() > 50, "{} knots", u.len());
    assert_eq!(u[0].as_array().unwrap().len(), 10);
    // and a file that is not MCAP is refused with its name
    let bad = env.path("not.mcap");
    std::fs::write(&bad, "hello").unwrap();
    let o = env.run(&["replay", bad.to_str().unwrap()], Duration::from_secs(30));
    assert_eq!(o.status.code(), Some(2));
    let e = String::from_utf8_lossy(&o.stderr);
    assert!(
        e.contains("not.mcap") && e.contains("not a readable MCAP file"),
        "{e}"
    );
}
