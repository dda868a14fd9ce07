//! `[scene]` and `[collision]`: obstacles in the robot's surroundings (boxes, spheres and
//! upright capsules, static or moving along a scripted path) and how the planner keeps every
//! link of the robot clear of them and of itself.

use super::error::{check_range, ConfigError};
use serde::{Deserialize, Serialize};
use std::path::Path;

/// Largest number of obstacles in one scene (the size of [`crate::ObstacleStates`]).
pub const MAX_OBSTACLES: usize = 16;

/// `[scene]`: what surrounds the robot besides the manipulated object.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct SceneConfig {
    /// Obstacles (`[[scene.obstacle]]`), each with a `name`, a `shape`, its size and either
    /// a `position` or a `path`; at most 16. Present in the simulated world as bodies the robot
    /// can hit, published by the bridge, and avoided by the planner with every link. Default:
    /// none.
    pub obstacle: Vec<ObstacleConfig>,
}

/// The shape of an obstacle.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum ObstacleShapeKind {
    /// A box of full extents `size`, turned by `yaw` about the vertical.
    #[default]
    Box,
    /// A sphere of `radius`.
    Sphere,
    /// An upright capsule of `radius` and `height` (end to end): a person, a post.
    Capsule,
}

impl ObstacleShapeKind {
    /// Wire code ([`crate::ObstacleState::shape`]).
    pub fn code(self) -> u32 {
        match self {
            Self::Box => 1,
            Self::Sphere => 2,
            Self::Capsule => 3,
        }
    }

    /// The shape of a wire code.
    pub fn from_code(code: u32) -> Option<Self> {
        match code {
            1 => Some(Self::Box),
            2 => Some(Self::Sphere),
            3 => Some(Self::Capsule),
            _ => None,
        }
    }
}

/// One `[[scene.obstacle]]`.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ObstacleConfig {
    /// Name, unique in the scene (reports and contacts use it). Required.
    pub name: String,
    /// `box`, `sphere` or `capsule` (upright). Default box.
    pub shape: ObstacleShapeKind,
    /// A box's full extents x, y, z in its own frame (m). Required for a box.
    pub size: [f64; 3],
    /// A sphere's or capsule's radius (m). Required for those.
    pub radius: f64,
    /// A capsule's height, end to end (m; at least twice the radius). Required for a capsule.
    pub height: f64,
    /// Where the centre stays, in the world (m). Either this or `path`.
    pub position: Option<[f64; 3]>,
    /// A box's turn about the vertical (rad). Default 0.
    pub yaw: f64,
    /// Waypoints `[t, x, y, z]` of the centre (s from the start of the run, m), the first at
    /// t = 0, times increasing; the centre moves on straight lines between them at constant
    /// speed and stays at the last one. Either this or `position`. Default: none.
    pub path: Vec<[f64; 4]>,
    /// The path starts over after its last waypoint, which must then be the first one's
    /// position. Default false.
    pub repeat: bool,
    /// On the robot: the ROS 2 topic of this obstacle's pose from motion capture
    /// (`geometry_msgs/PoseStamped`, e.g. `/vrpn_mocap/person/pose`, the capture's frame being
    /// the world). hwbridge publishes it where the capture sees it (the centre at the pose's
    /// position, a box turned by its yaw) with the filtered velocity of its poses, and leaves
    /// it out until its first pose. `position` or `path` stay required: where it stands in the
    /// simulated world. Needs hwbridge built with the `ros2` feature. Default none.
    pub mocap_topic: Option<String>,
}

impl ObstacleConfig {
    /// Whether the obstacle moves.
    pub fn moves(&self) -> bool {
        self.path.len() > 1
    }

