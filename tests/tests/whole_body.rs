//! Every link of the robot kept clear of obstacles that are really there: the scene's
//! obstacles are built into the simulated world and published by the bridge, the planner's
//! whole-body clearance term keeps the base and every arm link away from them, and the
//! bridge measures each link's clearance against the description's own shapes and counts
//! every contact. A table and a wall on the reach sequence (the base passes the wall's end,
//! the hand reaches over the table): no contact with the term, contacts without it (so the
//! obstacles are in the way and the term is what avoids them); a person walking across the
//! way to the targets, there and back, who never touches the robot; the door opened beside a
//! cabinet in the physics world; bad obstacles refused with the file and key named.

use pathwise_tests::{f, test_env};
use std::time::Duration;

const KINEMATIC_TOML: &str = include_str!("../../config/kinematic.toml");

/// (link, smallest clearance) of a report's obstacle section, and its contacts.
fn clearances(r: &serde_json::Value) -> (Vec<(String, f64)>, Vec<serde_json::Value>) {
    let o = &r["simbridge"]["obstacles"];
    let links = o["link_min_clearance_m"]
        .as_object()
        .unwrap_or_else(|| panic!("no link clearances in {o}"))
        .iter()
        .map(|(k, v)| (k.clone(), v.as_f64().unwrap()))
        .collect();
    (links, o["contacts"].as_array().unwrap().clone())
}

#[test]
fn the_reach_sequence_passes_a_wall_and_reaches_over_a_table_touching_neither() {
    let env = test_env!("whole-body-reach");
    let (out, r) = env.sim(&["reach", "--scene", "table-and-wall"], 300);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "sim reach failed:\n{stderr}");
    assert_eq!(f(&r, "task.reached"), 4.0, "{}", r["task"]);
    let (links, contacts) = clearances(&r);
    assert!(contacts.is_empty(), "contacts: {contacts:?}");
    // every link with shapes was measured, the base and the hand among them
    for l in ["base_link", "panda_link4", "panda_hand"] {
        assert!(links.iter().any(|(k, _)| k == l), "{l} in {links:?}");
    }
    let min = f(&r, "simbridge.obstacles.min_clearance_m");
    assert!(min > 0.0, "closest approach {min}");
    // the hand went over the table, close: the obstacles were in the way
    assert!(min < 0.2, "closest approach {min}");
    assert_eq!(f(&r, "planner.obstacles_rejected"), 0.0);
    assert!(f(&r, "lowlevel.max_velocity_ratio") <= 1.0);
    assert_eq!(r["ipc"]["leftover_services"], serde_json::json!([]));
}

#[test]
fn without_the_clearance_term_the_same_sequence_hits_the_table() {
    let env = test_env!("whole-body-off");
    let cfg = env.path("no_clearance.toml");
    std::fs::write(
        &cfg,
        format!("{KINEMATIC_TOML}\n[collision]\nobstacles = false\n"),
    )
    .unwrap();
    let (out, r) = env.sim(
        &[
            "reach",
            "--scene",
            "table-and-wall",
            "--config",
            cfg.to_str().unwrap(),
        ],
        300,
    );
    assert!(!out.status.success(), "a contact fails the run");
    let (_, contacts) = clearances(&r);
    assert!(
        contacts
            .iter()
            .any(|c| c["obstacle"] == "table" && c["count"].as_u64().unwrap() > 0),
        "contacts: {contacts:?}"
    );
    assert_eq!(f(&r, "simbridge.obstacles.min_clearance_m"), 0.0);
}

#[test]
fn a_person_walking_across_the_way_never_touches_the_robot_that_reaches_beyond() {
    let env = test_env!("whole-body-person");
    let (out, r) = env.sim(&["reach", "--scene", "person"], 300);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "sim reach failed:\n{stderr}");
    // the second target lies beyond the person's line, the third before it again
    assert_eq!(f(&r, "task.reached"), 3.0, "{}", r["task"]);
    let (_, contacts) = clearances(&r);
    assert!(contacts.is_empty(), "contacts: {contacts:?}");
    let min = f(&r, "simbridge.obstacles.min_clearance_m");
    assert!(min > 0.0, "closest approach {min}");
    // the person came by: within a metre of a link (0.12 to 0.56 m over five seeds)
    assert!(min < 1.0, "closest approach {min}");
    assert_eq!(
        r["simbridge"]["obstacles"]["min_clearance_obstacle"],
        "person"
    );
    assert!(f(&r, "lowlevel.max_velocity_ratio") <= 1.0);
}

#[test]
fn the_door_opens_beside_a_cabinet_the_robot_never_touches() {
    let env = test_env!("whole-body-door");
    let (out, r) = env.sim(&["door", "--scene", "cabinet"], 300);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "sim door failed:\n{stderr}");
    let (links, contacts) = clearances(&r);
    assert!(contacts.is_empty(), "contacts: {contacts:?}");
    assert!(links.iter().all(|(_, d)| *d > 0.0), "{links:?}");
    assert!(f(&r, "task.object_error") <= f(&r, "task.tolerance"));
}

#[test]
fn bad_obstacles_are_refused_naming_the_file_and_key() {
    let env = test_env!("whole-body-bad");
    let cases = [
        (
            "[[obstacle]]\nname = \"post\"\nshape = \"capsule\"\nradius = 0.2\nheight = 0.3\nposition = [1.0, 0.0, 0.5]\n",
            "scene.obstacle[0].height",
        ),
        (
            "[[obstacle]]\nname = \"walker\"\nshape = \"sphere\"\nradius = 0.2\npath = [[0.0, 0.0, 1.0, 0.5], [2.0, 2.0, 1.0, 0.5]]\nrepeat = true\n",
            "ends at its first waypoint",
        ),
        (
            "[[obstacle]]\nname = \"box\"\nsize = [1.0, 1.0, 1.0]\n",
            "scene.obstacle[0].position",
        ),
        ("[[obstacle]]\nname = \"x\"\nshape = \"cone\"\n", "cone"),
    ];
    for (i, (text, want)) in cases.iter().enumerate() {
        let file = env.path(&format!("scene{i}.toml"));
        std::fs::write(&file, text).unwrap();
        let out = env.run(
            &["sim", "reach", "--scene", file.to_str().unwrap()],
            Duration::from_secs(60),
        );
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{text}: {stderr}");
        assert!(stderr.contains(want), "{text}: wanted {want:?} in {stderr}");
        assert!(
            stderr.contains(file.file_name().unwrap().to_str().unwrap()),
            "names the file: {stderr}"
        );
    }
}
