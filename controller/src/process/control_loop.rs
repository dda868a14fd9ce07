//! The controller's loop, the same for every task: take the newest task and state, run one
//! planner iteration from the state, publish the whole optimal sequence and the statistics.

use super::task_server::{TaskAction, TaskJudge, TaskProgress, TaskServer};
use super::{ControllerError, ControllerSummary};
use crate::collision::{ObstacleFreshness, WholeBodyClearance};
use crate::kinematic::KinematicState;
use crate::model::{Cost, Dynamics};
use crate::mppi::{IterationStats, Mppi};
use pathwise_shared::clock::{monotonic_ns, ClockMode};
use pathwise_shared::config::TaskConfig;
use pathwise_shared::fault_signals::{
    normal_planner, slow_planner, CORRUPT_PLANS, SLOW_PLANNER_FACTOR,
};
use pathwise_shared::ipc;
use pathwise_shared::obstacle_sources::ObstacleSources;
use pathwise_shared::services::ServiceNames;
use pathwise_shared::{Header, ObstacleStates, Plan, PlannerStats, RobotState, Task, TaskStatus};
use std::sync::atomic::Ordering;
use std::time::Duration;

/// What a task adds to the loop: how a measured state becomes the model's start state, the
/// cost, and how the model's inputs become the tracker's joint velocities.
pub trait Problem: TaskJudge {
    /// The rollout model.
    type Model: Dynamics;
    /// The cost over its states.
    type Cost: Cost<<Self::Model as Dynamics>::State>;
    /// Where the model's coordinates sit in the tracker's joint vector.
    fn joint_map(&self) -> &super::JointMap;
    /// A newly accepted task, resolved into the world ([`Task::REACH`], [`Task::HOLD`] as a
    /// reach to the pose it holds, or [`Task::MANIPULATE`]).
    fn set_task(&mut self, task: &Task);
    /// The model's start state from a measured state (no allocation).
    fn start_state(&mut self, s: &RobotState) -> <Self::Model as Dynamics>::State;
    /// Before the iteration at time `t` from `x0`: phase decisions. True resets the solver's
    /// sequence (a new goal).
    fn prepare(&mut self, t: f64, x0: &<Self::Model as Dynamics>::State) -> bool;
    /// Before the iteration at time `t`: the newest checked obstacles (none: none
    /// published); how old they are. No allocation.
    fn set_obstacles(&mut self, obstacles: Option<&ObstacleStates>, t: f64) -> ObstacleFreshness;
    /// The whole-body clearance term of the coming plan (none: none configured) and the
    /// robot's part of `x0` it measures.
    fn collision_at<'a>(
        &'a self,
        x0: &'a <Self::Model as Dynamics>::State,
    ) -> Option<(&'a WholeBodyClearance, &'a KinematicState)>;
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
    /// The task's progress at `x0` (no allocation).
    fn progress(&self, x0: &<Self::Model as Dynamics>::State) -> TaskProgress;
}