    /// Centre and velocity at `t` seconds from the start of the run (m, m/s).
    pub fn motion_at(&self, t: f64) -> ([f64; 3], [f64; 3]) {
        let p = &self.path;
        match p.len() {
            0 => (self.position.unwrap_or([0.0; 3]), [0.0; 3]),
            1 => ([p[0][1], p[0][2], p[0][3]], [0.0; 3]),
            n => {
                let end = p[n - 1][0];
                let mut t = t.max(0.0);
                if self.repeat && end > 0.0 {
                    t = t.rem_euclid(end);
                }
                if t >= end {
                    return ([p[n - 1][1], p[n - 1][2], p[n - 1][3]], [0.0; 3]);
                }
                let k = p.iter().rposition(|w| w[0] <= t).unwrap_or(0).min(n - 2);
                let (a, b) = (p[k], p[k + 1]);
                let span = b[0] - a[0];
                let s = (t - a[0]) / span;
                let lerp = |i: usize| a[i] + s * (b[i] - a[i]);
                let vel = |i: usize| (b[i] - a[i]) / span;
                ([lerp(1), lerp(2), lerp(3)], [vel(1), vel(2), vel(3)])
            }
        }
    }

    /// The half extents the wire carries: a box's half sizes; a sphere's radius three
    /// times; a capsule's radius, radius and half its height.
    pub fn half_extents(&self) -> [f64; 3] {
        match self.shape {
            ObstacleShapeKind::Box => self.size.map(|s| s / 2.0),
            ObstacleShapeKind::Sphere => [self.radius; 3],
            ObstacleShapeKind::Capsule => [self.radius, self.radius, self.height / 2.0],
        }
    }

    fn validate(&self, file: &Path, i: usize) -> Result<(), ConfigError> {
        let key = |k: &str| format!("scene.obstacle[{i}].{k}");
        let bad = |k: &str, v: &dyn std::fmt::Debug, allowed: &str| {
            Err(ConfigError::invalid(file, key(k), v, allowed))
        };
        if self.name.trim().is_empty() {
            return bad("name", &self.name, "a non-empty name");
        }
        if let Some(t) = self
            .mocap_topic
            .as_ref()
            .filter(|t| !super::hardware::is_ros_topic(t))
        {
            return bad(
                "mocap_topic",
                t,
                "an absolute ROS 2 topic name: '/' then letters, digits, '_' and '/', no '//', \
                 not ending in '/'",
            );
        }
        match self.shape {
            ObstacleShapeKind::Box => {
                for (j, s) in self.size.iter().enumerate() {
                    check_range(file, &format!("{}[{j}]", key("size")), *s, 0.005, 50.0)?;
                }
                if self.radius != 0.0 || self.height != 0.0 {
                    return bad(
                        "radius",
                        &(self.radius, self.height),
                        "no radius or height for a box (its size is `size`)",
                    );
                }
            }
            ObstacleShapeKind::Sphere | ObstacleShapeKind::Capsule => {
                check_range(file, &key("radius"), self.radius, 0.005, 10.0)?;
                if self.size != [0.0; 3] {
                    return bad(
                        "size",
                        &self.size,
                        "no size for a sphere or capsule (radius and height)",
                    );
                }
                if self.shape == ObstacleShapeKind::Capsule {
                    check_range(file, &key("height"), self.height, 2.0 * self.radius, 50.0)?;
                } else if self.height != 0.0 {
                    return bad("height", &self.height, "no height for a sphere");
                }
                if self.yaw != 0.0 {
                    return bad("yaw", &self.yaw, "0 (only a box turns)");
                }
            }
        }
        check_range(file, &key("yaw"), self.yaw, -10.0, 10.0)?;
        match (&self.position, self.path.is_empty()) {
            (Some(_), false) => {
                return bad(
                    "path",
                    &self.path,
                    "either `position` (static) or `path` (moving), not both",
                )
            }
            (None, true) => return bad("position", &"(missing)", "a position [x, y, z] or a path"),
            (Some(p), true) => {
                for (j, v) in p.iter().enumerate() {
                    check_range(file, &format!("{}[{j}]", key("position")), *v, -1e3, 1e3)?;
                }
            }
            (None, false) => {}
        }
        for (j, w) in self.path.iter().enumerate() {
            for (c, v) in w.iter().enumerate() {
                check_range(file, &format!("{}[{j}][{c}]", key("path")), *v, -1e3, 1e5)?;
            }
            let previous = if j == 0 {
                None
            } else {
                Some(self.path[j - 1][0])
            };
            let ok = match previous {
                None => w[0] == 0.0,
                Some(t) => w[0] > t,
            };
            if !ok {
                return bad(
                    &format!("path[{j}][0]"),
                    &w[0],
                    "the first waypoint at t = 0, each later one after the one before",
                );
            }
        }
        if self.repeat {
            let (first, last) = match (self.path.first(), self.path.last()) {
                (Some(f), Some(l)) if self.path.len() > 1 => (f, l),
                _ => return bad("repeat", &true, "a path of two waypoints or more to repeat"),
            };
            if (1..4).any(|c| (first[c] - last[c]).abs() > 1e-9) {
                return bad(
                    "path",
                    &last,
                    "a repeating path ends at its first waypoint's position",
                );
            }
        }
        Ok(())
    }
}

