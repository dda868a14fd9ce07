//! `[manipulation]`: the whole-body manipulation task (paper section IV-A): which rollout
//! model, the cost weights of each phase, and when the phases switch. Reference weights from
//! DESIGN.md section 4 (the paper's public door-task implementation).

use super::error::{check_range, ConfigError};
use serde::{Deserialize, Serialize};
use std::path::Path;

/// The planner's rollout model for manipulation.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "lowercase")]
pub enum ManipulationModelKind {
    /// The reduced-order model: exact velocity tracking, the object's own dynamics, capsule
    /// contact resolved on the object (controller `manipulation::ReducedManipulation`).
    #[default]
    Reduced,
    /// rapier3d, the simulated world's engine: the object and its contact with the hand,
    /// the hand posed by the arm's kinematics each step.
    Rapier,
}

impl ManipulationModelKind {
    /// Name used in reports.
    pub fn as_str(self) -> &'static str {
        match self {
            Self::Reduced => "reduced",
            Self::Rapier => "rapier",
        }
    }
}

impl std::str::FromStr for ManipulationModelKind {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        [Self::Reduced, Self::Rapier]
            .into_iter()
            .find(|k| k.as_str() == s)
            .ok_or_else(|| format!("model '{s}' is not one of: reduced, rapier"))
    }
}

/// How the rapier rollout model represents the hand's collision geometry (paper Table I and
/// Fig. 8: the collision shape sets the planner's rate, most of all in contact). The reduced
/// model always uses capsules.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "lowercase")]
pub enum HandShapeKind {
    /// The hook as the robot description models it: its primitives (finger and hook, two
    /// boxes).
    #[default]
    Boxes,
    /// Each primitive as the capsule along its long side (rounded primitives, the reduced
    /// model's contact geometry).
    Capsules,
    /// One convex hull around the hand's triangle mesh: one shape, but it fills the hook's
    /// gap (the convex hull of a mesh).
    Hull,
    /// The hand's triangle mesh itself (every primitive's surface as a coarse CAD export
    /// would tessellate it, 4 x 4 quads a face): what a mesh-based description collides with.
    Mesh,
}

impl HandShapeKind {
    /// Every kind, in the order the experiments compare them.
    pub const ALL: [Self; 4] = [Self::Mesh, Self::Hull, Self::Boxes, Self::Capsules];

    /// Name used in reports.
    pub fn as_str(self) -> &'static str {
        match self {
            Self::Boxes => "boxes",
            Self::Capsules => "capsules",
            Self::Hull => "hull",
            Self::Mesh => "mesh",
        }
    }
}

/// Most rollouts the rapier rollout model steps in one world (`manipulation.rapier_batch`).
pub const MAX_RAPIER_BATCH: usize = 16;

