//! One MPPI iteration (DESIGN.md section 4): shift, sample (cached, noise-free, Gaussian),
//! roll out in parallel, weigh with adaptive temperature, momentum update, smooth.

use super::{
    adaptive_weights, momentum_update, shift_sequence, MppiParams, RolloutNoise, SavitzkyGolay,
};
use crate::model::{Cost, Dynamics};
use rayon::prelude::*;
use std::time::Instant;

/// Time spent in each stage of the last iteration (us), as rapier's `Counters`.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct StageTimes {
    /// Warm start: shifting the sequences, history update.
    pub shift_us: f64,
    /// Sampling and rollouts (parallel).
    pub rollout_us: f64,
    /// Modified costs and weights.
    pub weights_us: f64,
    /// Momentum update, projection, cache selection.
    pub update_us: f64,
    /// Savitzky-Golay filter.
    pub filter_us: f64,
}

/// What the last iteration found.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct IterationStats {
    /// Iterations so far.
    pub iteration: u64,
    /// Lowest rollout cost.
    pub cost_min: f64,
    /// Mean rollout cost.
    pub cost_mean: f64,
    /// Cost of the noise-free rollout of the previous solution.
    pub cost_nominal: f64,
    /// Stage times.
    pub times: StageTimes,
    /// Rollouts run (K: `rollouts`, or sized to `iteration_budget_ms`).
    pub rollouts: usize,
    /// Rollout steps simulated.
    pub rollout_steps: u64,
}

/// A worker's model and state, alone on its cache lines: the state is written every rollout
/// step, and sharing a line with the next worker's model (read every step) made two threads
/// barely faster than one.
#[repr(align(128))]
struct Worker<D: Dynamics> {
    model: D,
    /// State slots: one, or the model's batch size.
    xs: Vec<D::State>,
}

/// Most rollouts per parallel task.
const ROLLOUT_CHUNK: usize = 4;

/// Rollouts per parallel task for `k` rollouts on `threads` threads: up to
/// [`ROLLOUT_CHUNK`], and small enough for four tasks per thread, so that a few rollouts
/// spread evenly (20 in chunks of 4 on two threads give one thread 12 of them; in chunks of
/// 2 each thread runs 10).
fn rollout_chunk(k: usize, threads: usize) -> usize {
    (k / (4 * threads.max(1))).clamp(1, ROLLOUT_CHUNK)
}

/// Projects a sequence of inputs, `nu` per step, onto the bounds `lo`..`hi` (per input).
#[inline]
fn clamp_rows(seq: &mut [f64], nu: usize, lo: &[f64], hi: &[f64]) {
    for row in seq.chunks_exact_mut(nu) {
        for ((x, lo), hi) in row.iter_mut().zip(lo).zip(hi) {
            *x = x.clamp(*lo, *hi);
        }
    }
}

/// One worker slot per pool thread, each touched only by its own thread.
struct PerThread<D: Dynamics>(Vec<std::cell::UnsafeCell<Worker<D>>>);

// SAFETY: slot i is only accessed by pool thread i (see `get`), or by the owner through
// `&mut self` while no iteration runs.
unsafe impl<D: Dynamics> Sync for PerThread<D> {}

impl<D: Dynamics> PerThread<D> {
    /// The worker of pool thread `i`.
    ///
    /// # Safety
    /// Only pool thread `i` may call this with `i`, and not re-entrantly.
    #[allow(clippy::mut_from_ref)]
    unsafe fn get(&self, i: usize) -> &mut Worker<D> {
        // SAFETY: guaranteed by the caller.
        unsafe { &mut *self.0[i].get() }
    }

    fn first(&mut self) -> &mut Worker<D> {
        self.0[0].get_mut()
    }

    /// Every worker, through the owner's exclusive access (no iteration runs).
    fn all(&mut self) -> impl Iterator<Item = &mut Worker<D>> {
        self.0.iter_mut().map(|c| c.get_mut())
    }
}

