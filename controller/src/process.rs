//! The controller process: newest state and task in, whole optimal input sequences out.
//!
//! Simulated clock: one iteration per planning period of simulated time (the bridge holds the
//! clock for it, see `simbridge --planner-gate`), from the state at the period's start. Real
//! time: iterations back to back on the newest state.

use crate::kinematic::{KinematicManipulator, KinematicState};
use crate::mppi::Mppi;
use crate::reach::ReachTaskCost;
use pathwise_shared::clock::{monotonic_ns, ClockMode};
use pathwise_shared::config::ConfigError;
use pathwise_shared::ipc;
use pathwise_shared::model::SerialChain;
use pathwise_shared::process::{ProcessArgs, ProcessSetup};
use pathwise_shared::services::ServiceNames;
use pathwise_shared::{Header, Plan, PlannerStats, RobotState, Task, MAX_DOF};
use std::sync::atomic::Ordering;
use std::time::Duration;

/// Command-line arguments of the controller process.
#[derive(Debug, Clone, clap::Args)]
pub struct ControllerArgs {
    /// Prefix, configuration, clock, statistics file.
    #[command(flatten)]
    pub process: ProcessArgs,
}

/// Why the controller could not run.
#[derive(Debug, thiserror::Error)]
pub enum ControllerError {
    /// Bad configuration or model (exit code 2).
    #[error("{0}")]
    Input(String),
    /// Shared memory, or another planner runs (exit code 1).
    #[error("{0}")]
    Ipc(String),
}

impl ControllerError {
    /// Process exit code.
    pub fn exit_code(&self) -> i32 {
        match self {
            Self::Input(_) => 2,
            Self::Ipc(_) => 1,
        }
    }
}

impl From<ConfigError> for ControllerError {
    fn from(e: ConfigError) -> Self {
        Self::Input(e.to_string())
    }
}

/// Final statistics.
#[derive(Debug, Clone, Default, serde::Serialize, serde::Deserialize)]
pub struct ControllerSummary {
    /// Iterations run.
    pub iterations: u64,
    /// Wall time per iteration (ms): p50, p99, max.
    pub iteration_ms: [f64; 3],
    /// Iterations per wall second at the median iteration time.
    pub rate_hz_p50: f64,
    /// Rollouts, horizon steps, threads.
    pub rollouts: usize,
    /// Horizon steps.
    pub horizon_steps: usize,
    /// Threads.
    pub threads: usize,
    /// Median stage times (us): shift, rollout, weights, update, filter.
    pub stage_us_p50: [f64; 5],
}

/// Where the kinematic model's coordinates sit in the tracker's joint vector.
struct JointMap {
    base: [usize; 3],
    arm: Vec<usize>,
    n: usize,
}

/// Runs the controller until SIGINT/SIGTERM.
pub fn run(args: &ControllerArgs) -> Result<ControllerSummary, ControllerError> {
    let ProcessSetup {
        config: cfg,
        file,
        clock,
        names,
    } = args.process.setup()?;
    let desc = cfg
        .robot_description()
        .map_err(|e| ControllerError::Input(e.to_string()))?;
    let model = KinematicManipulator::new(&desc, &cfg.kinematic)
        .map_err(|e| ControllerError::Input(e.to_string()))?;
    cfg.planner.validate(&file, 2 + model.arm_dof())?;
    let tracker_chain = SerialChain::new(&desc, Some(&cfg.robot.root_link), &cfg.robot.tip_link)
        .map_err(|e| ControllerError::Input(e.to_string()))?;
    let find = |name: &str| {
        tracker_chain
            .joint_names
            .iter()
            .position(|j| j == name)
            .ok_or_else(|| {
                ControllerError::Input(format!(
                    "{}: joint '{name}' of the kinematic model is not in the tracker's chain {:?}",
                    file.display(),
                    tracker_chain.joint_names
                ))
            })
    };
    if cfg.robot.velocity_joints.len() < 3 {
        return Err(ControllerError::Input(format!(
            "{}: robot.velocity_joints must name the base's x, y and yaw joints first",
            file.display()
        )));
    }
    let map = JointMap {
        base: [
            find(&cfg.robot.velocity_joints[0])?,
            find(&cfg.robot.velocity_joints[1])?,
            find(&cfg.robot.velocity_joints[2])?,
        ],
        arm: model
            .arm_joints
            .iter()
            .map(|j| find(j))
            .collect::<Result<_, _>>()?,
        n: tracker_chain.dof(),
    };
    let cost = ReachTaskCost::new(&cfg.reach, &model);
    let params = cfg.planner.clone();
    let proto = model.clone();
    let mut mppi = Mppi::new(params.clone(), move || proto.clone());
    let period_ns = (1e9 / cfg.kinematic.sim_rate_hz).round() as i64;
    let reach_limit = arm_reach(&model);
    tracing::info!(
        "controller: MPPI {} rollouts x {} steps of {} s, {} threads, {} clock (prefix '{}')",
        params.rollouts,
        params.steps(),
        params.dt,
        params.threads,
        clock.as_str(),
        args.process.prefix
    );
    let summary = mppi.with_pool(move |mppi| {
        control_loop(
            mppi,
            &model,
            cost,
            &map,
            &names,
            clock,
            period_ns,
            reach_limit,
        )
    })?;
    if let Some(p) = &args.process.stats {
        let _ = std::fs::write(
            p,
            serde_json::to_string_pretty(&summary).expect("serialises"),
        );
    }
    Ok(summary)
}

