//! The controller's loop, the same for every task: take the newest task and state, run one
//! planner iteration from the state, publish the whole optimal sequence and the statistics.

use super::{ControllerError, ControllerSummary};
use crate::model::{Cost, Dynamics};
use crate::mppi::{IterationStats, Mppi};
use pathwise_shared::clock::{monotonic_ns, ClockMode};
use pathwise_shared::fault_signals::{
    normal_planner, slow_planner, CORRUPT_PLANS, SLOW_PLANNER_FACTOR,
};
use pathwise_shared::ipc;
use pathwise_shared::services::ServiceNames;
use pathwise_shared::{Header, Plan, PlannerStats, RobotState, Task};
use std::sync::atomic::Ordering;
use std::time::Duration;

/// What a task adds to the loop: how a measured state becomes the model's start state, the
/// cost, and how the model's inputs become the tracker's joint velocities.
pub trait Problem {
    /// The rollout model.
    type Model: Dynamics;
    /// The cost over its states.
    type Cost: Cost<<Self::Model as Dynamics>::State>;
    /// The task kind served ([`Task::REACH`] or [`Task::MANIPULATE`]).
    const KIND: u32;
    /// Where the model's coordinates sit in the tracker's joint vector.
    fn joint_map(&self) -> &super::JointMap;
    /// A new or repeated task message.
    fn set_task(&mut self, task: &Task);
    /// The model's start state from a measured state (no allocation).
    fn start_state(&mut self, s: &RobotState) -> <Self::Model as Dynamics>::State;
    /// Before the iteration at time `t` from `x0`: phase decisions. True resets the solver's
    /// sequence (a new goal).
    fn prepare(&mut self, t: f64, x0: &<Self::Model as Dynamics>::State) -> bool;
    /// The cost of the coming iteration.
    fn cost(&self) -> &Self::Cost;
    /// Writes the solution as joint-velocity knots into `plan.u`.
    fn write_plan(
        &mut self,
        mppi: &mut Mppi<Self::Model>,
        x0: &<Self::Model as Dynamics>::State,
        plan: &mut Plan,
    );
    /// Task-specific statistics fields.
    fn fill_stats(&self, x0: &<Self::Model as Dynamics>::State, stats: &mut PlannerStats);
}