/// The solver, generic over the dynamics (one instance per worker) and, per call, the cost.
/// Every buffer is allocated at construction; an iteration allocates nothing.
pub struct Mppi<D: Dynamics> {
    p: MppiParams,
    nu: usize,
    n: usize,
    /// Rollouts the model steps together (1: one at a time).
    batch: usize,
    /// Time budget sizing K, with its running estimates.
    budget: RolloutBudget,
    pool: std::sync::Arc<rayon::ThreadPool>,
    workers: PerThread<D>,
    u: Vec<f64>,
    z: Vec<f64>,
    /// This iteration's K sampled (projected) sequences; the noise of sample k is v^k - u.
    v: Vec<f64>,
    /// The previous iteration's samples (double-buffered with `v`): the cached best rollouts
    /// are rows `cached[..cache_valid]` of it, so keeping them copies nothing.
    v_prev: Vec<f64>,
    costs: Vec<f64>,
    modified: Vec<f64>,
    weights: Vec<f64>,
    order: Vec<usize>,
    cached: Vec<usize>,
    cache_valid: usize,
    /// Time (s) the cached rows are yet to be shifted by; the rollout that copies a row shifts
    /// it, in parallel and on data it touches anyway.
    cache_shift: f64,
    history: Vec<f64>,
    history_len: usize,
    history_t: Option<f64>,
    filters: Vec<Option<SavitzkyGolay>>,
    filtered: Vec<f64>,
    std: Vec<f64>,
    inv_sigma: Vec<f64>,
    last_t0: Option<f64>,
    stats: IterationStats,
}

impl<D: Dynamics> Mppi<D> {
    /// A solver with `params` (validated by the caller) and one model per thread from `make`.
    pub fn new(params: MppiParams, mut make: impl FnMut() -> D) -> Self {
        let workers: Vec<Worker<D>> = (0..params.threads)
            .map(|_| Worker {
                model: make(),
                xs: Vec::new(),
            })
            .collect();
        let nu = workers[0].model.input_dim();
        let batch = workers[0].model.batch_size().max(1);
        let workers = PerThread(
            workers
                .into_iter()
                .map(std::cell::UnsafeCell::new)
                .collect(),
        );
        let n = params.steps();
        let budget = RolloutBudget::new(&params, batch);
        let k_max = budget.max_rollouts;
        let pin = params.pin_threads;
        let cores = core_affinity::get_core_ids().unwrap_or_default();
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(params.threads)
            .thread_name(|i| format!("mppi-{i}"))
            .start_handler(move |i| {
                // rapier's step allocates and frees blocks up to 128 KiB: kept on the thread
                pathwise_shared::rt_alloc::mark_realtime_thread();
                if pin && !cores.is_empty() {
                    let _ = core_affinity::set_for_current(cores[i % cores.len()]);
                }
            })
            .build()
            .map(std::sync::Arc::new)
            .expect("rollout thread pool");
        let filters: Vec<Option<SavitzkyGolay>> = (0..nu)
            .map(|i| {
                let w = params.filter_window[i];
                (w > 1).then(|| SavitzkyGolay::new(w, params.filter_order[i], n))
            })
            .collect();
        let history_len = filters
            .iter()
            .flatten()
            .map(SavitzkyGolay::history_len)
            .max()
            .unwrap_or(0)
            .max(1);
        let std = params.sigma.iter().map(|s| s.sqrt()).collect();
        let inv_sigma = params
            .sigma
            .iter()
            .map(|s| if *s > 0.0 { 1.0 / s } else { 0.0 })
            .collect();
        let mut u = vec![0.0; n * nu];
        for (i, x) in u.iter_mut().enumerate() {
            let d = i % nu;
            *x = 0f64.clamp(params.input_min[d], params.input_max[d]);
        }
        Self {
            nu,
            n,
            batch,
            budget,
            pool,
            workers,
            z: vec![0.0; n * nu],
            v: vec![0.0; k_max * n * nu],
            v_prev: vec![0.0; k_max * n * nu],
            costs: vec![0.0; k_max],
            modified: vec![0.0; k_max],
            weights: vec![0.0; k_max],
            order: (0..k_max).collect(),
            cached: vec![0; cached_count(k_max, params.cached_fraction)],
            cache_valid: 0,
            cache_shift: 0.0,
            history: vec![0.0; history_len * nu],
            history_len,
            history_t: None,
            filters,
            filtered: u.clone(),
            u,
            std,
            inv_sigma,
            last_t0: None,
            stats: IterationStats::default(),
            p: params,
        }
    }

