//! When the manipulation task changes phase, decided once per planner iteration from the
//! measured state: a phase ends when its tracking target is reached, or when its stage cost
//! stops improving (paper section IV-A) with the tip near it; manipulation falls back to
//! reaching when the hand has lost the handle.

use super::task_cost::Phase;
use crate::costs::Se3Tracking;
use crate::kinematic::Frame;
use pathwise_shared::config::ManipulationConfig;

/// Detects that a cost has stopped improving: the best value of each window of time is
/// compared with the best of the window before.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StallDetector {
    window: f64,
    rel: f64,
    start: f64,
    best: f64,
    previous_best: f64,
    stalled: bool,
}

impl StallDetector {
    /// Windows of `window` seconds; stalled when a window improves on the last by less than
    /// `rel` (relative).
    pub fn new(window: f64, rel: f64) -> Self {
        Self {
            window,
            rel,
            start: f64::NAN,
            best: f64::INFINITY,
            previous_best: f64::INFINITY,
            stalled: false,
        }
    }

    /// Starts over (a new phase).
    pub fn reset(&mut self) {
        *self = Self::new(self.window, self.rel);
    }

    /// Adds the cost at time `t`; true once the cost has stalled.
    pub fn update(&mut self, t: f64, cost: f64) -> bool {
        if self.start.is_nan() {
            self.start = t;
        }
        self.best = self.best.min(cost);
        if t - self.start >= self.window {
            if self.previous_best.is_finite() {
                let gain = (self.previous_best - self.best) / self.previous_best.abs().max(1e-9);
                self.stalled = gain < self.rel;
            }
            self.previous_best = self.best;
            self.best = f64::INFINITY;
            self.start = t;
        }
        self.stalled
    }
}

/// Stall windows a manipulation is given to move the object before it counts as stuck (the
/// shelf door often takes more than the two a stall needs).
const STUCK_WINDOWS: f64 = 5.0;

/// Seconds a hooked manipulation of an object that stays where it is released may go without
/// bringing the object `stuck_progress` nearer its target before it re-grips in place (or,
/// seated at the grasp already, lets go and grasps anew).
/// Shelf doors hooked at 1.3 rad sat there for 40 s, the planner's model pulling them open and
/// the world's door not moving; a slow pull there may still be on its way (a door let go at
/// 1.27 rad after 8 s swung back to 0.94 as the hand left the gap).
const NO_PROGRESS_S: f64 = 15.0;

/// [`NO_PROGRESS_S`] for an object within three tolerances of its target. Jittered door runs
/// hung at 1.43-1.48 rad with the hand 0.8-1 rad off the grasp frame's orientation and joint 5
/// in its limit band; a fresh grasp, the base moved, finished some within 2 s, but at 15 s
/// such a hang took 25-30 s of the 60 s a run has (3 of 8 runs), and letting go dragged others
/// back 0.3 rad (hence the re-grip).
const NO_PROGRESS_NEAR_TARGET_S: f64 = 8.0;

/// Seconds of a re-grip: manipulation tracks the grasp frame under the reaching weights (the
/// orientation 10 instead of 4), the object term still holding the object, meant to turn a
/// hand that has turned off the grasp frame into a joint's limit band back. Measured, it does
/// little of that (one door run: 0.88 rad off before, 0.78-0.84 after, the door then pulled
/// from 1.47 to the target in 8 s); what it saves is the hold.
const REGRIP_S: f64 = 3.0;

/// Distance from the grasp point (m) within which an approach that has stalled for
/// [`STUCK_WINDOWS`] goes on to insert from where it is: the pre-grasp may be out of reach
/// beside a nearly open door (a door let go at 1.45 rad had its tip 4-8 cm from the grasp
/// and 17 cm from the pre-grasp for the last 20 s of its run).
const DETOUR_TO_GRASP_M: f64 = 0.2;

