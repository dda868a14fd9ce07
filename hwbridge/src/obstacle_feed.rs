//! The obstacles around the real robot, published for the planner (`ObstacleStates` on
//! `<prefix>/obstacles`, as simbridge publishes the simulated world's): the configured
//! `[[scene.obstacle]]` where their positions or scripted paths put them, and those with a
//! `mocap_topic` where motion capture sees them, with the filtered velocity of their poses.
//! Every tenth cycle (100 Hz, the capture's rate) from the bridge's loop: no allocation, no
//! lock (the poses come through atomics from the capture's own thread).
//!
//! The message's stamp is the time of the oldest tracked pose in it, every tracked obstacle
//! carried back to that time along its velocity: the planner predicts them all forward from
//! one stamp, and one tracked body the capture has lost ages the whole message, so that the
//! planner's stale-obstacle margin (`collision.obstacle_max_age_s`) applies.

use pathwise_shared::config::SceneConfig;
use pathwise_shared::ipc::{self, Ipc, IpcError, LatestPublisher};
use pathwise_shared::services::ServiceNames;
use pathwise_shared::{Header, ObstacleState, ObstacleStates};
use serde::{Deserialize, Serialize};

/// Publish every this many cycles.
const EVERY_CYCLES: u64 = 10;

/// One tracked body's newest pose.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct TrackedPose {
    /// Position of its centre in the world (m).
    pub position: [f64; 3],
    /// Turn about the vertical (rad).
    pub yaw: f64,
    /// Velocity (m/s): the low-passed difference of consecutive poses.
    pub velocity: [f64; 3],
    /// Monotonic time it arrived (ns).
    pub at_ns: i64,
}

/// Where tracked poses come from (motion capture over ROS 2 on the robot).
pub trait PoseSource: Send {
    /// The newest pose of body `k` (the order of the topics it was started with); none
    /// before its first. No allocation, no lock.
    fn pose(&self, k: usize) -> Option<TrackedPose>;
    /// For logs.
    fn describe(&self) -> String;
}

/// One obstacle as last published, for the bridge's summary.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct PublishedObstacle {
    /// [`pathwise_shared::config::ObstacleConfig::name`].
    pub name: String,
    /// From motion capture.
    pub tracked: bool,
    /// Whether it was in the last message (a tracked one is left out until its first pose).
    pub published: bool,
    /// Centre at the message's stamp (m).
    pub position: [f64; 3],
    /// Velocity (m/s).
    pub velocity: [f64; 3],
}

/// The configured obstacles, tracked or not, and their publisher.
pub struct ObstacleFeed {
    scene: SceneConfig,
    /// Per obstacle: its body in `source` (tracked) or none.
    tracked: Vec<Option<usize>>,
    source: Option<Box<dyn PoseSource>>,
    publisher: LatestPublisher<ObstacleStates>,
    producer: u64,
    seq: u64,
    message: ObstacleStates,
    /// Messages published.
    pub messages: u64,
}

impl ObstacleFeed {
    /// The feed of `scene` (none without obstacles), tracked obstacles read from `source` in
    /// the order of their `mocap_topic`s, published under `names` on `node`.
    pub fn open(
        node: &iceoryx2::node::Node<Ipc>,
        names: &ServiceNames,
        scene: &SceneConfig,
        source: Option<Box<dyn PoseSource>>,
    ) -> Result<Option<Self>, IpcError> {
        Self::open_on(node, &names.obstacles(), scene, source)
    }

    /// [`Self::open`] on the iceoryx2 service `service` (`pathwise ros2` publishes its
    /// obstacles on [`ServiceNames::external_obstacles`]).
    pub fn open_on(
        node: &iceoryx2::node::Node<Ipc>,
        service: &str,
        scene: &SceneConfig,
        source: Option<Box<dyn PoseSource>>,
    ) -> Result<Option<Self>, IpcError> {
        if scene.obstacle.is_empty() {
            return Ok(None);
        }
        let mut k = 0;
        let tracked = scene
            .obstacle
            .iter()
            .map(|o| {
                o.mocap_topic.as_ref().map(|_| {
                    k += 1;
                    k - 1
                })
            })
            .collect();
        Ok(Some(Self {
            scene: scene.clone(),
            tracked,
            source,
            publisher: ipc::sole_publisher::<ObstacleStates>(node, service)?,
            producer: ipc::new_producer_id(),
            seq: 0,
            message: ObstacleStates::default(),
            messages: 0,
        }))
    }

    /// The topics of the tracked obstacles, in the order a [`PoseSource`] must serve them.
    pub fn topics(scene: &SceneConfig) -> Vec<String> {
        scene
            .obstacle
            .iter()
            .filter_map(|o| o.mocap_topic.clone())
            .collect()
    }

