//! The time series of one run, read back from its MCAP recording (see `crate::recording`):
//! what the per-run figures and the experiments plot. Times are seconds from the run's first
//! robot state, as the launcher counts a run's time (its timeline, `sim_seconds` and time to
//! success): on the simulated clock that is simulated time from the world's start, on the
//! realtime clock the messages carry the machine's monotonic clock, whose origin (the boot) is
//! no time of the run's.

use serde_json::Value;
use std::path::Path;

/// One robot state sample.
#[derive(Debug, Clone, Default)]
pub struct StateSample {
    /// Seconds from the run's first state.
    pub t: f64,
    /// Joint positions.
    pub q: Vec<f64>,
    /// Joint velocities.
    pub qdot: Vec<f64>,
    /// The object's configuration (rad or m).
    pub object_q: f64,
}

/// One planner statistics message.
#[derive(Debug, Clone, Copy, Default)]
pub struct PlannerSample {
    /// Seconds from the run's first state.
    pub t: f64,
    /// Iteration time (ms, wall).
    pub iteration_ms: f64,
    /// Lowest rollout cost of the iteration.
    pub cost_min: f64,
    /// Cost of the nominal (published) sequence.
    pub cost_nominal: f64,
    /// Task phase code (0 none, 1 approach, 2 insert, 3 manipulate).
    pub phase: u32,
    /// Iterations so far.
    pub iterations: u64,
}

/// The series of one recording.
#[derive(Debug, Clone, Default)]
pub struct RunSeries {
    /// Robot states in time order.
    pub states: Vec<StateSample>,
    /// Planner statistics in time order.
    pub planner: Vec<PlannerSample>,
}

fn numbers(v: &Value, key: &str) -> Vec<f64> {
    v[key]
        .as_array()
        .map(|a| a.iter().map(|x| x.as_f64().unwrap_or(f64::NAN)).collect())
        .unwrap_or_default()
}

impl RunSeries {
    /// Reads `path` (an MCAP recording of a `sim` run).
    pub fn read(path: &Path) -> Result<Self, String> {
        let bytes = std::fs::read(path).map_err(|e| format!("{}: {e}", path.display()))?;
        let stream = mcap::MessageStream::new(&bytes)
            .map_err(|e| format!("{}: not a readable MCAP file: {e}", path.display()))?;
        let mut messages = Vec::new();
        for m in stream {
            let m = m.map_err(|e| format!("{}: not a readable MCAP file: {e}", path.display()))?;
            let topic = m.channel.topic.as_str();
            if topic != "/robot_state" && topic != "/planner_stats" {
                continue;
            }
            let v: Value = serde_json::from_slice(&m.data).map_err(|e| {
                format!("{}: a message on {topic} is not JSON: {e}", path.display())
            })?;
            messages.push((topic == "/robot_state", v));
        }
        Ok(Self::from_messages(messages))
    }

    /// The series of a recording's `/robot_state` (`true`) and `/planner_stats` (`false`)
    /// messages, in any order, timed from the earliest state's stamp.
    pub fn from_messages(messages: impl IntoIterator<Item = (bool, Value)>) -> Self {
        let stamp = |v: &Value| v["stamp_ns"].as_i64().unwrap_or(0);
        let messages: Vec<(bool, Value)> = messages.into_iter().collect();
        let origin = messages
            .iter()
            .filter(|(state, _)| *state)
            .map(|(_, v)| stamp(v))
            .min()
            .or_else(|| messages.iter().map(|(_, v)| stamp(v)).min())
            .unwrap_or(0);
        let mut out = Self::default();
        for (state, v) in messages {
            let t = (stamp(&v) - origin) as f64 * 1e-9;
            if state {
                out.states.push(StateSample {
                    t,
                    q: numbers(&v, "q"),
                    qdot: numbers(&v, "qdot"),
                    object_q: v["object_q"].as_f64().unwrap_or(f64::NAN),
                });
            } else {
                out.planner.push(PlannerSample {
                    t,
                    iteration_ms: v["iteration_ms"].as_f64().unwrap_or(f64::NAN),
                    cost_min: v["cost_min"].as_f64().unwrap_or(f64::NAN),
                    cost_nominal: v["cost_nominal"].as_f64().unwrap_or(f64::NAN),
                    phase: v["phase"].as_u64().unwrap_or(0) as u32,
                    iterations: v["iterations"].as_u64().unwrap_or(0),
                });
            }
        }
        out.states.sort_by(|a, b| a.t.total_cmp(&b.t));
        out.planner.sort_by(|a, b| a.t.total_cmp(&b.t));
        out
    }

