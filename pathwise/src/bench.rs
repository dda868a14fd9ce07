//! `pathwise bench ...`: benchmarks that print JSON (medians, percentiles), never asserted in
//! tests.

use crate::stack::{run_stack, Observer, StackOptions};
use pathwise_shared::clock::{monotonic_ns, sleep_until_ns, ClockMode};
use pathwise_shared::histogram::AtomicHistogram;
use pathwise_shared::{Plan, RobotState};
use serde_json::json;
use std::process::{Command, Stdio};

/// `pathwise bench ...`
#[derive(Debug, clap::Subcommand)]
pub enum BenchCommand {
    /// The 1 kHz tracker under full CPU load: lateness percentiles and overruns, next to a
    /// bare absolute-deadline loop under the same load.
    Tracker(TrackerBenchArgs),
    /// A full planner iteration (sample, roll out, weigh, update, filter) of a model, from a
    /// representative start state; prints one JSON line.
    Rollouts(RolloutBenchArgs),
    /// What a live viewer costs: the drawer task on the realtime clock without a live
    /// server, with a viewer that reads, with one that never reads; the planner's rate and
    /// the tracker's lateness of each.
    Live(crate::bench_live::LiveBenchArgs),
    /// Burn one core (load generator for the tracker benchmark).
    #[command(hide = true)]
    Load {
        /// Seconds to burn.
        #[arg(long)]
        seconds: f64,
    },
}

/// Arguments of `bench rollouts`.
#[derive(Debug, clap::Args)]
pub struct RolloutBenchArgs {
    /// Rollout model: kinematic (target reaching), reduced or rapier (manipulation, from a
    /// state in contact with the handle).
    #[arg(long, default_value = "kinematic")]
    pub model: String,
    /// Object of the manipulation models (from the catalogue).
    #[arg(long, default_value = "door")]
    pub object: String,
    /// Rollouts per iteration.
    #[arg(long, default_value_t = 200)]
    pub rollouts: usize,
    /// Horizon steps.
    #[arg(long, default_value_t = 100)]
    pub horizon_steps: usize,
    /// Rollout threads.
    #[arg(long, default_value_t = 2)]
    pub threads: usize,
    /// Seconds of iterations to time (after 20 warm-up iterations; at least one is timed).
    #[arg(long, default_value_t = 3.0)]
    pub seconds: f64,
    /// Print JSON (the only format; kept for the documented command line).
    #[arg(long)]
    pub json: bool,
    /// Kinematic model: the obstacles of this scene (as `sim reach --scene` takes it) in the
    /// whole-body clearance cost, where they stand 7 s into the run (the person crossing the
    /// way ahead).
    #[arg(long)]
    pub scene: Option<String>,
    /// Kinematic model: the self-collision term on (`collision.self_collision`).
    #[arg(long)]
    pub self_collision: bool,
    /// Rapier model: rollouts stepped together in one world (`manipulation.rapier_batch`, 1 to
    /// 16; default: the configuration's).
    #[arg(long)]
    pub rapier_batch: Option<usize>,
    /// Rapier model: the hand's collision geometry (`manipulation.hand_shape`: boxes,
    /// capsules, hull or mesh; default: the configuration's).
    #[arg(long)]
    pub hand_shape: Option<String>,
}

/// Arguments of `bench tracker`.
#[derive(Debug, clap::Args)]
pub struct TrackerBenchArgs {
    /// Seconds of tracker operation.
    #[arg(long, default_value_t = 30.0)]
    pub seconds: f64,
    /// Seconds of the bare loop, half before and half after the stack, for comparison (0 to
    /// skip).
    #[arg(long, default_value_t = 10.0)]
    pub baseline_seconds: f64,
    /// Load processes (default: one per core).
    #[arg(long)]
    pub load: Option<usize>,
    /// SCHED_FIFO priority for both loops.
    #[arg(long, default_value_t = 80)]
    pub priority: i32,
    /// Core both loops are pinned to.
    #[arg(long, default_value_t = 1)]
    pub core: usize,
}