impl SceneConfig {
    pub(crate) fn validate(&self, file: &Path) -> Result<(), ConfigError> {
        if self.obstacle.len() > MAX_OBSTACLES {
            return Err(ConfigError::invalid(
                file,
                "scene.obstacle",
                self.obstacle.len(),
                format!("at most {MAX_OBSTACLES} obstacles"),
            ));
        }
        for (i, o) in self.obstacle.iter().enumerate() {
            o.validate(file, i)?;
            if self.obstacle[..i].iter().any(|p| p.name == o.name) {
                return Err(ConfigError::invalid(
                    file,
                    format!("scene.obstacle[{i}].name"),
                    &o.name,
                    "a name no other obstacle has",
                ));
            }
        }
        Ok(())
    }
}

/// `[collision]`: the planner's whole-body clearance cost (paper eq. 26, extended from the
/// end effector to every link): each link's collision shapes from the robot description, as
/// capsules, against the scene's obstacles and against the other links they can meet.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct CollisionConfig {
    /// Every link kept clear of the scene's obstacles. Default true.
    pub obstacles: bool,
    /// Links kept clear of each other (pairs that are adjacent, that can never meet or that
    /// always overlap excluded, found once from the description). Default false.
    pub self_collision: bool,
    /// Clearance under which a link-obstacle pair costs (m). Default 0.10.
    pub margin_m: f64,
    /// A moving obstacle is kept this many seconds of its travel farther away (m of margin
    /// per m/s of its speed, added to `margin_m`): the planner sees one horizon ahead, and a
    /// base slower than the obstacle must start to give way before that. Default 1.0: 1.1 m
    /// from a person walking at 1 m/s.
    pub speed_margin_s: f64,
    /// A moving obstacle is taken as everywhere its velocity carries it over this many seconds
    /// past each step of the horizon (what it sweeps, a capsule along its velocity): the way
    /// ahead of a person is kept clear for as long as a base slower than the person needs to
    /// get out of it, while the way behind is free as soon as the person has passed (s).
    /// Default 2.0: a 0.5 m/s base needs 2.4 s to cross the 1.2 m a person and its margins
    /// take, of which the 1 s horizon sees the first.
    pub sweep_s: f64,
    /// Clearance under which a pair of the robot's own links costs (m). Default 0.03.
    pub self_margin_m: f64,
    /// Weight of the squared shortfall under the margin (per m^2 and pair). Default 5000:
    /// touching costs 50, as much as 0.7 m of tracking error under `reach.w_lin`.
    pub clearance_weight: f64,
    /// The indicator of eq. 26: added for every pair in contact (clearance <= 0). Default 500.
    pub contact_weight: f64,
    /// Obstacles are predicted over the horizon at the velocity last published for them; an
    /// obstacle state older than this is stale: where the obstacles are is no longer known,
    /// and the planner keeps predicting them from it with a margin that grows by
    /// `stale_growth_mps` per second past this age (s). Default 0.5.
    pub obstacle_max_age_s: f64,
    /// How fast a stale obstacle's margin grows (m per s past `obstacle_max_age_s`): as fast as
    /// the obstacle could have come closer while it was not seen. Default 1.5, a person's
    /// brisk walk.
    pub stale_growth_mps: f64,
}

