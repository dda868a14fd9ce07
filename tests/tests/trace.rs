//! `--trace PATH`: one Chrome/Perfetto trace of every process of a real run, each on
//! its own named track, with the planner's stages inside its iterations, the tracker's ticks
//! and the bridge's physics steps; and the report's end-to-end latency from a state to the
//! command that used a plan computed from it.

use pathwise_tests::{f, test_env};
use std::collections::HashMap;

#[test]
fn a_traced_run_has_every_process_and_planner_stage_on_its_own_track() {
    let env = test_env!("trace");
    let trace = env.path("trace.json");
    let (out, r) = env.sim(
        &[
            "door",
            "--object",
            "drawer",
            "--seconds",
            "1",
            "--trace",
            trace.to_str().unwrap(),
        ],
        120,
    );
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(r["command"], "sim door", "{stderr}");
    let events: Vec<serde_json::Value> =
        serde_json::from_str(&std::fs::read_to_string(&trace).expect("trace written")).unwrap();
    let mut tracks: HashMap<u64, String> = HashMap::new();
    let mut spans: HashMap<(u64, String), usize> = HashMap::new();
    for e in &events {
        let pid = e["pid"].as_u64().unwrap();
        let name = e["name"].as_str().unwrap_or("").to_string();
        if e["ph"] == "M" && name == "process_name" {
            tracks.insert(pid, e["args"]["name"].as_str().unwrap().to_string());
        } else if e["ph"] == "B" || e["ph"] == "X" {
            *spans.entry((pid, name)).or_default() += 1;
        }
    }
    let pid_of = |role: &str| *tracks.iter().find(|(_, n)| *n == role).unwrap().0;
    let count = |role: &str, span: &str| {
        spans
            .get(&(pid_of(role), span.to_string()))
            .copied()
            .unwrap_or(0)
    };
    // 1 s at 1 kHz, 200 Hz planning
    assert!(count("simbridge", "physics_step") >= 900, "{spans:?}");
    assert!(count("lowlevel", "tick") >= 900, "{spans:?}");
    let iterations = count("controller", "iteration");
    assert!(iterations >= 150, "{spans:?}");
    for stage in [
        "shift",
        "sample_rollout",
        "weights",
        "update",
        "filter",
        "publish",
    ] {
        assert_eq!(count("controller", stage), iterations, "{stage}: {spans:?}");
    }
    // end to end: at least one plan per planning period measured, finite and positive
    let lat = &r["ipc"]["state_to_command_via_plan_us"];
    assert!(
        f(lat, "p50") > 0.0 && f(lat, "p99") >= f(lat, "p50"),
        "{lat}"
    );
}
