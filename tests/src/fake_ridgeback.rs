//! A fake Ridgeback on ROS 2 (its own DDS participant, as the robot's driver would be): it
//! takes `geometry_msgs/TwistStamped` velocity commands in the base frame, follows them with
//! a first-order lag, stops on its own after the driver's `cmd_vel` timeout (0.5 s), and
//! publishes `nav_msgs/Odometry` (pose in the odometry frame, twist in the base frame) at
//! 50 Hz, in an odometry frame that starts where the base starts (as wheel odometry does).
//! Optionally it publishes the pose in the world as motion capture would (`PoseStamped`).

use pathwise_hwbridge::hardware::ros2_msgs::{
    Odometry, Pose, PoseStamped, Quaternion, Twist, TwistStamped, Vector3,
};
use ros2_client::{Context, MessageTypeName, Name, NodeName, NodeOptions, QosProfile};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

/// The Ridgeback driver's `cmd_vel` timeout (s): no command for this long stops the base.
pub const CMD_VEL_TIMEOUT_S: f64 = 0.5;
/// Time constant of the fake's velocity response (s).
const LAG_S: f64 = 0.02;
const PERIOD: Duration = Duration::from_millis(20);

/// What the fake base saw and did.
#[derive(Debug, Clone, Default)]
pub struct FakeBaseReport {
    /// Velocity commands received.
    pub commands: u64,
    /// Odometry messages sent.
    pub odometry: u64,
    /// Times the `cmd_vel` timeout stopped the base.
    pub timeouts: u64,
    /// Largest commanded |vx|, |vy| (m/s) and |wz| (rad/s).
    pub max_command: [f64; 3],
    /// The newest command (base frame).
    pub last_command: [f64; 3],
    /// Pose (x, y, yaw) and world velocity every 20 ms.
    pub history: Vec<([f64; 3], [f64; 3])>,
}

/// A running fake base; stops when dropped.
pub struct FakeRidgeback {
    report: Arc<Mutex<FakeBaseReport>>,
    stop: Arc<AtomicBool>,
    unplugged: Arc<AtomicBool>,
    thread: Option<std::thread::JoinHandle<()>>,
}

/// The ros2-client name of an absolute topic `/ns/.../base`.
pub fn topic_name(t: &str) -> Name {
    let (ns, base) = t.rsplit_once('/').unwrap();
    Name::new(if ns.is_empty() { "/" } else { ns }, base).unwrap()
}

