//! The articulated object's configuration from motion capture: the handle's pose
//! (`geometry_msgs/PoseStamped`, e.g. `/vrpn_mocap/door_handle/pose`) turned into the angle
//! about the hinge or the travel along the slide of `sim.object`
//! (`ObjectConfig::configuration_from_handle`); the velocity is the low-passed difference of
//! consecutive poses. A ROS 2 thread of its own; the 1 kHz loop reads atomics.

use super::ros2_msgs::PoseStamped;
use super::ros2_node::{node, spawn_reader, topic};
use super::{ObjectSource, StartError};
use pathwise_shared::clock::monotonic_ns;
use pathwise_shared::config::ObjectConfig;
use std::sync::atomic::{AtomicBool, AtomicI64, AtomicU64, Ordering};
use std::sync::Arc;
use std::time::Duration;

/// Weight of the newest difference in the velocity's low-pass (per message).
const VELOCITY_SMOOTHING: f64 = 0.3;
/// Poll period of the thread (motion capture publishes at about 100 Hz).
const POLL: Duration = Duration::from_millis(5);

#[derive(Default)]
struct Shared {
    q: AtomicU64,
    qd: AtomicU64,
    at_ns: AtomicI64,
    stop: AtomicBool,
}

/// The object's configuration from motion capture of its handle.
pub struct Ros2Object {
    shared: Arc<Shared>,
    thread: Option<std::thread::JoinHandle<()>>,
    topic: String,
}

impl Ros2Object {
    /// Subscribes to `topic` for `object`'s handle and waits up to `timeout_s` for a pose.
    pub fn start(
        topic_name: &str,
        object: &ObjectConfig,
        timeout_s: f64,
    ) -> Result<Self, StartError> {
        let fail = |reason: String| StartError {
            device: "object motion capture",
            address: topic_name.to_string(),
            reason,
        };
        let shared = Arc::new(Shared::default());
        let thread = {
            let (shared, object, name) =
                (Arc::clone(&shared), object.clone(), topic_name.to_string());
            spawn_reader(
                "object-ros2",
                move || {
                    let (ctx, mut n) = node("pathwise_hwbridge_object")?;
                    let t = topic(&mut n, &name, "geometry_msgs", "PoseStamped", false)?;
                    let sub = n
                        .create_subscription::<PoseStamped>(&t, None)
                        .map_err(|e| format!("{e:?}"))?;
                    Ok((ctx, n, sub))
                },
                move |(_ctx, _node, sub)| {
                    let mut last: Option<(f64, i64)> = None;
                    let mut qd = 0.0;
                    while !shared.stop.load(Ordering::Relaxed) {
                        while let Ok(Some((m, _))) = sub.take() {
                            let p = m.pose.position;
                            let q = object.configuration_from_handle([p.x, p.y, p.z]);
                            let now = monotonic_ns();
                            if let Some((q0, t0)) = last {
                                let dt = (now - t0) as f64 * 1e-9;
                                if dt > 1e-4 {
                                    qd += VELOCITY_SMOOTHING * ((q - q0) / dt - qd);
                                }
                            }
                            last = Some((q, now));
                            shared.q.store(q.to_bits(), Ordering::Relaxed);
                            shared.qd.store(qd.to_bits(), Ordering::Relaxed);
                            shared.at_ns.store(now, Ordering::Release);
                        }
                        std::thread::sleep(POLL);
                    }
                },
            )
            .map_err(fail)?
        };
        let deadline = monotonic_ns() + (timeout_s * 1e9) as i64;
        while shared.at_ns.load(Ordering::Acquire) == 0 {
            if monotonic_ns() > deadline {
                shared.stop.store(true, Ordering::Relaxed);
                let _ = thread.join();
                return Err(fail(format!(
                    "no pose within {timeout_s} s (is the motion-capture node up, the body \
                     tracked?)"
                )));
            }
            std::thread::sleep(Duration::from_millis(5));
        }
        Ok(Self {
            shared,
            thread: Some(thread),
            topic: topic_name.to_string(),
        })
    }
}

impl ObjectSource for Ros2Object {
    fn read(&mut self, q: &mut f64, qd: &mut f64) -> i64 {
        *q = f64::from_bits(self.shared.q.load(Ordering::Relaxed));
        *qd = f64::from_bits(self.shared.qd.load(Ordering::Relaxed));
        self.shared.at_ns.load(Ordering::Acquire)
    }

    fn describe(&self) -> String {
        format!("object from motion capture {}", self.topic)
    }
}

impl Drop for Ros2Object {
    fn drop(&mut self) {
        self.shared.stop.store(true, Ordering::Relaxed);
        if let Some(t) = self.thread.take() {
            let _ = t.join();
        }
    }
}
