use super::Header;
use crate::config::{ObstacleShapeKind, SceneConfig, MAX_OBSTACLES};
use iceoryx2::prelude::ZeroCopySend;

/// One obstacle as its source sees it now: shape, size, pose and velocity.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Default, ZeroCopySend)]
#[type_name("pathwise::ObstacleState::v1")]
pub struct ObstacleState {
    /// 1 box, 2 sphere, 3 upright capsule ([`ObstacleShapeKind::code`]).
    pub shape: u32,
    /// Index of the obstacle in its source's scene (stable while it runs).
    pub id: u32,
    /// Half extents (m): a box's half sizes; a sphere's radius three times; a capsule's
    /// radius, radius and half its height.
    pub half_extents: [f64; 3],
    /// Centre in the world (m).
    pub position: [f64; 3],
    /// A box's turn about the vertical (rad).
    pub yaw: f64,
    /// Velocity of the centre (m/s): the planner predicts the obstacle at it.
    pub velocity: [f64; 3],
}

impl ObstacleState {
    /// The same obstacle `dt` seconds later (earlier when negative) along its velocity.
    pub fn carried(self, dt: f64) -> Self {
        Self {
            position: [0, 1, 2].map(|c| self.position[c] + self.velocity[c] * dt),
            ..self
        }
    }

    /// Horizontal distance from `p` (x, y) to the circle that bounds the obstacle's
    /// footprint (negative inside it): a box's half diagonal, a sphere's or capsule's radius.
    pub fn horizontal_gap(&self, p: [f64; 2]) -> f64 {
        let [hx, hy, _] = self.half_extents;
        let radius = match ObstacleShapeKind::from_code(self.shape) {
            Some(ObstacleShapeKind::Box) => hx.hypot(hy),
            _ => hx.max(hy),
        };
        (self.position[0] - p[0]).hypot(self.position[1] - p[1]) - radius
    }

    /// Obstacle `id` of a scene, configured as `o`, at `position` turned by `yaw` and moving
    /// at `velocity`.
    pub fn of(
        o: &crate::config::ObstacleConfig,
        id: usize,
        position: [f64; 3],
        yaw: f64,
        velocity: [f64; 3],
    ) -> Self {
        Self {
            shape: o.shape.code(),
            id: id as u32,
            half_extents: o.half_extents(),
            position,
            yaw,
            velocity,
        }
    }
}

/// Why an [`ObstacleStates`] message was refused.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ObstacleRejection {
    /// More obstacles than the message holds.
    TooMany,
    /// An obstacle of a shape code that is none of 1, 2, 3.
    UnknownShape,
    /// A size that is not finite and positive, or a capsule shorter than its width.
    BadSize,
    /// A pose or velocity that is not finite.
    NotFinite,
}

/// The obstacles around the robot, published by the bridge (the simulated world's, or
/// motion capture's on the robot) at its state rate or slower.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, ZeroCopySend)]
#[type_name("pathwise::ObstacleStates::v1")]
pub struct ObstacleStates {
    /// Producer, sequence number and the clock time the poses hold at.
    pub header: Header,
    /// Valid entries of `obstacles`.
    pub n: u32,
    /// The obstacles (first `n` valid).
    pub obstacles: [ObstacleState; MAX_OBSTACLES],
}

impl Default for ObstacleStates {
    fn default() -> Self {
        Self {
            header: Header::default(),
            n: 0,
            obstacles: [ObstacleState::default(); MAX_OBSTACLES],
        }
    }
}

impl ObstacleStates {
    /// The valid entries.
    pub fn valid(&self) -> &[ObstacleState] {
        &self.obstacles[..(self.n as usize).min(MAX_OBSTACLES)]
    }

    /// The configured obstacles of `scene` where their paths put them `t_s` seconds after the
    /// start of the run (at most [`MAX_OBSTACLES`], which the configuration enforces).
    pub fn from_scene(scene: &SceneConfig, t_s: f64, header: Header) -> Self {
        let mut m = Self {
            header,
            ..Self::default()
        };
        for (i, o) in scene.obstacle.iter().take(MAX_OBSTACLES).enumerate() {
            let (position, velocity) = o.motion_at(t_s);
            m.push(ObstacleState::of(o, i, position, o.yaw, velocity));
        }
        m
    }

    /// Appends `o` (dropped when the message is full).
    pub fn push(&mut self, o: ObstacleState) {
        if let Some(slot) = self.obstacles.get_mut(self.n as usize) {
            *slot = o;
            self.n += 1;
        }
    }

    /// `self` and `other` (two sources' checked messages) as one: stamped at the older of
    /// the two stamps, the newer message's obstacles carried back to it along their
    /// velocities, so that the planner predicts them all from one stamp and a source that
    /// stops ages the whole scene (its stale margin applies). `other`'s obstacles beyond
    /// [`MAX_OBSTACLES`] are dropped; returns how many.
    pub fn merge(&mut self, other: &Self) -> usize {
        self.merge_keeping_nearest(other, None)
    }

