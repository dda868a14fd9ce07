//! A fake motion-capture node (as `vrpn_mocap` publishes): the pose of an articulated
//! object's handle at a scripted configuration, `geometry_msgs/PoseStamped` at 100 Hz, on its
//! own DDS participant.

use pathwise_hwbridge::hardware::ros2_msgs::{
    Header, Pose, PoseStamped, Quaternion, Time, Vector3,
};
use pathwise_shared::config::ObjectConfig;
use ros2_client::{Context, MessageTypeName, NodeName, NodeOptions, QosProfile};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;
use std::time::{Duration, Instant};

/// A running fake capture of one handle; stops when dropped.
pub struct FakeMocap {
    stop: Arc<AtomicBool>,
    thread: Option<std::thread::JoinHandle<()>>,
}

impl FakeMocap {
    /// Publishes on `topic` the handle of `object` at configuration `q(t)`, `t` in seconds
    /// since the start.
    pub fn start(topic: &str, object: ObjectConfig, q: fn(f64) -> f64) -> Self {
        Self::start_path(topic, move |t| object.handle_at(q(t)))
    }

    /// Publishes on `topic` a body at position `p(t)` (unturned), `t` in seconds since the
    /// start.
    pub fn start_path(topic: &str, p: impl Fn(f64) -> [f64; 3] + Send + 'static) -> Self {
        let stop = Arc::new(AtomicBool::new(false));
        let ctx = Context::new().expect("DDS participant");
        let mut node = ctx
            .new_node(
                NodeName::new("/", "fake_mocap").unwrap(),
                NodeOptions::new(),
            )
            .unwrap();
        let t = node
            .create_topic(
                &crate::fake_ridgeback::topic_name(topic),
                MessageTypeName::new("geometry_msgs", "PoseStamped"),
                &QosProfile::publisher_default(),
            )
            .unwrap();
        let publisher = node.create_publisher::<PoseStamped>(&t, None).unwrap();
        let thread = {
            let stop = stop.clone();
            std::thread::spawn(move || {
                let _keep = (ctx, node);
                let start = Instant::now();
                while !stop.load(Ordering::Relaxed) {
                    let t = start.elapsed().as_secs_f64();
                    let p = p(t);
                    let _ = publisher.publish(PoseStamped {
                        header: Header {
                            // the capture's clock: the time the pose holds at
                            stamp: Time::from_ns((t * 1e9) as i64 + 1_000_000_000),
                            frame_id: "world".into(),
                        },
                        pose: Pose {
                            position: Vector3 {
                                x: p[0],
                                y: p[1],
                                z: p[2],
                            },
                            orientation: Quaternion::default(),
                        },
                    });
                    std::thread::sleep(Duration::from_millis(10));
                }
            })
        };
        Self {
            stop,
            thread: Some(thread),
        }
    }
}

impl Drop for FakeMocap {
    fn drop(&mut self) {
        self.stop.store(true, Ordering::Relaxed);
        if let Some(t) = self.thread.take() {
            let _ = t.join();
        }
    }
}
