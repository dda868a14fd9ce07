//! The whole-body clearance cost: every shape of the robot against every obstacle of the
//! scene (predicted to the step's time, a moving one over the `collision.sweep_s` after it:
//! at the time it is nearest the shape) and every pair of its own links that can meet, each
//! pair costing the squared shortfall under its margin plus, in contact, the indicator of
//! eq. 26.

use super::body::{RobotBody, MAX_BODY_SHAPES, NO_SHAPE};
use super::distance::{obstacle_distance, shape_distance, PlacedShape};
use super::scene::{PlannedObstacle, PlannedScene};
use super::self_pairs::{self_collision_pairs, PairCensus};
use crate::kinematic::{KinematicManipulator, KinematicState};
use crate::manipulation::geometry::norm;
use pathwise_shared::config::{CollisionConfig, PathwiseConfig};
use pathwise_shared::model::{ModelError, RobotDescription};
use pathwise_shared::ObstacleStates;
use std::cell::RefCell;

/// How old the obstacles of a plan are.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ObstacleFreshness {
    /// No obstacle state received yet: nothing to avoid.
    NoneReceived,
    /// The newest state is within `collision.obstacle_max_age_s`.
    Fresh,
    /// The newest state is older: kept, with a growing margin.
    Stale,
}

/// The smallest clearances of one state.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Clearances {
    /// Smallest distance of a link from an obstacle (m; negative: penetration; infinite:
    /// no obstacle).
    pub obstacle_m: f64,
    /// The link of `obstacle_m` ([`RobotBody::links`]).
    pub obstacle_link: usize,
    /// Smallest distance between two links of a kept pair (m; infinite: no pair).
    pub self_m: f64,
}

thread_local! {
    /// Each rollout thread's placed shapes: the cost is shared by the threads and takes `&self`,
    /// and a 32-shape array cleared per call cost more than the distances themselves.
    static PLACED: RefCell<[PlacedShape; MAX_BODY_SHAPES]> =
        const { RefCell::new([NO_SHAPE; MAX_BODY_SHAPES]) };
}

/// The clearance cost over the kinematic model's states.
#[derive(Debug, Clone)]
pub struct WholeBodyClearance {
    /// The robot's shapes.
    pub body: RobotBody,
    /// The obstacles of the coming plan.
    pub scene: PlannedScene,
    /// Pairs of shapes kept clear of each other (empty: no self-collision term).
    pub pairs: Vec<(u8, u8)>,
    /// How the self-collision pairs were chosen (none: no self-collision term).
    pub census: Option<PairCensus>,
    cfg: CollisionConfig,
    dt: f64,
}

impl WholeBodyClearance {
    /// The cost of `body` under `cfg`, planner steps of `dt`, self-collision `pairs`.
    pub fn new(body: RobotBody, cfg: &CollisionConfig, dt: f64, pairs: Vec<(u8, u8)>) -> Self {
        Self {
            body,
            scene: PlannedScene::default(),
            pairs,
            census: None,
            cfg: cfg.clone(),
            dt,
        }
    }

    /// The term `cfg.collision` asks for on the arm of `model` (none: neither obstacles nor
    /// self-collision), the self-collision pairs found from the arm's limits and its start
    /// joints `start_arm_q`.
    pub fn from_config(
        cfg: &PathwiseConfig,
        desc: &RobotDescription,
        model: &KinematicManipulator,
        start_arm_q: &[f64],
    ) -> Result<Option<Self>, ModelError> {
        let c = &cfg.collision;
        if !c.obstacles && !c.self_collision {
            return Ok(None);
        }
        let body = RobotBody::new(desc, &cfg.robot)?;
        let (pairs, census) = if c.self_collision {
            let (p, census) =
                self_collision_pairs(&body, &model.limits, start_arm_q, c.self_margin_m);
            (p, Some(census))
        } else {
            (Vec::new(), None)
        };
        let mut out = Self::new(body, c, cfg.planner.dt, pairs);
        out.census = census;
        Ok(Some(out))
    }

    /// Whether the term costs anything: obstacles to avoid, or pairs of links.
    #[inline]
    pub fn active(&self) -> bool {
        (self.cfg.obstacles && !self.scene.obstacles().is_empty()) || !self.pairs.is_empty()
    }

    /// Takes the newest checked obstacles `m` (none: none published) for a plan that starts
    /// at `t` (s). A state older than `collision.obstacle_max_age_s` is stale: its obstacles
    /// are kept, predicted on from it, with the margin growing at `stale_growth_mps` for as
    /// long as nothing newer comes. No allocation.
    pub fn take_obstacles(&mut self, m: Option<&ObstacleStates>, t: f64) -> ObstacleFreshness {
        let Some(m) = m else {
            self.scene.clear();
            return ObstacleFreshness::NoneReceived;
        };
        self.scene.update(m, t);
        if self
            .scene
            .age_past(self.cfg.obstacle_max_age_s, self.cfg.stale_growth_mps)
        {
            ObstacleFreshness::Stale
        } else {
            ObstacleFreshness::Fresh
        }
    }

