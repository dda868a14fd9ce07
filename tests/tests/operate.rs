//! The installed stack, operated end to end: `pathwise install` into a scratch prefix, the
//! three processes started exactly as the installed units' `ExecStart` lines say (the bridge
//! as `simbridge --clock realtime`, as the bridge unit's comment tells for bring-up without
//! the robot), then driven only through `pathwise task` and `pathwise status`: a reach target
//! is reached, the drawer opens, a reach from the hooked handle is reached, a flood of tasks
//! stalls neither the planner nor the tracker, `task stop` brings the robot to rest, and
//! `status` turns red when the tracker is killed and green again when it is restarted. The
//! installed view unit serves the stack in Foxglove meanwhile: transforms, and the drawer of
//! the installed configuration.

use foxglove::messages::{FrameTransforms, SceneUpdate};
use foxglove::Decode;
use pathwise::scene::LiveClient;
use pathwise_shared::config::{object_catalogue, PathwiseConfig};
use pathwise_shared::ipc;
use pathwise_shared::services::ServiceNames;
use pathwise_shared::{Command as Cmd, RobotState, TaskStatus};
use pathwise_tests::test_env;
use std::process::{Child, Command, Output, Stdio};
use std::time::{Duration, Instant};

/// The `ExecStart` line of an installed unit, as program and arguments.
fn exec_start(unit: &std::path::Path) -> Vec<String> {
    let text = std::fs::read_to_string(unit).unwrap();
    let line = text
        .lines()
        .find(|l| l.starts_with("ExecStart="))
        .unwrap_or_else(|| panic!("{}: no ExecStart", unit.display()));
    line["ExecStart=".len()..]
        .split_whitespace()
        .map(str::to_string)
        .collect()
}

struct Stack {
    children: Vec<(String, Child)>,
}

impl Stack {
    fn start(&mut self, name: &str, argv: &[String], log: &std::path::Path) {
        let file = std::fs::File::create(log).unwrap();
        let child = Command::new(&argv[0])
            .args(&argv[1..])
            .env_remove("PATHWISE_PREFIX")
            .stdin(Stdio::null())
            .stdout(Stdio::null())
            .stderr(file)
            .spawn()
            .unwrap_or_else(|e| panic!("{name}: {e}"));
        self.children.push((name.to_string(), child));
    }

    fn kill(&mut self, name: &str) {
        let i = self.children.iter().position(|(n, _)| n == name).unwrap();
        let (_, mut c) = self.children.remove(i);
        let _ = c.kill();
        let _ = c.wait();
    }
}

impl Drop for Stack {
    fn drop(&mut self) {
        // the planner first, the bridge last, as systemd stops the target
        for (_, c) in self.children.iter_mut().rev() {
            // SAFETY: a pid we spawned and have not reaped.
            unsafe { libc::kill(c.id() as i32, libc::SIGTERM) };
        }
        for (_, c) in self.children.iter_mut() {
            let _ = c.wait();
        }
    }
}

fn text(o: &Output) -> String {
    format!(
        "exit {:?}\nstdout:\n{}\nstderr:\n{}",
        o.status.code(),
        String::from_utf8_lossy(&o.stdout),
        String::from_utf8_lossy(&o.stderr)
    )
}