/// `[manipulation]`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ManipulationConfig {
    /// Rollout model. Default `"reduced"`.
    pub model: ManipulationModelKind,
    /// The hand's collision geometry in the rapier rollout model: `"boxes"`, `"capsules"`,
    /// `"hull"` or `"mesh"`. Default `"boxes"`.
    pub hand_shape: HandShapeKind,
    /// Rollouts the rapier rollout model steps together in one world: a copy of the object
    /// and the hand per rollout, the copies far apart along the object's axis, one rapier
    /// step for all, so the step's fixed work is shared by the batch. 1 (each rollout its
    /// own world) to [`MAX_RAPIER_BATCH`]. Default 10: the default 20 rollouts on 2 threads
    /// are one batch a thread (docs/manipulation.md gives the measurements).
    pub rapier_batch: usize,
    /// The link whose collision shapes are the hand that pushes, pulls and hooks (the
    /// planner's contact model, and the low-friction colliders of the simulated world).
    /// Default: the last link on the chain to the tool with a primitive collision shape (the
    /// RoyalPanda's `panda_hand`, finger and hook); empty where no link has one.
    pub hand_link: String,
    /// The wrist's links kept out of the object's panel (`wrist_collision_weight`): links
    /// rigid with the tool between the last arm joint and the hand, and the link before the
    /// last joint. Default: those of them with collision shapes (the RoyalPanda's
    /// `panda_link7` and `panda_link6`).
    pub wrist_links: Vec<String>,
    /// Reaching: translation tracking weight of the (pre-)grasp frame. Default 100.
    pub reach_w_lin: f64,
    /// Reaching: rotation tracking weight. Default 10.
    pub reach_w_ang: f64,
    /// Manipulation: translation tracking weight (stay on the handle). Default 100 (the
    /// paper's 1 lets the finger slide off the bar in our world).
    pub manip_w_lin: f64,
    /// Manipulation: rotation tracking weight. Default 4 (paper 0). At 10 the grasp frame's
    /// orientation, which turns with the object, held the last tenth of a radian back (the
    /// dishwasher flap at 1.42 rad with the finger 35 degrees off it and the wrist at its
    /// limit, the shelf door at 1.50): 8 of 10 jittered shelf-door runs and 0 of 5 dishwasher
    /// runs succeeded. At 2 the freer hand wedged against the door and, slipping, flung it past
    /// its target in 2 of 10 runs (44 of 50 runs over the five objects); at 4, 48 of 50.
    pub manip_w_ang: f64,
    /// Manipulation: weight of the squared withdrawal of the tip along the finger (out of the
    /// gap, towards the bar) beyond `manip_withdrawal_free_m`, on top of the tracking. The
    /// reduced model lets the bar slide along the finger without friction, and the object
    /// does not care where along the finger it presses, so the samples trade the finger's
    /// depth (a tracking cost of 0.1 at 3 cm) for the object's progress until the bar slips
    /// off its end: 3.9 contact losses per jittered door run and 3.1 per shelf-door run at 0,
    /// 0.5 and 0.5 at 3000. Default 3000 (0: off).
    pub manip_withdrawal_weight: f64,
    /// Withdrawal along the finger the barrier above leaves free (m): the finger slides
    /// along the bar as the object turns. Default 0.015 (the tip counts as off the bar 3.5 cm
    /// out of the grasp point).
    pub manip_withdrawal_free_m: f64,
    /// Contact indicator while reaching (collision avoidance, eq. 26): cost per step in which
    /// the hand touches the object. Default 10.
    pub contact_weight: f64,
    /// The contact indicator while inserting: the finger slides into a gap 7 cm wide, and
    /// most samples that move it graze the bar or the panel. Default 3: replaying 17
    /// insertions that had stalled for over 2.5 s in the simulated world, with the planner
    /// alone on the reduced model (3 seeds each), 6 of 51 got the tip within 3 cm of the grasp
    /// in 4 s at 10, 26 at 3, 36 at 1 (which knocked the door over 0.01 rad in 15 of them,
    /// against 6 at 3).
    pub insert_contact_weight: f64,
    /// Cost per metre of penetration the object cannot give way to (pushing against a limit
    /// or a rigid part), every phase. Default 100.
    pub blocked_weight: f64,
    /// The reduced model's arm stalls where a step would press the hand deeper than this
    /// (m) into what the object cannot give way to, and deeper than it already was: the
    /// robot stays where it was for that step, as the world's velocity-tracked arm stops
    /// against the hinge's reaction. 0: the hand passes through, penalised by
    /// `blocked_weight` only. Default 0.002.
    pub stall_depth_m: f64,
    /// Object configuration error weight (eq. 29): w |e| (|e| + object_linear). Default 20.
    pub object_weight: f64,
    /// Linear part of the object error term: with 0 the term is the paper's squared error,
    /// whose pull vanishes near the target; a linear part keeps the samples pulling the last
    /// few degrees. Default 3: replaying 42 states of the simulated world's doors and flaps
    /// that hung between 1.40 and 1.52 rad for 3 s or more (2 seeds each, the planner alone on
    /// the reduced model, 4 s), 11 of 84 reached the target at 1, 63 at 3, 76 at 6; but at 6
    /// the world's door was flung to its stop or hung at 1.3 in 5 of 20 jittered runs.
    pub object_linear: f64,
    /// Panel in the base's footprint (plus margin): cost weight * (0.05 + depth in m).
    /// Default 100.
    pub base_collision_weight: f64,
    /// The wrist's links (the two next to the hand) in the panel: cost weight * (0.05 + depth
    /// in m); 0 leaves the wrist out of the planner's model. Default 100.
    pub wrist_collision_weight: f64,
    /// Joint-limit constant (eq. 27). Default 10 (the reference 1000 makes one violating
    /// sample stretch the adaptive temperature's cost range so far that the others weigh
    /// almost alike).
    pub joint_limit_constant: f64,
    /// Joint-limit quadratic weight. Default 100.
    pub joint_limit_quadratic: f64,
    /// The joint-limit cost starts this far inside each arm joint's limits (rad or m), so
    /// that the samples see a limit coming (the elbow folding as a door swings towards the
    /// robot) and move the base instead. Default 0.04. With an earlier contact model, at 0.05
    /// the shelf door succeeded in 3 of 10 jittered seeds instead of 6 at 0.15;
    /// at 0.15 the dishwasher flap hung at 1.49-1.52 rad with joints 2 and 6 at the band's
    /// edge in one run of 10, at 0.08 all 10 succeeded and the door's mean time to success
    /// was 23 s instead of 29. At 0.08 the flap still hung so (1.49-1.52 rad for the last
    /// 36 s, one run in ten, in two invocations): the planner alone, replayed from that state on
    /// its own model, holds the flap at 1.53-1.55 only, the samples that would push it further
    /// turning a joint into the band; at 0.04 ten jittered dishwasher runs all succeeded
    /// (24.1 s mean time to success, 26.6 at 0.08 with one failure), ten door runs too (29.2
    /// s, 27.9). A soft ramp before the band (weight 3 over 0.4 rad) made it worse: 6 of 10.
    pub joint_limit_margin: f64,
    /// Reach without cost (m, eq. 28). Default 0.85.
    pub r_max: f64,
    /// Reach the arm is comfortable at while manipulating (m, from its mount to the tip):
    /// beyond it `reach_comfort_weight * (r - reach_comfort_m)^2`, no constant, so that the
    /// base follows the handle instead of the arm stretching towards `r_max`. Default 0.70.
    /// The flap's hangs came with the arm stretched: 0.73 and 0.76 m at the end of the two
    /// failed dishwasher runs of two invocations (the base backed away 0.1-0.15 m as the
    /// flap opened), 0.59-0.75 m in the 18 that succeeded, the slowest of them at 0.75.
    pub reach_comfort_m: f64,
    /// Weight of the comfortable reach (0: off). Default 300 (0.3 at 0.73 m): ten jittered
    /// dishwasher runs and ten door runs all succeeded (26.5 s and 28.6 s mean time to
    /// success; 24.1 and 29.2 at 0), and the 50 runs of the success protocol all succeeded
    /// where the same build at 0 had one flap hang of 50.
    pub reach_comfort_weight: f64,
    /// Posture: weight of the squared distance of the arm's joints from the robot's start
    /// configuration (`robot.start_q`), which keeps the redundant arm out of contorted
    /// configurations that end at a joint limit. Default 0.02.
    pub posture_weight: f64,
    /// Shortest reach without cost (m): the arm's mount kept at least this far from the tip
    /// (the reach term, eq. 28, bounded from below too), so that the base backs away as a
    /// door swings towards the robot instead of folding the arm. Default 0.55.
    pub r_min: f64,
    /// Reach constant. Default 10.
    pub reach_constant: f64,
    /// Reach quadratic weight. Default 1000.
    pub reach_quadratic: f64,
    /// Pre-grasp reached: position tolerance (m). Default 0.05.
    pub approach_tolerance_m: f64,
    /// Grasp reached (the finger behind the bar): position tolerance (m). Default 0.03.
    pub grasp_tolerance_m: f64,
    /// Orientation tolerance of both (rad). Default 0.2.
    pub orientation_tolerance_rad: f64,
    /// The stage cost "stops improving" when its best over this window (s) is within
    /// `stall_improvement` (relative) of the best before it; the phase then switches if the
    /// tip is within twice its tolerance. Default 1.0.
    pub stall_window_s: f64,
    /// Relative improvement below which the cost has stalled. Default 0.02.
    pub stall_improvement: f64,
    /// Contact lost during manipulation: the tip no longer past the bar along the finger, off
    /// the bar's length, or further than this across the gap from the grasp point (m); the
    /// planner goes back to reaching. Default 0.08.
    pub lost_distance_m: f64,
    /// Margin kept between the panel and the base's footprint (m). Default 0.05.
    pub base_margin_m: f64,
    /// A manipulation that after five stall windows has a stalled stage cost and has not
    /// moved the object this far (rad or m) from where it was when manipulation began gives
    /// up and reaches again: the finger hooks the bar in name only. Default 0.05.
    pub stuck_progress: f64,
}

