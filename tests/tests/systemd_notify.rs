//! The processes speak systemd's notification protocol for real (`Type=notify`,
//! `WatchdogSec=` in `deploy/systemd/`): each is started as systemd would, with
//! `$NOTIFY_SOCKET` and `$WATCHDOG_USEC`, and the test plays systemd's side of the socket.
//! READY=1 must come only once a process serves (the tracker: after it has ticked on a state
//! from the bridge; the planner: once it has a state and answers tasks, with or without one),
//! and WATCHDOG=1 must keep coming while its loop runs, idle or planning.

use pathwise_shared::ipc;
use pathwise_shared::services::ServiceNames;
use pathwise_shared::{Header, Task};
use pathwise_tests::test_env;
use std::os::unix::net::UnixDatagram;
use std::process::{Child, Stdio};
use std::time::{Duration, Instant};

struct Unit {
    child: Child,
    socket: UnixDatagram,
}

impl Unit {
    /// Messages received within `wait`.
    fn messages(&self, wait: Duration) -> Vec<String> {
        let until = Instant::now() + wait;
        let mut out = Vec::new();
        let mut buf = [0u8; 512];
        while Instant::now() < until {
            self.socket
                .set_read_timeout(Some(until - Instant::now() + Duration::from_millis(1)))
                .unwrap();
            if let Ok(k) = self.socket.recv(&mut buf) {
                out.push(String::from_utf8_lossy(&buf[..k]).into_owned());
            }
        }
        out
    }

    /// Discards what has queued up so far.
    fn drain(&self) {
        self.socket.set_nonblocking(true).unwrap();
        let mut buf = [0u8; 512];
        while self.socket.recv(&mut buf).is_ok() {}
        self.socket.set_nonblocking(false).unwrap();
    }

    /// Waits up to `limit` for a message starting with `what`.
    fn wait_for(&self, what: &str, limit: Duration) -> bool {
        let until = Instant::now() + limit;
        let mut buf = [0u8; 512];
        while Instant::now() < until {
            self.socket
                .set_read_timeout(Some(Duration::from_millis(50)))
                .unwrap();
            if let Ok(k) = self.socket.recv(&mut buf) {
                if buf[..k].starts_with(what.as_bytes()) {
                    return true;
                }
            }
        }
        false
    }
}

impl Drop for Unit {
    fn drop(&mut self) {
        // SAFETY: a pid we spawned and have not reaped.
        unsafe { libc::kill(self.child.id() as i32, libc::SIGTERM) };
        let _ = self.child.wait();
    }
}

fn start(env: &pathwise_tests::TestEnv, role: &[&str]) -> Unit {
    let path = env.path(&format!("{}.notify", role[0]));
    let _ = std::fs::remove_file(&path);
    let socket = UnixDatagram::bind(&path).unwrap();
    let mut args = role.to_vec();
    args.extend(["--clock", "realtime", "--prefix", &env.prefix]);
    let child = env
        .command(&args)
        .env("NOTIFY_SOCKET", &path)
        .env("WATCHDOG_USEC", "200000")
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    Unit { child, socket }
}

#[test]
fn ready_comes_once_each_process_serves_and_the_watchdog_is_fed_from_its_loop() {
    let env = test_env!("sd-notify");
    // the tracker alone has no state to track: not ready
    let tracker = start(&env, &["lowlevel"]);
    let early = tracker.messages(Duration::from_millis(1500));
    assert!(
        !early.iter().any(|m| m.starts_with("READY=1")),
        "tracker ready without a bridge: {early:?}"
    );
    let bridge = start(&env, &["simbridge"]);
    assert!(
        bridge.wait_for("READY=1", Duration::from_secs(20)),
        "bridge never ready"
    );
    assert!(
        tracker.wait_for("READY=1", Duration::from_secs(10)),
        "tracker never ready"
    );
    // the planner serves tasks once it has a state: ready without one, fed while idle
    let planner = start(&env, &["controller", "--task", "manipulation"]);
    assert!(
        planner.wait_for("READY=1", Duration::from_secs(20)),
        "planner never ready"
    );
    planner.drain();
    let idle = planner.messages(Duration::from_millis(1000));
    let fed = idle.iter().filter(|m| *m == "WATCHDOG=1").count();
    assert!(
        (5..=15).contains(&fed),
        "idle planner: {fed} watchdog messages in 1 s: {idle:?}"
    );
    // and planning
    let node = ipc::node("sd-notify-test").unwrap();
    let names = ServiceNames::new(&env.prefix);
    let task_pub = ipc::task_publisher(&node, &names.task()).unwrap();
    let _ = task_pub.send_copy(Task {
        header: Header::new(1, 99, 0),
        task_id: 1,
        kind: Task::MANIPULATE,
        object_target: 1.57,
        ..Task::default()
    });
    let stats =
        ipc::latest_subscriber::<pathwise_shared::PlannerStats>(&node, &names.planner_stats())
            .unwrap();
    let until = Instant::now() + Duration::from_secs(20);
    while ipc::take_latest(&stats).is_none() {
        assert!(Instant::now() < until, "the planner never planned the task");
        std::thread::sleep(Duration::from_millis(20));
    }
    // WatchdogSec 0.2 s: a message every 0.1 s from each running loop
    for (name, unit) in [
        ("bridge", &bridge),
        ("tracker", &tracker),
        ("planner", &planner),
    ] {
        unit.drain();
        let msgs = unit.messages(Duration::from_millis(1000));
        let fed = msgs.iter().filter(|m| *m == "WATCHDOG=1").count();
        assert!(
            (5..=15).contains(&fed),
            "{name}: {fed} watchdog messages in 1 s: {msgs:?}"
        );
    }
}
