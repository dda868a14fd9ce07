//! The obstacles around the robot from every source: the bridge's (`<prefix>/obstacles`: the
//! simulated world, or the robot's configured and tracked obstacles) and those from outside
//! it (`<prefix>/external_obstacles`: `pathwise ros2 --obstacles`). Each source's newest
//! checked message is kept and the two are merged at the older stamp
//! ([`ObstacleStates::merge`]), as the planner plans with them and the viewers draw them.
//! No allocation.

use crate::ipc::{self, Ipc, IpcError, LatestSubscriber};
use crate::messages::{ObstacleRejection, ObstacleStates};
use crate::services::ServiceNames;

/// The sources' names, in the order of [`ObstacleSources`]' subscribers.
pub const SOURCE_NAMES: [&str; 2] = ["bridge", "external"];

/// A message a source sent that failed its check.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct RejectedObstacles {
    /// Which source ([`SOURCE_NAMES`]).
    pub source: &'static str,
    /// Why.
    pub why: ObstacleRejection,
}

/// Both obstacle services, each one's newest checked message, and the two merged.
pub struct ObstacleSources {
    subs: [LatestSubscriber<ObstacleStates>; 2],
    newest: [Option<ObstacleStates>; 2],
    merged: ObstacleStates,
    /// Messages refused by [`ObstacleStates::check`], both sources.
    pub rejected: u64,
    /// Merged messages that left obstacles out, the sources together holding more than one
    /// message does ([`crate::config::MAX_OBSTACLES`]; see [`Self::poll`] for which).
    pub full_merges: u64,
    /// Most obstacles one merged message left out.
    pub most_dropped: u64,
}

impl ObstacleSources {
    /// Subscribes to both services under `names` on `node`.
    pub fn open(node: &iceoryx2::node::Node<Ipc>, names: &ServiceNames) -> Result<Self, IpcError> {
        Ok(Self {
            subs: [
                ipc::latest_subscriber(node, &names.obstacles())?,
                ipc::latest_subscriber(node, &names.external_obstacles())?,
            ],
            newest: [None, None],
            merged: ObstacleStates::default(),
            rejected: 0,
            full_merges: 0,
            most_dropped: 0,
        })
    }

    /// Takes each source's newest message; one that fails its check is refused, counted and
    /// returned (the last of this poll) while the source's previous message stays. When a
    /// source sent a message it kept, the sources are merged again ([`Self::merged`]),
    /// keeping, when they hold more than one message does, those nearest `near` (the robot's
    /// base, x and y; none: the first source's first, [`ObstacleStates::merge_keeping_nearest`]);
    /// returns also whether that happened.
    pub fn poll(&mut self, near: Option<[f64; 2]>) -> (bool, Option<RejectedObstacles>) {
        let (mut changed, mut rejected) = (false, None);
        for ((sub, newest), source) in self.subs.iter().zip(&mut self.newest).zip(SOURCE_NAMES) {
            let Some(m) = ipc::take_latest(sub) else {
                continue;
            };
            match m.check() {
                Ok(()) => {
                    *newest = Some(m);
                    changed = true;
                }
                Err(why) => {
                    self.rejected += 1;
                    rejected = Some(RejectedObstacles { source, why });
                }
            }
        }
        if changed {
            let mut sources = self.newest.iter().flatten();
            if let Some(first) = sources.next() {
                self.merged = *first;
                let dropped: u64 = sources
                    .map(|m| self.merged.merge_keeping_nearest(m, near) as u64)
                    .sum();
                if dropped > 0 {
                    self.full_merges += 1;
                    self.most_dropped = self.most_dropped.max(dropped);
                }
            }
        }
        (changed, rejected)
    }

    /// Every source's newest obstacles as one message, as the last [`Self::poll`] that took
    /// one merged them (none: no source has sent any).
    pub fn merged(&self) -> Option<&ObstacleStates> {
        self.newest
            .iter()
            .any(Option::is_some)
            .then_some(&self.merged)
    }
}
