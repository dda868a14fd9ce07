//! `pathwise bench rollouts --seconds 0` panicked on an index out of bounds: no iteration was
//! timed, and the median of none was taken. The bench now times at least one iteration, so a
//! zero (or negative) time still prints a measured line, as a profiler's fixed-workload run
//! (valgrind's callgrind: 20 warm-up iterations and one timed) wants.

use std::process::Command;

#[test]
fn a_bench_of_zero_seconds_times_one_iteration() {
    let o = Command::new(env!("CARGO_BIN_EXE_pathwise"))
        .args([
            "bench",
            "rollouts",
            "--model",
            "reduced",
            "--rollouts",
            "4",
            "--horizon-steps",
            "67",
            "--threads",
            "1",
            "--seconds",
            "0",
            "--json",
        ])
        .output()
        .expect("run pathwise");
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert!(o.status.success(), "{stderr}");
    let line: serde_json::Value = serde_json::from_slice(&o.stdout).expect("one JSON line");
    assert_eq!(line["iterations"], 1, "{line}");
    let rate = line["rate_hz_median"].as_f64().unwrap();
    assert!(rate.is_finite() && rate > 0.0, "{line}");
}