    /// Runs `f` on one of the solver's own threads, so that iterations called from it fork
    /// their rollouts without any allocation (the real-time way to drive the solver).
    pub fn with_pool<R: Send>(&mut self, f: impl FnOnce(&mut Self) -> R + Send) -> R
    where
        Self: Send,
    {
        let pool = std::sync::Arc::clone(&self.pool);
        pool.install(|| f(self))
    }

    /// Inputs.
    pub fn input_dim(&self) -> usize {
        self.nu
    }

    /// Horizon steps.
    pub fn steps(&self) -> usize {
        self.n
    }

    /// Parameters.
    pub fn params(&self) -> &MppiParams {
        &self.p
    }

    /// The current optimal (filtered) sequence: N knots of `input_dim` values, knot i for time
    /// t0 + i dt of the last iteration.
    pub fn solution(&self) -> &[f64] {
        &self.filtered
    }

    /// Statistics of the last iteration.
    pub fn stats(&self) -> &IterationStats {
        &self.stats
    }

    /// Forgets the solution (e.g. when the task changes): zero inputs, no momentum, no cache.
    pub fn reset(&mut self) {
        for (i, x) in self.u.iter_mut().enumerate() {
            let d = i % self.nu;
            *x = 0f64.clamp(self.p.input_min[d], self.p.input_max[d]);
        }
        self.filtered.copy_from_slice(&self.u);
        self.z.fill(0.0);
        self.cache_valid = 0;
    }

    /// Moves the solution, momentum and cache to `t0`, first recording into the history the
    /// part of the published solution that was executed since the last iteration.
    fn warm_start(&mut self, t0: f64) {
        let (nu, dt) = (self.nu, self.p.dt);
        let Some(last) = self.last_t0 else {
            self.history_t = Some(t0 - dt);
            for h in 0..self.history_len {
                self.history[h * nu..(h + 1) * nu].copy_from_slice(&self.filtered[..nu]);
            }
            return;
        };
        let elapsed = t0 - last;
        // history: the applied inputs at dt spacing up to (excluding) t0, newest first
        let mut ht = self.history_t.unwrap_or(last - dt);
        while ht + dt < t0 - 1e-9 {
            ht += dt;
            let pos = ((ht - last) / dt).max(0.0);
            let a = (pos.floor() as usize).min(self.n - 1);
            let b = (a + 1).min(self.n - 1);
            let f = if a == b { 0.0 } else { pos - a as f64 };
            self.history.copy_within(0..(self.history_len - 1) * nu, nu);
            for d in 0..nu {
                let (va, vb) = (self.filtered[a * nu + d], self.filtered[b * nu + d]);
                self.history[d] = va + f * (vb - va);
            }
        }
        self.history_t = Some(ht);
        shift_sequence(&mut self.u, nu, dt, elapsed);
        shift_sequence(&mut self.z, nu, dt, elapsed);
        self.cache_shift = elapsed;
    }

