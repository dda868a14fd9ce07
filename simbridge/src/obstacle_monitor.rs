//! What the robot's links did near the scene's obstacles, measured in the world the bridge
//! steps: every link's collision shapes of the robot description (boxes as boxes, not the
//! planner's capsules) placed by the measured joints, against every obstacle where its path
//! puts it, by parry's distance query. The smallest clearance of each link and of the whole
//! robot, and every contact (a link touching an obstacle: its count and duration).

use crate::world::{builder_rotation_fix, obstacle_pose, obstacle_shape, shape_collider};
use nalgebra::Isometry3;
use pathwise_shared::config::{ObstacleConfig, SceneConfig};
use pathwise_shared::model::{RobotDescription, SerialChain};
use rapier3d::parry::query;
use rapier3d::prelude::{Pose, SharedShape};
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;

/// A pair closer than this counts as touching (m): parry's distance is 0 for overlapping
/// shapes, and rapier keeps touching shapes up to about a millimetre apart.
const TOUCHING_M: f32 = 1e-3;

/// Beyond this bound (m) a pair is only measured when it could lower its link's smallest
/// clearance.
const NEAR_M: f32 = 0.5;

/// One link's contacts with one obstacle over a run.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct ObstacleContact {
    /// The robot's link.
    pub link: String,
    /// The obstacle ([`ObstacleConfig::name`]).
    pub obstacle: String,
    /// Contacts: times the pair went from clear to touching.
    pub count: u64,
    /// Seconds touching in all.
    pub seconds: f64,
    /// Simulated time of the first contact (s from the start).
    pub first_s: f64,
    /// Touching already when the run started (the planner's to get out of, not its doing).
    #[serde(default)]
    pub at_start: bool,
    /// Still touching when the run ended.
    #[serde(default)]
    pub at_end: bool,
}

/// The clearance and contacts of a run with obstacles.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct ObstacleReport {
    /// Smallest clearance of any link from any obstacle (m; 0: touching); none without
    /// obstacles.
    pub min_clearance_m: Option<f64>,
    /// The link of `min_clearance_m`.
    pub min_clearance_link: String,
    /// The obstacle of `min_clearance_m`.
    pub min_clearance_obstacle: String,
    /// Simulated time of `min_clearance_m` (s).
    pub min_clearance_at_s: f64,
    /// Each link's smallest clearance from any obstacle (m).
    pub link_min_clearance_m: BTreeMap<String, f64>,
    /// Contacts, by link and obstacle; empty: none.
    pub contacts: Vec<ObstacleContact>,
}

impl ObstacleContact {
    /// Whether the planner caused it: anything but one contact the run started in and left.
    pub fn caused(&self) -> bool {
        !self.at_start || self.at_end || self.count > 1
    }
}

impl ObstacleReport {
    /// Contacts the planner caused ([`ObstacleContact::caused`]).
    pub fn caused_contacts(&self) -> usize {
        self.contacts.iter().filter(|c| c.caused()).count()
    }
}

/// One collision shape of a robot link.
pub(crate) struct LinkShape {
    /// Index of its link's pose in the chain's link poses.
    pub(crate) element: usize,
    /// The shape's pose in its link's frame.
    pub(crate) local: Isometry3<f64>,
    pub(crate) shape: SharedShape,
    /// Index into the links' names.
    pub(crate) link: usize,
}

impl LinkShape {
    /// Its pose among the chain's link poses `poses`.
    pub(crate) fn pose(&self, poses: &[Isometry3<f64>]) -> Pose {
        crate::world::pose(&(poses[self.element] * self.local))
    }
}

/// Every collision shape the world gives the links of `chain` in `desc` (meshes have none),
/// and the names of the links that have one (in chain order; [`LinkShape::link`] indexes it).
pub(crate) fn robot_link_shapes(
    desc: &RobotDescription,
    chain: &SerialChain,
) -> (Vec<LinkShape>, Vec<String>) {
    let mut shapes = Vec::new();
    let mut links: Vec<String> = Vec::new();
    for (element, e) in chain.elements.iter().enumerate() {
        let Some(link) = desc.link(&e.child) else {
            continue;
        };
        for (origin, shape) in &link.collisions {
            let Some(builder) = shape_collider(shape) else {
                continue;
            };
            if links.last() != Some(&e.child) {
                links.push(e.child.clone());
            }
            let fix = builder_rotation_fix(shape);
            let fix = Isometry3::from_parts(
                nalgebra::Translation3::identity(),
                nalgebra::UnitQuaternion::from_quaternion(nalgebra::Quaternion::new(
                    fix.rotation.w as f64,
                    fix.rotation.x as f64,
                    fix.rotation.y as f64,
                    fix.rotation.z as f64,
                )),
            );
            shapes.push(LinkShape {
                element,
                local: origin * fix,
                shape: builder.shape.clone(),
                link: links.len() - 1,
            });
        }
    }
    (shapes, links)
}