    /// [`Self::merge`], but when the two hold more than [`MAX_OBSTACLES`] the ones left out
    /// are those farthest from `near` (the robot's base, x and y in the world; none: `other`'s
    /// last, as [`Self::merge`]): ranked by the horizontal distance from it to their
    /// footprint's bounding circle, so that the robot never plans without the obstacle beside
    /// it because a far one took its place. The kept ones stay in their sources' order.
    /// Returns how many were left out.
    pub fn merge_keeping_nearest(&mut self, other: &Self, near: Option<[f64; 2]>) -> usize {
        let (a, b) = (self.header.stamp_ns, other.header.stamp_ns);
        let stamp = a.min(b);
        let back = |from: i64| (stamp - from) as f64 * 1e-9;
        let mut all = [ObstacleState::default(); 2 * MAX_OBSTACLES];
        let mut total = 0;
        for (o, dt) in (self.valid().iter().map(|o| (o, back(a))))
            .chain(other.valid().iter().map(|o| (o, back(b))))
        {
            all[total] = o.carried(dt);
            total += 1;
        }
        let mut keep = [true; 2 * MAX_OBSTACLES];
        let dropped = total.saturating_sub(MAX_OBSTACLES);
        match near {
            // the farthest first out, ties to the later one
            Some(p) if dropped > 0 => {
                let gap = all.map(|o| o.horizontal_gap(p));
                for _ in 0..dropped {
                    let far = (0..total)
                        .filter(|&i| keep[i])
                        .max_by(|&i, &j| gap[i].total_cmp(&gap[j]))
                        .expect("more obstacles than room");
                    keep[far] = false;
                }
            }
            // none to leave out, or `other`'s last
            _ => keep[MAX_OBSTACLES..].fill(false),
        }
        self.n = 0;
        for (o, _) in all[..total].iter().zip(keep).filter(|(_, k)| *k) {
            self.push(*o);
        }
        self.header.stamp_ns = stamp;
        dropped
    }

    /// Checks every entry: what a receiver must do before it plans with them.
    pub fn check(&self) -> Result<(), ObstacleRejection> {
        if self.n as usize > MAX_OBSTACLES {
            return Err(ObstacleRejection::TooMany);
        }
        for o in self.valid() {
            let shape =
                ObstacleShapeKind::from_code(o.shape).ok_or(ObstacleRejection::UnknownShape)?;
            if !o.half_extents.iter().all(|h| h.is_finite() && *h > 0.0)
                || (shape == ObstacleShapeKind::Capsule && o.half_extents[2] < o.half_extents[0])
            {
                return Err(ObstacleRejection::BadSize);
            }
            if !(o.position.iter().chain(&o.velocity).all(|v| v.is_finite()) && o.yaw.is_finite()) {
                return Err(ObstacleRejection::NotFinite);
            }
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn two_sources_merge_at_the_older_stamp() {
        let person = ObstacleState {
            shape: 3,
            half_extents: [0.15, 0.15, 0.9],
            position: [1.0, 0.0, 0.9],
            velocity: [0.0, 1.0, 0.0],
            ..Default::default()
        };
        let mut bridge = ObstacleStates::default();
        bridge.header.stamp_ns = 2_000_000_000;
        bridge.push(person);
        let mut outside = ObstacleStates::default();
        outside.header.stamp_ns = 1_500_000_000;
        outside.push(ObstacleState {
            position: [3.0, 0.0, 0.9],
            velocity: [-1.0, 0.0, 0.0],
            ..person
        });
        assert_eq!(bridge.merge(&outside), 0);
        assert_eq!(bridge.header.stamp_ns, 1_500_000_000);
        // the bridge's person carried back 0.5 s along y; the other as it was
        assert_eq!(bridge.valid().len(), 2);
        assert!((bridge.valid()[0].position[1] + 0.5).abs() < 1e-12);
        assert_eq!(bridge.valid()[1].position, [3.0, 0.0, 0.9]);
        // a full message keeps its own and counts what it dropped
        let mut full = ObstacleStates::default();
        for _ in 0..MAX_OBSTACLES {
            full.push(person);
        }
        assert_eq!(full.merge(&outside), 1);
        assert_eq!(full.valid().len(), MAX_OBSTACLES);
    }

    #[test]
    fn bad_obstacles_are_refused_by_kind() {
        let mut m = ObstacleStates {
            n: 1,
            ..Default::default()
        };
        m.obstacles[0] = ObstacleState {
            shape: 3,
            half_extents: [0.15, 0.15, 0.9],
            ..Default::default()
        };
        assert_eq!(m.check(), Ok(()));
        let mut b = m;
        b.obstacles[0].shape = 7;
        assert_eq!(b.check(), Err(ObstacleRejection::UnknownShape));
        let mut b = m;
        b.obstacles[0].half_extents[2] = 0.1;
        assert_eq!(b.check(), Err(ObstacleRejection::BadSize));
        let mut b = m;
        b.obstacles[0].velocity[1] = f64::NAN;
        assert_eq!(b.check(), Err(ObstacleRejection::NotFinite));
        let mut b = m;
        b.n = MAX_OBSTACLES as u32 + 1;
        assert_eq!(b.check(), Err(ObstacleRejection::TooMany));
    }
}