struct Nothing;
impl Observer for Nothing {
    fn observe(&mut self, _: f64, _: &RobotState, _: Option<&Plan>) {}
}

/// Runs a bench command.
pub fn run(cmd: &BenchCommand) -> Result<i32, String> {
    match cmd {
        BenchCommand::Load { seconds } => {
            let end = monotonic_ns() + (*seconds * 1e9) as i64;
            let mut x = 0u64;
            while monotonic_ns() < end {
                for i in 0..10_000u64 {
                    x = std::hint::black_box(x.wrapping_mul(6364136223846793005).wrapping_add(i));
                }
            }
            Ok(0)
        }
        BenchCommand::Tracker(a) => tracker(a),
        BenchCommand::Rollouts(a) => rollouts(a),
        BenchCommand::Live(a) => crate::bench_live::run(a),
    }
}

/// What the bare absolute-deadline loop measured.
struct BareLoop {
    fifo: bool,
    lateness_us: [f64; 4],
    overruns: u64,
    ticks: u64,
}

impl BareLoop {
    fn json(&self) -> serde_json::Value {
        let s = self.lateness_us;
        json!({
            "sched": if self.fifo { "fifo" } else { "other" },
            "ticks": self.ticks,
            "lateness_us": {"p50": s[0], "p99": s[1], "p999": s[2], "max": s[3]},
            "overruns": self.overruns,
        })
    }
}

/// A 1 kHz loop of absolute-deadline sleeps and nothing else, at SCHED_FIFO `priority` on
/// `core`, for `seconds`, on a thread of its own.
fn bare_loop(priority: i32, core: usize, seconds: f64) -> Result<BareLoop, String> {
    std::thread::spawn(move || {
        let grant = pathwise_shared::rt::make_realtime(priority, Some(core));
        let hist = AtomicHistogram::new(1.0, 20_000);
        let period = 1_000_000;
        let mut next = monotonic_ns() + period;
        let end = next + (seconds * 1e9) as i64;
        let mut overruns = 0u64;
        while next < end {
            sleep_until_ns(next);
            let wake = monotonic_ns();
            hist.record((wake - next) as f64 * 1e-3);
            next += period;
            // missed slots, counted and skipped as the tracker's loop does
            if wake > next {
                let missed = (wake - next) / period + 1;
                overruns += missed as u64;
                next += missed * period;
            }
        }
        BareLoop {
            fifo: grant.fifo,
            lateness_us: hist.summary(),
            overruns,
            ticks: hist.count(),
        }
    })
    .join()
    .map_err(|_| "the bare loop panicked".to_string())
}

