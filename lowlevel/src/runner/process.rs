use super::counters::{rejection_code, rejection_name, LoopCounters, TrackerSummary};
use crate::tracker::{TickInput, Tracker, TrackerParams};
use pathwise_shared::clock::{monotonic_ns, sleep_until_ns, ClockMode};
use pathwise_shared::config::ConfigError;
use pathwise_shared::ipc::{self, IpcError, LatestPublisher, LatestSubscriber};
use pathwise_shared::model::ModelError;
use pathwise_shared::process::{ProcessArgs, ProcessSetup};
use pathwise_shared::services::ServiceNames;
use pathwise_shared::{Command, Header, Plan, RobotState, TrackerStats};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;
use std::time::Duration;

/// Command-line arguments of the tracker process.
#[derive(Debug, Clone, clap::Args)]
pub struct LowlevelArgs {
    /// Prefix, configuration, clock, statistics file.
    #[command(flatten)]
    pub process: ProcessArgs,
    /// Stop after this many seconds of the clock (default: run until SIGINT/SIGTERM).
    #[arg(long)]
    pub seconds: Option<f64>,
}

/// Why the tracker could not run.
#[derive(Debug, thiserror::Error)]
pub enum LowlevelError {
    /// Bad configuration (exit code 2).
    #[error(transparent)]
    Config(#[from] ConfigError),
    /// Bad robot model (exit code 2).
    #[error(transparent)]
    Model(#[from] ModelError),
    /// Shared-memory setup failed, or another tracker runs.
    #[error(transparent)]
    Ipc(#[from] IpcError),
    /// Writing the statistics failed.
    #[error("cannot write {path}: {reason}")]
    Stats {
        /// File.
        path: PathBuf,
        /// Reason.
        reason: String,
    },
}

impl LowlevelError {
    /// Process exit code: 2 for bad input, 1 otherwise.
    pub fn exit_code(&self) -> i32 {
        match self {
            Self::Config(_) | Self::Model(_) => 2,
            _ => 1,
        }
    }
}

/// Wall time without a new state after which the simulated-clock loop declares the bridge
/// lost and commands a stop. Longer than the bridge holds the clock for a slow planner (2 s,
/// `simbridge --planner-gate`): a held simulated clock is a frozen world, not a lost bridge
/// (at 50 ms every planner hiccup above that stopped the robot, 6-24 times per `sim door`).
const SIM_STATE_LOST_WALL_NS: i64 = 2_500_000_000;
/// Poll interval of the simulated-clock loop while waiting for the next state.
const SIM_POLL: Duration = Duration::from_micros(15);
/// Poll interval once no state has come for [`SIM_IDLE_AFTER_NS`] (the clock is held, e.g. by
/// the planner): polling less leaves the cores to the planner.
const SIM_IDLE_POLL: Duration = Duration::from_micros(200);
/// Wall time the simulated-clock loop waits for the plan a state names before answering it
/// without (a tracker restarted after the plan was sent never gets it).
const NAMED_PLAN_WAIT_NS: i64 = 50_000_000;
/// Wall time without a state after which the loop polls at [`SIM_IDLE_POLL`].
const SIM_IDLE_AFTER_NS: i64 = 500_000;

/// The ports and state of the tracker loop; one [`Self::cycle`] per tick.
pub struct TrackerLoop {
    tracker: Tracker,
    state_sub: LatestSubscriber<RobotState>,
    plan_sub: LatestSubscriber<Plan>,
    cmd_pub: LatestPublisher<Command>,
    counters: Arc<LoopCounters>,
    producer_id: u64,
    seq: u64,
    state: RobotState,
    have_state: bool,
    state_wall_ns: i64,
    command: Command,
    state_max_age_ns: i64,
    /// The newest plan received.
    plan: Plan,
    /// Whether [`Self::plan`] is yet to be offered to the tracker.
    plan_pending: bool,
    /// Clock time of the last accepted plan (or of the first tick, before any plan).
    last_plan_ns: Option<i64>,
    /// Publication wall time of the recent states, by sequence number (ring), to measure the
    /// end-to-end latency of the plans computed from them.
    state_wall: Box<[(u64, i64); STATE_RING]>,
    /// Publication wall time of the state the newly accepted plan was computed from, until the
    /// first command from that plan is out.
    pending_latency_from: Option<i64>,
}

/// States remembered for the end-to-end latency (2 s at 1 kHz: longer than any plan's age limit).
const STATE_RING: usize = 2048;

/// Measured joint speed (rad/s or m/s) above which a joint counts as moving for
/// [`LoopCounters::max_motion_without_plan_ns`].
const MOVING_SPEED: f64 = 0.01;

impl TrackerLoop {
    /// Opens the ports under `names`. Refuses to start when another tracker publishes.
    pub fn new(
        node: &iceoryx2::node::Node<ipc::Ipc>,
        names: &ServiceNames,
        tracker: Tracker,
        state_max_age_ns: i64,
        counters: Arc<LoopCounters>,
    ) -> Result<Self, IpcError> {
        Ok(Self {
            cmd_pub: ipc::sole_publisher(node, &names.command())?,
            state_sub: ipc::latest_subscriber(node, &names.state())?,
            plan_sub: ipc::latest_subscriber(node, &names.plan())?,
            tracker,
            counters,
            producer_id: ipc::new_producer_id(),
            seq: 0,
            state: RobotState::default(),
            have_state: false,
            state_wall_ns: 0,
            command: Command::default(),
            state_max_age_ns,
            plan: Plan::default(),
            plan_pending: false,
            last_plan_ns: None,
            state_wall: Box::new([(0, 0); STATE_RING]),
            pending_latency_from: None,
        })
    }

    /// Receives plans; the newest is kept as [`Self::plan`] until offered.
    fn receive_plans(&mut self) {
        while let Ok(Some(sample)) = self.plan_sub.receive() {
            self.plan = *sample.payload();
            self.plan_pending = true;
        }
    }

    /// Whether the plan the state in hand names (`RobotState::plan`, in plan lock-step) has
    /// come, or a newer one of its planner: none is worth waiting for then.
    fn named_plan_here(&self) -> bool {
        let (have, named) = (&self.plan.header, &self.state.plan);
        named.seq == 0
            || have == named
            || (have.producer_id == named.producer_id && have.seq > named.seq)
    }

    /// Receives plans until the one the state in hand names is here or the wall clock passes
    /// `deadline_ns`, counting a state left without it. The plan was sent before the state:
    /// it is here, or on its way from a planner the scheduler paused mid-send.
    fn wait_for_named_plan(&mut self, deadline_ns: i64) {
        self.receive_plans();
        while !self.named_plan_here() && monotonic_ns() < deadline_ns {
            std::thread::sleep(SIM_POLL);
            self.receive_plans();
        }
        if !self.named_plan_here() {
            self.counters
                .named_plans_missed
                .fetch_add(1, Ordering::Relaxed);
        }
    }

    /// Offers the newest plan received to the tracker. In plan lock-step (the simulated clock
    /// with the planner gate) only the plan the state names: the bridge publishes a state to
    /// the planner and the tracker at once and holds the clock until the plan of it is out,
    /// so that plan can reach the tracker before or after its answer to the state, as the
    /// scheduler has it; taking whichever it had, two runs of one seed would part within 0.1 s
    /// simulated (docs/real-time.md). Otherwise (the realtime clock, a hardware bridge) the
    /// newest, as it comes.
    fn take_plan(&mut self, now_ns: i64) {
        self.receive_plans();
        // a received plan's seq is never 0, so a state naming none offers none
        let named = self.state.plan_lockstep == 0 || self.plan.header == self.state.plan;
        if self.plan_pending && named {
            self.plan_pending = false;
            match self.tracker.offer_plan(&self.plan, now_ns) {
                Ok(()) => {
                    self.last_plan_ns = Some(now_ns);
                    let seq = self.plan.state_seq;
                    let (known, wall) = self.state_wall[(seq as usize) % STATE_RING];
                    self.pending_latency_from = (seq != 0 && known == seq).then_some(wall);
                }
                Err(e) => {
                    let code = rejection_code(&e);
                    self.counters.last_rejection.store(code, Ordering::Relaxed);
                    self.counters.rejections_by_reason[code as usize]
                        .fetch_add(1, Ordering::Relaxed);
                    self.counters
                        .rejected_plans
                        .store(self.tracker.rejected_plans(), Ordering::Relaxed);
                }
            }
        }
    }

    fn tick_and_publish(&mut self, now_ns: i64, state_fresh: bool) {
        let _tick = tracing::trace_span!("tick").entered();
        self.take_plan(now_ns);
        let outcome = self.tracker.tick(
            TickInput {
                now_ns,
                state: &self.state,
                state_fresh,
            },
            &mut self.command,
        );
        self.seq += 1;
        self.command.header = Header::new(self.seq, self.producer_id, now_ns);
        self.command.state_seq = self.state.header.seq;
        // A full or absent subscriber is not the loop's problem: newest-value semantics.
        let _ = self.cmd_pub.send_copy(self.command);
        if let Some(from) = self.pending_latency_from.take() {
            self.counters
                .state_to_command_us
                .record((monotonic_ns() - from) as f64 * 1e-3);
        }
        let c = &self.counters;
        c.ticks.fetch_add(1, Ordering::Relaxed);
        c.clock_ns.store(now_ns, Ordering::Relaxed);
        c.record_velocity_ratio(outcome.velocity_ratio);
        c.in_safe_stop.store(outcome.safe_stop, Ordering::Relaxed);
        c.safe_stops
            .store(self.tracker.safe_stops(), Ordering::Relaxed);
        c.world_changes
            .store(self.tracker.world_changes(), Ordering::Relaxed);
        if let Some(age) = outcome.plan_age_ns {
            c.plan_age_ms.record(age as f64 * 1e-6);
        }
        let since_plan = now_ns - *self.last_plan_ns.get_or_insert(now_ns);
        let n = self.command.n_dof as usize;
        let moving = state_fresh && self.state.qdot[..n].iter().any(|v| v.abs() > MOVING_SPEED);
        if moving {
            c.max_motion_without_plan_ns
                .fetch_max(since_plan, Ordering::Relaxed);
        }
    }

    /// One simulated-clock cycle: if a new state arrived, tick at its time stamp and answer
    /// it; otherwise wait briefly. Returns the clock time of the tick, if one ran.
    pub fn cycle_sim(&mut self) -> Option<i64> {
        let mut fresh = None;
        while let Ok(Some(sample)) = self.state_sub.receive() {
            fresh = Some(*sample.payload());
        }
        let wall = monotonic_ns();
        match fresh {
            Some(s) if !self.have_state || s.header != self.state.header => {
                self.state = s;
                self.have_state = true;
                self.state_wall_ns = wall;
                self.state_wall[(s.header.seq as usize) % STATE_RING] = (s.header.seq, s.wall_ns);
                self.counters
                    .state_ipc_us
                    .record((wall - s.wall_ns) as f64 * 1e-3);
                let now = s.header.stamp_ns;
                if s.plan_lockstep != 0 {
                    self.wait_for_named_plan(wall + NAMED_PLAN_WAIT_NS);
                }
                self.tick_and_publish(now, true);
                let done = monotonic_ns();
                self.counters.compute_us.record((done - wall) as f64 * 1e-3);
                self.counters
                    .lateness_us
                    .record((done - s.wall_ns) as f64 * 1e-3);
                Some(now)
            }
            _ => {
                if self.have_state && wall - self.state_wall_ns > SIM_STATE_LOST_WALL_NS {
                    // the bridge is gone: command a stop (at the last known time)
                    let now = self.state.header.stamp_ns;
                    self.tick_and_publish(now, false);
                    self.state_wall_ns = wall;
                }
                let idle = self.have_state && wall - self.state_wall_ns > SIM_IDLE_AFTER_NS;
                std::thread::sleep(if idle { SIM_IDLE_POLL } else { SIM_POLL });
                None
            }
        }
    }

    /// One realtime cycle at wall time `now_ns` (CLOCK_MONOTONIC, the bridge's stamps too).
    pub fn cycle_realtime(&mut self, now_ns: i64) {
        while let Ok(Some(sample)) = self.state_sub.receive() {
            let s = *sample.payload();
            self.counters
                .state_ipc_us
                .record((now_ns - s.wall_ns).max(0) as f64 * 1e-3);
            self.state_wall[(s.header.seq as usize) % STATE_RING] = (s.header.seq, s.wall_ns);
            self.state = s;
            self.have_state = true;
        }
        let fresh = self.have_state && now_ns - self.state.header.stamp_ns <= self.state_max_age_ns;
        self.tick_and_publish(now_ns, fresh);
    }
}

/// Runs the tracker until SIGINT/SIGTERM (or `--seconds` of the clock).
pub fn run(args: &LowlevelArgs) -> Result<TrackerSummary, LowlevelError> {
    let ProcessSetup {
        config: cfg,
        file,
        clock,
        names,
    } = args.process.setup()?;
    let desc = cfg.robot_description()?;
    let chain = cfg.robot_chain(&desc)?;
    let params = TrackerParams::from_config(&cfg, &chain, &file)?;
    let node = ipc::node("lowlevel")?;
    let counters = Arc::new(LoopCounters::default());
    let state_max_age_ns = (cfg.tracker.state_max_age_s * 1e9) as i64;
    let mut lp = TrackerLoop::new(
        &node,
        &names,
        Tracker::new(params),
        state_max_age_ns,
        Arc::clone(&counters),
    )?;
    let stop = pathwise_shared::rt::termination_flag();
    let reporter = spawn_reporter(names.clone(), Arc::clone(&counters), Arc::clone(&stop));
    let grant = pathwise_shared::rt::make_realtime(
        if clock == ClockMode::Realtime {
            cfg.tracker.rt_priority
        } else {
            0
        },
        if clock == ClockMode::Realtime {
            cfg.tracker.core
        } else {
            None
        },
    );
    counters.sched_fifo.store(grant.fifo, Ordering::Relaxed);
    tracing::info!(
        "lowlevel: tracking {} joints at {} Hz on the {} clock (prefix '{}')",
        chain.dof(),
        cfg.tracker.rate_hz,
        clock.as_str(),
        args.process.prefix
    );
    let limit_ns = args.seconds.map(|s| (s * 1e9) as i64);
    match clock {
        ClockMode::Sim => {
            let mut first: Option<i64> = None;
            while !stop.load(Ordering::Relaxed) {
                if let Some(now) = lp.cycle_sim() {
                    let t0 = *first.get_or_insert(now);
                    if limit_ns.is_some_and(|l| now - t0 >= l) {
                        break;
                    }
                }
            }
        }
        ClockMode::Realtime => {
            let period = (1e9 / cfg.tracker.rate_hz) as i64;
            let start = monotonic_ns();
            let mut next = start + period;
            while !stop.load(Ordering::Relaxed) {
                sleep_until_ns(next);
                let wake = monotonic_ns();
                counters.lateness_us.record((wake - next) as f64 * 1e-3);
                lp.cycle_realtime(wake);
                let done = monotonic_ns();
                counters.compute_us.record((done - wake) as f64 * 1e-3);
                next += period;
                if done > next {
                    // skip the missed slots instead of bursting to catch up
                    let missed = (done - next) / period + 1;
                    counters
                        .overruns
                        .fetch_add(missed as u64, Ordering::Relaxed);
                    next += missed * period;
                }
                if limit_ns.is_some_and(|l| wake - start >= l) {
                    break;
                }
            }
        }
    }
    stop.store(true, Ordering::Relaxed);
    let _ = reporter.join();
    let summary = counters.summary_with_histogram(clock.as_str());
    if let Some(p) = &args.process.stats {
        write_json(p, &summary)?;
    }
    tracing::info!(
        "lowlevel: {} ticks, lateness p99 {:.1} us, {} rejected plans, {} safe stops",
        summary.ticks,
        summary.lateness_us.p99,
        summary.rejected_plans,
        summary.safe_stops
    );
    Ok(summary)
}

fn write_json(path: &Path, summary: &TrackerSummary) -> Result<(), LowlevelError> {
    let text = serde_json::to_string_pretty(summary).expect("summary serialises");
    std::fs::write(path, text).map_err(|e| LowlevelError::Stats {
        path: path.to_path_buf(),
        reason: e.to_string(),
    })
}

/// The non-real-time reporter: publishes [`TrackerStats`] about 10 times a second and logs
/// rejected plans once per burst.
fn spawn_reporter(
    names: ServiceNames,
    counters: Arc<LoopCounters>,
    stop: Arc<AtomicBool>,
) -> std::thread::JoinHandle<()> {
    // the loop starts only once the reporter's node exists: a process killed while creating
    // an iceoryx2 node leaves files behind that no cleanup can attribute to a dead process
    let (ready_tx, ready_rx) = std::sync::mpsc::channel();
    let handle = std::thread::Builder::new()
        .name("lowlevel-report".into())
        .spawn(move || {
            let publisher = ipc::node("lowlevel-report").and_then(|node| {
                ipc::sole_publisher::<TrackerStats>(&node, &names.tracker_stats())
                    .map(|p| (node, p))
            });
            let _ = ready_tx.send(());
            if let Err(e) = &publisher {
                tracing::warn!("lowlevel: no statistics service: {e}");
            }
            let id = ipc::new_producer_id();
            // systemd (Type=notify): READY once the loop has ticked on a state, WATCHDOG only
            // while its tick counter advances; the 1 kHz loop itself does no I/O
            let mut notifier = pathwise_shared::sd_notify::Notifier::from_env();
            let mut last_ticks = 0;
            let mut seq = 0;
            let mut logged_rejections = 0;
            let mut in_burst = false;
            while !stop.load(Ordering::Relaxed) {
                std::thread::sleep(Duration::from_millis(100));
                let s = counters.summary("");
                if s.ticks > last_ticks {
                    // ready only once a state from the bridge came in (on the realtime clock
                    // the loop ticks, commanding zero, before that)
                    if counters.state_ipc_us.count() > 0 {
                        notifier.ready("tracking");
                    }
                    notifier.watchdog();
                    last_ticks = s.ticks;
                }
                if s.rejected_plans > logged_rejections {
                    if !in_burst {
                        tracing::warn!(
                            "lowlevel: rejecting plans ({}), never actuated",
                            rejection_name(counters.last_rejection.load(Ordering::Relaxed))
                        );
                        in_burst = true;
                    }
                } else if in_burst {
                    tracing::warn!(
                        "lowlevel: plan rejections stopped; {} rejected in all",
                        s.rejected_plans
                    );
                    in_burst = false;
                }
                logged_rejections = s.rejected_plans;
                if let Ok((_, p)) = &publisher {
                    seq += 1;
                    let clock = counters.clock_ns.load(Ordering::Relaxed);
                    let _ = p.send_copy(TrackerStats {
                        header: Header::new(seq, id, clock),
                        ticks: s.ticks,
                        overruns: s.overruns,
                        rejected_plans: s.rejected_plans,
                        safe_stops: s.safe_stops,
                        clock_ns: clock,
                        lateness_us: [
                            s.lateness_us.p50,
                            s.lateness_us.p99,
                            s.lateness_us.p999,
                            s.lateness_us.max,
                        ],
                        compute_us: [
                            s.compute_us.p50,
                            s.compute_us.p99,
                            s.compute_us.p999,
                            s.compute_us.max,
                        ],
                        plan_age_ms: [
                            s.plan_age_ms.p50,
                            s.plan_age_ms.p99,
                            s.plan_age_ms.p999,
                            s.plan_age_ms.max,
                        ],
                        max_velocity_ratio: s.max_velocity_ratio,
                        sched_fifo: u32::from(counters.sched_fifo.load(Ordering::Relaxed)),
                        in_safe_stop: u32::from(counters.in_safe_stop.load(Ordering::Relaxed)),
                        rejected_by_reason: std::array::from_fn(|i| {
                            counters.rejections_by_reason[i].load(Ordering::Relaxed)
                        }),
                        pid: std::process::id(),
                        _reserved: 0,
                        started_wall_ns: pathwise_shared::clock::process_started_ns(),
                        wall_ns: pathwise_shared::clock::monotonic_ns(),
                    });
                }
            }
        })
        .expect("spawn reporter thread");
    let _ = ready_rx.recv();
    handle
}
