use super::Header;
use iceoryx2::prelude::ZeroCopySend;

/// Cumulative statistics of the 1 kHz tracker, published about 10 times a second by its
/// non-real-time reporter thread (never from the loop itself).
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Default, ZeroCopySend)]
#[type_name("pathwise::TrackerStats::v2")]
pub struct TrackerStats {
    /// Producer, sequence number and the clock time of the report.
    pub header: Header,
    /// Ticks executed so far.
    pub ticks: u64,
    /// Ticks that started more than one period late.
    pub overruns: u64,
    /// Plans rejected by validation.
    pub rejected_plans: u64,
    /// Transitions into the safe-stop ramp (stale plan or stale state).
    pub safe_stops: u64,
    /// Latest clock time seen by the tracker (ns).
    pub clock_ns: i64,
    /// Wake-up lateness percentiles (us): p50, p99, p99.9, max.
    pub lateness_us: [f64; 4],
    /// Compute time per tick (us): p50, p99, p99.9, max.
    pub compute_us: [f64; 4],
    /// Age of the plan in use at each tick (ms): p50, p99, p99.9, max.
    pub plan_age_ms: [f64; 4],
    /// Largest |velocity command| / velocity limit over every joint and tick.
    pub max_velocity_ratio: f64,
    /// 1 when the loop runs under SCHED_FIFO.
    pub sched_fifo: u32,
    /// 1 while the tracker is in its safe-stop ramp or hold.
    pub in_safe_stop: u32,
    /// Plans rejected per reason: index 1 wrong dimension, 2 bad knot count, 3 bad time step,
    /// 4 NaN or Inf, 5 absurd value, 6 time base out of tolerance, 7 out-of-order sequence,
    /// 8 from a retired planner instance (0 unused).
    pub rejected_by_reason: [u64; 9],
    /// Process id of the tracker.
    pub pid: u32,
    /// Reserved (alignment).
    pub _reserved: u32,
    /// CLOCK_MONOTONIC time the tracker process started (ns).
    pub started_wall_ns: i64,
    /// CLOCK_MONOTONIC time of this report (ns).
    pub wall_ns: i64,
}
