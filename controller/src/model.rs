//! What the solver needs of a system: dynamics to roll out and a cost to sum.

/// A system the planner can roll out. One instance per worker thread; `step` must not
/// allocate.
pub trait Dynamics: Send {
    /// The rolled-out state (cloned from the start state for every rollout with `clone_from`).
    type State: Clone + Send + Sync;
    /// Number of inputs.
    fn input_dim(&self) -> usize;
    /// Advances `x` by `dt` under input `u` (length [`Self::input_dim`]).
    fn step(&mut self, x: &mut Self::State, u: &[f64], dt: f64);
    /// Rollouts this model steps together in one [`Self::step_batch`] (1: one at a time).
    /// The solver then partitions its rollouts into batches of this size in rollout order,
    /// the same for any thread count, and steps each batch in lockstep.
    fn batch_size(&self) -> usize {
        1
    }
    /// Advances every state of `xs` (at most [`Self::batch_size`]) by `dt`, state `b` under
    /// the input `u[b * stride..][..input_dim]`, allocating no more than [`Self::step`] does.
    fn step_batch(&mut self, xs: &mut [Self::State], u: &[f64], stride: usize, dt: f64) {
        let nu = self.input_dim();
        for (b, x) in xs.iter_mut().enumerate() {
            self.step(x, &u[b * stride..b * stride + nu], dt);
        }
    }
}

/// A cost over rolled-out states and inputs. Shared read-only by every worker.
pub trait Cost<S>: Sync {
    /// Cost of being in `x` after applying `u` at step `i` of the horizon.
    fn stage(&self, x: &S, u: &[f64], i: usize) -> f64;
    /// Cost of the final state.
    fn terminal(&self, _x: &S) -> f64 {
        0.0
    }
}
