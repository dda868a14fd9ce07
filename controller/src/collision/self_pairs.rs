//! Which pairs of the robot's own shapes the self-collision term checks, found once from
//! the description as a robot setup tool would: every pair of shapes on different links,
//! minus those on one rigid body or on bodies joined by a joint (adjacent), those that never
//! come within the margin in any of [`SAMPLES`] configurations drawn within the joint limits
//! (never), those that overlap in nearly all of them (always: the description's shapes
//! overlap by construction) and those that overlap at the start configuration.

use super::body::{RobotBody, MAX_BODY_SHAPES, NO_SHAPE};
use super::distance::shape_distance;
use crate::kinematic::{Frame, KinematicState, MAX_ARM_DOF};
use pathwise_shared::model::JointLimits;

/// Configurations drawn to find the pairs that never meet or always overlap.
pub const SAMPLES: usize = 2000;

/// A pair overlapping in at least this share of the samples counts as always overlapping.
const ALWAYS: f64 = 0.95;

/// How the candidate pairs were sorted.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize)]
pub struct PairCensus {
    /// Pairs of shapes on different links.
    pub candidates: usize,
    /// On one rigid body, or on bodies joined by one joint.
    pub adjacent: usize,
    /// Never within the margin.
    pub never: usize,
    /// Overlapping in nearly every sample.
    pub always: usize,
    /// Overlapping at the start configuration.
    pub at_start: usize,
    /// Kept.
    pub kept: usize,
}

fn state_at(q: &[f64]) -> KinematicState {
    let mut s = KinematicState {
        base: [0.0; 3],
        q: [0.0; MAX_ARM_DOF],
        ee: Frame::IDENTITY,
        mount: [0.0; 3],
        sin_cos: [(0.0, 1.0); MAX_ARM_DOF + 1],
    };
    for (i, v) in q.iter().enumerate().take(MAX_ARM_DOF) {
        s.q[i] = *v;
        s.sin_cos[i] = v.sin_cos();
    }
    s
}

/// The pairs of `body`'s shapes to keep at least `margin` apart, the arm within `limits`
/// and starting at `start_q`. Deterministic (a fixed-seed generator).
pub fn self_collision_pairs(
    body: &RobotBody,
    limits: &[JointLimits],
    start_q: &[f64],
    margin: f64,
) -> (Vec<(u8, u8)>, PairCensus) {
    let caps = body.parts();
    let mut census = PairCensus::default();
    let mut candidates = Vec::new();
    for i in 0..caps.len() {
        for j in i + 1..caps.len() {
            if caps[i].link == caps[j].link {
                continue;
            }
            census.candidates += 1;
            if caps[i].frame.abs_diff(caps[j].frame) <= 1 {
                census.adjacent += 1;
            } else {
                candidates.push((i, j));
            }
        }
    }
    let mut near = vec![0usize; candidates.len()];
    let mut overlap = vec![0usize; candidates.len()];
    let mut placed = [NO_SHAPE; MAX_BODY_SHAPES];
    let mut uniform = crate::kinematic::uniform_samples(0x2545_f491_4f6c_dd1d);
    let n = body.arm_dof().min(limits.len());
    let mut q = [0.0; MAX_ARM_DOF];
    for _ in 0..SAMPLES {
        crate::kinematic::draw_within(&mut q[..n], &limits[..n], &mut uniform);
        body.place(&state_at(&q[..n]), &mut placed);
        for (k, &(i, j)) in candidates.iter().enumerate() {
            let bounds = caps[i].bound + caps[j].bound;
            let d = shape_distance(&placed[i], &placed[j], bounds, margin);
            near[k] += usize::from(d < margin);
            overlap[k] += usize::from(d < 0.0);
        }
    }
    body.place(&state_at(&start_q[..n.min(start_q.len())]), &mut placed);
    let mut kept = Vec::new();
    for (k, &(i, j)) in candidates.iter().enumerate() {
        if near[k] == 0 {
            census.never += 1;
        } else if overlap[k] as f64 >= ALWAYS * SAMPLES as f64 {
            census.always += 1;
        } else if shape_distance(&placed[i], &placed[j], 0.0, f64::INFINITY) < 0.0 {
            census.at_start += 1;
        } else {
            kept.push((i as u8, j as u8));
        }
    }
    census.kept = kept.len();
    (kept, census)
}

#[cfg(test)]
mod tests {
    use super::*;
    use pathwise_shared::config::PathwiseConfig;

    #[test]
    fn the_royal_pandas_hand_can_meet_its_base_and_its_first_link_cannot() {
        let cfg = PathwiseConfig::default();
        let desc = cfg.robot_description().unwrap();
        let body = RobotBody::new(&desc, &cfg.robot).unwrap();
        let chain = cfg.robot_chain(&desc).unwrap();
        let (pairs, census) =
            self_collision_pairs(&body, &chain.limits[3..], &cfg.robot.start_q[3..], 0.03);
        println!("{census:?}");
        assert_eq!(
            census.candidates,
            census.adjacent + census.never + census.always + census.at_start + census.kept
        );
        let link = |c: u8| body.links[body.parts()[c as usize].link].as_str();
        let has = |a: &str, b: &str| {
            pairs
                .iter()
                .any(|&(i, j)| (link(i), link(j)) == (a, b) || (link(j), link(i)) == (a, b))
        };
        assert!(has("base_link", "panda_hand"), "{census:?}");
        assert!(!has("base_link", "panda_link1"), "adjacent by the mount");
    }
}