fn tracker(a: &TrackerBenchArgs) -> Result<i32, String> {
    let exe = std::env::current_exe().map_err(|e| e.to_string())?;
    let n_load = a.load.unwrap_or_else(|| {
        std::thread::available_parallelism()
            .map(|n| n.get())
            .unwrap_or(2)
    });
    let total = a.seconds + a.baseline_seconds + 10.0;
    let mut load: Vec<_> = (0..n_load)
        .map(|_| {
            Command::new(&exe)
                .args(["bench", "load", "--seconds", &total.to_string()])
                .stdout(Stdio::null())
                .spawn()
                .map_err(|e| format!("cannot start load: {e}"))
        })
        .collect::<Result<_, _>>()?;
    std::thread::sleep(std::time::Duration::from_millis(500));
    // 1. the bare loop: absolute-deadline sleeps, nothing else; half of its time before the
    // stack and half after, so a host whose noise drifts during the bench shows in the two
    let half = a.baseline_seconds / 2.0;
    let before = (half > 0.0)
        .then(|| bare_loop(a.priority, a.core, half))
        .transpose()?;
    // 2. the real stack on the realtime clock: simbridge, lowlevel, plan tool
    let dir = std::env::temp_dir().join(format!("pathwise-bench-{}", std::process::id()));
    let cfg_path = dir.join("bench.toml");
    std::fs::create_dir_all(&dir).map_err(|e| e.to_string())?;
    std::fs::write(
        &cfg_path,
        format!(
            "[tracker]\nrt_priority = {}\ncore = {}\n[sim]\nclock = \"realtime\"\n",
            a.priority, a.core
        ),
    )
    .map_err(|e| e.to_string())?;
    let mut opts = StackOptions {
        prefix: format!("pathwise-bench-{}", std::process::id()),
        config: Some(cfg_path),
        clock: ClockMode::Realtime,
        seconds: a.seconds,
        run_dir: dir.clone(),
        faults: Vec::new(),
        wall_limit_s: a.seconds * 3.0 + 30.0,
        bridge_extra: Vec::new(),
        trace: None,
        hardware_arm: None,
        live: None,
    };
    let controller = vec![
        "plan".into(),
        "publish".into(),
        "--pattern".into(),
        "sine".into(),
    ];
    let outcome = run_stack(&mut opts, controller, &mut Nothing);
    let after = (half > 0.0)
        .then(|| bare_loop(a.priority, a.core, half))
        .transpose()?;
    for l in load.iter_mut() {
        let _ = l.kill();
        let _ = l.wait();
    }
    let outcome = outcome?;
    let t = outcome
        .tracker
        .ok_or_else(|| format!("the tracker wrote no statistics; see {}", dir.display()))?;
    let out = json!({
        "bench": "tracker",
        "seconds": a.seconds,
        "load_processes": n_load,
        "tracker": {
            "sched": t.sched,
            "ticks": t.ticks,
            "lateness_us": t.lateness_us,
            "compute_us": t.compute_us,
            "overruns": t.overruns,
        },
        "baseline_loop_before": before.as_ref().map(BareLoop::json),
        "baseline_loop_after": after.as_ref().map(BareLoop::json),
    });
    println!("{}", serde_json::to_string(&out).expect("serialises"));
    let _ = std::fs::remove_dir_all(&dir);
    Ok(0)
}

/// The reach problem `pathwise bench rollouts --model kinematic` and the criterion benches
/// time: the kinematic configuration's robot at its start pose, a target 1 m ahead and to the
/// left, pointing down (base and arm both have to move).
pub struct ReachProblem {
    /// `config/kinematic.toml`.
    pub cfg: pathwise_shared::config::PathwiseConfig,
    /// The rollout model.
    pub model: pathwise_controller::kinematic::KinematicManipulator,
    /// The start state.
    pub x0: pathwise_controller::kinematic::KinematicState,
    /// The cost.
    pub cost: pathwise_controller::reach::ReachTaskCost,
}

/// See [`ReachProblem`].
pub fn reach_problem() -> Result<ReachProblem, String> {
    reach_problem_with(None, false)
}

/// Seconds into the run at which the benchmarks take a scene's obstacles: the built-in
/// person is then crossing the way to the target 1.4 m ahead of the base at 1 m/s; the
/// static scenes are the same at any time.
const SCENE_AT_S: f64 = 7.0;