    /// One iteration from state `x0` at time `t0` (s) under `cost`. Returns the statistics;
    /// the new solution is [`Self::solution`].
    pub fn iterate<C: Cost<D::State>>(
        &mut self,
        x0: &D::State,
        t0: f64,
        cost: &C,
    ) -> IterationStats {
        let t_start = Instant::now();
        // trace spans (`--trace`): disabled callsites cost a load and a branch, no allocation
        let stage = tracing::trace_span!("shift").entered();
        self.warm_start(t0);
        self.last_t0 = Some(t0);
        let t_shift = Instant::now();
        drop(stage);
        // noise is drawn inside the rollout workers, so sampling and rollout are one stage
        let stage = tracing::trace_span!("sample_rollout").entered();
        let (nu, n, k) = (self.nu, self.n, self.budget.rollouts());
        let len = n * nu;
        // the cache lists the best of last time first: a smaller K keeps the best of them
        self.cache_valid = self
            .cache_valid
            .min(cached_count(k, self.p.cached_fraction));
        let iteration = self.stats.iteration;
        // every worker's state slots exist before the rollouts: with work stealing a thread
        // may run its first rollout long after warm-up, and must not allocate a slot then
        // (found by the no-alloc test, 1 allocation in about 1 of 20 runs)
        let batch = self.batch;
        for w in self.workers.all() {
            while w.xs.len() < batch {
                w.xs.push(x0.clone());
            }
        }
        {
            let u = &self.u;
            let (v_prev, cached) = (&self.v_prev, &self.cached[..self.cache_valid]);
            let (cache_valid, cache_shift) = (self.cache_valid, self.cache_shift);
            let (std, lo, hi) = (&self.std, &self.p.input_min, &self.p.input_max);
            let (seed, dt) = (self.p.seed, self.p.dt);
            let workers = &self.workers;
            // a batched model's batches are the partition, the same for any thread count
            let chunk = if batch > 1 {
                batch
            } else {
                rollout_chunk(k, self.p.threads)
            };
            let v = &mut self.v[..k * len];
            let costs = &mut self.costs[..k];
            // rollout r's input sequence: 0 noise-free; 1..=cached the best of last time,
            // shifted; then sampled and projected onto the input bounds
            let fill = |r: usize, vr: &mut [f64]| {
                if r == 0 {
                    vr.copy_from_slice(u);
                } else if r <= cache_valid {
                    let p = cached[r - 1];
                    vr.copy_from_slice(&v_prev[p * len..(p + 1) * len]);
                    shift_sequence(vr, nu, dt, cache_shift);
                } else {
                    let mut noise = RolloutNoise::new(seed, iteration, r as u64);
                    // step by step (no division for the input's index), drawn in the same
                    // order as the inputs lie
                    let rows = vr.chunks_exact_mut(nu).zip(u.chunks_exact(nu));
                    for (x, u) in rows {
                        for d in 0..nu {
                            x[d] = (u[d] + std[d] * noise.normal()).clamp(lo[d], hi[d]);
                        }
                    }
                }
            };
            // small chunks, stolen dynamically: cached and noise-free rollouts cost less than
            // sampled ones, so a static split would leave one thread idle
            let mut body = || {
                v.par_chunks_mut(chunk * len)
                    .zip(costs.par_chunks_mut(chunk))
                    .enumerate()
                    .for_each(|(c, (v, costs))| {
                        // SAFETY: the slot of the current pool thread; this body makes no
                        // nested rayon call, so no other task runs on this thread meanwhile.
                        let w = unsafe { workers.get(rayon::current_thread_index().unwrap_or(0)) };
                        for (kk, vr) in v.chunks_exact_mut(len).enumerate() {
                            fill(c * chunk + kk, vr);
                        }
                        if batch > 1 {
                            // the batch in lockstep: every state one step, then their costs
                            let xs = &mut w.xs[..costs.len()];
                            for x in xs.iter_mut() {
                                x.clone_from(x0);
                            }
                            costs.fill(0.0);
                            for i in 0..n {
                                w.model.step_batch(xs, &v[i * nu..], len, dt);
                                for (kk, (x, j)) in xs.iter().zip(costs.iter_mut()).enumerate() {
                                    let ui = &v[kk * len + i * nu..kk * len + (i + 1) * nu];
                                    *j += cost.stage(x, ui, i);
                                }
                            }
                            for (x, j) in xs.iter().zip(costs.iter_mut()) {
                                *j += cost.terminal(x);
                            }
                            return;
                        }
                        let x = &mut w.xs[0];
                        for (vr, j) in v.chunks_exact(len).zip(costs.iter_mut()) {
                            x.clone_from(x0);
                            let mut total = 0.0;
                            for i in 0..n {
                                let ui = &vr[i * nu..(i + 1) * nu];
                                w.model.step(x, ui, dt);
                                total += cost.stage(x, ui, i);
                            }
                            *j = total + cost.terminal(x);
                        }
                    });
            };
            // inside the pool (see `with_pool`) the rollouts fork on the local deques, which
            // never allocate once warm; from outside, `install` goes through rayon's global
            // injector, which allocates a block every 63 jobs
            if self.pool.current_thread_index().is_some() {
                body();
            } else {
                self.pool.install(body);
            }
        }
        let t_roll = Instant::now();
        drop(stage);
        let stage = tracing::trace_span!("weights").entered();
        // modified cumulative cost (eq. 22): J + w sum_i u_i^T Sigma^-1 (u_i - eps_i), with
        // eps_i = v_i - u_i
        let gamma = self.p.input_cost_weight;
        for r in 0..k {
            let mut extra = 0.0;
            if gamma > 0.0 {
                let v = &self.v[r * len..(r + 1) * len];
                let rows = v.chunks_exact(nu).zip(self.u.chunks_exact(nu));
                for (v, u) in rows {
                    for d in 0..nu {
                        extra += u[d] * self.inv_sigma[d] * (u[d] - (v[d] - u[d]));
                    }
                }
            }
            self.modified[r] = self.costs[r] + gamma * extra;
        }
        adaptive_weights(&self.modified[..k], self.p.h, &mut self.weights[..k]);
        let t_weights = Instant::now();
        drop(stage);
        let stage = tracing::trace_span!("update").entered();
        {
            // eq. 31-32, on one thread: split over threads it took longer (1.35x here), each
            // thread then reading the half of every sample that the other core rolled out
            let (alpha, beta) = (self.p.alpha, self.p.beta);
            momentum_update(
                &mut self.u,
                &mut self.z,
                &self.v[..k * len],
                &self.weights[..k],
                alpha,
                beta,
            );
        }
        clamp_rows(&mut self.u, nu, &self.p.input_min, &self.p.input_max);
        // keep the best rollouts for the next iteration's warm start: this iteration's samples
        // become the previous ones, and the cache lists the best rows of them
        std::mem::swap(&mut self.v, &mut self.v_prev);
        let n_cached = cached_count(k, self.p.cached_fraction);
        if n_cached > 0 {
            let modified = &self.modified;
            let order = &mut self.order[..k];
            order.sort_unstable_by(|a, b| modified[*a].total_cmp(&modified[*b]).then(a.cmp(b)));
            self.cached[..n_cached].copy_from_slice(&order[..n_cached]);
            self.cache_valid = n_cached;
            for (i, o) in self.order.iter_mut().enumerate() {
                *o = i;
            }
        }
        let t_update = Instant::now();
        drop(stage);
        let stage = tracing::trace_span!("filter").entered();
        self.smooth();
        let t_filter = Instant::now();
        drop(stage);
        let finite = self.costs[..k].iter().filter(|c| c.is_finite());
        let (mut sum, mut cnt, mut min) = (0.0, 0usize, f64::INFINITY);
        for c in finite {
            sum += c;
            cnt += 1;
            min = min.min(*c);
        }
        let us = |a: Instant, b: Instant| (b - a).as_secs_f64() * 1e6;
        self.budget.record(
            k,
            us(t_shift, t_roll),
            us(t_start, t_shift) + us(t_roll, t_filter),
        );
        self.stats = IterationStats {
            iteration: iteration + 1,
            cost_min: min,
            cost_mean: if cnt > 0 { sum / cnt as f64 } else { f64::NAN },
            cost_nominal: self.costs[0],
            times: StageTimes {
                shift_us: us(t_start, t_shift),
                rollout_us: us(t_shift, t_roll),
                weights_us: us(t_roll, t_weights),
                update_us: us(t_weights, t_update),
                filter_us: us(t_update, t_filter),
            },
            rollouts: k,
            rollout_steps: (k * n) as u64,
        };
        self.stats
    }

