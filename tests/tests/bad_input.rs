//! Bad files and a second process in a taken role: a clear message naming the file, key and
//! value, exit code 2 for bad input, and nothing started.

use pathwise_tests::test_env;
use std::time::Duration;

const LIMIT: Duration = Duration::from_secs(60);

fn stderr(o: &std::process::Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

#[test]
fn an_out_of_range_config_value_is_named_with_its_allowed_range() {
    let env = test_env!("badcfg");
    let cfg = env.path("bad.toml");
    std::fs::write(&cfg, "[tracker]\nramp_time_s = -1.0\n").unwrap();
    let o = env.run(&["lowlevel", "--config", cfg.to_str().unwrap()], LIMIT);
    assert_eq!(o.status.code(), Some(2));
    let e = stderr(&o);
    assert!(
        e.contains("bad.toml") && e.contains("tracker.ramp_time_s"),
        "{e}"
    );
    assert!(e.contains("-1.0") && e.contains("allowed"), "{e}");
}

#[test]
fn an_unknown_config_key_is_refused_with_its_line() {
    let env = test_env!("unknownkey");
    let cfg = env.path("typo.toml");
    std::fs::write(&cfg, "[tracker]\nramp_tme_s = 0.05\n").unwrap();
    let o = env.run(&["simbridge", "--config", cfg.to_str().unwrap()], LIMIT);
    assert_eq!(o.status.code(), Some(2));
    let e = stderr(&o);
    assert!(
        e.contains("typo.toml") && e.contains("ramp_tme_s") && e.contains("line 2"),
        "{e}"
    );
}

#[test]
fn a_malformed_urdf_names_the_file_and_the_joint() {
    let env = test_env!("badurdf");
    let urdf = env.path("broken.urdf");
    std::fs::write(
        &urdf,
        r#"<robot name="r"><link name="a"/><link name="b"/>
        <joint name="j1" type="revolute"><parent link="a"/><child link="b"/>
        <axis xyz="0 0 1"/><limit lower="1" upper="-1" velocity="1" effort="1"/></joint></robot>"#,
    )
    .unwrap();
    let o = env.run(&["robot", "inspect", urdf.to_str().unwrap()], LIMIT);
    assert_eq!(o.status.code(), Some(2));
    let e = stderr(&o);
    assert!(
        e.contains("broken.urdf") && e.contains("'j1'") && e.contains("lower"),
        "{e}"
    );

    std::fs::write(&urdf, "<robot name=\"r\"><link name=\"a\">").unwrap();
    let o = env.run(&["robot", "inspect", urdf.to_str().unwrap()], LIMIT);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("broken.urdf"), "{}", stderr(&o));
}

#[test]
fn a_second_tracker_on_the_same_stack_is_refused() {
    let env = test_env!("tworoles");
    let mut first = env
        .command(&["lowlevel", "--prefix", &env.prefix])
        .spawn()
        .unwrap();
    std::thread::sleep(Duration::from_millis(500));
    let second = env.run(&["lowlevel", "--prefix", &env.prefix], LIMIT);
    // SAFETY: signalling a child we spawned.
    unsafe { libc_kill(first.id() as i32) };
    let _ = first.wait();
    assert_eq!(second.status.code(), Some(1));
    let e = stderr(&second);
    assert!(e.contains("another process in the same role"), "{e}");
}

unsafe extern "C" {
    fn kill(pid: i32, sig: i32) -> i32;
}

/// SIGTERM a process.
unsafe fn libc_kill(pid: i32) {
    // SAFETY: plain syscall wrapper.
    unsafe { kill(pid, 15) };
}

