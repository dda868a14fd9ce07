//! `pathwise sim reach`: controller, tracker and bridge as separate processes; the end
//! effector visits a sequence of target poses around the robot (paper Fig. 3), each sent as
//! `pathwise task reach` sends it; a target counts as reached when the controller says so
//! (`[task]` tolerances: 2 cm and 0.05 rad by default).

use crate::planner_task::{controller_args, finish, PlannerTask};
use crate::stack::{run_stack, Observer};
use nalgebra::{Isometry3, Translation3, UnitQuaternion};
use pathwise_shared::config::{config_path, PathwiseConfig};
use pathwise_shared::ipc::{self, LatestSubscriber};
use pathwise_shared::model::SerialChain;
use pathwise_shared::{Plan, PlannerStats, RobotState, Task, TaskState};
use serde::Deserialize;
use serde_json::json;
use std::path::PathBuf;
use std::time::{Duration, Instant};

/// The built-in kinematic configuration (`config/kinematic.toml`).
pub const KINEMATIC_TOML: &str = include_str!("../../config/kinematic.toml");

/// One target: world position and the tool's yaw, pointing down.
#[derive(Debug, Clone, Copy, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Target {
    /// Position (m).
    pub position: [f64; 3],
    /// Roll, pitch, yaw of the tool frame (rad), URDF convention.
    pub rpy: [f64; 3],
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct TargetFile {
    target: Vec<Target>,
}

/// Six targets around the robot (which starts at the origin facing +x): in front, ahead
/// (base motion), right, behind, left, low in front.
pub fn default_targets() -> Vec<Target> {
    let down = |yaw: f64| [std::f64::consts::PI, 0.0, yaw];
    vec![
        Target {
            position: [0.75, 0.20, 0.55],
            rpy: down(0.0),
        },
        Target {
            position: [1.60, 0.60, 0.80],
            rpy: down(0.5),
        },
        Target {
            position: [0.80, -1.20, 0.45],
            rpy: down(-1.2),
        },
        Target {
            position: [-1.00, 0.30, 0.60],
            rpy: down(3.0),
        },
        Target {
            position: [0.20, 1.30, 0.95],
            rpy: down(1.6),
        },
        Target {
            position: [1.20, 0.00, 0.35],
            rpy: down(0.0),
        },
    ]
}

/// Arguments of `pathwise sim reach`.
#[derive(Debug, Clone, clap::Args)]
pub struct SimReachArgs {
    /// Largest simulated seconds for the whole sequence.
    #[arg(long, default_value_t = 120.0)]
    pub seconds: f64,
    /// Simulated seconds allowed per target before it counts as missed.
    #[arg(long, default_value_t = 30.0)]
    pub target_timeout: f64,
    /// Targets file (TOML: [[target]] position = [x, y, z], rpy = [r, p, y]); default six
    /// targets around the robot.
    #[arg(long)]
    pub targets: Option<PathBuf>,
    /// Drive the real robot's bridge (hwbridge) against the arm at this FCI address,
    /// `host:port`, instead of simbridge (realtime clock; its `--config` must command the arm
    /// by torque, as hwbridge drives the Panda).
    #[arg(long)]
    pub hwbridge: Option<String>,
    /// Another robot in the RoyalPanda's place: its URDF, with every value the configuration
    /// leaves out derived from it (as `pathwise robot init` prints them).
    #[arg(long)]
    pub urdf: Option<PathBuf>,
    /// The robot's tool and base.
    #[command(flatten)]
    pub robot: crate::robot_init::RobotChoice,
    /// The simulated world: kinematic (default of the reaching task) or physics.
    #[arg(long)]
    pub world: Option<pathwise_shared::config::SimModel>,
    /// Obstacles around the robot: a built-in scene (table-and-wall, person) with the
    /// targets it is made for (unless --targets names others), or a TOML file of
    /// `[[obstacle]]` tables. In the physics world they are bodies the robot can hit; the
    /// report gives every link's smallest clearance and every contact.
    #[arg(long)]
    pub scene: Option<String>,
    /// Flags every `sim` command takes.
    #[command(flatten)]
    pub common: crate::cli::SimCommon,
}

