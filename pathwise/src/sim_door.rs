//! `pathwise sim door`: the whole stack as separate processes opens an articulated object (a
//! door, shelf door, dishwasher, microwave or drawer from the catalogue) through contact, on
//! the simulated clock; `--disturb` knocks the hand off the handle halfway (the paper's
//! replanning test). Success: the object within its tolerance of the target within the run's
//! simulated seconds, and no command beyond a joint's limit.

use crate::planner_task::{controller_args, finish, PlannerTask};
use crate::stack::{run_stack, Observer};
use pathwise_controller::kinematic::Frame;
use pathwise_controller::manipulation::ObjectModel;
use pathwise_shared::config::{config_path, object_catalogue, PathwiseConfig};
use pathwise_shared::ipc::{self, LatestPublisher, LatestSubscriber};
use pathwise_shared::model::SerialChain;
use pathwise_shared::services::ServiceNames;
use pathwise_shared::{Disturbance, Header, Plan, PlannerStats, RobotState, Task};
use serde_json::json;
use std::path::PathBuf;
use std::time::{Duration, Instant};

/// Arguments of `pathwise sim door`.
#[derive(Debug, Clone, clap::Args)]
pub struct SimDoorArgs {
    /// Object from the catalogue: door, shelf_door, dishwasher, microwave, drawer.
    #[arg(long, default_value = "door")]
    pub object: String,
    /// Object catalogue (TOML, `[[object]]` tables); default the built-in one.
    #[arg(long)]
    pub objects: Option<PathBuf>,
    /// Planner noise seed (overrides `planner.seed`).
    #[arg(long)]
    pub seed: Option<u64>,
    /// Largest simulated seconds; the task must succeed within them.
    #[arg(long, default_value_t = 60.0)]
    pub seconds: f64,
    /// Knock the hand off the handle when the object is halfway to its target.
    #[arg(long)]
    pub disturb: bool,
    /// Push of the disturbance (N) along the finger, out of the gap; half of it again upwards.
    /// 40 N knocks the hand about 0.25 m off the handle; at 80 N the push whips the light
    /// wrist past its velocity limits (an external impulse, but the measured-velocity check
    /// would rightly flag it).
    #[arg(long, default_value_t = 40.0)]
    pub disturb_force: f64,
    /// Duration of the push (s of simulated time).
    #[arg(long, default_value_t = 0.3)]
    pub disturb_duration: f64,
    /// Start the base off its configured pose by up to 0.2 m in x and y and 0.3 rad in yaw,
    /// drawn from the seed (the success protocol of `experiments success`).
    #[arg(long)]
    pub start_jitter: bool,
    /// Obstacles around the robot: the built-in `cabinet` (beside the door's free edge) or a
    /// TOML file of `[[obstacle]]` tables; the report gives every link's smallest clearance
    /// and every contact, and a contact fails the run.
    #[arg(long)]
    pub scene: Option<String>,
    /// Simulated seconds the object must stay within tolerance before the run ends.
    #[arg(long, default_value_t = 0.5)]
    pub hold: f64,
    /// Flags every `sim` command takes.
    #[command(flatten)]
    pub common: crate::cli::SimCommon,
}

#[derive(Debug, Clone, Default, serde::Serialize)]
struct DisturbanceResult {
    at_s: f64,
    object_q: f64,
    force_n: [f64; 3],
    /// Farthest the tip got from the grasp frame after the push (m).
    max_tip_distance_m: f64,
    /// The hand left the handle (beyond the controller's contact-lost distance).
    knocked_off: bool,
    /// Simulated seconds from the push until the controller was back at the handle after the
    /// hand was knocked off: it entered its insert or manipulate phase again, or the finger
    /// hooks the bar again (`ObjectModel::hooks`) in one of them (a push during insertion
    /// need not change the phase: the planner may stay in insert and pull the object open
    /// from there).
    regrasp_s: Option<f64>,
}

