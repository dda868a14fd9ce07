//! 100 kill -9 / restart cycles of each process of the stack: every restart
//! reopens its services and publishes again, the processes that stay up do not grow, no
//! iceoryx2 file is left behind. Alone in its test binary: it counts the files iceoryx2 keeps
//! machine-wide, which a test running beside it would change.

use pathwise_tests::{f, test_env};

#[test]
fn a_hundred_kill_restart_cycles_of_each_process_leak_nothing() {
    let env = test_env!("cycles");
    let (out, r) = env.sim(&["cycles", "--cycles", "100"], 300);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(r["command"], "sim cycles", "{stderr}");
    let cycles = r["cycles"].as_array().expect("cycles");
    let roles: Vec<&str> = cycles.iter().map(|c| c["role"].as_str().unwrap()).collect();
    assert_eq!(roles, ["controller", "lowlevel", "simbridge"], "{stderr}");
    for c in cycles {
        assert_eq!(f(c, "cycles"), 100.0, "{c}");
        assert_eq!(f(c, "served_again"), 100.0, "{c}");
        assert_eq!(c["unexpected_exits"], serde_json::json!([]), "{c}");
        for m in c["rss_kib"].as_array().unwrap() {
            assert!(f(m, "baseline") > 1000.0, "no memory reading: {m}");
            if m["restarted"] == false {
                assert!(
                    f(m, "end") - f(m, "baseline") <= f(&r, "rss_growth_limit_kib"),
                    "{} grew while {} was restarted: {m}",
                    m["process"],
                    c["role"]
                );
            }
        }
    }
    let files = &r["iceoryx2_files"];
    assert!(
        f(files, "after") <= f(files, "before"),
        "iceoryx2 files left behind: {files}"
    );
    assert_eq!(r["ipc"]["leftover_services"], serde_json::json!([]));
    for p in r["processes"].as_array().unwrap() {
        assert_eq!(p["exit_code"], 0, "{p}");
    }
    assert!(out.status.success(), "{stderr}");
    assert_eq!(r["success"], true);
}