/// [`reach_problem`] with the whole-body clearance cost: the obstacles of `scene` where they
/// stand [`SCENE_AT_S`] into the run, and the self-collision term when `self_collision`.
pub fn reach_problem_with(
    scene: Option<&crate::scenarios::Scenario>,
    self_collision: bool,
) -> Result<ReachProblem, String> {
    use pathwise_controller::kinematic::KinematicManipulator;
    use pathwise_controller::reach::ReachTaskCost;
    use pathwise_shared::config::PathwiseConfig;
    let err = |e: &dyn std::fmt::Display| e.to_string();
    let cfg = PathwiseConfig::from_toml_str(
        crate::sim_reach::KINEMATIC_TOML,
        "config/kinematic.toml".as_ref(),
    )
    .map_err(|e| err(&e))?;
    let desc = cfg.robot_description().map_err(|e| err(&e))?;
    let model = KinematicManipulator::with_base(
        &desc,
        &cfg.robot,
        pathwise_shared::config::BaseKind::Differential,
    )
    .map_err(|e| err(&e))?;
    let mut cost = ReachTaskCost::new(&cfg.reach, &model);
    cost.set_target([1.2, 0.6, 0.6], [1.0, 0.0, 0.0, 0.0]);
    let x0 = model.state([0.0; 3], &cfg.robot.start_q[3..]);
    let mut cfg = cfg;
    if let Some(s) = scene {
        cfg.scene.obstacle = s.obstacles.clone();
    }
    cfg.collision.self_collision = self_collision;
    if scene.is_some() || self_collision {
        use pathwise_controller::collision::WholeBodyClearance;
        let mut c = WholeBodyClearance::from_config(&cfg, &desc, &model, &cfg.robot.start_q[3..])
            .map_err(|e| err(&e))?
            .ok_or("collision.obstacles is off")?;
        let obstacles = pathwise_shared::ObstacleStates::from_scene(
            &cfg.scene,
            SCENE_AT_S,
            pathwise_shared::Header::default(),
        );
        c.scene.update(&obstacles, 0.0);
        cost.collision = Some(c);
    }
    Ok(ReachProblem {
        cfg,
        model,
        x0,
        cost,
    })
}

/// The manipulation problem `pathwise bench rollouts --model reduced|rapier` and the
/// criterion benches time: the default configuration with `object`, the robot in contact
/// with the handle and the object a third of the way open, the manipulate phase's cost.
pub struct ManipulationBenchProblem {
    /// The default configuration with `object`.
    pub cfg: pathwise_shared::config::PathwiseConfig,
    /// The reduced rollout model (the rapier model is built from it).
    pub reduced: pathwise_controller::manipulation::ReducedManipulation,
    /// The start state, in contact.
    pub x0: pathwise_controller::manipulation::ManipulationState,
    /// The manipulate phase's cost.
    pub cost: pathwise_controller::manipulation::ManipulationCost,
    /// The object's configuration at the start.
    pub object_q: f64,
    /// The deepest hand contact at the start (m, > 0 in contact).
    pub start_contact_depth_m: f64,
}

/// See [`ManipulationBenchProblem`].
pub fn manipulation_problem(object: &str) -> Result<ManipulationBenchProblem, String> {
    use pathwise_controller::kinematic::KinematicManipulator;
    use pathwise_controller::manipulation::{in_contact_configuration, ManipulationCost, Phase};
    use pathwise_controller::process::ManipulationProblem;
    use pathwise_shared::config::{object_catalogue, PathwiseConfig};
    let err = |e: &dyn std::fmt::Display| e.to_string();
    let mut cfg = PathwiseConfig::default();
    let cat = object_catalogue(None).map_err(|e| err(&e))?;
    cfg.sim.object = cat
        .into_iter()
        .find(|o| o.name == object)
        .ok_or_else(|| format!("--object {object}: not in the catalogue"))?;
    let desc = cfg.robot_description().map_err(|e| err(&e))?;
    let robot = KinematicManipulator::new(&desc, &cfg.robot).map_err(|e| err(&e))?;
    let reduced =
        ManipulationProblem::reduced_model(&cfg, &desc, robot.clone()).map_err(|e| err(&e))?;
    let chain = cfg.robot_chain(&desc).map_err(|e| err(&e))?;
    let o = &reduced.object;
    let oq = o.limits[0] + (o.target - o.limits[0]) / 3.0;
    let q = in_contact_configuration(&chain, &cfg.robot.start_q, o, oq)
        .ok_or("no configuration reaches the handle of this object")?;
    let x0 = reduced.state(robot.state([q[0], q[1], q[2]], &q[3..]), oq, 0.0);
    let mut depth = f64::NEG_INFINITY;
    reduced.contacts(&x0.robot.ee, &o.motion(oq), x0.hand_side, |c| {
        depth = depth.max(c.depth)
    });
    let mut cost = ManipulationCost::new(
        &cfg.manipulation,
        o.clone(),
        &robot,
        &cfg.robot.start_q[3..],
    );
    cost.phase = Phase::Manipulate;
    Ok(ManipulationBenchProblem {
        cfg,
        reduced,
        x0,
        cost,
        object_q: oq,
        start_contact_depth_m: depth,
    })
}