    /// The planner's rate over time: iterations per clock second in windows of `window_s`,
    /// as (window centre, Hz). On the simulated clock this is iterations per simulated second
    /// (the bridge's gate holds the clock for the planner); `iteration_hz` is the wall rate.
    pub fn iterations_per_clock_second(&self, window_s: f64) -> Vec<(f64, f64)> {
        let mut out = Vec::new();
        let Some(first) = self.planner.first() else {
            return out;
        };
        let mut start = first;
        for p in &self.planner {
            if p.t - start.t >= window_s {
                let n = p.iterations.saturating_sub(start.iterations) as f64;
                out.push((0.5 * (p.t + start.t), n / (p.t - start.t)));
                start = p;
            }
        }
        out
    }

    /// The planner's wall-clock rate per message: (t, 1000 / iteration_ms).
    pub fn iteration_hz(&self) -> Vec<(f64, f64)> {
        self.planner
            .iter()
            .filter(|p| p.iteration_ms > 0.0)
            .map(|p| (p.t, 1e3 / p.iteration_ms))
            .collect()
    }

    /// The nominal cost over time, averaged in windows of `window_s` (the raw series jumps
    /// with every iteration's noise).
    pub fn cost_windows(&self, window_s: f64) -> Vec<(f64, f64)> {
        let cost: Vec<(f64, f64)> = self.planner.iter().map(|p| (p.t, p.cost_nominal)).collect();
        window_means(&cost, window_s)
    }
}

/// The finite values of `points` (time order) averaged in consecutive windows of `window_s`,
/// each placed at the middle of its first and last point.
pub fn window_means(points: &[(f64, f64)], window_s: f64) -> Vec<(f64, f64)> {
    let mut out = Vec::new();
    let (mut sum, mut n, mut start, mut last) = (0.0, 0usize, None, 0.0);
    for &(t, v) in points.iter().filter(|p| p.1.is_finite()) {
        let s = *start.get_or_insert(t);
        sum += v;
        n += 1;
        last = t;
        if t - s >= window_s {
            out.push((0.5 * (s + t), sum / n as f64));
            (sum, n, start) = (0.0, 0, None);
        }
    }
    if let Some(s) = start.filter(|_| n > 0) {
        out.push((0.5 * (s + last), sum / n as f64));
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use serde_json::json;

    #[test]
    fn a_realtime_run_is_timed_from_its_first_state_not_from_the_boot() {
        // the realtime clock stamps with the machine's monotonic clock: 22430.5 s since boot
        let boot = 22_430_500_000_000_i64;
        let state = |ns: i64, object_q: f64| {
            (
                true,
                json!({"stamp_ns": boot + ns, "q": [0.0], "qdot": [0.0], "object_q": object_q}),
            )
        };
        let plan = |ns: i64| {
            (
                false,
                json!({"stamp_ns": boot + ns, "iteration_ms": 5.0, "iterations": 1}),
            )
        };
        let run =
            RunSeries::from_messages([plan(200_000_000), state(500_000_000, 0.2), state(0, 0.1)]);
        let t: Vec<f64> = run.states.iter().map(|s| s.t).collect();
        assert_eq!(t, [0.0, 0.5]);
        assert_eq!(run.states[0].object_q, 0.1);
        assert_eq!(run.iteration_hz(), [(0.2, 200.0)]);
        // the simulated clock starts at 0: its times stay simulated time
        let sim = RunSeries::from_messages([
            (true, json!({"stamp_ns": 0})),
            (false, json!({"stamp_ns": 1_500_000_000_i64})),
        ]);
        assert_eq!(sim.planner[0].t, 1.5);
    }
}
