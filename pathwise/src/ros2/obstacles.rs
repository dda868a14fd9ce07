//! `pathwise ros2 --obstacles FILE`: obstacles from ROS 2 for the planner. The file holds
//! `[[obstacle]]` tables (as `sim reach --scene FILE` takes them); one with a `mocap_topic`
//! comes from that `geometry_msgs/PoseStamped` topic (a tracked person, a perception node's
//! object), with the filtered velocity of its poses, the others stand or move where the file
//! puts them. Published on `<prefix>/external_obstacles`, which the planner merges with the
//! bridge's obstacles, in whichever world the stack runs: a body only ROS knows about is
//! avoided in the simulated world as on the robot.
//!
//! Stamps are on the stack's clock (the newest robot state's), the poses' arrival times moved
//! onto it: on the simulated clock the stack's time is not the machine's.

use crate::scenarios;
use pathwise_hwbridge::hardware::Ros2Poses;
use pathwise_hwbridge::obstacle_feed::{ObstacleFeed, PoseSource, TrackedPose};
use pathwise_shared::clock::monotonic_ns;
use pathwise_shared::config::SceneConfig;
use pathwise_shared::ipc::Ipc;
use pathwise_shared::services::ServiceNames;
use std::sync::atomic::{AtomicI64, Ordering};
use std::sync::Arc;

/// Tracked poses with their arrival times moved from the machine's monotonic clock onto the
/// stack's (`offset`: monotonic minus stack time, ns).
struct OnStackClock {
    poses: Ros2Poses,
    offset: Arc<AtomicI64>,
}

impl PoseSource for OnStackClock {
    fn pose(&self, k: usize) -> Option<TrackedPose> {
        let mut p = self.poses.pose(k)?;
        p.at_ns -= self.offset.load(Ordering::Relaxed);
        Some(p)
    }

    fn describe(&self) -> String {
        self.poses.describe()
    }
}

/// The obstacles of one file, published for the planner.
pub struct Ros2Obstacles {
    feed: ObstacleFeed,
    offset: Arc<AtomicI64>,
}

impl Ros2Obstacles {
    /// Loads `file` (refused with the file, key and value when an obstacle is bad),
    /// subscribes to its pose topics and opens the publisher under `names` on `node`.
    pub fn start(
        node: &iceoryx2::node::Node<Ipc>,
        names: &ServiceNames,
        file: &str,
    ) -> Result<Self, String> {
        let scene = SceneConfig {
            obstacle: scenarios::load(file)?.obstacles,
        };
        let topics = ObstacleFeed::topics(&scene);
        let offset = Arc::new(AtomicI64::new(0));
        let source: Option<Box<dyn PoseSource>> = if topics.is_empty() {
            None
        } else {
            let poses = Ros2Poses::start(&topics).map_err(|e| e.to_string())?;
            Some(Box::new(OnStackClock {
                poses,
                offset: Arc::clone(&offset),
            }))
        };
        let feed = ObstacleFeed::open_on(node, &names.external_obstacles(), &scene, source)
            .map_err(|e| e.to_string())?
            .ok_or_else(|| format!("--obstacles {file}: no obstacle in it"))?;
        tracing::info!("ros2: obstacles for the planner: {}", feed.describe());
        Ok(Self { feed, offset })
    }

    /// Publishes the obstacles as they are at `stack_ns`, the stack clock's newest time.
    pub fn publish(&mut self, stack_ns: i64) {
        self.offset
            .store(monotonic_ns() - stack_ns, Ordering::Relaxed);
        self.feed.publish(stack_ns as f64 * 1e-9, stack_ns);
    }

    /// Messages published.
    pub fn messages(&self) -> u64 {
        self.feed.messages
    }

    /// Obstacles of the file, and how many of them the last message held.
    pub fn counts(&self) -> (usize, usize) {
        let p = self.feed.published();
        (p.len(), p.iter().filter(|o| o.published).count())
    }
}