struct DoorObserver {
    object: ObjectModel,
    chain: SerialChain,
    tasks: crate::task_client::TaskClient,
    task: Task,
    status: Option<pathwise_shared::TaskStatus>,
    push_pub: LatestPublisher<Disturbance>,
    stats_sub: LatestSubscriber<PlannerStats>,
    producer: u64,
    seq: u64,
    last_publish: Option<Instant>,
    last_t: f64,
    q: f64,
    max_q: f64,
    success_at: Option<f64>,
    within_since: Option<f64>,
    hold: f64,
    done: bool,
    phase: u32,
    phases: Vec<(f64, &'static str)>,
    stats: PlannerStats,
    disturb: Option<(f64, f64)>,
    lost_distance: f64,
    disturbance: Option<DisturbanceResult>,
    /// Every 0.1 s: t, object q, phase, tip-to-grasp distance and error, joints (CSV header).
    timeline: Vec<[f64; 22]>,
}

impl DoorObserver {
    fn publish_task(&mut self, t: f64) {
        // repeated now and then, as an operator's launcher would: a restarted controller
        // takes it up again (repeats change nothing for the instance that has it)
        self.tasks.send(&self.task, (t * 1e9) as i64);
        self.last_publish = Some(Instant::now());
    }
}

impl Observer for DoorObserver {
    fn poll(&mut self) {
        if self
            .last_publish
            .is_none_or(|p| p.elapsed() > Duration::from_millis(100))
        {
            self.publish_task(self.last_t);
        }
        if let Some(st) = self.tasks.poll() {
            self.status = Some(st);
        }
        if let Some(p) = ipc::take_latest(&self.stats_sub) {
            if p.phase != self.phase {
                self.phase = p.phase;
                self.phases
                    .push((self.last_t, crate::task_cmd::phase_name(p.phase)));
                if p.phase >= 2 {
                    if let Some(d) = self.disturbance.as_mut().filter(|d| d.regrasp_s.is_none()) {
                        if d.knocked_off {
                            d.regrasp_s = Some(self.last_t - d.at_s);
                        }
                    }
                }
            }
            self.stats = p;
        }
    }

    fn observe(&mut self, t: f64, s: &RobotState, _plan: Option<&Plan>) {
        self.last_t = t;
        if s.n_object == 0 {
            return;
        }
        self.q = s.object_q[0];
        self.max_q = self.max_q.max(self.q);
        // the disturbance: once, halfway
        if let Some((force, duration)) = self.disturb {
            let lo = self.object.limits[0];
            if self.disturbance.is_none() && self.q >= lo + 0.5 * (self.object.target - lo) {
                // pull the finger out of the gap along its axis, and up
                let g = self.object.grasp_at(self.q);
                let z = [g.r[2], g.r[5], g.r[8]];
                let f = [-force * z[0], -force * z[1], -force * z[2] + 0.5 * force];
                self.seq += 1;
                let _ = self.push_pub.send_copy(Disturbance {
                    header: Header::new(self.seq, self.producer, (t * 1e9) as i64),
                    force: f,
                    duration_ns: (duration * 1e9) as i64,
                });
                tracing::info!("disturbance at {t:.2} s (object at {:.3})", self.q);
                self.disturbance = Some(DisturbanceResult {
                    at_s: t,
                    object_q: self.q,
                    force_n: f,
                    ..DisturbanceResult::default()
                });
            }
        }
        let sample = self.timeline.last().is_none_or(|l| t - l[0] >= 0.1 - 1e-9);
        if sample || self.disturbance.is_some() {
            let tip = self.chain.forward_kinematics(&s.q[..self.chain.dof()]);
            let tip = Frame::from_isometry(&tip);
            let g = self.object.grasp_at(self.q);
            let dist = (0..3)
                .map(|i| (tip.p[i] - g.p[i]).powi(2))
                .sum::<f64>()
                .sqrt();
            let hooked = self.object.hooks(self.q, &tip.p, self.lost_distance);
            let in_gap_phase = self.phase >= 2;
            if let Some(d) = self.disturbance.as_mut() {
                if t - d.at_s < 5.0 {
                    d.max_tip_distance_m = d.max_tip_distance_m.max(dist);
                    d.knocked_off |= dist > self.lost_distance;
                }
                if d.knocked_off && d.regrasp_s.is_none() && hooked && in_gap_phase {
                    d.regrasp_s = Some(t - d.at_s);
                }
            }
            if sample {
                // the tip's error in the grasp frame's axes, and its rotation angle
                let d = [tip.p[0] - g.p[0], tip.p[1] - g.p[1], tip.p[2] - g.p[2]];
                let e = |j: usize| g.r[j] * d[0] + g.r[3 + j] * d[1] + g.r[6 + j] * d[2];
                let tr: f64 = (0..9).map(|i| g.r[i] * tip.r[i]).sum();
                let mut row = [0.0; 22];
                row[..12].copy_from_slice(&[
                    t,
                    self.q,
                    self.phase as f64,
                    dist,
                    self.stats.tracking_error_m,
                    e(0),
                    e(1),
                    e(2),
                    ((tr - 1.0) * 0.5).clamp(-1.0, 1.0).acos(),
                    s.q[0],
                    s.q[1],
                    s.q[2],
                ]);
                let n = self.chain.dof().min(13);
                row[12..12 + n.saturating_sub(3)].copy_from_slice(&s.q[3..n]);
                self.timeline.push(row);
            }
        }
        if self.object.at_target(self.q) {
            let since = *self.within_since.get_or_insert(t);
            if t - since >= self.hold && !self.done {
                // success: within tolerance since `since`, held for `hold`
                self.success_at = Some(since);
                self.done = true;
            }
        } else {
            self.within_since = None;
        }
    }

