//! rapier's own stage times in the rapier rollout model: each world step's `Counters`
//! (collision detection, islands, solver, ...) summed over the steps a model took, so a
//! benchmark can say where a rollout step's time goes inside the engine. rapier times its
//! stages only when built with its `profiler` feature (this crate's `rapier-profiler`);
//! without it every time stays zero and [`RapierStageTimes::timed`] is false.

use rapier3d::counters::Counters;
#[cfg(feature = "rapier-profiler")]
use rapier3d::counters::Timer;

/// The stages, in rapier's order; they nest as rapier's do: collision detection holds the
/// broad and the narrow phase, the solver holds the constraints' assembly and the velocity
/// iterations.
pub const RAPIER_STAGES: [&str; 12] = [
    // the whole `PhysicsPipeline::step`
    "step",
    // the user's changes propagated at the start of a step (the hand's new pose)
    "user_changes",
    // broad plus narrow phase
    "collision_detection",
    // which collider pairs' bounding boxes overlap
    "broad_phase",
    // the contact manifolds of those pairs
    "narrow_phase",
    // which bodies interact, activation and sleeping
    "island_construction",
    // the persistent solver contact graph kept up to date
    "constraints_collection",
    // the constraint solver: assembly, iterations and position update
    "solver",
    // of the solver: the constraints' assembly
    "velocity_assembly",
    // of the solver: the velocity iterations
    "velocity_resolution",
    // the bodies' kinematics and dynamics (the object's multibody among them)
    "update",
    // continuous collision detection
    "ccd",
];

/// rapier's stage times ([`RAPIER_STAGES`]) summed over [`Self::steps`] world steps.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct RapierStageTimes {
    /// World steps summed (0 by default).
    pub steps: u64,
    /// Microseconds per stage, in the order of [`RAPIER_STAGES`] (zeros by default).
    pub us: [f64; RAPIER_STAGES.len()],
}

#[cfg(feature = "rapier-profiler")]
fn timers(c: &Counters) -> [&Timer; RAPIER_STAGES.len()] {
    [
        &c.step_time,
        &c.stages.user_changes,
        &c.stages.collision_detection_time,
        &c.cd.broad_phase_time,
        &c.cd.narrow_phase_time,
        &c.stages.island_construction_time,
        &c.stages.island_constraints_collection_time,
        &c.stages.solver_time,
        &c.solver.velocity_assembly_time,
        &c.solver.velocity_resolution_time,
        &c.stages.update_time,
        &c.stages.ccd_time,
    ]
}

impl RapierStageTimes {
    /// Adds the counters of one world step (their times only with the `rapier-profiler`
    /// feature: without it rapier's timers stay zero, and a rollout step does no work for
    /// them).
    #[inline]
    pub fn add_step(&mut self, c: &Counters) {
        self.steps += 1;
        #[cfg(feature = "rapier-profiler")]
        for (sum, t) in self.us.iter_mut().zip(timers(c)) {
            *sum += t.time().as_secs_f64() * 1e6;
        }
        #[cfg(not(feature = "rapier-profiler"))]
        let _ = c;
    }

    /// Adds `o`'s sums to these (another worker's).
    pub fn merge(&mut self, o: &Self) {
        self.steps += o.steps;
        for (a, b) in self.us.iter_mut().zip(o.us) {
            *a += b;
        }
    }

    /// Whether rapier timed its stages (built with its `profiler` feature): without it,
    /// steps are counted but every time is zero.
    pub fn timed(&self) -> bool {
        self.us[0] > 0.0
    }

    /// Mean microseconds per step of each stage, in the order of [`RAPIER_STAGES`]; zeros
    /// before the first step.
    pub fn per_step_us(&self) -> [f64; RAPIER_STAGES.len()] {
        let n = self.steps.max(1) as f64;
        self.us.map(|t| t / n)
    }
}