#[derive(Debug, Clone, Default, serde::Serialize)]
struct TargetResult {
    reached: bool,
    unreachable: bool,
    time_s: Option<f64>,
    position_error_m: f64,
    orientation_error_rad: f64,
    position: [f64; 3],
}

struct ReachObserver {
    chain: SerialChain,
    targets: Vec<(Target, Isometry3<f64>)>,
    results: Vec<TargetResult>,
    current: usize,
    started_at: f64,
    timeout: f64,
    tasks: crate::task_client::TaskClient,
    task: Option<Task>,
    answered: bool,
    stats_sub: LatestSubscriber<PlannerStats>,
    last_publish: Option<Instant>,
    done_at: Option<f64>,
    planner_stats: PlannerStats,
    last_t: f64,
}

impl ReachObserver {
    fn publish_task(&mut self, t: f64) {
        let Some((_, iso)) = self.targets.get(self.current) else {
            return;
        };
        let task = *self.task.get_or_insert_with(|| {
            let q = iso.rotation.quaternion();
            let mut task = self.tasks.new_task(Task::REACH);
            task.target_position = iso.translation.vector.into();
            task.target_quaternion = [q.i, q.j, q.k, q.w];
            task.timeout_s = self.timeout;
            task
        });
        // repeated now and then, whether or not the clock moves: a controller that starts
        // (or restarts) late picks it up; repeats change nothing for the one that has it
        self.tasks.send(&task, (t * 1e9) as i64);
        self.last_publish = Some(Instant::now());
    }

    fn advance(&mut self, t: f64) {
        self.current += 1;
        self.started_at = t;
        self.task = None;
        self.answered = false;
        if self.current >= self.targets.len() {
            self.done_at = Some(t);
        } else {
            self.publish_task(t);
        }
    }
}

impl Observer for ReachObserver {
    fn poll(&mut self) {
        if self
            .last_publish
            .is_none_or(|p| p.elapsed() > Duration::from_millis(100))
        {
            self.publish_task(self.last_t);
        }
        self.follow_status(self.last_t);
    }

    fn observe(&mut self, t: f64, s: &RobotState, _plan: Option<&Plan>) {
        self.last_t = t;
        if let Some(p) = ipc::take_latest(&self.stats_sub) {
            self.planner_stats = p;
        }
        if self.current >= self.targets.len() {
            return;
        }
        if self
            .last_publish
            .is_none_or(|p| p.elapsed() > Duration::from_millis(100))
        {
            self.publish_task(t);
        }
        // the world's measure of the errors, for the report
        let ee = self.chain.forward_kinematics(&s.q[..self.chain.dof()]);
        let (_, iso) = &self.targets[self.current];
        let dp = (ee.translation.vector - iso.translation.vector).norm();
        let da = ee.rotation.angle_to(&iso.rotation);
        let r = &mut self.results[self.current];
        r.position_error_m = dp;
        r.orientation_error_rad = da;
        self.follow_status(t);
    }
}

impl ReachObserver {
    /// The controller's verdict on the current target, as `pathwise task` follows it (also
    /// while the clock stands: a refused target starts no plan, and on the simulated clock
    /// the bridge's time waits for the first plan).
    fn follow_status(&mut self, t: f64) {
        if self.current >= self.targets.len() {
            return;
        }
        let (Some(task), Some(status)) =
            (self.task, self.tasks.poll().or(self.tasks.last().copied()))
        else {
            return;
        };
        let (dp, da) = {
            let r = &self.results[self.current];
            (r.position_error_m, r.orientation_error_rad)
        };
        let r = &mut self.results[self.current];
        use crate::task_client::TaskView;
        let view = self.tasks.view(&status, &task, self.answered);
        let state = match view {
            TaskView::InForce(o) => {
                self.answered = true;
                o.state()
            }
            TaskView::Ended(o) => o.state(),
            TaskView::Unanswered | TaskView::Replaced => return,
        };
        let n = self.current + 1;
        match state {
            TaskState::Reached => {
                r.reached = true;
                r.time_s = Some(t - self.started_at);
                tracing::info!(
                    "target {n} reached after {:.2} s (error {dp:.4} m, {da:.4} rad)",
                    t - self.started_at
                );
                self.advance(t);
            }
            TaskState::Unreachable => {
                r.unreachable = true;
                tracing::warn!("target {n} is outside the robot's reach; skipped");
                self.advance(t);
            }
            TaskState::Active | TaskState::None => {}
            other => {
                tracing::warn!(
                    "target {n} {}: {} (error {dp:.3} m, {da:.3} rad)",
                    other.as_str(),
                    match view {
                        TaskView::InForce(o) | TaskView::Ended(o) => o.text().to_string(),
                        _ => String::new(),
                    }
                );
                self.advance(t);
            }
        }
    }
}