impl Default for ManipulationConfig {
    fn default() -> Self {
        Self {
            model: ManipulationModelKind::Reduced,
            hand_shape: HandShapeKind::Boxes,
            rapier_batch: 10,
            hand_link: String::new(),
            wrist_links: Vec::new(),
            reach_w_lin: 100.0,
            reach_w_ang: 10.0,
            manip_w_lin: 100.0,
            manip_w_ang: 4.0,
            manip_withdrawal_weight: 3000.0,
            manip_withdrawal_free_m: 0.015,
            contact_weight: 10.0,
            insert_contact_weight: 3.0,
            blocked_weight: 100.0,
            stall_depth_m: 0.002,
            object_weight: 20.0,
            object_linear: 3.0,
            base_collision_weight: 100.0,
            wrist_collision_weight: 100.0,
            joint_limit_constant: 10.0,
            joint_limit_quadratic: 100.0,
            joint_limit_margin: 0.04,
            posture_weight: 0.02,
            r_max: 0.85,
            r_min: 0.55,
            reach_comfort_m: 0.70,
            reach_comfort_weight: 300.0,
            reach_constant: 10.0,
            reach_quadratic: 1000.0,
            approach_tolerance_m: 0.05,
            grasp_tolerance_m: 0.03,
            orientation_tolerance_rad: 0.2,
            stall_window_s: 1.0,
            stall_improvement: 0.02,
            lost_distance_m: 0.08,
            base_margin_m: 0.05,
            stuck_progress: 0.05,
        }
    }
}

