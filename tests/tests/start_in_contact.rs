//! A robot that starts in contact is planned out of it, not frozen: a crate placed into the
//! front of the base on the kinematic world (nothing physical pushes it out). The controller
//! says so and counts the plans it made in contact; the bridge reports the contact as one
//! the run started in and left; the target behind the robot is reached with no other
//! contact.

use pathwise_tests::{f, test_env};

const CRATE: &str = "[[obstacle]]\nname = \"crate\"\nshape = \"box\"\nsize = [0.4, 0.6, 0.4]\nposition = [0.62, 0.0, 0.2]\n";

const TARGET_BEHIND: &str = "[[target]]\nposition = [-1.0, 0.3, 0.6]\nrpy = [3.14159, 0.0, 3.0]\n";

#[test]
fn a_start_inside_an_obstacle_is_reported_and_left() {
    let env = test_env!("start-in-contact");
    let scene = env.path("crate.toml");
    std::fs::write(&scene, CRATE).unwrap();
    let targets = env.path("behind.toml");
    std::fs::write(&targets, TARGET_BEHIND).unwrap();
    let (out, r) = env.sim(
        &[
            "reach",
            "--scene",
            scene.to_str().unwrap(),
            "--targets",
            targets.to_str().unwrap(),
        ],
        300,
    );
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "sim reach failed:\n{stderr}");
    let contacts = r["simbridge"]["obstacles"]["contacts"].as_array().unwrap();
    assert_eq!(contacts.len(), 1, "{contacts:?}");
    let c = &contacts[0];
    assert_eq!(c["link"], "base_link", "{c}");
    assert_eq!(c["at_start"], true, "{c}");
    assert_eq!(c["at_end"], false, "{c}");
    assert_eq!(c["count"], 1, "{c}");
    let planned_in_contact = f(&r, "planner.plans_in_contact");
    assert!(planned_in_contact >= 1.0, "{}", r["planner"]);
    assert_eq!(f(&r, "task.reached"), 1.0, "{}", r["task"]);
}