/// What the phase machine reads of the measured state, once per planner iteration.
#[derive(Debug, Clone, Copy)]
pub struct PhaseInputs<'a> {
    /// The tip frame.
    pub tip: &'a Frame,
    /// The current phase's tracked frame.
    pub tracked: &'a Frame,
    /// The tip's distance from the grasp point when it hooks the handle
    /// ([`super::ObjectModel::hooks`]); `None`: it does not.
    pub hooked: Option<f64>,
    /// The tip's distance from the grasp point (m).
    pub grasp_distance: f64,
    /// The object's configuration (rad or m).
    pub object_q: f64,
    /// The object's distance from its target (rad or m).
    pub object_error: f64,
    /// The object is within three success tolerances of its target.
    pub near_target: bool,
    /// The stage cost at the measured state.
    pub stage_cost: f64,
    /// The object is past its target (beyond the tolerance, away from where it started:
    /// flung) with the tip in the gap, within twice the grasp tolerance of the grasp point.
    pub past_target_in_gap: bool,
    /// The object stays where it is when let go at its configuration (no spring or weight
    /// torque: a door on a vertical hinge, a drawer; a counterbalanced flap closes).
    pub stays_if_released: bool,
}

/// The phase machine.
#[derive(Debug, Clone)]
pub struct PhaseSwitch {
    cfg: ManipulationConfig,
    stall: StallDetector,
    /// Current phase.
    pub phase: Phase,
    /// Phase changes so far (time, new phase).
    pub changes: u32,
    /// Times the handle was lost during manipulation.
    pub contact_losses: u32,
    /// Object configuration and time when manipulation began.
    manipulation_start: (f64, f64),
    /// The last manipulation gave up as stuck (not as lost): reach again from the start.
    gave_up_stuck: bool,
    /// The object's smallest distance from its target in this manipulation, and when it
    /// came `stuck_progress` nearer than the one before.
    progress: (f64, f64),
    /// When the current phase began.
    phase_start: f64,
    /// The current re-grip ends at this time.
    regrip_until: f64,
    /// Re-grips so far.
    pub regrips: u32,
}

impl PhaseSwitch {
    /// How far across the gap from the grasp point the tip may be and still hook the bar
    /// (`manipulation.lost_distance_m`).
    pub fn lost_distance_m(&self) -> f64 {
        self.cfg.lost_distance_m
    }

    /// Distance from the grasp point within which the tip counts as seated in the gap (m):
    /// twice `manipulation.grasp_tolerance_m`.
    pub fn seated_distance_m(&self) -> f64 {
        2.0 * self.cfg.grasp_tolerance_m
    }

    /// Starts in [`Phase::Approach`].
    pub fn new(cfg: &ManipulationConfig) -> Self {
        Self {
            cfg: cfg.clone(),
            stall: StallDetector::new(cfg.stall_window_s, cfg.stall_improvement),
            phase: Phase::Approach,
            changes: 0,
            contact_losses: 0,
            manipulation_start: (0.0, 0.0),
            gave_up_stuck: false,
            progress: (f64::INFINITY, 0.0),
            phase_start: 0.0,
            regrip_until: f64::NEG_INFINITY,
            regrips: 0,
        }
    }

    /// Whether manipulation at time `t` is re-gripping (tracks under the reaching weights).
    pub fn regripping(&self, t: f64) -> bool {
        self.phase == Phase::Manipulate && t < self.regrip_until
    }