    /// Savitzky-Golay per input over [applied history | nominal]; the nominal becomes the
    /// filtered sequence (so the next warm start is the smooth one that is executed).
    fn smooth(&mut self) {
        let nu = self.nu;
        for d in 0..nu {
            match &self.filters[d] {
                Some(f) => {
                    let (u, hist, out) = (&self.u, &self.history, &mut self.filtered);
                    let hl = self.history_len;
                    f.apply(
                        |i| u[i * nu + d],
                        |m| hist[(m.min(hl) - 1) * nu + d],
                        &mut |i, val| out[i * nu + d] = val,
                    );
                }
                None => {
                    for i in 0..self.n {
                        self.filtered[i * nu + d] = self.u[i * nu + d];
                    }
                }
            }
        }
        clamp_rows(&mut self.filtered, nu, &self.p.input_min, &self.p.input_max);
        self.u.copy_from_slice(&self.filtered);
    }

    /// Every worker's model (one per pool thread), between iterations: to read what a model
    /// accumulates over its rollouts, such as the rapier model's stage times.
    pub fn models_mut(&mut self) -> impl Iterator<Item = &mut D> {
        self.workers.all().map(|w| &mut w.model)
    }

    /// Rolls the current solution out from `x0` with the first worker's model, calling
    /// `visit(i, state_after_step_i, input_i)`.
    pub fn rollout_solution(
        &mut self,
        x0: &D::State,
        mut visit: impl FnMut(usize, &D::State, &[f64]),
    ) {
        let nu = self.nu;
        let w = self.workers.first();
        if w.xs.is_empty() {
            w.xs.push(x0.clone());
        }
        let x = &mut w.xs[0];
        x.clone_from(x0);
        for i in 0..self.n {
            let ui = &self.filtered[i * nu..(i + 1) * nu];
            w.model.step(x, ui, self.p.dt);
            visit(i, x, ui);
        }
    }
}