    /// The margin kept from obstacle `o`: `margin_m`, `speed_margin_s` of its travel when it
    /// moves (a protective separation that grows with the obstacle's speed), and the distance
    /// it could have come while its state is stale.
    #[inline]
    fn margin_of(&self, o: &PlannedObstacle) -> f64 {
        self.cfg.margin_m + self.cfg.speed_margin_s * norm(o.velocity) + self.scene.unknown_margin_m
    }

    #[inline]
    fn penalty(&self, d: f64, margin: f64) -> f64 {
        if d >= margin {
            return 0.0;
        }
        let short = margin - d;
        let hit = if d <= 0.0 {
            self.cfg.contact_weight
        } else {
            0.0
        };
        self.cfg.clearance_weight * short * short + hit
    }

    /// The cost of state `x` at step `step` of the horizon (the state after that step's
    /// input: the obstacles `lead_s + (step + 1) dt` after their stamp). No allocation.
    #[inline]
    pub fn cost(&self, x: &KinematicState, step: usize) -> f64 {
        if !self.active() {
            return 0.0;
        }
        let t = self.scene.lead_s + (step + 1) as f64 * self.dt;
        // nothing to do while every obstacle is beyond its margin of the upright cylinder that
        // holds the whole robot, around its base
        let sweep = self.cfg.sweep_s;
        let near = self.cfg.obstacles
            && self.scene.obstacles().iter().any(|o| {
                let c = o.centre_nearest(t, [x.base[0], x.base[1], o.centre[2]], sweep);
                let (dx, dy) = (c[0] - x.base[0], c[1] - x.base[1]);
                (dx * dx + dy * dy).sqrt() - self.body.radius - o.horizontal_radius()
                    < self.margin_of(o)
            });
        if !near && self.pairs.is_empty() {
            return 0.0;
        }
        PLACED.with_borrow_mut(|placed| {
            let n = self.body.place(x, placed);
            let mut c = 0.0;
            if near {
                for o in self.scene.obstacles() {
                    let margin = self.margin_of(o);
                    for (shape, part) in placed[..n].iter().zip(self.body.parts()) {
                        // where the obstacle is going, seen from this shape
                        let centre = o.centre_nearest(t, shape.centre(), sweep);
                        let d = obstacle_distance(shape, part.bound, o, centre, margin);
                        c += self.penalty(d, margin);
                    }
                }
            }
            for &(i, j) in &self.pairs {
                let margin = self.cfg.self_margin_m;
                let (i, j) = (i as usize, j as usize);
                let bounds = self.body.parts()[i].bound + self.body.parts()[j].bound;
                let d = shape_distance(&placed[i], &placed[j], bounds, margin);
                c += self.penalty(d, margin);
            }
            c
        })
    }

