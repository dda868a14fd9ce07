//! The Ridgeback over ROS 2 (ros2-client on RustDDS, no ROS installation): velocity commands
//! as `geometry_msgs/TwistStamped` at `hardware.base_rate_hz`, odometry from
//! `nav_msgs/Odometry`, optionally the pose from motion capture (`geometry_msgs/PoseStamped`).
//!
//! All ROS 2 work runs on the driver's own thread. The bridge's 1 kHz loop only reads the
//! newest pose and velocity (a sequence lock over atomics) and stores the newest command
//! (atomics): no lock, no allocation, no waiting. The thread sends zero velocity when the
//! loop's commands stop coming for [`COMMAND_HOLD_NS`], and when the driver is dropped it
//! sends zero [`STOP_REPEATS`] times, a period apart, before it leaves the DDS domain.

use super::ros2_msgs::{Header, Odometry, PoseStamped, Time, Twist, TwistStamped, Vector3};
use super::ros2_node::{node, topic};
use super::{BaseDriver, BaseError, StartError, BASE_DOF};
use pathwise_shared::clock::monotonic_ns;
use pathwise_shared::config::HardwareConfig;
use std::sync::atomic::{fence, AtomicBool, AtomicI64, AtomicU64, Ordering};
use std::sync::Arc;
use std::time::Duration;

/// A command older than this (ns) is replaced by zero velocity on the wire: the bridge loop
/// writes every millisecond, so this only happens when it is gone or stalled.
pub const COMMAND_HOLD_NS: i64 = 50_000_000;

/// Zero-velocity messages sent when the driver stops, one period apart. A single last
/// message, published just before the participant is torn down, can be lost with it (the
/// writer sends asynchronously; ros2-client exposes no wait for acknowledgment), and the
/// base would then coast on its last command until its own `cmd_vel` timeout.
pub const STOP_REPEATS: u32 = 5;

/// What the ROS 2 thread and the bridge loop share.
#[derive(Default)]
struct Shared {
    /// Sequence lock over `q` and `qd`: odd while the thread writes.
    seq: AtomicU64,
    q: [AtomicU64; BASE_DOF],
    qd: [AtomicU64; BASE_DOF],
    /// When the newest odometry came (monotonic ns); 0 before the first.
    odom_ns: AtomicI64,
    cmd: [AtomicU64; BASE_DOF],
    cmd_ns: AtomicI64,
    stop: AtomicBool,
    published: AtomicU64,
}

/// The base over ROS 2.
pub struct Ros2Base {
    shared: Arc<Shared>,
    thread: Option<std::thread::JoinHandle<()>>,
    odom_timeout_ns: i64,
    description: String,
}

/// Topics and rates, from `[hardware]`.
#[derive(Debug, Clone)]
struct Topics {
    cmd_vel: String,
    odom: String,
    mocap: Option<String>,
    period: Duration,
}

impl Ros2Base {
    /// Starts the ROS 2 node and waits for the first odometry (and pose, with motion capture)
    /// up to `hardware.base_start_timeout_s`.
    pub fn start(hw: &HardwareConfig) -> Result<Self, StartError> {
        let topics = Topics {
            cmd_vel: hw.base_cmd_vel_topic.clone(),
            odom: hw.base_odom_topic.clone(),
            mocap: hw.base_mocap_topic.clone(),
            period: Duration::from_secs_f64(1.0 / hw.base_rate_hz),
        };
        let fail = |reason: String| StartError {
            device: "base",
            address: format!("ROS 2 {} / {}", topics.cmd_vel, topics.odom),
            reason,
        };
        let shared = Arc::new(Shared::default());
        let (ready_tx, ready_rx) = std::sync::mpsc::channel::<Result<(), String>>();
        let thread = {
            let (shared, topics) = (Arc::clone(&shared), topics.clone());
            std::thread::Builder::new()
                .name("base-ros2".into())
                .spawn(move || run_node(&topics, &shared, &ready_tx))
                .map_err(|e| fail(format!("cannot start its thread: {e}")))?
        };
        match ready_rx.recv() {
            Ok(Ok(())) => {}
            Ok(Err(e)) => return Err(fail(e)),
            Err(_) => return Err(fail("its thread ended at start".into())),
        }
        let deadline = monotonic_ns() + (hw.base_start_timeout_s * 1e9) as i64;
        while shared.odom_ns.load(Ordering::Acquire) == 0 {
            if monotonic_ns() > deadline {
                shared.stop.store(true, Ordering::Relaxed);
                let _ = thread.join();
                return Err(fail(format!(
                    "no odometry on {}{} within {} s (is the base's driver up, on the same \
                     ROS_DOMAIN_ID?)",
                    topics.odom,
                    topics
                        .mocap
                        .as_ref()
                        .map(|m| format!(" and pose on {m}"))
                        .unwrap_or_default(),
                    hw.base_start_timeout_s
                )));
            }
            std::thread::sleep(Duration::from_millis(5));
        }
        Ok(Self {
            shared,
            thread: Some(thread),
            odom_timeout_ns: (hw.base_odom_timeout_s * 1e9) as i64,
            description: format!(
                "ROS 2 base ({} out at {} Hz, odometry {}{})",
                topics.cmd_vel,
                hw.base_rate_hz,
                topics.odom,
                topics
                    .mocap
                    .as_ref()
                    .map(|m| format!(", pose from motion capture {m}"))
                    .unwrap_or_default()
            ),
        })
    }