/// Runs the command; returns the exit code.
pub fn run(args: &SimReachArgs) -> Result<i32, String> {
    let scenario = args
        .scene
        .as_deref()
        .map(crate::scenarios::load)
        .transpose()?;
    let targets = match &args.targets {
        Some(p) => {
            let text = std::fs::read_to_string(p).map_err(|e| format!("{}: {e}", p.display()))?;
            let f: TargetFile =
                toml::from_str(&text).map_err(|e| format!("{}: {e}", p.display()))?;
            if f.target
                .iter()
                .any(|t| t.position.iter().chain(&t.rpy).any(|v| !v.is_finite()))
            {
                return Err(format!(
                    "{}: target values must be finite numbers",
                    p.display()
                ));
            }
            f.target
        }
        None => match &scenario {
            Some(s) if !s.targets.is_empty() => s.targets.clone(),
            _ => default_targets(),
        },
    };
    if targets.is_empty() {
        return Err("no targets".into());
    }
    let mut opts =
        args.common
            .stack_options(&PathwiseConfig::default(), args.seconds, "sim-reach")?;
    std::fs::create_dir_all(&opts.run_dir).map_err(|e| e.to_string())?;
    let given = config_path(args.common.config.clone());
    let robot_chosen = args.urdf.is_some()
        || args.robot.tip.is_some()
        || args.robot.base.is_some()
        || args.world.is_some();
    let config_file = match (given, robot_chosen) {
        (Some(p), false) => p,
        (None, false) => {
            let p = opts.run_dir.join("kinematic.toml");
            std::fs::write(&p, KINEMATIC_TOML).map_err(|e| e.to_string())?;
            p
        }
        (template, true) => {
            // the configuration the run uses, complete, beside its report
            let (text, file) = match &template {
                Some(p) => (
                    std::fs::read_to_string(p).map_err(|e| format!("{}: {e}", p.display()))?,
                    p.clone(),
                ),
                None => (
                    KINEMATIC_TOML.to_string(),
                    PathBuf::from("config/kinematic.toml"),
                ),
            };
            let cfg = crate::robot_init::configure_robot(
                &text,
                &file,
                args.urdf.as_deref(),
                &args.robot,
                args.world,
            )?;
            let p = opts.run_dir.join("robot.toml");
            let text = cfg.to_commented_toml(&crate::robot_init::header(&cfg));
            std::fs::write(&p, text).map_err(|e| e.to_string())?;
            p
        }
    };
    let config_file = match &scenario {
        Some(s) => {
            let text = std::fs::read_to_string(&config_file)
                .map_err(|e| format!("{}: {e}", config_file.display()))?;
            let out = opts.run_dir.join("scene.toml");
            crate::scenarios::write_config(&text, &config_file, s, &out)?;
            out
        }
        None => config_file,
    };
    let cfg = PathwiseConfig::load(Some(&config_file)).map_err(|e| e.to_string())?;
    opts.config = Some(config_file);
    opts.hardware_arm = args.hwbridge.clone();
    let PlannerTask {
        node,
        tasks,
        stats_sub,
        chain,
        controller_stats,
    } = PlannerTask::open(&cfg, &mut opts, "reach-tasks")?;
    let isos: Vec<(Target, Isometry3<f64>)> = targets
        .iter()
        .map(|t| {
            let p = t.position;
            (
                *t,
                Isometry3::from_parts(
                    Translation3::new(p[0], p[1], p[2]),
                    UnitQuaternion::from_euler_angles(t.rpy[0], t.rpy[1], t.rpy[2]),
                ),
            )
        })
        .collect();
    let mut obs = ReachObserver {
        results: targets
            .iter()
            .map(|t| TargetResult {
                position: t.position,
                ..TargetResult::default()
            })
            .collect(),
        chain,
        targets: isos,
        current: 0,
        started_at: 0.0,
        timeout: args.target_timeout,
        tasks,
        task: None,
        answered: false,
        stats_sub,
        last_publish: None,
        done_at: None,
        planner_stats: PlannerStats::default(),
        last_t: 0.0,
    };
    let controller = controller_args("reach", &controller_stats);
    // the sequence ends the run early: the observer's done time caps it
    let seconds = args.seconds;
    opts.seconds = seconds;
    let mut outcome = run_stack_until_done(&mut opts, controller, &mut obs)?;
    // the launcher's own task and statistics ports go first, then nothing may remain
    let (results, done_at) = (std::mem::take(&mut obs.results), obs.done_at);
    drop(obs);
    let ctl = finish(node, &controller_stats, &opts, &mut outcome);
    let reachable_ok = results.iter().all(|r| r.reached || r.unreachable);
    let t = outcome.tracker.clone().unwrap_or_default();
    let obstacles = outcome.bridge.as_ref().and_then(|b| b.obstacles.clone());
    let no_contact = obstacles.as_ref().is_none_or(|o| o.caused_contacts() == 0)
        && crate::scenarios::no_self_contact(&cfg, &outcome);
    let ok = reachable_ok
        && no_contact
        && results.iter().any(|r| r.reached)
        && t.max_velocity_ratio <= 1.0
        && outcome.unexpected_exits.is_empty()
        && !outcome.timed_out
        && outcome.leftover_services.is_empty();
    let c = ctl.clone().unwrap_or_default();
    let report = crate::report::build(
        "sim reach",
        ok,
        json!({"object": "none", "seed": cfg.planner.seed, "clock": opts.clock.as_str(),
               "targets": results.len()}),
        json!({
            "kind": "reach",
            "position_tolerance_m": cfg.task.position_tolerance_m,
            "orientation_tolerance_rad": cfg.task.orientation_tolerance_rad,
            "targets": results,
            "reached": results.iter().filter(|r| r.reached).count(),
            "unreachable": results.iter().filter(|r| r.unreachable).count(),
            "sequence_done_s": done_at,
            "scene": scenario.as_ref().map(|s| s.name.clone()),
        }),
        crate::report::planner_json(&c, ctl.is_some(), cfg.kinematic.sim_rate_hz),
        &outcome,
        &opts.run_dir,
    );
    let path = args.common.report_path(&opts.run_dir);
    crate::report::write(&path, &report)?;
    if let Some(o) = &obstacles {
        eprintln!("{}", crate::scenarios::clearance_line(o));
    }
    if let Some(r) = outcome
        .bridge
        .as_ref()
        .and_then(|b| b.self_contacts.as_ref())
    {
        eprintln!("{}", crate::scenarios::self_clearance_line(r));
    }
    eprintln!(
        "sim reach: {} — {}/{} targets reached ({} unreachable) in {:.1} s simulated ({:.1} s wall); planner p50 {:.2} ms ({:.0} Hz); report {}",
        if ok { "OK" } else { "FAILED" },
        results.iter().filter(|r| r.reached).count(),
        results.len(),
        results.iter().filter(|r| r.unreachable).count(),
        outcome.sim_seconds,
        outcome.wall_seconds,
        c.iteration_ms[0],
        c.rate_hz_p50,
        path.display()
    );
    Ok(if ok { 0 } else { 1 })
}

/// Runs the stack until the observer's sequence is done (or the time limit).
fn run_stack_until_done(
    opts: &mut crate::stack::StackOptions,
    controller: Vec<String>,
    obs: &mut ReachObserver,
) -> Result<crate::stack::StackOutcome, String> {
    struct Until<'a>(&'a mut ReachObserver);
    impl Observer for Until<'_> {
        fn observe(&mut self, t: f64, s: &RobotState, p: Option<&Plan>) {
            self.0.observe(t, s, p)
        }
        fn poll(&mut self) {
            self.0.poll()
        }
        fn done(&self) -> bool {
            self.0.done_at.is_some()
        }
    }
    run_stack(opts, controller, &mut Until(obs))
}