    /// The smallest clearances of `x`, the obstacles `t` seconds after their stamp.
    pub fn clearances(&self, x: &KinematicState, t: f64) -> Clearances {
        let mut placed = [NO_SHAPE; MAX_BODY_SHAPES];
        let n = self.body.place(x, &mut placed);
        let mut out = Clearances {
            obstacle_m: f64::INFINITY,
            obstacle_link: 0,
            self_m: f64::INFINITY,
        };
        for o in self.scene.obstacles() {
            let centre = o.centre_at(t);
            for (k, cap) in placed[..n].iter().enumerate() {
                let d = obstacle_distance(cap, 0.0, o, centre, f64::INFINITY);
                if d < out.obstacle_m {
                    out.obstacle_m = d;
                    out.obstacle_link = self.body.parts()[k].link;
                }
            }
        }
        for &(i, j) in &self.pairs {
            out.self_m = out.self_m.min(shape_distance(
                &placed[i as usize],
                &placed[j as usize],
                0.0,
                f64::INFINITY,
            ));
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::collision::PlannedScene;
    use crate::kinematic::KinematicManipulator;
    use pathwise_shared::config::PathwiseConfig;
    use pathwise_shared::{ObstacleState, ObstacleStates};

    fn scene_with(o: ObstacleState) -> PlannedScene {
        let mut m = ObstacleStates {
            n: 1,
            ..Default::default()
        };
        m.obstacles[0] = o;
        let mut s = PlannedScene::default();
        s.update(&m, 0.0);
        s
    }

    #[test]
    fn a_wall_beside_the_base_costs_and_a_far_one_does_not() {
        let cfg = PathwiseConfig::default();
        let desc = cfg.robot_description().unwrap();
        let model = KinematicManipulator::new(&desc, &cfg.robot).unwrap();
        let body = RobotBody::new(&desc, &cfg.robot).unwrap();
        let x = model.state([0.0, 0.0, 0.0], &cfg.robot.start_q[3..]);
        let mut c = WholeBodyClearance::new(body, &cfg.collision, 0.01, Vec::new());
        // the Ridgeback is 0.95 m long: a wall 5 cm behind its back face
        let wall = |x: f64| ObstacleState {
            shape: 1,
            half_extents: [0.05, 1.0, 0.5],
            position: [x, 0.0, 0.5],
            ..Default::default()
        };
        c.scene = scene_with(wall(-0.475 - 0.05 - 0.05));
        let near = c.clearances(&x, 0.0);
        // the base's box, 0.475 m behind its centre: a 5 cm gap
        assert!((near.obstacle_m - 0.05).abs() < 1e-9, "{near:?}");
        assert_eq!(c.body.links[near.obstacle_link], "base_link");
        assert!(c.cost(&x, 0) > 0.0);
        c.scene = scene_with(wall(-2.0));
        assert_eq!(c.cost(&x, 0), 0.0);
        // a person 0.875 m behind the base: walking away, beyond the margin its speed adds
        // (0.6 m); walking towards it, the way it will sweep in 3 s reaches the base
        let far = ObstacleState {
            shape: 3,
            half_extents: [0.15, 0.15, 0.9],
            position: [-1.5, 0.0, 0.9],
            velocity: [-1.0, 0.0, 0.0],
            ..Default::default()
        };
        c.scene = scene_with(far);
        assert_eq!(c.cost(&x, 0), 0.0);
        c.scene = scene_with(ObstacleState {
            velocity: [1.0, 0.0, 0.0],
            ..far
        });
        assert!(c.cost(&x, 0) > 0.0);
        // 0.375 m from the base, walking towards it: within the margin its speed adds
        let mut person = ObstacleState {
            shape: 3,
            half_extents: [0.15, 0.15, 0.9],
            position: [-1.0, 0.0, 0.9],
            velocity: [1.0, 0.0, 0.0],
            ..Default::default()
        };
        c.scene = scene_with(person);
        assert!(c.cost(&x, 0) > 0.0);
        // without the speed's margin and the sweep: clear now, within the margin later
        let mut no_speed = cfg.collision.clone();
        no_speed.speed_margin_s = 0.0;
        no_speed.sweep_s = 0.0;
        let mut c = WholeBodyClearance::new(c.body.clone(), &no_speed, 0.01, Vec::new());
        c.scene = scene_with(person);
        assert_eq!(c.cost(&x, 0), 0.0);
        assert!(
            c.cost(&x, 35) > 0.0,
            "0.36 s later the person is 0.21 m closer"
        );
        // standing there, never
        person.velocity = [0.0; 3];
        c.scene = scene_with(person);
        assert_eq!(c.cost(&x, 35), 0.0);
    }

    #[test]
    fn a_stale_obstacle_is_kept_with_a_margin_that_grows() {
        let cfg = PathwiseConfig::default();
        let desc = cfg.robot_description().unwrap();
        let model = KinematicManipulator::new(&desc, &cfg.robot).unwrap();
        let body = RobotBody::new(&desc, &cfg.robot).unwrap();
        let x = model.state([0.0, 0.0, 0.0], &cfg.robot.start_q[3..]);
        let mut c = WholeBodyClearance::new(body, &cfg.collision, 0.01, Vec::new());
        // a wall 0.3 m behind the base's back face, published at t = 0
        let mut m = ObstacleStates {
            n: 1,
            ..Default::default()
        };
        m.obstacles[0] = ObstacleState {
            shape: 1,
            half_extents: [0.05, 1.0, 0.5],
            position: [-0.475 - 0.3 - 0.05, 0.0, 0.5],
            ..Default::default()
        };
        assert_eq!(c.take_obstacles(Some(&m), 0.1), ObstacleFreshness::Fresh);
        assert_eq!(c.cost(&x, 0), 0.0, "0.3 m is beyond the 0.1 m margin");
        // 0.2 s past the 0.5 s age limit: 0.3 m more margin at 1.5 m/s
        let max_age = cfg.collision.obstacle_max_age_s;
        assert_eq!(
            c.take_obstacles(Some(&m), max_age + 0.2),
            ObstacleFreshness::Stale
        );
        assert_eq!(c.scene.obstacles().len(), 1, "kept");
        assert!((c.scene.unknown_margin_m - 0.3).abs() < 1e-9);
        let stale = c.cost(&x, 0);
        assert!(stale > 0.0);
        // and more the longer it stays stale
        c.take_obstacles(Some(&m), max_age + 0.4);
        assert!(c.cost(&x, 0) > stale);
        // a fresh state again: the margin is the configured one
        m.header.stamp_ns = 1_000_000_000;
        assert_eq!(c.take_obstacles(Some(&m), 1.05), ObstacleFreshness::Fresh);
        assert_eq!(c.cost(&x, 0), 0.0);
        assert_eq!(c.take_obstacles(None, 2.0), ObstacleFreshness::NoneReceived);
        assert!(c.scene.obstacles().is_empty());
    }
}