    /// Velocity messages sent so far.
    pub fn published(&self) -> u64 {
        self.shared.published.load(Ordering::Relaxed)
    }
}

impl BaseDriver for Ros2Base {
    fn read(&mut self, q: &mut [f64; BASE_DOF], qd: &mut [f64; BASE_DOF]) -> Result<(), BaseError> {
        let s = &self.shared;
        let at = s.odom_ns.load(Ordering::Acquire);
        if at == 0 || monotonic_ns() - at > self.odom_timeout_ns {
            return Err(BaseError::Timeout);
        }
        // sequence lock: the writer holds it for a few stores; bounded retries
        for _ in 0..64 {
            let before = s.seq.load(Ordering::Acquire);
            if before % 2 == 1 {
                std::hint::spin_loop();
                continue;
            }
            for k in 0..BASE_DOF {
                q[k] = f64::from_bits(s.q[k].load(Ordering::Relaxed));
                qd[k] = f64::from_bits(s.qd[k].load(Ordering::Relaxed));
            }
            fence(Ordering::Acquire);
            if s.seq.load(Ordering::Relaxed) == before {
                return Ok(());
            }
        }
        Ok(()) // a torn read of two consecutive odometry messages, 20 ms apart at most
    }

    fn write(&mut self, v: &[f64; BASE_DOF]) -> Result<(), BaseError> {
        if self.thread.as_ref().is_none_or(|t| t.is_finished()) {
            return Err(BaseError::Connection);
        }
        for (slot, v) in self.shared.cmd.iter().zip(v) {
            slot.store(v.to_bits(), Ordering::Relaxed);
        }
        self.shared.cmd_ns.store(monotonic_ns(), Ordering::Release);
        Ok(())
    }

    fn stop(&mut self) {
        let _ = self.write(&[0.0; BASE_DOF]);
    }

    fn describe(&self) -> String {
        self.description.clone()
    }
}

impl Drop for Ros2Base {
    fn drop(&mut self) {
        self.shared.stop.store(true, Ordering::Relaxed);
        if let Some(t) = self.thread.take() {
            let _ = t.join();
        }
    }
}

/// World-frame (x, y) velocity into the base frame at heading `yaw`, and back.
fn rotate(v: [f64; 2], yaw: f64) -> [f64; 2] {
    let (s, c) = yaw.sin_cos();
    [c * v[0] - s * v[1], s * v[0] + c * v[1]]
}

