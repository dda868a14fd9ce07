//! What the robot's links did near each other, measured in the world the bridge steps: every
//! pair of links with collision shapes that are not neighbours in the chain and were clear of
//! each other at the start, their shapes from the robot description placed by the measured
//! joints, by parry's distance query. The smallest clearance and every contact (a link
//! touching another: its count and duration), whatever the planner's own pairs are.

use crate::obstacle_monitor::{robot_link_shapes, LinkShape};
use nalgebra::Isometry3;
use pathwise_shared::model::{RobotDescription, SerialChain};
use rapier3d::parry::query;
use serde::{Deserialize, Serialize};

/// A pair closer than this counts as touching (m), as for obstacles.
const TOUCHING_M: f32 = 1e-3;

/// One pair of links' contacts over a run.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct SelfContact {
    /// One link.
    pub link_a: String,
    /// The other, farther along the chain.
    pub link_b: String,
    /// Contacts: times the pair went from clear to touching.
    pub count: u64,
    /// Seconds touching in all.
    pub seconds: f64,
    /// Simulated time of the first contact (s from the start).
    pub first_s: f64,
}

/// The links' clearance from each other over a run.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct SelfContactReport {
    /// Pairs measured: links with shapes, not neighbours, clear at the start.
    pub pairs: usize,
    /// Pairs left out because they touched at the start.
    pub touching_at_start: Vec<[String; 2]>,
    /// Smallest clearance of a measured pair (m; 0: touching); none without pairs.
    pub min_clearance_m: Option<f64>,
    /// The pair of `min_clearance_m`.
    pub min_clearance_pair: [String; 2],
    /// Simulated time of `min_clearance_m` (s).
    pub min_clearance_at_s: f64,
    /// Contacts, by pair; empty: none.
    pub contacts: Vec<SelfContact>,
}

/// One measured pair of links.
struct LinkPair {
    a: usize,
    b: usize,
    touching: bool,
    count: u64,
    steps_touching: u64,
    first_s: f64,
}

/// The measurement (sized at start; no allocation per step).
pub struct SelfContactMonitor {
    shapes: Vec<LinkShape>,
    links: Vec<String>,
    pairs: Vec<LinkPair>,
    touching_at_start: Vec<[String; 2]>,
    now: Vec<bool>,
    min: (f32, usize, f64),
    started: bool,
}

impl SelfContactMonitor {
    /// For the links of `chain` in `desc`; none with fewer than two links that have shapes.
    pub fn new(desc: &RobotDescription, chain: &SerialChain) -> Option<Self> {
        let (shapes, links) = robot_link_shapes(desc, chain);
        if links.len() < 2 {
            return None;
        }
        Some(Self {
            shapes,
            pairs: Vec::new(),
            touching_at_start: Vec::new(),
            now: Vec::new(),
            min: (f32::INFINITY, 0, 0.0),
            started: false,
            links,
        })
    }

    /// The smallest distance between the shapes of links `a` and `b` at the link poses
    /// `poses` (m).
    fn distance(&self, poses: &[Isometry3<f64>], a: usize, b: usize, skip_beyond: f32) -> f32 {
        let mut best = f32::INFINITY;
        for sa in self.shapes.iter().filter(|s| s.link == a) {
            let pa = sa.pose(poses);
            let ba = sa.shape.compute_local_bounding_sphere();
            for sb in self.shapes.iter().filter(|s| s.link == b) {
                let pb = sb.pose(poses);
                let bb = sb.shape.compute_local_bounding_sphere();
                let lower = (pa * ba.center - pb * bb.center).length() - ba.radius - bb.radius;
                if lower > skip_beyond.min(best) {
                    continue;
                }
                if let Ok(d) = query::distance(&pa, sa.shape.as_ref(), &pb, sb.shape.as_ref()) {
                    best = best.min(d.distance.max(0.0));
                }
            }
        }
        best
    }

    /// Measures the robot with the chain's link poses `poses` (`SerialChain::link_poses` of
    /// the measured joints), `t` seconds from the start. The first call picks the pairs
    /// (links apart in the chain, clear of each other now).
    pub fn observe(&mut self, poses: &[Isometry3<f64>], t: f64) {
        if !self.started {
            self.started = true;
            // links in chain order: neighbours share a joint and always touch there
            for a in 0..self.links.len() {
                for b in a + 2..self.links.len() {
                    if self.distance(poses, a, b, f32::INFINITY) <= TOUCHING_M {
                        self.touching_at_start
                            .push([self.links[a].clone(), self.links[b].clone()]);
                        continue;
                    }
                    self.pairs.push(LinkPair {
                        a,
                        b,
                        touching: false,
                        count: 0,
                        steps_touching: 0,
                        first_s: 0.0,
                    });
                }
            }
            self.now = vec![false; self.pairs.len()];
        }
        for k in 0..self.pairs.len() {
            let (a, b) = (self.pairs[k].a, self.pairs[k].b);
            let d = self.distance(poses, a, b, self.min.0.max(TOUCHING_M));
            if d < self.min.0 {
                self.min = (d, k, t);
            }
            self.now[k] = d <= TOUCHING_M;
        }
        for (p, &now) in self.pairs.iter_mut().zip(&self.now) {
            if now {
                if !p.touching {
                    if p.count == 0 {
                        p.first_s = t;
                    }
                    p.count += 1;
                }
                p.steps_touching += 1;
            }
            p.touching = now;
        }
    }

    /// The report, each observation `dt` seconds long.
    pub fn report(&self, dt: f64) -> SelfContactReport {
        let name = |k: usize| {
            let p = &self.pairs[k];
            [self.links[p.a].clone(), self.links[p.b].clone()]
        };
        let mut r = SelfContactReport {
            pairs: self.pairs.len(),
            touching_at_start: self.touching_at_start.clone(),
            ..Default::default()
        };
        if self.min.0.is_finite() {
            r.min_clearance_m = Some(self.min.0 as f64);
            r.min_clearance_pair = name(self.min.1);
            r.min_clearance_at_s = self.min.2;
        }
        for (k, p) in self.pairs.iter().enumerate().filter(|(_, p)| p.count > 0) {
            let [link_a, link_b] = name(k);
            r.contacts.push(SelfContact {
                link_a,
                link_b,
                count: p.count,
                seconds: p.steps_touching as f64 * dt,
                first_s: p.first_s,
            });
        }
        r
    }
}
