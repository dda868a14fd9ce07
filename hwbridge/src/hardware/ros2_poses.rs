//! Tracked bodies from motion capture: each body's pose (`geometry_msgs/PoseStamped`, e.g.
//! `/vrpn_mocap/person/pose`) and the low-passed difference of consecutive poses as its
//! velocity, over the poses' own stamps (the capture's clock: network and polling jitter do
//! not enter it) or, for unstamped poses, their arrival times. One ROS 2 thread for all of
//! them; the bridge's loop reads atomics.

use super::ros2_msgs::PoseStamped;
use super::ros2_node::{node, spawn_reader, topic};
use super::StartError;
use crate::obstacle_feed::{PoseSource, TrackedPose};
use pathwise_shared::clock::monotonic_ns;
use std::sync::atomic::{AtomicBool, AtomicI64, AtomicU64, Ordering};
use std::sync::Arc;
use std::time::Duration;

/// Weight of the newest difference in the velocity's low-pass (per message).
const VELOCITY_SMOOTHING: f64 = 0.3;
/// Poll period of the thread (motion capture publishes at about 100 Hz).
const POLL: Duration = Duration::from_millis(5);

/// One body's newest pose: position, yaw, velocity as f64 bits; its arrival time last.
#[derive(Default)]
struct Slot {
    values: [AtomicU64; 7],
    at_ns: AtomicI64,
}

#[derive(Default)]
struct Shared {
    slots: Vec<Slot>,
    stop: AtomicBool,
}

/// The tracked bodies of `topics`, in their order.
pub struct Ros2Poses {
    shared: Arc<Shared>,
    thread: Option<std::thread::JoinHandle<()>>,
    topics: Vec<String>,
}

/// The turn about the vertical of the unit quaternion (x, y, z, w).
fn yaw_of(x: f64, y: f64, z: f64, w: f64) -> f64 {
    (2.0 * (w * z + x * y)).atan2(1.0 - 2.0 * (y * y + z * z))
}

impl Ros2Poses {
    /// Subscribes to every topic (no waiting for poses: a body not yet seen is left out).
    pub fn start(topics: &[String]) -> Result<Self, StartError> {
        let fail = |reason: String| StartError {
            device: "obstacle motion capture",
            address: topics.join(", "),
            reason,
        };
        let shared = Arc::new(Shared {
            slots: topics.iter().map(|_| Slot::default()).collect(),
            stop: AtomicBool::new(false),
        });
        let thread = {
            let (shared, names) = (Arc::clone(&shared), topics.to_vec());
            spawn_reader(
                "obstacles-ros2",
                move || {
                    let (ctx, mut n) = node("pathwise_hwbridge_obstacles")?;
                    let mut subs = Vec::new();
                    for name in &names {
                        let t = topic(&mut n, name, "geometry_msgs", "PoseStamped", false)?;
                        subs.push(
                            n.create_subscription::<PoseStamped>(&t, None)
                                .map_err(|e| format!("{name}: {e:?}"))?,
                        );
                    }
                    Ok((ctx, n, subs))
                },
                move |(_ctx, _node, subs)| read_poses(&subs, &shared),
            )
            .map_err(fail)?
        };
        Ok(Self {
            shared,
            thread: Some(thread),
            topics: topics.to_vec(),
        })
    }
}

/// Takes every subscription's new poses into its slot until told to stop.
fn read_poses(subs: &[ros2_client::Subscription<PoseStamped>], shared: &Shared) {
    // (position, stamp or arrival time) of each body's previous pose
    let mut last: Vec<Option<([f64; 3], i64)>> = vec![None; subs.len()];
    let mut velocity = vec![[0.0; 3]; subs.len()];
    while !shared.stop.load(Ordering::Relaxed) {
        for (k, sub) in subs.iter().enumerate() {
            while let Ok(Some((m, _))) = sub.take() {
                let (p, q) = (m.pose.position, m.pose.orientation);
                let position = [p.x, p.y, p.z];
                let now = monotonic_ns();
                let stamp = m.header.stamp.to_ns();
                let t = if stamp > 0 { stamp } else { now };
                if let Some((p0, t0)) = last[k] {
                    let dt = (t - t0) as f64 * 1e-9;
                    if dt > 1e-4 {
                        for c in 0..3 {
                            let d = (position[c] - p0[c]) / dt;
                            velocity[k][c] += VELOCITY_SMOOTHING * (d - velocity[k][c]);
                        }
                    }
                }
                last[k] = Some((position, t));
                let v = velocity[k];
                let values = [
                    position[0],
                    position[1],
                    position[2],
                    yaw_of(q.x, q.y, q.z, q.w),
                    v[0],
                    v[1],
                    v[2],
                ];
                let slot = &shared.slots[k];
                for (a, x) in slot.values.iter().zip(values) {
                    a.store(x.to_bits(), Ordering::Relaxed);
                }
                slot.at_ns.store(now, Ordering::Release);
            }
        }
        std::thread::sleep(POLL);
    }
}

impl PoseSource for Ros2Poses {
    fn pose(&self, k: usize) -> Option<TrackedPose> {
        let slot = self.shared.slots.get(k)?;
        let at_ns = slot.at_ns.load(Ordering::Acquire);
        if at_ns == 0 {
            return None;
        }
        let v = |i: usize| f64::from_bits(slot.values[i].load(Ordering::Relaxed));
        Some(TrackedPose {
            position: [v(0), v(1), v(2)],
            yaw: v(3),
            velocity: [v(4), v(5), v(6)],
            at_ns,
        })
    }

    fn describe(&self) -> String {
        format!("motion capture {}", self.topics.join(", "))
    }
}

impl Drop for Ros2Poses {
    fn drop(&mut self) {
        self.shared.stop.store(true, Ordering::Relaxed);
        if let Some(t) = self.thread.take() {
            let _ = t.join();
        }
    }
}

#[cfg(test)]
mod tests {
    #[test]
    fn yaw_of_a_turn_about_z() {
        let h = 0.3f64;
        assert!((super::yaw_of(0.0, 0.0, h.sin(), h.cos()) - 2.0 * h).abs() < 1e-12);
    }
}