/// Runs the loop until SIGINT/SIGTERM. `n_joints` is the tracker's joint count.
pub fn control_loop<P: Problem>(
    mppi: &mut Mppi<P::Model>,
    problem: &mut P,
    n_joints: usize,
    names: &ServiceNames,
    clock: ClockMode,
    period_ns: i64,
) -> Result<ControllerSummary, ControllerError> {
    let ipc_err = |e: ipc::IpcError| ControllerError::Ipc(e.to_string());
    let node = ipc::node("controller").map_err(ipc_err)?;
    let plan_pub = ipc::sole_publisher::<Plan>(&node, &names.plan()).map_err(ipc_err)?;
    let stats_pub =
        ipc::sole_publisher::<PlannerStats>(&node, &names.planner_stats()).map_err(ipc_err)?;
    let state_sub = ipc::latest_subscriber::<RobotState>(&node, &names.state()).map_err(ipc_err)?;
    let task_sub = ipc::latest_subscriber::<Task>(&node, &names.task()).map_err(ipc_err)?;
    let stop = pathwise_shared::rt::termination_flag();
    // fault injection (`--fault corrupt-plan`): SIGUSR1 makes the next second of the clock's
    // plans corrupt, so that the tracker's rejection is exercised end to end
    let corrupt = std::sync::Arc::new(std::sync::atomic::AtomicBool::new(false));
    let _ = pathwise_shared::rt::register_flag(CORRUPT_PLANS, std::sync::Arc::clone(&corrupt));
    let mut corrupt_until_ns = i64::MIN;
    // fault injection (`--fault slow-controller`, `normal-controller`): iterations that take
    // SLOW_PLANNER_FACTOR times as long, in simulated time on the simulated clock
    let slow_on = std::sync::Arc::new(std::sync::atomic::AtomicBool::new(false));
    let slow_off = std::sync::Arc::new(std::sync::atomic::AtomicBool::new(false));
    let _ = pathwise_shared::rt::register_flag(slow_planner(), std::sync::Arc::clone(&slow_on));
    let _ = pathwise_shared::rt::register_flag(normal_planner(), std::sync::Arc::clone(&slow_off));
    let mut slowdown = 1i64;
    let mut corrupt_sent = 0u64;
    let producer = ipc::new_producer_id();
    let n = mppi.steps();
    let dt_ns = (mppi.params().dt * 1e9).round() as i64;
    let mut plan = Plan {
        n_dof: n_joints as u32,
        n_knots: n as u32,
        dt_ns,
        ..Plan::default()
    };
    let mut task: Option<Task> = None;
    let mut state = RobotState::default();
    let mut next_ns = i64::MIN;
    let mut seq = 0u64;
    let mut times_ms: Vec<f64> = pathwise_shared::rt::prefaulted_vec(1 << 16);
    let mut stage: Vec<[f64; 5]> = pathwise_shared::rt::prefaulted_vec(1 << 16);
    let mut warned_kind = false;
    // systemd (Type=notify): ready with the first plan out, watchdog fed per iteration
    let mut notifier = pathwise_shared::sd_notify::Notifier::from_env();
    while !stop.load(Ordering::Relaxed) {
        if let Some(t) = ipc::take_latest(&task_sub) {
            if t.kind != P::KIND {
                if !warned_kind {
                    tracing::warn!(
                        "controller: ignoring task {} of kind {} (this controller serves kind {})",
                        t.task_id,
                        t.kind,
                        P::KIND
                    );
                    warned_kind = true;
                }
            } else {
                if task.is_none_or(|old| old.task_id != t.task_id) {
                    tracing::info!("controller: task {} (kind {})", t.task_id, t.kind);
                }
                problem.set_task(&t);
                task = Some(t);
            }
        }
        if let Some(s) = ipc::take_latest(&state_sub) {
            state = s;
        }
        let ready = state.header.seq != 0
            && task.is_some()
            && (clock == ClockMode::Realtime || state.header.stamp_ns >= next_ns);
        if !ready {
            std::thread::sleep(Duration::from_micros(20));
            continue;
        }
        if slow_on.swap(false, Ordering::Relaxed) {
            tracing::warn!("controller: fault injection: iterations {SLOW_PLANNER_FACTOR}x slower");
            slowdown = SLOW_PLANNER_FACTOR;
        }
        if slow_off.swap(false, Ordering::Relaxed) {
            tracing::info!("controller: fault injection over: iterations at the normal rate");
            slowdown = 1;
        }
        let t = task.expect("ready implies a task");
        let x0 = problem.start_state(&state);
        let t0 = state.header.stamp_ns as f64 * 1e-9;
        let wall0 = monotonic_ns();
        if problem.prepare(t0, &x0) {
            mppi.reset();
        }
        let iteration_span = tracing::trace_span!("iteration").entered();
        let st: IterationStats = mppi.iterate(&x0, t0, problem.cost());
        let publish_span = tracing::trace_span!("publish").entered();
        problem.write_plan(mppi, &x0, &mut plan);
        seq += 1;
        plan.header = Header::new(seq, producer, state.header.stamp_ns);
        plan.state_seq = state.header.seq;
        plan.t0_ns = state.header.stamp_ns;
        // on the simulated clock the bridge holds the clock here until the next plan is out
        plan.next_plan_ns = match clock {
            // on a grid of periods: with a period that is not a multiple of the bridge's step
            // the state comes a little past the due time, and the rate still averages out
            ClockMode::Sim => {
                let stamp = state.header.stamp_ns;
                stamp - stamp.rem_euclid(period_ns) + slowdown * period_ns
            }
            ClockMode::Realtime => 0,
        };
        if corrupt.swap(false, Ordering::Relaxed) {
            corrupt_until_ns = state.header.stamp_ns + 1_000_000_000;
            tracing::warn!("controller: fault injection: corrupt plans for 1 s");
        }
        if state.header.stamp_ns < corrupt_until_ns {
            // cycle through NaN, too many joints, a time base far in the future
            let mut bad = plan;
            match corrupt_sent % 3 {
                0 => bad.u[0][0] = f64::NAN,
                1 => bad.n_dof = pathwise_shared::MAX_DOF as u32 + 1,
                _ => bad.t0_ns += 3_600_000_000_000,
            }
            corrupt_sent += 1;
            let _ = plan_pub.send_copy(bad);
        } else {
            let _ = plan_pub.send_copy(plan);
        }
        drop(publish_span);
        drop(iteration_span);
        let ms = (monotonic_ns() - wall0) as f64 * 1e-6;
        let tt = st.times;
        let stage_us = [
            tt.shift_us,
            tt.rollout_us,
            tt.weights_us,
            tt.update_us,
            tt.filter_us,
        ];
        if times_ms.len() < times_ms.capacity() {
            times_ms.push(ms);
            stage.push(stage_us);
        }
        let mut stats = PlannerStats {
            header: Header::new(seq, producer, state.header.stamp_ns),
            iterations: st.iteration,
            task_id: t.task_id,
            iteration_ms: ms,
            cost_min: st.cost_min,
            cost_nominal: st.cost_nominal,
            stage_us,
            rollouts: mppi.params().rollouts as u32,
            horizon_steps: n as u32,
            threads: mppi.params().threads as u32,
            ..PlannerStats::default()
        };
        problem.fill_stats(&x0, &mut stats);
        let _ = stats_pub.send_copy(stats);
        notifier.ready("planning");
        notifier.watchdog();
        match clock {
            ClockMode::Sim => next_ns = plan.next_plan_ns,
            ClockMode::Realtime if slowdown > 1 => {
                // the iteration took `ms`; make it take `slowdown` times that
                let extra = ms * (slowdown - 1) as f64;
                std::thread::sleep(Duration::from_secs_f64(extra * 1e-3));
            }
            ClockMode::Realtime => {}
        }
    }
    Ok(ControllerSummary::from_samples(
        &times_ms,
        &stage,
        mppi.params(),
        n,
    ))
}