fn rollouts(a: &RolloutBenchArgs) -> Result<i32, String> {
    use pathwise_controller::manipulation::{RapierManipulation, RapierStageTimes};
    use pathwise_controller::mppi::Mppi;
    let err = |e: &dyn std::fmt::Display| e.to_string();
    let kinematic = a.model == "kinematic";
    if !["kinematic", "reduced", "rapier"].contains(&a.model.as_str()) {
        return Err(format!(
            "--model {}: allowed: kinematic, reduced, rapier",
            a.model
        ));
    }
    let mut extra = json!({});
    let scene = a.scene.as_deref().map(crate::scenarios::load).transpose()?;
    if (scene.is_some() || a.self_collision) && !kinematic {
        return Err("--scene and --self-collision: the kinematic model only".into());
    }
    if (a.rapier_batch.is_some() || a.hand_shape.is_some()) && a.model != "rapier" {
        return Err("--rapier-batch and --hand-shape: the rapier model only".into());
    }
    let (times, stages, engine) = if kinematic {
        let p = reach_problem_with(scene.as_ref(), a.self_collision)?;
        let mut params = p.cfg.planner.clone();
        params.rollouts = a.rollouts;
        params.threads = a.threads;
        params.horizon_s = a.horizon_steps as f64 * params.dt;
        time_iterations(params, p.model, p.x0, p.cost, a.seconds, |_| None)?
    } else {
        let p = manipulation_problem(&a.object)?;
        let mut params = p.cfg.planner.clone();
        params.rollouts = a.rollouts;
        params.threads = a.threads;
        params.horizon_s = a.horizon_steps as f64 * params.dt;
        extra = json!({"object": a.object, "object_q": p.object_q,
                       "start_contact_depth_m": p.start_contact_depth_m});
        if a.model == "reduced" {
            time_iterations(params, p.reduced, p.x0, p.cost, a.seconds, |_| None)?
        } else {
            let mut cfg = p.cfg.clone();
            if let Some(b) = a.rapier_batch {
                cfg.manipulation.rapier_batch = b;
                // the configuration's own range (`manipulation.rapier_batch`)
                cfg.validate("--rapier-batch".as_ref())
                    .map_err(|e| err(&e))?;
            }
            if let Some(name) = a.hand_shape.as_deref() {
                use pathwise_shared::config::HandShapeKind;
                cfg.manipulation.hand_shape = HandShapeKind::ALL
                    .into_iter()
                    .find(|k| k.as_str() == name)
                    .ok_or_else(|| {
                        format!("--hand-shape {name}: allowed: boxes, capsules, hull, mesh")
                    })?;
            }
            extra["rapier_batch"] = json!(cfg.manipulation.rapier_batch);
            extra["hand_shape"] = json!(cfg.manipulation.hand_shape.as_str());
            let rapier = RapierManipulation::new(&p.reduced, &cfg).map_err(|e| err(&e))?;
            // rapier's own stages, summed over the workers' world steps of each iteration
            let engine = |m: &mut Mppi<RapierManipulation>| {
                let mut t = RapierStageTimes::default();
                for model in m.models_mut() {
                    t.merge(&model.take_stage_times());
                }
                Some(t)
            };
            time_iterations(params, rapier, p.x0, p.cost, a.seconds, engine)?
        }
    };
    let stage_median = |i: usize| upper_median(stages.iter().map(|s| s[i]).collect());
    let median = upper_median(times.clone());
    let steps = (a.rollouts * a.horizon_steps) as f64;
    let mut out = json!({
        "model": a.model,
        "scene": a.scene,
        "self_collision": a.self_collision,
        "rollouts": a.rollouts,
        "horizon": a.horizon_steps,
        "threads": a.threads,
        "iterations": times.len(),
        "iteration_ms_median": median,
        "rate_hz_median": 1e3 / median,
        "rollout_steps_per_s": steps / (median * 1e-3),
        "stage_us_median": {"shift": stage_median(0), "rollout": stage_median(1),
                            "weights": stage_median(2), "update": stage_median(3),
                            "filter": stage_median(4)},
    });
    if let (Some(o), Some(e)) = (out.as_object_mut(), extra.as_object()) {
        o.extend(e.clone());
    }
    if let Some(o) = out.as_object_mut() {
        if let Some(e) = engine_stages(&engine) {
            o.insert("rapier_stages".into(), e);
        }
    }
    println!("{out}");
    Ok(0)
}