    fn done(&self) -> bool {
        self.done
    }
}

/// Loads the configuration (`--config`, else the defaults), puts the chosen object in and
/// writes the resolved file that every process reads.
fn resolve_config(
    args: &SimDoorArgs,
    run_dir: &std::path::Path,
) -> Result<(PathwiseConfig, PathBuf), String> {
    let base = config_path(args.common.config.clone());
    let mut cfg = PathwiseConfig::load(base.as_deref()).map_err(|e| e.to_string())?;
    let catalogue = object_catalogue(args.objects.as_deref()).map_err(|e| e.to_string())?;
    let names: Vec<&str> = catalogue.iter().map(|o| o.name.as_str()).collect();
    cfg.sim.object = catalogue
        .iter()
        .find(|o| o.name == args.object)
        .cloned()
        .ok_or_else(|| {
            format!(
                "--object = {:?}, allowed: {}",
                args.object,
                names.join(", ")
            )
        })?;
    if let Some(s) = args.seed {
        cfg.planner.seed = s;
    }
    if let Some(name) = &args.scene {
        let scenario = crate::scenarios::load(name)?;
        cfg.scene.obstacle.extend(scenario.obstacles);
    }
    if args.start_jitter {
        // the base's start pose, uniformly within +-0.2 m and +-0.3 rad, from the seed
        let mut uniform = crate::scenarios::seeded_uniform(cfg.planner.seed);
        let (dx, dy, dyaw) = (0.2 * uniform(), 0.2 * uniform(), 0.3 * uniform());
        if cfg.robot.start_q.len() >= 3 {
            cfg.robot.start_q[0] += dx;
            cfg.robot.start_q[1] += dy;
            cfg.robot.start_q[2] += dyaw;
        }
    }
    let text = toml::to_string(&cfg)
        .map_err(|e| format!("cannot write the resolved configuration: {e}"))?;
    let path = run_dir.join("config.toml");
    std::fs::write(
        &path,
        format!("# resolved by `pathwise sim door` for this run\n{text}"),
    )
    .map_err(|e| format!("cannot write {}: {e}", path.display()))?;
    // the processes read exactly this file
    let cfg = PathwiseConfig::load(Some(&path)).map_err(|e| e.to_string())?;
    Ok((cfg, path))
}

/// Runs the command; returns the exit code.
pub fn run(args: &SimDoorArgs) -> Result<i32, String> {
    if !(args.disturb_force.is_finite() && (0.0..=1000.0).contains(&args.disturb_force)) {
        return Err(format!(
            "--disturb-force = {}, allowed: 0 ..= 1000 N",
            args.disturb_force
        ));
    }
    if !(args.disturb_duration > 0.0 && args.disturb_duration <= 5.0) {
        return Err(format!(
            "--disturb-duration = {}, allowed: 0 < s <= 5",
            args.disturb_duration
        ));
    }
    if !(args.hold >= 0.0 && args.hold < args.seconds) {
        return Err(format!(
            "--hold = {}, allowed: 0 <= s < --seconds",
            args.hold
        ));
    }
    let mut opts =
        args.common
            .stack_options(&PathwiseConfig::default(), args.seconds, "sim-door")?;
    std::fs::create_dir_all(&opts.run_dir).map_err(|e| e.to_string())?;
    let (cfg, config_file) = resolve_config(args, &opts.run_dir)?;
    opts.config = Some(config_file);
    let PlannerTask {
        node,
        mut tasks,
        stats_sub,
        chain,
        controller_stats,
    } = PlannerTask::open(&cfg, &mut opts, "door-task")?;
    let push_pub =
        ipc::sole_publisher::<Disturbance>(&node, &ServiceNames::new(&opts.prefix).disturbance())
            .map_err(|e| e.to_string())?;
    let object = ObjectModel::from(&cfg.sim.object);
    let mut task = tasks.new_task(Task::MANIPULATE);
    let _ = task.set_object(&cfg.sim.object.name);
    task.object_target = object.target;
    let mut obs = DoorObserver {
        q: object.limits[0],
        max_q: object.limits[0],
        object,
        chain,
        tasks,
        task,
        status: None,
        push_pub,
        stats_sub,
        producer: ipc::new_producer_id(),
        seq: 0,
        last_publish: None,
        last_t: 0.0,
        success_at: None,
        within_since: None,
        hold: args.hold,
        done: false,
        phase: 0,
        phases: Vec::new(),
        stats: PlannerStats::default(),
        disturb: args
            .disturb
            .then_some((args.disturb_force, args.disturb_duration)),
        lost_distance: cfg.manipulation.lost_distance_m,
        disturbance: None,
        timeline: Vec::new(),
    };
    let controller = controller_args("manipulation", &controller_stats);
    let mut outcome = run_stack(&mut opts, controller, &mut obs)?;
    let o = obs;
    let controller_status = o.status.map(|st| {
        let own = if st.current.task_id == o.task.task_id {
            st.current
        } else {
            st.other
        };
        json!({"state": own.state().as_str(), "reason": own.text()})
    });
    let (q_final, success_at, phases, disturbance, stats, max_q) = (
        o.q,
        o.success_at,
        o.phases.clone(),
        o.disturbance.clone(),
        o.stats,
        o.max_q,
    );
    let object = o.object.clone();
    let timeline_path = opts.run_dir.join("timeline.csv");
    let mut csv = String::from(
        "t_s,object_q,phase,tip_to_grasp_m,tracking_error_m,grasp_err_x,grasp_err_y,grasp_err_z,grasp_err_rad,base_x,base_y,base_yaw,q3,q4,q5,q6,q7,q8,q9,q10,q11,q12\n",
    );
    for r in &o.timeline {
        let cells: Vec<String> = r.iter().map(|v| format!("{v:.4}")).collect();
        csv.push_str(&cells.join(","));
        csv.push('\n');
    }
    let _ = std::fs::write(&timeline_path, csv);
    drop(o);
    let ctl = finish(node, &controller_stats, &opts, &mut outcome);
    let t = outcome.tracker.clone().unwrap_or_default();
    let task_ok = success_at.is_some();
    let obstacles = outcome.bridge.as_ref().and_then(|b| b.obstacles.clone());
    let ok = task_ok
        && obstacles.as_ref().is_none_or(|o| o.caused_contacts() == 0)
        && crate::scenarios::no_self_contact(&cfg, &outcome)
        && t.max_velocity_ratio <= 1.0
        && outcome.tracker.is_some()
        && outcome.unexpected_exits.is_empty()
        && !outcome.timed_out
        && outcome.leftover_services.is_empty()
        && (!args.disturb || disturbance.is_some());
    let c = ctl.clone().unwrap_or_default();
    let report = crate::report::build(
        "sim door",
        ok,
        json!({"object": cfg.sim.object.name, "seed": cfg.planner.seed,
               "clock": opts.clock.as_str(), "disturb": args.disturb,
               "base_start": &cfg.robot.start_q[..cfg.robot.start_q.len().min(3)]}),
        json!({
            "kind": "manipulation",
            "object_target": object.target,
            "object_final": q_final,
            "object_error": (q_final - object.target).abs(),
            "object_max": max_q,
            "tolerance": object.tolerance,
            "time_to_success_s": success_at,
            "phases": phases.iter().map(|(t, p)| json!({"t_s": t, "phase": p})).collect::<Vec<_>>(),
            "contact_losses": stats.contact_losses,
            "controller_status": controller_status,
            "disturbance": disturbance,
            "timeline": timeline_path.display().to_string(),
            "scene": args.scene,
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
        "sim door: {} — {} at {:.3} (target {:.2} +- {:.2}){} in {:.1} s simulated ({:.1} s wall); planner {} p50 {:.2} ms ({:.0} Hz); max velocity ratio {:.2}; report {}",
        if ok { "OK" } else { "FAILED" },
        cfg.sim.object.name,
        q_final,
        object.target,
        object.tolerance,
        success_at.map(|s| format!(", success at {s:.1} s")).unwrap_or_default(),
        outcome.sim_seconds,
        outcome.wall_seconds,
        c.model,
        c.iteration_ms[0],
        c.rate_hz_p50,
        t.max_velocity_ratio,
        path.display()
    );
    Ok(if ok { 0 } else { 1 })
}