/// Rollouts kept for the next warm start out of `k` (at most `k - 1`: the noise-free rollout
/// is always re-run).
fn cached_count(k: usize, fraction: f64) -> usize {
    ((k as f64 * fraction).floor() as usize).min(k.saturating_sub(1))
}

/// Sizes K to `iteration_budget_ms` from running means of the time per rollout and of the
/// rest of the iteration. The rollout stage costs about c0 + K c1 (forking, then K rollouts
/// over the threads); sizing K = budget / (time / K) of the last K has its fixed point at
/// c0 + K c1 = budget, so the estimate needs no model of the fork cost.
#[derive(Debug, Clone, Copy)]
struct RolloutBudget {
    /// The rollout stage's share of the budget (us); 0: off.
    budget_us: f64,
    min_rollouts: usize,
    max_rollouts: usize,
    /// The model's batch: a K above the configured one is a whole number of batches (a
    /// partial last batch steps its unused copies for nothing).
    batch: usize,
    /// Running mean of the rollout stage's time per rollout (us); NaN before the first.
    per_rollout_us: f64,
    /// Running mean of the other stages' time (us).
    other_us: f64,
}

impl RolloutBudget {
    /// Weight of the newest iteration in the running means: about five iterations' memory,
    /// quick to follow a change of load and smoothing one slow iteration.
    const SMOOTHING: f64 = 0.2;
    /// Most K may grow by from one iteration to the next.
    const MAX_GROWTH: f64 = 1.5;

    fn new(p: &MppiParams, batch: usize) -> Self {
        let on = p.iteration_budget_ms > 0.0;
        Self {
            budget_us: p.iteration_budget_ms * 1e3,
            min_rollouts: p.rollouts,
            max_rollouts: if on {
                p.max_rollouts.max(p.rollouts)
            } else {
                p.rollouts
            },
            batch: batch.max(1),
            per_rollout_us: f64::NAN,
            other_us: 0.0,
        }
    }

    /// K for the next iteration.
    fn rollouts(&self) -> usize {
        if self.budget_us <= 0.0 || !self.per_rollout_us.is_finite() {
            return self.min_rollouts;
        }
        let fit = (self.budget_us - self.other_us).max(0.0) / self.per_rollout_us.max(1e-3);
        let k = fit.floor().min(self.max_rollouts as f64) as usize;
        (k / self.batch * self.batch).clamp(self.min_rollouts, self.max_rollouts)
    }