    /// The message for `t_s` seconds into the run at monotonic time `now_ns`.
    pub fn message_at(&self, t_s: f64, now_ns: i64, out: &mut ObstacleStates) {
        let pose = |k: usize| self.source.as_ref().and_then(|s| s.pose(k));
        let stamp = self
            .tracked
            .iter()
            .flatten()
            .filter_map(|&k| pose(k))
            .map(|p| p.at_ns)
            .min()
            .unwrap_or(now_ns)
            .min(now_ns);
        out.n = 0;
        for (i, o) in self.scene.obstacle.iter().enumerate() {
            match self.tracked[i] {
                None => {
                    let (position, velocity) = o.motion_at(t_s);
                    out.push(ObstacleState::of(o, i, position, o.yaw, velocity));
                }
                Some(k) => {
                    let Some(p) = pose(k) else {
                        continue;
                    };
                    // carried back along its velocity to the message's stamp
                    let back = (stamp - p.at_ns) as f64 * 1e-9;
                    out.push(ObstacleState::of(o, i, p.position, p.yaw, p.velocity).carried(back));
                }
            }
        }
        out.header = Header::new(self.seq, self.producer, stamp);
    }

    /// In cycle `cycle` of the bridge (`t_s` seconds into the run, monotonic `now_ns`):
    /// publishes every tenth. No allocation.
    pub fn cycle(&mut self, cycle: u64, t_s: f64, now_ns: i64) {
        if cycle % EVERY_CYCLES == 1 {
            self.publish(t_s, now_ns);
        }
    }

    /// Publishes the message for `t_s` seconds into the run at monotonic time `now_ns`
    /// ([`Self::message_at`]). No allocation.
    pub fn publish(&mut self, t_s: f64, now_ns: i64) {
        self.seq += 1;
        let mut m = self.message;
        self.message_at(t_s, now_ns, &mut m);
        self.message = m;
        let _ = self.publisher.send_copy(self.message);
        self.messages += 1;
    }

    /// Every obstacle as last published.
    pub fn published(&self) -> Vec<PublishedObstacle> {
        self.scene
            .obstacle
            .iter()
            .enumerate()
            .map(|(i, o)| {
                let m = self.message.valid().iter().find(|m| m.id as usize == i);
                PublishedObstacle {
                    name: o.name.clone(),
                    tracked: self.tracked[i].is_some(),
                    published: m.is_some(),
                    position: m.map(|m| m.position).unwrap_or_default(),
                    velocity: m.map(|m| m.velocity).unwrap_or_default(),
                }
            })
            .collect()
    }

    /// For logs.
    pub fn describe(&self) -> String {
        let tracked = self.tracked.iter().flatten().count();
        let source = self
            .source
            .as_ref()
            .map(|s| format!(" ({})", s.describe()))
            .unwrap_or_default();
        format!(
            "{} obstacles, {tracked} from motion capture{source}",
            self.scene.obstacle.len()
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use pathwise_shared::config::{ObstacleConfig, ObstacleShapeKind};

    struct Fixed(Option<TrackedPose>);
    impl PoseSource for Fixed {
        fn pose(&self, _: usize) -> Option<TrackedPose> {
            self.0
        }
        fn describe(&self) -> String {
            "fixed".into()
        }
    }

    #[test]
    fn tracked_obstacles_are_carried_to_the_oldest_pose_and_unseen_ones_left_out() {
        let scene = SceneConfig {
            obstacle: vec![
                ObstacleConfig {
                    name: "table".into(),
                    size: [1.0, 1.0, 0.7],
                    position: Some([2.0, 0.0, 0.35]),
                    ..Default::default()
                },
                ObstacleConfig {
                    name: "person".into(),
                    shape: ObstacleShapeKind::Capsule,
                    radius: 0.15,
                    height: 1.8,
                    position: Some([0.0, 0.0, 0.9]),
                    mocap_topic: Some("/vrpn_mocap/person/pose".into()),
                    ..Default::default()
                },
            ],
        };
        let names = ServiceNames::new(&format!("pathwise-test-feed-{}", std::process::id()));
        let node = ipc::node("feedtest").unwrap();
        let mut feed = ObstacleFeed::open(&node, &names, &scene, Some(Box::new(Fixed(None))))
            .unwrap()
            .unwrap();
        let mut m = ObstacleStates::default();
        feed.message_at(1.0, 5_000_000_000, &mut m);
        assert_eq!(m.n, 1, "the person not seen yet: left out");
        assert_eq!(m.obstacles[0].position, [2.0, 0.0, 0.35]);
        assert_eq!(m.header.stamp_ns, 5_000_000_000);
        // seen 0.2 s ago walking at 1 m/s along y
        feed.source = Some(Box::new(Fixed(Some(TrackedPose {
            position: [1.0, 0.5, 0.9],
            yaw: 0.0,
            velocity: [0.0, 1.0, 0.0],
            at_ns: 4_800_000_000,
        }))));
        feed.message_at(1.0, 5_000_000_000, &mut m);
        assert_eq!(m.n, 2);
        assert_eq!(m.header.stamp_ns, 4_800_000_000, "the oldest pose's time");
        assert_eq!(m.obstacles[1].id, 1);
        assert_eq!(m.obstacles[1].position, [1.0, 0.5, 0.9]);
        assert_eq!(m.obstacles[1].velocity, [0.0, 1.0, 0.0]);
        assert_eq!(m.check(), Ok(()));
    }
}