/// An upper bound of the arm's reach from its mount: the sum of its link offsets.
fn arm_reach(model: &KinematicManipulator) -> f64 {
    let zero = [0.0; crate::kinematic::MAX_ARM_DOF];
    let s = model.state([0.0; 3], &zero[..model.arm_dof()]);
    let d = (0..3)
        .map(|i| (s.ee.p[i] - s.mount[i]).powi(2))
        .sum::<f64>()
        .sqrt();
    // the stretched-out arm is at most this long; the zero pose is folded, so add its slack
    d.max(1.2)
}

#[allow(clippy::too_many_arguments)]
fn control_loop(
    mppi: &mut Mppi<KinematicManipulator>,
    model: &KinematicManipulator,
    mut cost: ReachTaskCost,
    map: &JointMap,
    names: &ServiceNames,
    clock: ClockMode,
    period_ns: i64,
    reach_limit: f64,
) -> Result<ControllerSummary, ControllerError> {
    let ipc_err = |e: ipc::IpcError| ControllerError::Ipc(e.to_string());
    let node = ipc::node("controller").map_err(ipc_err)?;
    let plan_pub = ipc::sole_publisher::<Plan>(&node, &names.plan()).map_err(ipc_err)?;
    let stats_pub =
        ipc::sole_publisher::<PlannerStats>(&node, &names.planner_stats()).map_err(ipc_err)?;
    let state_sub = ipc::latest_subscriber::<RobotState>(&node, &names.state()).map_err(ipc_err)?;
    let task_sub = ipc::latest_subscriber::<Task>(&node, &names.task()).map_err(ipc_err)?;
    let stop = pathwise_shared::rt::termination_flag();
    let producer = ipc::new_producer_id();
    let n = mppi.steps();
    let nu = mppi.input_dim();
    let dt_ns = (mppi.params().dt * 1e9).round() as i64;
    let mut plan = Plan {
        n_dof: map.n as u32,
        n_knots: n as u32,
        dt_ns,
        ..Plan::default()
    };
    let mut task: Option<Task> = None;
    let mut state = RobotState::default();
    let mut next_ns = i64::MIN;
    let mut seq = 0u64;
    let mut times_ms: Vec<f64> = Vec::with_capacity(1 << 16);
    let mut stage: Vec<[f64; 5]> = Vec::with_capacity(1 << 16);
    let mut thetas = vec![0.0; n + 1];
    let mut arm_q = vec![0.0; model.arm_dof()];
    while !stop.load(Ordering::Relaxed) {
        if let Some(t) = ipc::take_latest(&task_sub) {
            if task.is_none_or(|old| old.task_id != t.task_id) {
                tracing::info!("controller: task {} (kind {})", t.task_id, t.kind);
            }
            cost.set_target(t.target_position, t.target_quaternion);
            task = Some(t);
        }
        if let Some(s) = ipc::take_latest(&state_sub) {
            state = s;
        }
        let ready = state.header.seq != 0
            && task.is_some_and(|t| t.kind == Task::REACH)
            && (clock == ClockMode::Realtime || state.header.stamp_ns >= next_ns);
        if !ready {
            std::thread::sleep(Duration::from_micros(20));
            continue;
        }
        let t = task.expect("ready implies a task");
        // the kinematic state from the measured joints
        for (i, &j) in map.arm.iter().enumerate() {
            arm_q[i] = state.q[j];
        }
        let base = [
            state.q[map.base[0]],
            state.q[map.base[1]],
            state.q[map.base[2]],
        ];
        let x0: KinematicState = model.state(base, &arm_q);
        let wall0 = monotonic_ns();
        let st = mppi.iterate(&x0, state.header.stamp_ns as f64 * 1e-9, &cost);
        // joint-space plan: base (v, omega) at each knot's predicted heading (eq. 34)
        thetas[0] = base[2];
        mppi.rollout_solution(&x0, |i, x, _| thetas[i + 1] = x.base[2]);
        let sol = mppi.solution();
        for k in 0..n {
            let u = &sol[k * nu..(k + 1) * nu];
            let row = &mut plan.u[k];
            *row = [0.0; MAX_DOF];
            let (s, c) = thetas[k].sin_cos();
            row[map.base[0]] = u[0] * c;
            row[map.base[1]] = u[0] * s;
            row[map.base[2]] = u[1];
            for (i, &j) in map.arm.iter().enumerate() {
                row[j] = u[2 + i];
            }
        }
        seq += 1;
        plan.header = Header::new(seq, producer, state.header.stamp_ns);
        plan.state_seq = state.header.seq;
        plan.t0_ns = state.header.stamp_ns;
        let _ = plan_pub.send_copy(plan);
        let wall1 = monotonic_ns();
        let ms = (wall1 - wall0) as f64 * 1e-6;
        if times_ms.len() < times_ms.capacity() {
            times_ms.push(ms);
            let tt = st.times;
            stage.push([
                tt.shift_us,
                tt.rollout_us,
                tt.weights_us,
                tt.update_us,
                tt.filter_us,
            ]);
        }
        let dz = (t.target_position[2] - x0.mount[2]).abs();
        let _ = stats_pub.send_copy(PlannerStats {
            header: Header::new(seq, producer, state.header.stamp_ns),
            iterations: st.iteration,
            task_id: t.task_id,
            iteration_ms: ms,
            cost_min: st.cost_min,
            cost_nominal: st.cost_nominal,
            stage_us: [
                st.times.shift_us,
                st.times.rollout_us,
                st.times.weights_us,
                st.times.update_us,
                st.times.filter_us,
            ],
            rollouts: mppi.params().rollouts as u32,
            horizon_steps: n as u32,
            threads: mppi.params().threads as u32,
            unreachable: u32::from(dz > reach_limit),
        });
        if clock == ClockMode::Sim {
            next_ns = state.header.stamp_ns + period_ns;
        }
    }
    let mut sorted = times_ms.clone();
    sorted.sort_by(f64::total_cmp);
    let pick = |p: f64| {
        sorted
            .get(((sorted.len() as f64 * p) as usize).min(sorted.len().saturating_sub(1)))
            .copied()
            .unwrap_or(0.0)
    };
    let mut stage_p50 = [0.0; 5];
    for (s, slot) in stage_p50.iter_mut().enumerate() {
        let mut v: Vec<f64> = stage.iter().map(|x| x[s]).collect();
        v.sort_by(f64::total_cmp);
        *slot = v.get(v.len() / 2).copied().unwrap_or(0.0);
    }
    let p50 = pick(0.5);
    let summary = ControllerSummary {
        iterations: times_ms.len() as u64,
        iteration_ms: [p50, pick(0.99), sorted.last().copied().unwrap_or(0.0)],
        rate_hz_p50: if p50 > 0.0 { 1e3 / p50 } else { 0.0 },
        rollouts: mppi.params().rollouts,
        horizon_steps: n,
        threads: mppi.params().threads,
        stage_us_p50: stage_p50,
    };
    tracing::info!(
        "controller: {} iterations, p50 {:.2} ms ({:.0} Hz)",
        summary.iterations,
        p50,
        summary.rate_hz_p50
    );
    Ok(summary)
}