    /// Decides the phase at time `t` from the measured state `m`. Returns the new phase when
    /// it changed.
    pub fn update(&mut self, t: f64, m: &PhaseInputs) -> Option<Phase> {
        let (tip, hooked, object_q) = (m.tip, m.hooked, m.object_q);
        let error = m.object_error;
        if self.phase == Phase::Manipulate && error < self.progress.0 - self.cfg.stuck_progress {
            self.progress = (error, t);
        }
        let seated = hooked.is_some_and(|d| d < self.seated_distance_m());
        let hooked = hooked.is_some();
        let err = |target: &Frame| {
            Se3Tracking {
                target: *target,
                w_lin: 1.0,
                w_ang: 1.0,
            }
            .errors(tip)
        };
        let (dp, da) = err(m.tracked);
        let stalled = self.stall.update(t, m.stage_cost);
        let c = &self.cfg;
        let near = |tol: f64, k: f64| dp < k * tol && da < k * c.orientation_tolerance_rad;
        let next = match self.phase {
            // the finger is behind the bar at the grasp after all (it slipped past the bar's
            // end or centreline for a moment, and back): manipulate from where it is. Backing
            // out to the pre-grasp instead left a counterbalanced flap resting on the finger,
            // closing, with the pre-grasp out of reach. Not after giving up as stuck.
            Phase::Approach if seated && !self.gave_up_stuck => Some(Phase::Manipulate),
            // flung past the target (the hand slipped off a door it was pulling hard): a hook
            // cannot pull it back, but the finger in the gap can push the panel. Reaching for
            // the grasp instead kept a door at its stop for the rest of a run, its insertion
            // stalling 5 cm short with the wrist at its limit
            Phase::Approach | Phase::Insert if m.past_target_in_gap => Some(Phase::Manipulate),
            Phase::Approach
                if near(c.approach_tolerance_m, 1.0)
                    || (stalled && near(c.approach_tolerance_m, 2.0)) =>
            {
                Some(Phase::Insert)
            }
            // stalled for long short of a pre-grasp it cannot reach, near the grasp: insert
            // from here
            Phase::Approach
                if stalled
                    && t - self.phase_start >= STUCK_WINDOWS * c.stall_window_s
                    && m.grasp_distance < DETOUR_TO_GRASP_M =>
            {
                Some(Phase::Insert)
            }
            // near the grasp and past the bar: a finger short of the bar would count as lost
            // at once
            Phase::Insert
                if hooked
                    && (near(c.grasp_tolerance_m, 1.0)
                        || (stalled && near(c.grasp_tolerance_m, 2.0))) =>
            {
                Some(Phase::Manipulate)
            }
            // stuck short of the grasp: back out and come again
            Phase::Insert if stalled => Some(Phase::Approach),
            // the finger is off the bar, or it has stalled for a while without ever moving
            // the object (hooked in name only: pulling would slide it out): reach for it
            // again. Not when a stall comes after the object has moved (a flap held near its
            // target): giving up the hold there lets the object fall back
            Phase::Manipulate if !hooked && !m.past_target_in_gap => {
                self.contact_losses += 1;
                self.gave_up_stuck = false;
                Some(Phase::Approach)
            }
            Phase::Manipulate
                if stalled
                    && t - self.manipulation_start.1 >= STUCK_WINDOWS * c.stall_window_s
                    && (object_q - self.manipulation_start.0).abs() < c.stuck_progress =>
            {
                self.contact_losses += 1;
                self.gave_up_stuck = true;
                Some(Phase::Approach)
            }
            // hooked, and the object has not come nearer its target for a long while (only
            // where loosening the hold loses nothing). The hand turned off the grasp frame:
            // re-grip where it is, the object term kept (the `else` arm). Backing out to the
            // pre-grasp, or inserting anew without the object term, dragged a door at 1.45 rad
            // back to 1.11-1.20 as the hand turned in the gap. Seated as the grasp wants it
            // already: something else holds the object; back out and come again
            Phase::Manipulate
                if m.stays_if_released
                    && t - self.progress.1
                        >= if m.near_target {
                            NO_PROGRESS_NEAR_TARGET_S
                        } else {
                            NO_PROGRESS_S
                        } =>
            {
                if near(c.grasp_tolerance_m, 1.0) {
                    self.contact_losses += 1;
                    self.gave_up_stuck = true;
                    Some(Phase::Approach)
                } else {
                    self.regrips += 1;
                    self.regrip_until = t + REGRIP_S;
                    self.progress.1 = t;
                    None
                }
            }
            _ => None,
        };
        if let Some(p) = next {
            if p == Phase::Manipulate {
                self.manipulation_start = (object_q, t);
                self.progress = (error, t);
            }
            self.phase = p;
            self.phase_start = t;
            self.changes += 1;
            self.stall.reset();
        }
        next
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_cost_that_keeps_falling_never_stalls_and_a_flat_one_does() {
        let mut s = StallDetector::new(0.5, 0.02);
        for i in 0..300 {
            let t = i as f64 * 0.01;
            assert!(!s.update(t, 100.0 * (-t).exp()), "falling at t = {t}");
        }
        let mut s = StallDetector::new(0.5, 0.02);
        let stalled = (0..300).any(|i| s.update(i as f64 * 0.01, 5.0));
        assert!(stalled);
    }

    fn at(p: [f64; 3]) -> Frame {
        Frame {
            p,
            ..Frame::IDENTITY
        }
    }

    /// The measured state with the object's target at 1.57.
    fn inputs<'a>(
        tip: &'a Frame,
        tracked: &'a Frame,
        hooked: Option<f64>,
        object_q: f64,
        stage_cost: f64,
        past_target_in_gap: bool,
        stays_if_released: bool,
    ) -> PhaseInputs<'a> {
        PhaseInputs {
            tip,
            tracked,
            hooked,
            grasp_distance: f64::INFINITY,
            object_q,
            object_error: (object_q - 1.57).abs(),
            near_target: (object_q - 1.57).abs() < 0.15,
            stage_cost,
            past_target_in_gap,
            stays_if_released,
        }
    }

    /// A switch taken through approach and insert into manipulation with the object at `q`,
    /// and the pre-grasp and grasp frames it used.
    fn manipulating(q: f64, stays: bool) -> (PhaseSwitch, Frame, Frame) {
        let mut sw = PhaseSwitch::new(&ManipulationConfig::default());
        let pre = at([1.0, 0.16, 0.0]);
        let grasp = at([1.0, 0.0, 0.0]);
        sw.update(0.0, &inputs(&pre, &pre, None, q, 1.0, false, stays));
        sw.update(
            0.1,
            &inputs(&grasp, &grasp, Some(0.0), q, 1.0, false, stays),
        );
        assert_eq!(sw.phase, Phase::Manipulate);
        (sw, pre, grasp)
    }

    #[test]
    fn phases_follow_the_tip_and_fall_back_when_the_handle_is_lost() {
        let cfg = ManipulationConfig::default();
        let mut sw = PhaseSwitch::new(&cfg);
        let pre = at([1.0, 0.16, 0.0]);
        let grasp = at([1.0, 0.0, 0.0]);
        // far from the pre-grasp: stays
        assert_eq!(
            sw.update(
                0.0,
                &inputs(&at([0.5, 0.5, 0.0]), &pre, None, 0.0, 10.0, false, false)
            ),
            None
        );
        // at the pre-grasp: insert
        assert_eq!(
            sw.update(
                0.1,
                &inputs(&at([1.0, 0.17, 0.0]), &pre, None, 0.0, 1.0, false, false)
            ),
            Some(Phase::Insert)
        );
        // at the grasp: manipulate
        let (at_grasp, near) = (at([1.0, 0.005, 0.0]), at([1.0, 0.05, 0.0]));
        let hooked = |sw: &mut PhaseSwitch, t: f64, tip: &Frame| {
            sw.update(t, &inputs(tip, &grasp, Some(0.0), 0.0, 0.1, false, false))
        };
        assert_eq!(hooked(&mut sw, 0.2, &at_grasp), Some(Phase::Manipulate));
        // still near while the object moves: stays
        assert_eq!(hooked(&mut sw, 0.3, &near), None);
        // knocked off: back to reaching, counted
        assert_eq!(
            sw.update(
                0.4,
                &inputs(&at([1.0, 0.3, 0.0]), &grasp, None, 0.0, 0.1, false, false)
            ),
            Some(Phase::Approach)
        );
        assert_eq!(sw.contact_losses, 1);
    }

    #[test]
    fn a_stalled_insertion_backs_out_and_a_hooked_pull_never_gives_up() {
        let cfg = ManipulationConfig::default();
        let mut sw = PhaseSwitch::new(&cfg);
        let pre = at([1.0, 0.16, 0.0]);
        let grasp = at([1.0, 0.0, 0.0]);
        assert_eq!(
            sw.update(0.0, &inputs(&pre, &pre, None, 0.0, 1.0, false, false)),
            Some(Phase::Insert)
        );
        // stuck 10 cm short of the grasp with a flat cost: after two windows, back out
        let stuck = at([1.0, 0.1, 0.0]);
        let mut t = 0.0;
        let mut next = None;
        while next.is_none() && t < 5.0 {
            t += 0.01;
            next = sw.update(t, &inputs(&stuck, &grasp, None, 0.0, 3.0, false, false));
        }
        assert_eq!(next, Some(Phase::Approach));
        assert!(
            t >= 2.0 * cfg.stall_window_s - 0.02,
            "only after the cost has stalled: {t}"
        );
        // hooked, the object pulled from 0 to 1.2 and then stuck there (the cost flat) for
        // 10 s: it keeps holding
        let mut sw = PhaseSwitch::new(&cfg);
        sw.update(0.0, &inputs(&pre, &pre, None, 0.0, 1.0, false, false));
        sw.update(
            0.1,
            &inputs(&grasp, &grasp, Some(0.0), 0.0, 1.0, false, false),
        );
        assert_eq!(sw.phase, Phase::Manipulate);
        let resting_on_the_bar = at([1.0, 0.05, 0.0]);
        for i in 0..1000 {
            let t = 0.1 + i as f64 * 0.01;
            assert_eq!(
                sw.update(
                    t,
                    &inputs(
                        &resting_on_the_bar,
                        &grasp,
                        Some(0.0),
                        1.2,
                        2.0,
                        false,
                        false
                    )
                ),
                None
            );
        }
        // the moment the finger is off the bar, it reaches again
        assert_eq!(
            sw.update(
                10.2,
                &inputs(&resting_on_the_bar, &grasp, None, 1.2, 2.0, false, false)
            ),
            Some(Phase::Approach)
        );
        assert_eq!(sw.contact_losses, 1);
        // hooked but the object never moves: once the cost stalls, it reaches again
        let mut sw = PhaseSwitch::new(&cfg);
        sw.update(0.0, &inputs(&pre, &pre, None, 0.3, 1.0, false, false));
        sw.update(
            0.1,
            &inputs(&grasp, &grasp, Some(0.0), 0.3, 1.0, false, false),
        );
        let mut t: f64 = 0.1;
        let mut next = None;
        while next.is_none() && t < 10.0 {
            t += 0.01;
            next = sw.update(
                t,
                &inputs(
                    &resting_on_the_bar,
                    &grasp,
                    Some(0.0),
                    0.31,
                    2.0,
                    false,
                    false,
                ),
            );
        }
        assert_eq!(next, Some(Phase::Approach));
        assert!(t >= 5.0 * cfg.stall_window_s, "given five windows: {t}");
        // given up as stuck, it backs out even with the finger still seated at the grasp
        for i in 1..100 {
            let t = t + i as f64 * 0.01;
            assert_eq!(
                sw.update(t, &inputs(&grasp, &pre, Some(0.0), 0.31, 2.0, false, false)),
                None
            );
        }
    }

    #[test]
    fn a_finger_seated_behind_the_bar_right_after_a_loss_manipulates_again() {
        let (mut sw, pre, grasp) = manipulating(0.0, false);
        // off the bar's end for a moment: lost
        assert_eq!(
            sw.update(0.2, &inputs(&grasp, &grasp, None, 1.4, 1.0, false, false)),
            Some(Phase::Approach)
        );
        // hooking 10 cm from the grasp point is not seated: it keeps reaching
        assert_eq!(
            sw.update(
                0.3,
                &inputs(&grasp, &pre, Some(0.1), 1.4, 1.0, false, false)
            ),
            None
        );
        // back behind the bar 4 cm from the grasp point (within twice the grasp tolerance)
        assert_eq!(
            sw.update(
                0.4,
                &inputs(&grasp, &pre, Some(0.04), 1.4, 1.0, false, false)
            ),
            Some(Phase::Manipulate)
        );
        assert_eq!(sw.contact_losses, 1);
    }

    #[test]
    fn a_door_flung_past_its_target_is_pushed_back_from_the_gap_without_hooking() {
        let cfg = ManipulationConfig::default();
        let (mut sw, pre, grasp) = manipulating(1.5, false);
        // slipped off the bar while the door swung to its stop, the tip still in the gap:
        // it keeps manipulating (pushing the panel back), not counted as a loss
        let short = at([1.0, 0.05, 0.0]);
        assert_eq!(
            sw.update(0.2, &inputs(&short, &grasp, None, 1.7, 1.0, true, false)),
            None
        );
        assert_eq!(sw.contact_losses, 0);
        // back within the tolerance and not hooking: lost, reach again
        assert_eq!(
            sw.update(0.3, &inputs(&short, &grasp, None, 1.6, 1.0, false, false)),
            Some(Phase::Approach)
        );
        // reaching (or inserting) with the door flung and the tip in the gap: manipulate
        assert_eq!(
            sw.update(0.4, &inputs(&short, &pre, None, 1.7, 1.0, true, false)),
            Some(Phase::Manipulate)
        );
        let mut sw = PhaseSwitch::new(&cfg);
        sw.update(0.0, &inputs(&pre, &pre, None, 1.7, 1.0, false, false));
        assert_eq!(sw.phase, Phase::Insert);
        assert_eq!(
            sw.update(0.1, &inputs(&short, &grasp, None, 1.7, 1.0, true, false)),
            Some(Phase::Manipulate)
        );
    }

    #[test]
    fn a_hooked_door_that_stops_coming_nearer_its_target_is_gripped_anew() {
        // pulled to 1.3 in 10 s, then held there: let go 15 s after the last progress
        let (mut sw, _, grasp) = manipulating(0.0, true);
        let mut t: f64 = 0.1;
        let mut next = None;
        while next.is_none() && t < 40.0 {
            t += 0.01;
            let q = (0.13 * t).min(1.3);
            next = sw.update(t, &inputs(&grasp, &grasp, Some(0.0), q, 1.0, false, true));
        }
        assert_eq!(
            next,
            Some(Phase::Approach),
            "seated at the grasp: backs out"
        );
        assert!(
            (t - 25.0).abs() < 0.5,
            "15 s after reaching 1.3 at 10 s: {t}"
        );
        // held within three tolerances of the target (at 1.45) with the hand turned 0.9 rad
        // off the grasp frame: re-grips where it is after 8 s, still manipulating
        let (mut sw, _, grasp) = manipulating(0.0, true);
        let (sin, cos) = 0.9f64.sin_cos();
        let turned = Frame {
            r: [cos, -sin, 0.0, sin, cos, 0.0, 0.0, 0.0, 1.0],
            ..grasp
        };
        let mut t: f64 = 0.1;
        while sw.regrips == 0 && t < 40.0 {
            t += 0.01;
            let q = (0.145 * t).min(1.45);
            let next = sw.update(t, &inputs(&turned, &grasp, Some(0.0), q, 1.0, false, true));
            assert_eq!(next, None, "turned off the grasp: keeps the hold");
        }
        assert!(
            (t - 18.0).abs() < 1.0,
            "8 s after reaching 1.45 at 10 s: {t}"
        );
        assert!(sw.regripping(t) && sw.regripping(t + REGRIP_S - 0.1));
        assert!(!sw.regripping(t + REGRIP_S + 0.1), "for {REGRIP_S} s");
        // a slow pull that keeps coming nearer (0.06 rad every 12 s) is never given up
        let (mut sw, _, grasp) = manipulating(0.0, true);
        for i in 0..6000 {
            let t = 0.1 + i as f64 * 0.01;
            let q = 1.0 + 0.06 * (t / 12.0).floor();
            assert_eq!(
                sw.update(t, &inputs(&grasp, &grasp, Some(0.0), q, 1.0, false, true)),
                None
            );
        }
        // nor one that would move by itself when let go (the counterbalanced flap)
        let (mut sw, _, grasp) = manipulating(0.0, true);
        for i in 0..4000 {
            let t = 0.1 + i as f64 * 0.01;
            assert_eq!(
                sw.update(
                    t,
                    &inputs(&grasp, &grasp, Some(0.0), 1.3, 1.0, false, false)
                ),
                None
            );
        }
    }

    #[test]
    fn an_approach_stalled_short_of_an_unreachable_pre_grasp_inserts_from_near_the_grasp() {
        let cfg = ManipulationConfig::default();
        let pre = at([1.0, 0.16, 0.0]);
        // 12 cm short of the pre-grasp, beyond twice its tolerance
        let stuck_tip = at([1.0, 0.04, 0.0]);
        let first_change = |grasp_distance: f64| {
            let mut sw = PhaseSwitch::new(&cfg);
            (0..1000).find_map(|i| {
                let t = i as f64 * 0.01;
                let m = PhaseInputs {
                    grasp_distance,
                    ..inputs(&stuck_tip, &pre, None, 1.45, 5.0, false, true)
                };
                sw.update(t, &m).map(|p| (t, p))
            })
        };
        let (t, phase) = first_change(0.04).expect("inserts");
        assert_eq!(phase, Phase::Insert);
        assert!(
            t >= STUCK_WINDOWS * cfg.stall_window_s,
            "only once stalled for long, not at {t} s"
        );
        assert_eq!(
            first_change(0.5),
            None,
            "far from the grasp it keeps approaching"
        );
    }
}