/// Runs the loop until SIGINT/SIGTERM. `n_joints` is the tracker's joint count.
pub fn control_loop<P: Problem>(
    mppi: &mut Mppi<P::Model>,
    problem: &mut P,
    n_joints: usize,
    names: &ServiceNames,
    clock: ClockMode,
    period_ns: i64,
    task_cfg: &TaskConfig,
) -> Result<ControllerSummary, ControllerError> {
    let ipc_err = |e: ipc::IpcError| ControllerError::Ipc(e.to_string());
    let node = ipc::node("controller").map_err(ipc_err)?;
    let plan_pub = ipc::sole_publisher::<Plan>(&node, &names.plan()).map_err(ipc_err)?;
    let stats_pub =
        ipc::sole_publisher::<PlannerStats>(&node, &names.planner_stats()).map_err(ipc_err)?;
    let state_sub = ipc::latest_subscriber::<RobotState>(&node, &names.state()).map_err(ipc_err)?;
    let mut obstacle_sources = ObstacleSources::open(&node, names).map_err(ipc_err)?;
    let mut stale_plans = 0u64;
    let mut stale = false;
    let mut contact_plans = 0u64;
    let mut in_contact = false;
    let task_sub = ipc::task_subscriber(&node, &names.task()).map_err(ipc_err)?;
    let status_pub =
        ipc::sole_publisher::<TaskStatus>(&node, &names.task_status()).map_err(ipc_err)?;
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
    let mut server = TaskServer::new(task_cfg, problem.serves(), producer);
    let mut last_status_wall = 0;
    let mut state = RobotState::default();
    let mut new_state = false;
    let pid = std::process::id();
    let started_wall_ns = pathwise_shared::clock::process_started_ns();
    let mut next_ns = i64::MIN;
    let mut seq = 0u64;
    let mut times_ms: Vec<f64> = pathwise_shared::rt::prefaulted_vec(1 << 16);
    let mut stage: Vec<[f64; 5]> = pathwise_shared::rt::prefaulted_vec(1 << 16);
    let mut rollouts: Vec<usize> = pathwise_shared::rt::prefaulted_vec(1 << 16);
    // systemd (Type=notify): ready once serving tasks, watchdog fed per iteration and while
    // idle
    let mut notifier = pathwise_shared::sd_notify::Notifier::from_env();
    while !stop.load(Ordering::Relaxed) {
        // every sender's newest task (one buffered per sender: bounded work per cycle)
        while let Ok(Some(sample)) = task_sub.receive() {
            server.receive(sample.payload());
        }
        if let Some(s) = ipc::take_latest(&state_sub) {
            state = s;
            new_state = true;
        }
        let full_before = obstacle_sources.full_merges;
        let [x, y, _] = problem.joint_map().base_pose(&state.q);
        if let (_, Some(r)) = obstacle_sources.poll(Some([x, y])) {
            if obstacle_sources.rejected.is_power_of_two() {
                tracing::warn!(
                    "controller: rejected obstacle states from the {} ({:?}; {} so far)",
                    r.source,
                    r.why,
                    obstacle_sources.rejected
                );
            }
        }
        let full = obstacle_sources.full_merges;
        if full != full_before && full.is_power_of_two() {
            tracing::warn!(
                "controller: the obstacle sources together sent more than {} obstacles; those \
                 farthest from the base are not planned around (up to {} left out; {} merged \
                 states so far)",
                pathwise_shared::config::MAX_OBSTACLES,
                obstacle_sources.most_dropped,
                full
            );
        }
        let mut end_plans = false;
        match server.accept_pending(problem, &state) {
            TaskAction::NewGoal(t) => {
                problem.set_task(&t);
                mppi.reset();
                next_ns = i64::MIN;
                last_status_wall = 0;
            }
            TaskAction::EndPlans => end_plans = true,
            TaskAction::None => {}
        }
        if !server.planning() && server.current().is_some() && new_state {
            // a stop (or a failed task) is judged on the measured state alone: at rest yet?
            let x0 = problem.start_state(&state);
            let p = problem.progress(&x0);
            if server.judge(state.header.stamp_ns, &p, &state) == TaskAction::EndPlans {
                end_plans = true;
            }
            new_state = false;
        }
        if end_plans {
            seq += 1;
            let _ = plan_pub.send_copy(ending_plan(&plan, seq, producer, &state));
            next_ns = i64::MIN;
            last_status_wall = 0;
        }
        let wall = monotonic_ns();
        if wall - last_status_wall > 100_000_000 {
            let _ = status_pub.send_copy(server.stamped(state.header.stamp_ns));
            last_status_wall = wall;
            // systemd (Type=notify): ready once it serves tasks on the bridge's states; the
            // watchdog is fed while the loop turns, idle or planning
            if state.header.seq != 0 {
                notifier.ready("serving tasks");
            }
            notifier.watchdog();
        }
        let ready = state.header.seq != 0
            && server.planning()
            && (clock == ClockMode::Realtime || state.header.stamp_ns >= next_ns);
        if !ready {
            std::thread::sleep(Duration::from_micros(20));
            continue;
        }
        new_state = false;
        if slow_on.swap(false, Ordering::Relaxed) {
            tracing::warn!("controller: fault injection: iterations {SLOW_PLANNER_FACTOR}x slower");
            slowdown = SLOW_PLANNER_FACTOR;
        }
        if slow_off.swap(false, Ordering::Relaxed) {
            tracing::info!("controller: fault injection over: iterations at the normal rate");
            slowdown = 1;
        }
        let task_id = server.current().map(|t| t.task_id).unwrap_or(0);
        let x0 = problem.start_state(&state);
        let t0 = state.header.stamp_ns as f64 * 1e-9;
        let wall0 = monotonic_ns();
        let obstacles = obstacle_sources.merged();
        let obstacles_stamp = obstacles.map_or(0, |o| o.header.stamp_ns);
        let now_stale = problem.set_obstacles(obstacles, t0) == ObstacleFreshness::Stale;
        if now_stale {
            stale_plans += 1;
        }
        if now_stale != stale {
            if now_stale {
                tracing::warn!(
                    "controller: obstacle states stale ({:.2} s old): planning around their last prediction with a growing margin",
                    t0 - obstacles_stamp as f64 * 1e-9
                );
            } else {
                tracing::info!("controller: obstacle states fresh again");
            }
            stale = now_stale;
        }
        // a start in contact (placed into an obstacle, or folded into itself): said, and
        // planned out of by the clearance cost's indicator (eq. 26), not frozen in
        if let Some((term, x)) = problem.collision_at(&x0) {
            let c = term.clearances(x, term.scene.lead_s);
            let touching = c.obstacle_m <= 0.0 || c.self_m <= 0.0;
            if touching {
                contact_plans += 1;
            }
            if touching != in_contact {
                if touching {
                    if c.obstacle_m <= 0.0 {
                        tracing::warn!(
                            "controller: {} is in contact with an obstacle ({:.3} m deep): planning out of it",
                            term.body.links[c.obstacle_link],
                            -c.obstacle_m
                        );
                    }
                    if c.self_m <= 0.0 {
                        tracing::warn!(
                            "controller: two links are in contact ({:.3} m deep): planning out of it",
                            -c.self_m
                        );
                    }
                } else {
                    tracing::info!("controller: out of contact");
                }
                in_contact = touching;
            }
        }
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
            rollouts.push(st.rollouts);
        }
        let mut stats = PlannerStats {
            header: Header::new(seq, producer, state.header.stamp_ns),
            iterations: st.iteration,
            task_id,
            iteration_ms: ms,
            cost_min: st.cost_min,
            cost_nominal: st.cost_nominal,
            stage_us,
            rollouts: st.rollouts as u32,
            horizon_steps: n as u32,
            threads: mppi.params().threads as u32,
            ..PlannerStats::default()
        };
        stats.pid = pid;
        stats.started_wall_ns = started_wall_ns;
        stats.wall_ns = monotonic_ns();
        problem.fill_stats(&x0, &mut stats);
        let _ = stats_pub.send_copy(stats);
        let progress = problem.progress(&x0);
        if server.judge(state.header.stamp_ns, &progress, &state) == TaskAction::EndPlans {
            // failed: its plans end here
            seq += 1;
            let _ = plan_pub.send_copy(ending_plan(&plan, seq, producer, &state));
        }
        let _ = status_pub.send_copy(server.stamped(state.header.stamp_ns));
        last_status_wall = monotonic_ns();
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
    let mut summary =
        ControllerSummary::from_samples(&times_ms, &stage, &rollouts, mppi.params(), n);
    summary.obstacles_rejected = obstacle_sources.rejected;
    summary.obstacles_full_merges = obstacle_sources.full_merges;
    summary.obstacles_most_dropped = obstacle_sources.most_dropped;
    summary.obstacles_stale_plans = stale_plans;
    summary.plans_in_contact = contact_plans;
    Ok(summary)
}

/// The plan that ends the plans: one knot of zero velocity at the state's time, so the tracker
/// is past the plan's end at once and ramps the robot to rest within its ramp time.
fn ending_plan(plan: &Plan, seq: u64, producer: u64, state: &RobotState) -> Plan {
    let mut last = *plan;
    last.n_knots = 1;
    last.u[0] = [0.0; pathwise_shared::MAX_DOF];
    last.header = Header::new(seq, producer, state.header.stamp_ns);
    last.state_seq = state.header.seq;
    last.t0_ns = state.header.stamp_ns;
    last.next_plan_ns = 0;
    last
}