#[test]
fn the_installed_stack_reaches_opens_the_drawer_stops_and_reports_its_health() {
    let env = test_env!("operate");
    // install's service prefix is at most 32 characters
    let prefix = format!("op{}-{}", std::process::id(), env.dir.as_os_str().len());
    let root = env.path("root");
    let bin = env!("CARGO_BIN_EXE_pathwise-under-test");
    let run = |args: &[&str], limit: u64| -> Output {
        let mut all = args.to_vec();
        all.extend(["--prefix", &prefix]);
        let mut c = Command::new(bin)
            .args(&all)
            .env_remove("PATHWISE_PREFIX")
            .stdin(Stdio::null())
            .stdout(Stdio::piped())
            .stderr(Stdio::piped())
            .spawn()
            .unwrap();
        let until = Instant::now() + Duration::from_secs(limit);
        while c.try_wait().unwrap().is_none() {
            if Instant::now() > until {
                let _ = c.kill();
                panic!("pathwise {all:?} did not finish within {limit} s");
            }
            std::thread::sleep(Duration::from_millis(20));
        }
        c.wait_with_output().unwrap()
    };
    let install = Command::new(bin)
        .args([
            "install",
            "--prefix",
            root.to_str().unwrap(),
            "--service-prefix",
            &prefix,
        ])
        .output()
        .unwrap();
    assert!(install.status.success(), "{}", text(&install));
    // the robot cell of this test has the drawer: the operator's edit of the installed file
    let config = root.join("etc/pathwise/pathwise.toml");
    let mut cfg = PathwiseConfig::load(Some(&config)).unwrap();
    cfg.sim.object = object_catalogue(None)
        .unwrap()
        .into_iter()
        .find(|o| o.name == "drawer")
        .unwrap();
    std::fs::write(&config, toml_of(&cfg)).unwrap();
    let units = root.join("lib/systemd/system");
    let mut bridge = exec_start(&units.join("pathwise-bridge.service"));
    let at = bridge.iter().position(|a| a == "hwbridge").unwrap();
    bridge.splice(
        at..=at,
        ["simbridge".to_string(), "--clock".into(), "realtime".into()],
    );
    let lowlevel = exec_start(&units.join("pathwise-lowlevel.service"));
    let controller = exec_start(&units.join("pathwise-controller.service"));
    assert!(lowlevel.contains(&prefix) && controller.contains(&prefix));
    let mut stack = Stack {
        children: Vec::new(),
    };
    // status before anything runs: every process missing
    let o = run(&["status"], 30);
    assert_eq!(o.status.code(), Some(1), "{}", text(&o));
    let o = run(&["task", "hold"], 30);
    assert_eq!(o.status.code(), Some(1), "no stack: {}", text(&o));
    assert!(String::from_utf8_lossy(&o.stderr).contains("no controller answers"));
    stack.start("bridge", &bridge, &env.path("bridge.log"));
    stack.start("lowlevel", &lowlevel, &env.path("lowlevel.log"));
    stack.start("controller", &controller, &env.path("controller.log"));
    let wait_healthy = |what: &str| {
        let until = Instant::now() + Duration::from_secs(60);
        loop {
            let o = run(&["status", "--json"], 30);
            if o.status.code() == Some(0) {
                return serde_json::from_slice::<serde_json::Value>(&o.stdout).unwrap();
            }
            assert!(
                Instant::now() < until,
                "{what}: never healthy: {}",
                text(&o)
            );
            std::thread::sleep(Duration::from_millis(200));
        }
    };
    let v = wait_healthy("start");
    assert_eq!(v["processes"]["lowlevel"]["health"], "up");
    assert_eq!(v["task"]["kind"], "none");
    // the installed view unit, on a port of its own
    let mut view = exec_start(&units.join("pathwise-view.service"));
    assert!(view.contains(&prefix), "{view:?}");
    view.extend(["--address".into(), "127.0.0.1:0".into()]);
    let view_log = env.path("view.log");
    stack.start("view", &view, &view_log);
    let until = Instant::now() + Duration::from_secs(30);
    let address = loop {
        let log = std::fs::read_to_string(&view_log).unwrap_or_default();
        if let Some(rest) = log.split("view: ws://").nth(1) {
            break rest.split_whitespace().next().unwrap().to_string();
        }
        assert!(Instant::now() < until, "view printed no address: {log}");
        std::thread::sleep(Duration::from_millis(50));
    };
    let mut viewer = LiveClient::connect(&address, Duration::from_secs(20)).unwrap();
    viewer
        .subscribe(&["/tf", "/scene"], Duration::from_secs(20))
        .unwrap();
    let (mut transforms, mut drawer) = (0, false);
    let until = Instant::now() + Duration::from_secs(30);
    while (transforms < 10 || !drawer) && Instant::now() < until {
        let Some(m) = viewer.next_message(Duration::from_secs(1)).unwrap() else {
            continue;
        };
        if m.topic == "/tf" {
            let tf = FrameTransforms::decode(m.payload.as_slice()).unwrap();
            assert!(tf
                .transforms
                .iter()
                .any(|t| t.child_frame_id == "panda_hand"));
            transforms += 1;
        } else {
            let scene = SceneUpdate::decode(m.payload.as_slice()).unwrap();
            drawer |= scene.entities.iter().any(|e| e.id == "object/drawer");
        }
    }
    assert!(
        transforms >= 10 && drawer,
        "view: {transforms} transforms, drawer {drawer}"
    );
    drop(viewer);
    // a test-side view of the physical world: state and the tracker's commands
    let node = ipc::node("operate-test").unwrap();
    let names = ServiceNames::new(&prefix);
    let state_sub = ipc::latest_subscriber::<RobotState>(&node, &names.state()).unwrap();
    let cmd_sub = ipc::latest_subscriber::<Cmd>(&node, &names.command()).unwrap();
    let status_sub = ipc::latest_subscriber::<TaskStatus>(&node, &names.task_status()).unwrap();
    let newest_state = || {
        let until = Instant::now() + Duration::from_secs(5);
        loop {
            if let Some(s) = ipc::take_latest(&state_sub) {
                return s;
            }
            assert!(Instant::now() < until, "no state");
            std::thread::sleep(Duration::from_millis(2));
        }
    };

    // 1. a reach target, in the base frame
    let o = run(
        &[
            "task",
            "--timeout",
            "40",
            "reach",
            "--position",
            "0.5,0.3,0.7",
            "--frame",
            "base",
            "--json",
        ],
        120,
    );
    assert_eq!(o.status.code(), Some(0), "reach: {}", text(&o));
    let r: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(r["state"], "reached", "{r}");
    assert!(r["position_error_m"].as_f64().unwrap() < 0.03, "{r}");

    // 2. the drawer opens; the world says so
    let o = run(
        &["task", "--timeout", "120", "open", "--object", "drawer"],
        240,
    );
    assert_eq!(o.status.code(), Some(0), "open: {}", text(&o));
    let s = newest_state();
    assert!(
        (s.object_q[0] - 0.5).abs() < 0.03,
        "drawer at {} after the open task",
        s.object_q[0]
    );
    let v = wait_healthy("after open");
    assert_eq!(v["task"]["kind"], "open");
    assert_eq!(v["task"]["state"], "reached");
    assert!(
        v["processes"]["lowlevel"]["details"]["max_velocity_ratio"]
            .as_f64()
            .unwrap()
            <= 1.0
    );

    // 3. a reach given while the finger is hooked on the drawer's handle: the hand leaves
    //    the handle for the target, every command within its limits
    let o = run(
        &[
            "task",
            "--timeout",
            "40",
            "reach",
            "--position",
            "0.5,0.3,0.7",
            "--frame",
            "base",
        ],
        120,
    );
    assert_eq!(
        o.status.code(),
        Some(0),
        "reach from the handle: {}",
        text(&o)
    );
    let v = wait_healthy("after the reach from the handle");
    assert!(
        v["processes"]["lowlevel"]["details"]["max_velocity_ratio"]
            .as_f64()
            .unwrap()
            <= 1.0
    );

    // 4. a flood of tasks from a script: the planner goes on planning, the tracker ticking
    let planner_sub =
        ipc::latest_subscriber::<pathwise_shared::PlannerStats>(&node, &names.planner_stats())
            .unwrap();
    let tracker_sub =
        ipc::latest_subscriber::<pathwise_shared::TrackerStats>(&node, &names.tracker_stats())
            .unwrap();
    let newest = |f: &dyn Fn() -> Option<(u64, u64)>| {
        let until = Instant::now() + Duration::from_secs(5);
        loop {
            if let Some(x) = f() {
                return x;
            }
            assert!(Instant::now() < until, "no statistics");
            std::thread::sleep(Duration::from_millis(5));
        }
    };
    let counts = || {
        let p = newest(&|| ipc::take_latest(&planner_sub).map(|p| (p.iterations, 0)));
        let t = newest(&|| ipc::take_latest(&tracker_sub).map(|t| (t.ticks, 0)));
        (p.0, t.0)
    };
    let (it0, ticks0) = counts();
    let flood = ipc::task_publisher(&node, &names.task()).unwrap();
    let start = Instant::now();
    let mut sent = 0u64;
    while start.elapsed() < Duration::from_secs(2) {
        sent += 1;
        let _ = flood.send_copy(pathwise_shared::Task {
            header: pathwise_shared::Header::new(sent, 777, 0),
            task_id: sent,
            kind: pathwise_shared::Task::HOLD,
            ..pathwise_shared::Task::default()
        });
        if sent.is_multiple_of(64) {
            std::thread::sleep(Duration::from_millis(1));
        }
    }
    let (it1, ticks1) = counts();
    assert!(sent > 2000, "the flood sent only {sent} tasks");
    assert!(
        it1 > it0 + 20,
        "the planner stalled under the flood: {it0} -> {it1} iterations"
    );
    assert!(
        ticks1 > ticks0 + 1000,
        "the tracker stalled: {ticks0} -> {ticks1} ticks"
    );
    drop(flood);
    let v = wait_healthy("after the flood");
    assert!(
        v["processes"]["controller"]["details"]["tasks_received"]
            .as_u64()
            .unwrap()
            > 10
    );

    // 5. stop while moving: the tracker's commands reach zero within its ramp time, the
    //    robot comes to rest, and the plans have ended
    let o = run(
        &[
            "task",
            "--no-wait",
            "reach",
            "--position",
            "0.6,-0.4,0.9",
            "--frame",
            "base",
        ],
        30,
    );
    assert_eq!(o.status.code(), Some(0), "reach --no-wait: {}", text(&o));
    let until = Instant::now() + Duration::from_secs(10);
    loop {
        let s = newest_state();
        if s.qdot().iter().any(|v| v.abs() > 0.05) {
            break;
        }
        assert!(
            Instant::now() < until,
            "the robot never moved for the reach"
        );
    }
    let mut stop = Command::new(bin)
        .args(["task", "stop", "--prefix", &prefix])
        .env_remove("PATHWISE_PREFIX")
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    // commands as the tracker sends them, while the stop goes through
    let mut commands: Vec<(i64, f64)> = Vec::new();
    let mut accepted_ns = None;
    let until = Instant::now() + Duration::from_secs(20);
    while stop.try_wait().unwrap().is_none() {
        while let Ok(Some(c)) = cmd_sub.receive() {
            let c = *c.payload();
            let vmax = c.velocity[..c.n_dof as usize]
                .iter()
                .fold(0.0f64, |m, v| m.max(v.abs()));
            commands.push((c.header.stamp_ns, vmax));
        }
        if let Some(st) = ipc::take_latest(&status_sub) {
            if st.current.kind == pathwise_shared::Task::STOP && accepted_ns.is_none() {
                accepted_ns = Some(st.accepted_ns);
            }
        }
        assert!(Instant::now() < until, "task stop did not finish");
        std::thread::sleep(Duration::from_micros(200));
    }
    let o = stop.wait_with_output().unwrap();
    assert_eq!(o.status.code(), Some(0), "stop: {}", text(&o));
    let accepted = accepted_ns.expect("the stop's acceptance was seen");
    let ramp = cfg.tracker.ramp_time_s;
    let zero_at = commands
        .iter()
        .find(|(t, v)| *t >= accepted && *v < 1e-9)
        .map(|(t, _)| (t - accepted) as f64 * 1e-9)
        .unwrap_or_else(|| panic!("no zero command after the stop: {:?}", commands.last()));
    // the ramp itself, plus one plan poll of the tracker and the stop's one-knot plan
    assert!(
        zero_at <= ramp + 0.03,
        "commands zero {zero_at:.3} s after the stop was accepted (ramp {ramp} s)"
    );
    let s = newest_state();
    assert!(
        s.qdot().iter().all(|v| v.abs() < 0.02),
        "not at rest after the stop: {:?}",
        s.qdot()
    );
    let v = wait_healthy("after stop");
    assert_eq!(v["task"]["kind"], "stop");
    assert_eq!(v["processes"]["controller"]["details"]["planning"], false);

    // 6. the tracker killed: status red, naming it; restarted: green
    stack.kill("lowlevel");
    std::thread::sleep(Duration::from_millis(1500));
    let o = run(&["status"], 30);
    assert_eq!(o.status.code(), Some(1), "{}", text(&o));
    assert!(
        String::from_utf8_lossy(&o.stderr).contains("lowlevel:"),
        "{}",
        text(&o)
    );
    stack.start("lowlevel", &lowlevel, &env.path("lowlevel-2.log"));
    let v = wait_healthy("tracker restarted");
    assert_eq!(v["processes"]["lowlevel"]["health"], "up");
}

fn toml_of(cfg: &PathwiseConfig) -> String {
    toml::to_string(cfg).unwrap()
}