fn run_node(topics: &Topics, s: &Shared, ready: &std::sync::mpsc::Sender<Result<(), String>>) {
    let setup = || -> Result<_, String> {
        let (ctx, mut node) = node("pathwise_hwbridge_base")?;
        let cmd_topic = topic(
            &mut node,
            &topics.cmd_vel,
            "geometry_msgs",
            "TwistStamped",
            true,
        )?;
        let odom_topic = topic(&mut node, &topics.odom, "nav_msgs", "Odometry", false)?;
        let cmd_pub = node
            .create_publisher::<TwistStamped>(&cmd_topic, None)
            .map_err(|e| format!("{e:?}"))?;
        let odom_sub = node
            .create_subscription::<Odometry>(&odom_topic, None)
            .map_err(|e| format!("{e:?}"))?;
        let mocap_sub = match &topics.mocap {
            Some(m) => {
                let t = topic(&mut node, m, "geometry_msgs", "PoseStamped", false)?;
                Some(
                    node.create_subscription::<PoseStamped>(&t, None)
                        .map_err(|e| format!("{e:?}"))?,
                )
            }
            None => None,
        };
        Ok((ctx, node, cmd_pub, odom_sub, mocap_sub))
    };
    let (_ctx, _node, cmd_pub, odom_sub, mocap_sub) = match setup() {
        Ok(x) => {
            let _ = ready.send(Ok(()));
            x
        }
        Err(e) => {
            let _ = ready.send(Err(e));
            return;
        }
    };
    let mut odom: Option<Odometry> = None;
    let mut pose: Option<PoseStamped> = None;
    let mut yaw = 0.0;
    let mut stops_left = STOP_REPEATS;
    loop {
        let stopping = s.stop.load(Ordering::Relaxed);
        while let Ok(Some((m, _))) = odom_sub.take() {
            odom = Some(m);
        }
        if let Some(sub) = &mocap_sub {
            while let Ok(Some((m, _))) = sub.take() {
                pose = Some(m);
            }
        }
        if let Some(o) = odom.take() {
            let (x, y, heading) = match (&mocap_sub, &pose) {
                (None, _) => {
                    let p = &o.pose.pose;
                    (p.position.x, p.position.y, p.orientation.yaw())
                }
                (Some(_), Some(m)) => (
                    m.pose.position.x,
                    m.pose.position.y,
                    m.pose.orientation.yaw(),
                ),
                (Some(_), None) => {
                    std::thread::sleep(topics.period);
                    continue;
                }
            };
            yaw = heading;
            let t = &o.twist.twist;
            let v = rotate([t.linear.x, t.linear.y], heading);
            let seq = s.seq.load(Ordering::Relaxed);
            s.seq.store(seq + 1, Ordering::Relaxed);
            fence(Ordering::Release);
            for (k, value) in [x, y, heading].into_iter().enumerate() {
                s.q[k].store(value.to_bits(), Ordering::Relaxed);
            }
            for (k, value) in [v[0], v[1], t.angular.z].into_iter().enumerate() {
                s.qd[k].store(value.to_bits(), Ordering::Relaxed);
            }
            s.seq.store(seq + 2, Ordering::Release);
            s.odom_ns.store(monotonic_ns(), Ordering::Release);
        }
        // the newest command, in the base frame; zero once the loop stops commanding
        let fresh = monotonic_ns() - s.cmd_ns.load(Ordering::Acquire) <= COMMAND_HOLD_NS;
        let c = |k: usize| f64::from_bits(s.cmd[k].load(Ordering::Relaxed));
        let (world, rate) = if fresh && !stopping {
            ([c(0), c(1)], c(2))
        } else {
            ([0.0, 0.0], 0.0)
        };
        let body = rotate(world, -yaw);
        let msg = TwistStamped {
            header: Header {
                stamp: Time::from_ns(wall_clock_ns()),
                frame_id: "base_link".into(),
            },
            twist: Twist {
                linear: Vector3 {
                    x: body[0],
                    y: body[1],
                    z: 0.0,
                },
                angular: Vector3 {
                    x: 0.0,
                    y: 0.0,
                    z: rate,
                },
            },
        };
        if cmd_pub.publish(msg).is_ok() {
            s.published.fetch_add(1, Ordering::Relaxed);
        }
        if stopping {
            stops_left -= 1;
            if stops_left == 0 {
                break;
            }
        }
        std::thread::sleep(topics.period);
    }
}

/// ROS time: the system clock, as `ros2 topic echo` on the robot shows it.
fn wall_clock_ns() -> i64 {
    std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .map(|d| d.as_nanos() as i64)
        .unwrap_or(0)
}