    /// Records an iteration of `k` rollouts whose rollout stage took `rollout_us` and the
    /// rest `other_us`.
    fn record(&mut self, k: usize, rollout_us: f64, other_us: f64) {
        if self.budget_us <= 0.0 || k == 0 {
            return;
        }
        let unit = rollout_us / k as f64;
        if self.per_rollout_us.is_finite() {
            let a = Self::SMOOTHING;
            // growth is bounded: a K sized from one fast iteration should not overshoot
            let floor = self.per_rollout_us / Self::MAX_GROWTH;
            self.per_rollout_us = (1.0 - a) * self.per_rollout_us + a * unit.max(floor);
            self.other_us = (1.0 - a) * self.other_us + a * other_us;
        } else {
            self.per_rollout_us = unit;
            self.other_us = other_us;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_few_rollouts_spread_over_every_thread_in_small_chunks() {
        assert_eq!(rollout_chunk(20, 2), 2);
        assert_eq!(rollout_chunk(200, 2), ROLLOUT_CHUNK);
        assert_eq!(rollout_chunk(3, 2), 1);
        assert_eq!(rollout_chunk(20, 0), ROLLOUT_CHUNK);
    }

    fn budget(ms: f64, min: usize, max: usize) -> RolloutBudget {
        batched_budget(ms, min, max, 1)
    }

    fn batched_budget(ms: f64, min: usize, max: usize, batch: usize) -> RolloutBudget {
        RolloutBudget::new(
            &MppiParams {
                rollouts: min,
                max_rollouts: max,
                iteration_budget_ms: ms,
                ..MppiParams::default()
            },
            batch,
        )
    }

    /// Runs `iterations` of a rollout stage costing `fork_us + k * per_us` and other stages
    /// `other_us`; returns the last K.
    fn settle(b: &mut RolloutBudget, fork_us: f64, per_us: f64, other_us: f64) -> usize {
        let mut k = b.rollouts();
        for _ in 0..60 {
            b.record(k, fork_us + k as f64 * per_us, other_us);
            k = b.rollouts();
        }
        k
    }

    #[test]
    fn a_batched_models_k_is_a_whole_number_of_batches_above_the_configured_one() {
        // 100 + 10 K + 50 = 1000 us at K = 85: eight batches of 10
        let mut b = batched_budget(1.0, 20, 200, 10);
        assert_eq!(settle(&mut b, 100.0, 10.0, 50.0), 80);
        // the configured K stands when the budget fits no more (23: two batches and a part)
        let mut b = batched_budget(1.0, 23, 200, 10);
        assert_eq!(settle(&mut b, 100.0, 100.0, 50.0), 23);
    }

    #[test]
    fn without_a_budget_k_is_the_configured_rollouts() {
        let mut b = budget(0.0, 20, 200);
        assert_eq!(settle(&mut b, 100.0, 10.0, 50.0), 20);
    }

    #[test]
    fn k_settles_where_the_iteration_fills_its_budget_and_follows_a_slower_machine() {
        let mut b = budget(1.0, 20, 200);
        // 100 + 10 K + 50 = 1000 us at K = 85
        let k = settle(&mut b, 100.0, 10.0, 50.0);
        assert!((83..=85).contains(&k), "K = {k}");
        // twice the time per rollout: 100 + 20 K + 50 = 1000 at K = 42
        let k = settle(&mut b, 100.0, 20.0, 50.0);
        assert!((41..=43).contains(&k), "K = {k}");
    }

    #[test]
    fn k_stays_within_its_bounds() {
        let mut b = budget(1.0, 20, 60);
        assert_eq!(settle(&mut b, 0.0, 1.0, 0.0), 60, "a fast model is capped");
        let mut b = budget(1.0, 20, 60);
        assert_eq!(
            settle(&mut b, 0.0, 500.0, 0.0),
            20,
            "a slow one keeps its minimum"
        );
    }
}