impl Default for CollisionConfig {
    fn default() -> Self {
        Self {
            obstacles: true,
            self_collision: false,
            margin_m: 0.10,
            speed_margin_s: 0.5,
            sweep_s: 3.0,
            self_margin_m: 0.03,
            clearance_weight: 5000.0,
            contact_weight: 500.0,
            obstacle_max_age_s: 0.5,
            stale_growth_mps: 1.5,
        }
    }
}

impl CollisionConfig {
    pub(crate) fn validate(&self, file: &Path) -> Result<(), ConfigError> {
        check_range(file, "collision.margin_m", self.margin_m, 0.0, 2.0)?;
        check_range(
            file,
            "collision.speed_margin_s",
            self.speed_margin_s,
            0.0,
            10.0,
        )?;
        check_range(file, "collision.sweep_s", self.sweep_s, 0.0, 10.0)?;
        check_range(
            file,
            "collision.self_margin_m",
            self.self_margin_m,
            0.0,
            0.5,
        )?;
        check_range(
            file,
            "collision.clearance_weight",
            self.clearance_weight,
            0.0,
            1e9,
        )?;
        check_range(
            file,
            "collision.contact_weight",
            self.contact_weight,
            0.0,
            1e9,
        )?;
        check_range(
            file,
            "collision.obstacle_max_age_s",
            self.obstacle_max_age_s,
            0.001,
            60.0,
        )?;
        check_range(
            file,
            "collision.stale_growth_mps",
            self.stale_growth_mps,
            0.0,
            10.0,
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn walker() -> ObstacleConfig {
        ObstacleConfig {
            name: "person".into(),
            shape: ObstacleShapeKind::Capsule,
            radius: 0.15,
            height: 1.8,
            path: vec![
                [0.0, 1.0, -2.0, 0.9],
                [4.0, 1.0, 2.0, 0.9],
                [8.0, 1.0, -2.0, 0.9],
            ],
            repeat: true,
            ..Default::default()
        }
    }

    #[test]
    fn a_path_is_followed_at_constant_speed_and_repeats() {
        let o = walker();
        let (p, v) = o.motion_at(1.0);
        assert!((p[1] + 1.0).abs() < 1e-12 && (v[1] - 1.0).abs() < 1e-12);
        let (p, v) = o.motion_at(6.0);
        assert!((p[1] - 0.0).abs() < 1e-12 && (v[1] + 1.0).abs() < 1e-12);
        let (p, _) = o.motion_at(9.0);
        assert!((p[1] + 1.0).abs() < 1e-12, "{p:?}");
        let mut once = o.clone();
        once.repeat = false;
        assert_eq!(once.motion_at(9.0), ([1.0, -2.0, 0.9], [0.0; 3]));
    }

    #[test]
    fn bad_obstacles_name_their_key() {
        let file = Path::new("scene.toml");
        let check = |o: ObstacleConfig, want: &str| {
            let s = SceneConfig { obstacle: vec![o] };
            let e = s.validate(file).unwrap_err().to_string();
            assert!(e.contains(want), "{e}");
        };
        let mut o = walker();
        o.path[2][2] = 0.0;
        check(o, "scene.obstacle[0].path");
        let mut o = walker();
        o.path[1][0] = 0.0;
        check(o, "scene.obstacle[0].path[1][0]");
        let mut o = walker();
        o.position = Some([0.0; 3]);
        check(o, "not both");
        let mut o = walker();
        o.height = 0.2;
        check(o, "scene.obstacle[0].height");
        let b = ObstacleConfig {
            name: "table".into(),
            size: [1.0, 0.0, 0.7],
            position: Some([1.0, 0.0, 0.35]),
            ..Default::default()
        };
        check(b, "scene.obstacle[0].size[1]");
        let two = SceneConfig {
            obstacle: vec![walker(), walker()],
        };
        let e = two.validate(file).unwrap_err().to_string();
        assert!(e.contains("scene.obstacle[1].name"), "{e}");
    }
}