#[test]
fn bad_planner_parameters_are_refused_with_key_and_range() {
    let env = test_env!("badplanner");
    let base = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../config/kinematic.toml"
    ))
    .unwrap();
    // (what to change in the kinematic task's configuration, the key the error must name)
    let cases = [
        (
            "[planner]\n",
            "[planner]\nsigma = [0.05, 0.05, -0.25, 0.25, 0.25, 0.25, 0.25, 0.25, 0.25]\n",
            "planner.sigma[2]",
        ),
        (
            "[planner]\n",
            "[planner]\nsigma = [0.05, 0.05, 0.25]\n",
            "planner.sigma",
        ),
        ("horizon_s = 1.0", "horizon_s = 0.0", "planner.horizon_s"),
        (
            "[planner]\n",
            "[planner]\nfilter_window = [500, 50, 10, 10, 10, 10, 10, 10, 10]\n",
            "planner.filter_window[0]",
        ),
        ("rollouts = 200", "rollouts = 0", "planner.rollouts"),
        (
            "[planner]\n",
            "[planner]\niteration_budget_ms = -1.0\n",
            "planner.iteration_budget_ms",
        ),
        (
            "[planner]\n",
            "[planner]\niteration_budget_ms = 5.0\nmax_rollouts = 50\n",
            "planner.max_rollouts",
        ),
        ("[planner]\n", "[planner]\nmomentum = 0.5\n", "momentum"),
    ];
    for (i, (from, to, key)) in cases.iter().enumerate() {
        assert!(base.contains(from), "case {i}: the base config changed");
        let cfg = env.path(&format!("planner{i}.toml"));
        std::fs::write(&cfg, base.replacen(from, to, 1)).unwrap();
        let o = env.run(
            &[
                "controller",
                "--task",
                "reach",
                "--config",
                cfg.to_str().unwrap(),
            ],
            LIMIT,
        );
        assert_eq!(o.status.code(), Some(2), "case {i}: {}", stderr(&o));
        let e = stderr(&o);
        assert!(
            e.contains(key) && e.contains(&format!("planner{i}.toml")),
            "case {i}: {e}"
        );
        assert!(
            e.contains("allowed") || e.contains("unknown field"),
            "case {i}: {e}"
        );
    }
}

#[test]
fn an_unknown_object_and_a_bad_catalogue_entry_are_refused_by_name() {
    let env = test_env!("badobject");
    let o = env.run(&["sim", "door", "--object", "sofa"], LIMIT);
    assert_eq!(o.status.code(), Some(2));
    let e = stderr(&o);
    assert!(
        e.contains("sofa") && e.contains("drawer") && e.contains("dishwasher"),
        "{e}"
    );
    // a catalogue whose hook is not perpendicular to the finger
    let cat = env.path("objects.toml");
    let door = pathwise_shared::config::OBJECTS_TOML
        .split("[[object]]")
        .nth(1)
        .unwrap()
        .replace(
            "hook_direction = [0.0, 0.0, 1.0]",
            "hook_direction = [0.0, 1.0, 0.0]",
        );
    std::fs::write(&cat, format!("[[object]]{door}")).unwrap();
    let o = env.run(&["sim", "door", "--objects", cat.to_str().unwrap()], LIMIT);
    assert_eq!(o.status.code(), Some(2));
    let e = stderr(&o);
    assert!(
        e.contains("objects.toml")
            && e.contains("sim.object.hook_direction")
            && e.contains("perpendicular"),
        "{e}"
    );
    // a counterbalance beyond twice the panel's weight
    let flap = pathwise_shared::config::OBJECTS_TOML
        .split("[[object]]")
        .nth(3)
        .unwrap()
        .replace("counterbalance = 1.5", "counterbalance = 2.5");
    assert!(flap.contains("counterbalance = 2.5"), "{flap}");
    std::fs::write(&cat, format!("[[object]]{flap}")).unwrap();
    let o = env.run(&["sim", "door", "--objects", cat.to_str().unwrap()], LIMIT);
    assert_eq!(o.status.code(), Some(2));
    let e = stderr(&o);
    assert!(
        e.contains("sim.object.counterbalance") && e.contains("2.5") && e.contains("0 ..= 2"),
        "{e}"
    );
}