impl FakeRidgeback {
    /// Serves `cmd_vel` and `odom` (and `mocap` poses if given) from the world pose `start`
    /// (heading 0: the odometry frame is the start pose shifted).
    pub fn start(cmd_vel: &str, odom: &str, mocap: Option<&str>, start: [f64; 3]) -> Self {
        assert_eq!(
            start[2], 0.0,
            "the fake's odometry frame is its start pose, unrotated"
        );
        let report = Arc::new(Mutex::new(FakeBaseReport::default()));
        let stop = Arc::new(AtomicBool::new(false));
        let unplugged = Arc::new(AtomicBool::new(false));
        let ctx = Context::new().expect("DDS participant");
        let mut node = ctx
            .new_node(
                NodeName::new("/", "fake_ridgeback").unwrap(),
                NodeOptions::new(),
            )
            .unwrap();
        let qos = QosProfile::publisher_default();
        let t_cmd = node
            .create_topic(
                &topic_name(cmd_vel),
                MessageTypeName::new("geometry_msgs", "TwistStamped"),
                &qos,
            )
            .unwrap();
        let t_odom = node
            .create_topic(
                &topic_name(odom),
                MessageTypeName::new("nav_msgs", "Odometry"),
                &qos,
            )
            .unwrap();
        let cmd_sub = node
            .create_subscription::<TwistStamped>(&t_cmd, None)
            .unwrap();
        let odom_pub = node.create_publisher::<Odometry>(&t_odom, None).unwrap();
        let mocap_pub = mocap.map(|m| {
            let t = node
                .create_topic(
                    &topic_name(m),
                    MessageTypeName::new("geometry_msgs", "PoseStamped"),
                    &qos,
                )
                .unwrap();
            node.create_publisher::<PoseStamped>(&t, None).unwrap()
        });
        let thread = {
            let (report, stop, unplugged) = (report.clone(), stop.clone(), unplugged.clone());
            std::thread::spawn(move || {
                let _keep = (ctx, node);
                let mut pose = start;
                let mut body = [0.0f64; 3];
                let mut target = [0.0f64; 3];
                let mut last_cmd = Instant::now();
                let mut stopped_by_timeout = true;
                let mut next = Instant::now();
                while !stop.load(Ordering::Relaxed) {
                    next += PERIOD;
                    if let Some(w) = next.checked_duration_since(Instant::now()) {
                        std::thread::sleep(w);
                    }
                    let unplug = unplugged.load(Ordering::Relaxed);
                    while let Ok(Some((m, _))) = cmd_sub.take() {
                        if unplug {
                            continue;
                        }
                        let t = m.twist;
                        target = [t.linear.x, t.linear.y, t.angular.z];
                        last_cmd = Instant::now();
                        stopped_by_timeout = false;
                        let mut r = report.lock().unwrap();
                        r.commands += 1;
                        r.last_command = target;
                        for k in 0..3 {
                            r.max_command[k] = r.max_command[k].max(target[k].abs());
                        }
                    }
                    if !stopped_by_timeout && last_cmd.elapsed().as_secs_f64() > CMD_VEL_TIMEOUT_S {
                        target = [0.0; 3];
                        stopped_by_timeout = true;
                        report.lock().unwrap().timeouts += 1;
                    }
                    // first-order response in the base frame, integrated in the world
                    let dt = PERIOD.as_secs_f64();
                    for k in 0..3 {
                        body[k] += (target[k] - body[k]) * (dt / LAG_S).min(1.0);
                    }
                    let (s, c) = pose[2].sin_cos();
                    let world = [
                        c * body[0] - s * body[1],
                        s * body[0] + c * body[1],
                        body[2],
                    ];
                    for k in 0..3 {
                        pose[k] += world[k] * dt;
                    }
                    report.lock().unwrap().history.push((pose, world));
                    if unplug {
                        continue;
                    }
                    let mut o = Odometry::default();
                    o.header.frame_id = "odom".into();
                    o.child_frame_id = "base_link".into();
                    let world_pose = Pose {
                        position: Vector3 {
                            x: pose[0],
                            y: pose[1],
                            z: 0.0,
                        },
                        orientation: Quaternion::from_yaw(pose[2]),
                    };
                    o.pose.pose = Pose {
                        position: Vector3 {
                            x: pose[0] - start[0],
                            y: pose[1] - start[1],
                            z: 0.0,
                        },
                        orientation: Quaternion::from_yaw(pose[2]),
                    };
                    o.twist.twist = Twist {
                        linear: Vector3 {
                            x: body[0],
                            y: body[1],
                            z: 0.0,
                        },
                        angular: Vector3 {
                            x: 0.0,
                            y: 0.0,
                            z: body[2],
                        },
                    };
                    if let Some(p) = &mocap_pub {
                        let mut header = o.header.clone();
                        header.frame_id = "world".into();
                        let _ = p.publish(PoseStamped {
                            header,
                            pose: world_pose,
                        });
                    }
                    if odom_pub.publish(o).is_ok() {
                        report.lock().unwrap().odometry += 1;
                    }
                }
            })
        };
        Self {
            report,
            stop,
            unplugged,
            thread: Some(thread),
        }
    }

    /// The base's driver goes away: no odometry, no commands taken.
    pub fn pull_plug(&self) {
        self.unplugged.store(true, Ordering::Relaxed);
    }

    /// What happened so far.
    pub fn report(&self) -> FakeBaseReport {
        self.report.lock().unwrap().clone()
    }

    /// The report once the newest command taken is zero velocity, or after `patience`
    /// (whichever comes first): a message sent as the bridge exits may still be on its way
    /// through DDS, or in the fake's queue until its next 20 ms cycle.
    pub fn report_once_stopped(&self, patience: Duration) -> FakeBaseReport {
        let deadline = Instant::now() + patience;
        loop {
            let r = self.report();
            if r.last_command == [0.0; 3] || Instant::now() >= deadline {
                return r;
            }
            std::thread::sleep(PERIOD);
        }
    }
}

impl Drop for FakeRidgeback {
    fn drop(&mut self) {
        self.stop.store(true, Ordering::Relaxed);
        if let Some(t) = self.thread.take() {
            let _ = t.join();
        }
    }
}