/// The measurement (sized at start; no allocation per step).
pub struct ObstacleMonitor {
    shapes: Vec<LinkShape>,
    links: Vec<String>,
    obstacles: Vec<(ObstacleConfig, SharedShape)>,
    link_min: Vec<f32>,
    min: (f32, usize, usize, f64),
    touching: Vec<bool>,
    now: Vec<bool>,
    at_start: Vec<bool>,
    observations: u64,
    count: Vec<u64>,
    steps_touching: Vec<u64>,
    first_s: Vec<f64>,
}

impl ObstacleMonitor {
    /// For the links of `chain` in `desc` and the obstacles of `scene`; none without
    /// obstacles.
    pub fn new(desc: &RobotDescription, chain: &SerialChain, scene: &SceneConfig) -> Option<Self> {
        if scene.obstacle.is_empty() {
            return None;
        }
        let (shapes, links) = robot_link_shapes(desc, chain);
        let obstacles: Vec<_> = scene
            .obstacle
            .iter()
            .map(|o| (o.clone(), obstacle_shape(o)))
            .collect();
        let pairs = links.len() * obstacles.len();
        Some(Self {
            link_min: vec![f32::INFINITY; links.len()],
            links,
            shapes,
            min: (f32::INFINITY, 0, 0, 0.0),
            touching: vec![false; pairs],
            now: vec![false; pairs],
            at_start: vec![false; pairs],
            observations: 0,
            count: vec![0; pairs],
            steps_touching: vec![0; pairs],
            first_s: vec![0.0; pairs],
            obstacles,
        })
    }

    /// Measures the robot with the chain's link poses `poses` (`SerialChain::link_poses` of
    /// the measured joints) and the obstacles at `t` seconds from the start.
    pub fn observe(&mut self, poses: &[Isometry3<f64>], t: f64) {
        let n_obstacles = self.obstacles.len();
        self.now.fill(false);
        for (k, (o, oshape)) in self.obstacles.iter().enumerate() {
            let opose = obstacle_pose(o, t);
            let obound = oshape.compute_local_bounding_sphere();
            let ocentre = opose * obound.center;
            for s in &self.shapes {
                let pose = s.pose(poses);
                let bound = s.shape.compute_local_bounding_sphere();
                let lower = (pose * bound.center - ocentre).length() - bound.radius - obound.radius;
                if lower > NEAR_M && lower > self.link_min[s.link] {
                    continue;
                }
                let Ok(d) = query::distance(&pose, s.shape.as_ref(), &opose, oshape.as_ref())
                else {
                    continue;
                };
                let d = d.distance.max(0.0);
                if d < self.link_min[s.link] {
                    self.link_min[s.link] = d;
                }
                if d < self.min.0 {
                    self.min = (d, s.link, k, t);
                }
                let pair = s.link * n_obstacles + k;
                if d <= TOUCHING_M {
                    self.now[pair] = true;
                }
            }
        }
        if self.observations == 0 {
            self.at_start.copy_from_slice(&self.now);
        }
        self.observations += 1;
        for (pair, touching) in self.touching.iter_mut().enumerate() {
            let t_now = self.now[pair];
            if t_now {
                if !*touching {
                    if self.count[pair] == 0 {
                        self.first_s[pair] = t;
                    }
                    self.count[pair] += 1;
                }
                self.steps_touching[pair] += 1;
            }
            *touching = t_now;
        }
    }

    /// The report, each observation `dt` seconds long.
    pub fn report(&self, dt: f64) -> ObstacleReport {
        let n_obstacles = self.obstacles.len();
        let mut r = ObstacleReport::default();
        if self.min.0.is_finite() {
            r.min_clearance_m = Some(self.min.0 as f64);
            r.min_clearance_link = self.links[self.min.1].clone();
            r.min_clearance_obstacle = self.obstacles[self.min.2].0.name.clone();
            r.min_clearance_at_s = self.min.3;
        }
        for (l, m) in self.links.iter().zip(&self.link_min) {
            if m.is_finite() {
                r.link_min_clearance_m.insert(l.clone(), *m as f64);
            }
        }
        for (pair, &count) in self.count.iter().enumerate() {
            if count == 0 {
                continue;
            }
            r.contacts.push(ObstacleContact {
                link: self.links[pair / n_obstacles].clone(),
                obstacle: self.obstacles[pair % n_obstacles].0.name.clone(),
                count,
                seconds: self.steps_touching[pair] as f64 * dt,
                first_s: self.first_s[pair],
                at_start: self.at_start[pair],
                at_end: self.touching[pair],
            });
        }
        r
    }
}