/// The element at half the length of `v` sorted (the upper of the two middle ones when the
/// length is even); `v` is not empty.
fn upper_median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

/// rapier's stage times of each timed iteration, summed over its workers' world steps, as
/// `{"steps_per_iteration": n, "us_per_iteration_median": {stage: us}}` (CPU time summed over
/// the threads); `None` for the other models. Without the `rapier-profiler` feature rapier
/// does not time its stages, and this says how to build it.
fn engine_stages(
    engine: &[pathwise_controller::manipulation::RapierStageTimes],
) -> Option<serde_json::Value> {
    use pathwise_controller::manipulation::RAPIER_STAGES;
    let first = engine.first()?;
    if !first.timed() {
        return Some(json!("not timed: build with --features rapier-profiler"));
    }
    let mut medians = serde_json::Map::new();
    for (i, name) in RAPIER_STAGES.iter().enumerate() {
        let v = upper_median(engine.iter().map(|t| t.us[i]).collect());
        medians.insert((*name).into(), json!(v));
    }
    Some(json!({"steps_per_iteration": first.steps, "us_per_iteration_median": medians}))
}

/// Full planner iterations of `model` from `x0` under `cost` for `seconds`, at least one
/// (after 20 warm-up iterations), inside the solver's pool: per-iteration wall times (ms), stage times (us), and
/// what `engine` reads from the workers' models after each iteration (the rapier model's own
/// stage times).
type Timings<E> = (Vec<f64>, Vec<[f64; 5]>, Vec<E>);

fn time_iterations<D, C, E>(
    params: pathwise_controller::mppi::MppiParams,
    model: D,
    x0: D::State,
    cost: C,
    seconds: f64,
    mut engine: impl FnMut(&mut pathwise_controller::mppi::Mppi<D>) -> Option<E> + Send,
) -> Result<Timings<E>, String>
where
    D: pathwise_controller::model::Dynamics + Clone + 'static,
    C: pathwise_controller::model::Cost<D::State> + Send,
    E: Send,
{
    use pathwise_controller::mppi::Mppi;
    params
        .validate("<bench>".as_ref(), model.input_dim())
        .map_err(|e| e.to_string())?;
    let mut mppi = Mppi::new(params, move || model.clone());
    Ok(mppi.with_pool(move |m| {
        let mut t = 0.0;
        for _ in 0..20 {
            m.iterate(&x0, t, &cost);
            t += 0.01;
        }
        engine(m);
        let mut times = Vec::with_capacity(100_000);
        let mut stages = Vec::with_capacity(100_000);
        let mut engines = Vec::new();
        let start = std::time::Instant::now();
        while (times.is_empty() || start.elapsed().as_secs_f64() < seconds)
            && times.len() < times.capacity()
        {
            let i0 = std::time::Instant::now();
            let st = m.iterate(&x0, t, &cost);
            times.push(i0.elapsed().as_secs_f64() * 1e3);
            let s = st.times;
            stages.push([
                s.shift_us,
                s.rollout_us,
                s.weights_us,
                s.update_us,
                s.filter_us,
            ]);
            engines.extend(engine(m));
            t += 0.01;
        }
        (times, stages, engines)
    }))
}
