//! The arm kept out of its own base: a target inside the base's deck (where the tool would
//! go through the deck to reach it), on the kinematic world, where nothing physical stops a
//! link. The bridge measures every pair of links that are not neighbours against the
//! description's own shapes. With `collision.self_collision` the planner keeps the hand
//! above the deck; without it, the hand goes into it.

use pathwise_tests::{f, test_env, TestEnv};

const KINEMATIC_TOML: &str = include_str!("../../config/kinematic.toml");

/// 15 cm below the top of the deck (0.5 m high), beside the arm's mount.
const TARGET_IN_THE_DECK: &str =
    "[[target]]\nposition = [0.05, 0.25, 0.35]\nrpy = [3.14159, 0.0, 0.0]\n";

/// Runs the deck target with `self_collision`; the report.
fn reach_into_the_deck(env: &TestEnv, self_collision: bool) -> serde_json::Value {
    let cfg = env.path("self.toml");
    std::fs::write(
        &cfg,
        format!("{KINEMATIC_TOML}\n[collision]\nself_collision = {self_collision}\n"),
    )
    .unwrap();
    let targets = env.path("deck.toml");
    std::fs::write(&targets, TARGET_IN_THE_DECK).unwrap();
    let (out, r) = env.sim(
        &[
            "reach",
            "--targets",
            targets.to_str().unwrap(),
            "--target-timeout",
            "12",
            "--config",
            cfg.to_str().unwrap(),
        ],
        300,
    );
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(
        r["simbridge"]["self_contacts"]["pairs"].as_u64().unwrap() > 20,
        "the arm's pairs measured: {}\n{stderr}",
        r["simbridge"]["self_contacts"]
    );
    assert!(f(&r, "lowlevel.max_velocity_ratio") <= 1.0);
    assert_eq!(r["ipc"]["leftover_services"], serde_json::json!([]));
    r
}

#[test]
fn the_self_collision_term_keeps_the_hand_out_of_the_base() {
    let env = test_env!("self-collision-on");
    let r = reach_into_the_deck(&env, true);
    let s = &r["simbridge"]["self_contacts"];
    assert_eq!(s["contacts"], serde_json::json!([]), "{s}");
    let min = f(&r, "simbridge.self_contacts.min_clearance_m");
    assert!(min > 0.0, "{s}");
}

#[test]
fn without_the_self_collision_term_the_hand_goes_into_the_base() {
    let env = test_env!("self-collision-off");
    let r = reach_into_the_deck(&env, false);
    let s = &r["simbridge"]["self_contacts"];
    let contacts = s["contacts"].as_array().unwrap();
    assert!(
        contacts
            .iter()
            .any(|c| c["link_a"] == "base_link" && c["link_b"] == "panda_hand"),
        "{s}"
    );
}
