use pathwise_shared::histogram::AtomicHistogram;
use serde::Serialize;
use std::sync::atomic::{AtomicBool, AtomicI64, AtomicU32, AtomicU64, Ordering};

/// Statistics the real-time loop writes (relaxed atomics, preallocated histograms) and the
/// reporter thread reads. Owned by the caller of the loop, as rapier's `Counters`.
pub struct LoopCounters {
    /// Wake-up lateness (realtime clock) or state-to-command latency (simulated clock), us.
    pub lateness_us: AtomicHistogram,
    /// Work per tick, us.
    pub compute_us: AtomicHistogram,
    /// Age of the plan in use, ms.
    pub plan_age_ms: AtomicHistogram,
    /// State one-way IPC latency (publication to reception), us.
    pub state_ipc_us: AtomicHistogram,
    /// End-to-end latency (us of wall time): from the bridge's publication of a state to the
    /// first command sent from a plan the planner computed from that state (state -> planner
    /// -> plan -> tracker -> command), recorded once per accepted plan.
    pub state_to_command_us: AtomicHistogram,
    /// Ticks executed.
    pub ticks: AtomicU64,
    /// Ticks started more than one period late (realtime clock).
    pub overruns: AtomicU64,
    /// Plans rejected by the gate.
    pub rejected_plans: AtomicU64,
    /// Discriminant of the latest rejection (see [`rejection_name`]).
    pub last_rejection: AtomicU32,
    /// Entries into safe stop.
    pub safe_stops: AtomicU64,
    /// New worlds seen: states from a new bridge instance.
    pub world_changes: AtomicU64,
    /// Latest clock time (ns).
    pub clock_ns: AtomicI64,
    /// Largest velocity ratio, as f64 bits.
    pub max_velocity_ratio_bits: AtomicU64,
    /// Currently in safe stop.
    pub in_safe_stop: AtomicBool,
    /// Running under SCHED_FIFO.
    pub sched_fifo: AtomicBool,
    /// Longest clock time (ns) any joint moved (measured) since the last accepted plan.
    pub max_motion_without_plan_ns: AtomicI64,
    /// Rejected plans per reason, indexed by [`rejection_code`].
    pub rejections_by_reason: [AtomicU64; REJECTION_REASONS],
    /// States of plan lock-step answered without the plan they name, which did not come in
    /// time (a tracker restarted after it was sent).
    pub named_plans_missed: AtomicU64,
}

/// Number of rejection discriminants (0 = none, 1..=8 the reasons of [`rejection_name`]).
pub const REJECTION_REASONS: usize = 9;

impl Default for LoopCounters {
    fn default() -> Self {
        Self {
            lateness_us: AtomicHistogram::new(1.0, 20_000),
            compute_us: AtomicHistogram::new(0.25, 8_000),
            plan_age_ms: AtomicHistogram::new(0.5, 10_000),
            state_ipc_us: AtomicHistogram::new(0.5, 20_000),
            state_to_command_us: AtomicHistogram::new(10.0, 20_000),
            ticks: AtomicU64::new(0),
            overruns: AtomicU64::new(0),
            rejected_plans: AtomicU64::new(0),
            last_rejection: AtomicU32::new(0),
            safe_stops: AtomicU64::new(0),
            world_changes: AtomicU64::new(0),
            named_plans_missed: AtomicU64::new(0),
            clock_ns: AtomicI64::new(0),
            max_velocity_ratio_bits: AtomicU64::new(0f64.to_bits()),
            in_safe_stop: AtomicBool::new(true),
            sched_fifo: AtomicBool::new(false),
            max_motion_without_plan_ns: AtomicI64::new(0),
            rejections_by_reason: Default::default(),
        }
    }
}

/// Percentiles as written to reports.
#[derive(Debug, Clone, Copy, Serialize, serde::Deserialize, PartialEq, Default)]
pub struct Percentiles {
    /// Median.
    pub p50: f64,
    /// 99th percentile.
    pub p99: f64,
    /// 99.9th percentile.
    pub p999: f64,
    /// Maximum.
    pub max: f64,
}

impl From<[f64; 4]> for Percentiles {
    fn from(s: [f64; 4]) -> Self {
        Self {
            p50: s[0],
            p99: s[1],
            p999: s[2],
            max: s[3],
        }
    }
}