impl ManipulationConfig {
    pub(crate) fn validate(&self, file: &Path) -> Result<(), ConfigError> {
        for (k, v) in [
            ("reach_w_lin", self.reach_w_lin),
            ("reach_w_ang", self.reach_w_ang),
            ("manip_w_lin", self.manip_w_lin),
            ("manip_w_ang", self.manip_w_ang),
            ("manip_withdrawal_weight", self.manip_withdrawal_weight),
            ("contact_weight", self.contact_weight),
            ("insert_contact_weight", self.insert_contact_weight),
            ("blocked_weight", self.blocked_weight),
            ("object_weight", self.object_weight),
            ("object_linear", self.object_linear),
            ("posture_weight", self.posture_weight),
            ("reach_comfort_weight", self.reach_comfort_weight),
            ("base_collision_weight", self.base_collision_weight),
            ("wrist_collision_weight", self.wrist_collision_weight),
            ("joint_limit_constant", self.joint_limit_constant),
            ("joint_limit_quadratic", self.joint_limit_quadratic),
            ("reach_constant", self.reach_constant),
            ("reach_quadratic", self.reach_quadratic),
        ] {
            check_range(file, &format!("manipulation.{k}"), v, 0.0, 1e9)?;
        }
        for (k, v, lo, hi) in [
            ("r_max", self.r_max, 0.0, 100.0),
            ("r_min", self.r_min, 0.0, self.r_max),
            (
                "reach_comfort_m",
                self.reach_comfort_m,
                self.r_min,
                self.r_max,
            ),
            ("approach_tolerance_m", self.approach_tolerance_m, 1e-4, 1.0),
            ("grasp_tolerance_m", self.grasp_tolerance_m, 1e-4, 1.0),
            (
                "orientation_tolerance_rad",
                self.orientation_tolerance_rad,
                1e-4,
                3.2,
            ),
            ("stall_window_s", self.stall_window_s, 0.01, 60.0),
            ("stall_improvement", self.stall_improvement, 0.0, 1.0),
            ("lost_distance_m", self.lost_distance_m, 1e-3, 10.0),
            ("base_margin_m", self.base_margin_m, 0.0, 1.0),
            ("stall_depth_m", self.stall_depth_m, 0.0, 0.1),
            ("stuck_progress", self.stuck_progress, 0.0, 10.0),
            (
                "manip_withdrawal_free_m",
                self.manip_withdrawal_free_m,
                0.0,
                1.0,
            ),
            ("joint_limit_margin", self.joint_limit_margin, 0.0, 1.0),
        ] {
            check_range(file, &format!("manipulation.{k}"), v, lo, hi)?;
        }
        // beyond a few copies a world shares little more of a step's fixed work, and the
        // unused copies of a last, partial batch step along
        check_range(
            file,
            "manipulation.rapier_batch",
            self.rapier_batch as f64,
            1.0,
            MAX_RAPIER_BATCH as f64,
        )?;
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use crate::config::PathwiseConfig;
    use std::path::Path;

    #[test]
    fn a_rapier_batch_beyond_its_range_names_its_key_and_the_range() {
        let file = Path::new("robot.toml");
        let parse = |text: &str| {
            let cfg = PathwiseConfig::from_toml_str(text, file).unwrap();
            cfg.validate(file).map(|_| cfg)
        };
        for bad in [0, 17] {
            let err = parse(&format!("[manipulation]\nrapier_batch = {bad}\n"))
                .unwrap_err()
                .to_string();
            assert!(err.contains("robot.toml"), "{err}");
            assert!(err.contains("manipulation.rapier_batch"), "{err}");
            assert!(
                err.contains(&bad.to_string()) && err.contains("16"),
                "{err}"
            );
        }
        let cfg = parse("[manipulation]\nrapier_batch = 16\n").unwrap();
        assert_eq!(cfg.manipulation.rapier_batch, 16);
        assert_eq!(PathwiseConfig::default().manipulation.rapier_batch, 10);
    }
}