/// The tracker's final statistics, written as JSON at exit (`--stats PATH`).
#[derive(Debug, Clone, Serialize, serde::Deserialize, PartialEq, Default)]
pub struct TrackerSummary {
    /// Ticks executed.
    pub ticks: u64,
    /// `"fifo"` or `"other"`.
    pub sched: String,
    /// Clock mode.
    pub clock: String,
    /// Lateness (us): wake-up lateness on the realtime clock, state-to-command latency on the
    /// simulated clock.
    pub lateness_us: Percentiles,
    /// Compute time per tick (us).
    pub compute_us: Percentiles,
    /// Ticks started more than one period late.
    pub overruns: u64,
    /// Plan age at use (ms).
    pub plan_age_ms: Percentiles,
    /// Plans rejected.
    pub rejected_plans: u64,
    /// Entries into safe stop.
    pub safe_stops: u64,
    /// New worlds seen: states from a new bridge instance, after which no older plan is
    /// acted on.
    #[serde(default)]
    pub world_changes: u64,
    /// Simulated clock in plan lock-step: states answered without the plan they name (it did
    /// not come within 50 ms of wall time).
    #[serde(default)]
    pub named_plans_missed: u64,
    /// Largest |command| / limit.
    pub max_velocity_ratio: f64,
    /// State IPC latency (us).
    pub state_to_lowlevel_us: Percentiles,
    /// End-to-end latency (us, wall time): state published -> planner -> plan -> tracker ->
    /// first command from that plan, once per accepted plan computed from a known state.
    #[serde(default)]
    pub state_to_command_us: Percentiles,
    /// Longest time (ms of the clock) any joint moved, measured, since the last accepted plan:
    /// how long the robot ran on an old plan or on the stop ramp after the planner went away.
    #[serde(default)]
    pub max_motion_without_plan_ms: f64,
    /// Rejected plans per reason (name of [`rejection_name`] -> count; reasons never seen
    /// left out).
    #[serde(default)]
    pub rejections: std::collections::BTreeMap<String, u64>,
    /// The lateness histogram: non-empty 10 us bins as [low us, high us, ticks]; the last
    /// bin holds everything beyond 20 ms and ends at the maximum.
    #[serde(default)]
    pub lateness_histogram_us: Vec<[f64; 3]>,
}

impl LoopCounters {
    /// Raises the recorded maximum velocity ratio.
    pub fn record_velocity_ratio(&self, r: f64) {
        let mut cur = self.max_velocity_ratio_bits.load(Ordering::Relaxed);
        while r > f64::from_bits(cur) {
            match self.max_velocity_ratio_bits.compare_exchange_weak(
                cur,
                r.to_bits(),
                Ordering::Relaxed,
                Ordering::Relaxed,
            ) {
                Ok(_) => break,
                Err(c) => cur = c,
            }
        }
    }

    /// A snapshot for the reporter thread's watchdog and statistics (every 100 ms): without
    /// the lateness histogram, a scan of every bin it does not need.
    pub fn summary(&self, clock: &str) -> TrackerSummary {
        TrackerSummary {
            ticks: self.ticks.load(Ordering::Relaxed),
            sched: if self.sched_fifo.load(Ordering::Relaxed) {
                "fifo".into()
            } else {
                "other".into()
            },
            clock: clock.into(),
            lateness_us: self.lateness_us.summary().into(),
            compute_us: self.compute_us.summary().into(),
            overruns: self.overruns.load(Ordering::Relaxed),
            plan_age_ms: self.plan_age_ms.summary().into(),
            rejected_plans: self.rejected_plans.load(Ordering::Relaxed),
            safe_stops: self.safe_stops.load(Ordering::Relaxed),
            world_changes: self.world_changes.load(Ordering::Relaxed),
            named_plans_missed: self.named_plans_missed.load(Ordering::Relaxed),
            max_velocity_ratio: f64::from_bits(
                self.max_velocity_ratio_bits.load(Ordering::Relaxed),
            ),
            state_to_lowlevel_us: self.state_ipc_us.summary().into(),
            state_to_command_us: self.state_to_command_us.summary().into(),
            max_motion_without_plan_ms: self.max_motion_without_plan_ns.load(Ordering::Relaxed)
                as f64
                * 1e-6,
            rejections: self
                .rejections_by_reason
                .iter()
                .enumerate()
                .filter_map(|(code, n)| {
                    let n = n.load(Ordering::Relaxed);
                    (n > 0).then(|| (rejection_name(code as u32).to_string(), n))
                })
                .collect(),
            lateness_histogram_us: Vec::new(),
        }
    }

    /// [`Self::summary`] with the lateness histogram, for the run report at exit.
    pub fn summary_with_histogram(&self, clock: &str) -> TrackerSummary {
        TrackerSummary {
            lateness_histogram_us: self
                .lateness_us
                .bins(10)
                .into_iter()
                .map(|(lo, hi, n)| [lo, hi, n as f64])
                .collect(),
            ..self.summary(clock)
        }
    }
}

/// Human name of a rejection discriminant stored in [`LoopCounters::last_rejection`].
pub fn rejection_name(code: u32) -> &'static str {
    match code {
        1 => "wrong dimension",
        2 => "bad knot count",
        3 => "bad time step",
        4 => "NaN or Inf",
        5 => "absurd value",
        6 => "time base out of tolerance",
        7 => "duplicate or out-of-order sequence",
        8 => "from a retired planner instance",
        _ => "none",
    }
}

/// Discriminant of a rejection for [`LoopCounters::last_rejection`].
pub fn rejection_code(r: &pathwise_shared::messages::PlanRejection) -> u32 {
    use pathwise_shared::messages::PlanRejection::*;
    match r {
        WrongDimension { .. } => 1,
        BadKnotCount(_) => 2,
        BadTimeStep(_) => 3,
        NonFinite { .. } => 4,
        Absurd { .. } => 5,
        TimeBase { .. } => 6,
        OutOfOrder { .. } => 7,
        RetiredProducer => 8,
    }
}
