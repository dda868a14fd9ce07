//! Every `sim` run's recording: an MCAP file (`recording.mcap` next to the logs) that Foxglove
//! opens, with what the launcher sees of the stack — robot and object state, the plans (whole
//! optimal sequences), the tracker's commands, the planner's statistics (costs, phase, rate)
//! and the tracker's — as JSON messages with JSON schemas. `pathwise replay FILE` summarises
//! one without Foxglove.
//!
//! The launcher samples the newest message of each service on every pass of its loop, so a
//! recording holds what it saw, not every 1 kHz message (the report says how many), and keeps
//! at most one message per channel per [`MIN_INTERVAL_NS`] of the clock: states and commands
//! at 200 Hz, plans at 20 Hz (a whole sequence is kilobytes of JSON, and the planner publishes
//! up to 200 per second), statistics as they come. A 10 s drawer run is about 6 MB.

use pathwise_shared::{Command, Plan, PlannerStats, RobotState, TrackerStats, MAX_DOF};
use serde_json::{json, Value};
use std::collections::BTreeMap;
use std::fs::File;
use std::io::BufWriter;
use std::path::{Path, PathBuf};

/// Topics of a recording, with their JSON schemas' titles.
pub const TOPICS: [(&str, &str); 5] = [
    ("/robot_state", "pathwise.RobotState"),
    ("/plan", "pathwise.Plan"),
    ("/command", "pathwise.Command"),
    ("/planner_stats", "pathwise.PlannerStats"),
    ("/tracker_stats", "pathwise.TrackerStats"),
];

/// Shortest clock time between two recorded messages of each topic of [`TOPICS`] (ns).
pub const MIN_INTERVAL_NS: [i64; 5] = [5_000_000, 50_000_000, 5_000_000, 0, 0];

/// An MCAP file being written.
pub struct Recording {
    writer: mcap::Writer<BufWriter<File>>,
    channels: [u16; 5],
    sequence: u32,
    path: PathBuf,
    last_ns: [Option<i64>; 5],
}

fn dof(n: u32) -> usize {
    (n as usize).min(MAX_DOF)
}

fn numbers(title: &str, fields: &[(&str, &str)]) -> Value {
    let props: serde_json::Map<String, Value> = fields
        .iter()
        .map(|(name, kind)| {
            let schema = match *kind {
                "array" => json!({"type": "array", "items": {"type": "number"}}),
                "matrix" => json!({"type": "array", "items": {"type": "array", "items": {"type": "number"}}}),
                k => json!({"type": k}),
            };
            (name.to_string(), schema)
        })
        .collect();
    json!({"title": title, "type": "object", "properties": props})
}

fn schema(topic: &str) -> Value {
    let t = TOPICS
        .iter()
        .find(|t| t.0 == topic)
        .expect("a known topic")
        .1;
    match topic {
        "/robot_state" => numbers(
            t,
            &[
                ("stamp_ns", "integer"),
                ("seq", "integer"),
                ("q", "array"),
                ("qdot", "array"),
                ("effort", "array"),
                ("object_q", "number"),
                ("object_qdot", "number"),
                ("watchdog_stop", "boolean"),
            ],
        ),
        "/plan" => numbers(
            t,
            &[
                ("stamp_ns", "integer"),
                ("producer", "integer"),
                ("seq", "integer"),
                ("t0_ns", "integer"),
                ("dt_ns", "integer"),
                ("u", "matrix"),
            ],
        ),
        "/command" => numbers(
            t,
            &[
                ("stamp_ns", "integer"),
                ("velocity", "array"),
                ("effort", "array"),
                ("safe_stop", "boolean"),
                ("plan_stamp_ns", "integer"),
            ],
        ),
        "/planner_stats" => numbers(
            t,
            &[
                ("stamp_ns", "integer"),
                ("iterations", "integer"),
                ("iteration_ms", "number"),
                ("cost_min", "number"),
                ("cost_nominal", "number"),
                ("stage_us", "array"),
                ("phase", "integer"),
                ("contact_losses", "integer"),
                ("tracking_error_m", "number"),
            ],
        ),
        _ => numbers(
            t,
            &[
                ("clock_ns", "integer"),
                ("ticks", "integer"),
                ("overruns", "integer"),
                ("rejected_plans", "integer"),
                ("safe_stops", "integer"),
                ("lateness_us", "array"),
                ("plan_age_ms", "array"),
                ("in_safe_stop", "boolean"),
            ],
        ),
    }
}

impl Recording {
    /// Creates `path`.
    pub fn create(path: &Path) -> Result<Self, String> {
        let err = |e: &dyn std::fmt::Display| format!("recording {}: {e}", path.display());
        let file = File::create(path).map_err(|e| err(&e))?;
        let mut writer = mcap::Writer::new(BufWriter::new(file)).map_err(|e| err(&e))?;
        let mut channels = [0u16; 5];
        for (i, (topic, title)) in TOPICS.iter().enumerate() {
            let s = serde_json::to_vec(&schema(topic)).expect("serialises");
            let id = writer
                .add_schema(title, "jsonschema", &s)
                .map_err(|e| err(&e))?;
            channels[i] = writer
                .add_channel(id, topic, "json", &BTreeMap::new())
                .map_err(|e| err(&e))?;
        }
        Ok(Self {
            writer,
            channels,
            sequence: 0,
            last_ns: [None; 5],
            path: path.to_path_buf(),
        })
    }

    fn write(&mut self, channel: usize, t_ns: i64, v: &Value) {
        self.sequence += 1;
        let header = mcap::records::MessageHeader {
            channel_id: self.channels[channel],
            sequence: self.sequence,
            log_time: t_ns.max(0) as u64,
            publish_time: t_ns.max(0) as u64,
        };
        let data = serde_json::to_vec(v).expect("serialises");
        // a full disk ends the recording, not the run; finish() reports it
        let _ = self.writer.write_to_known_channel(&header, &data);
    }

    /// A state sample.
    pub fn state(&mut self, s: &RobotState) {
        if !self.due(0, s.header.stamp_ns) {
            return;
        }
        let n = dof(s.n_dof);
        let v = json!({"stamp_ns": s.header.stamp_ns, "seq": s.header.seq,
            "q": &s.q[..n], "qdot": &s.qdot[..n], "effort": &s.effort[..n],
            "object_q": s.object_q[0], "object_qdot": s.object_qdot[0],
            "watchdog_stop": s.watchdog_stop != 0});
        self.write(0, s.header.stamp_ns, &v);
    }

    /// True when channel `c` takes a message stamped `t` (see [`MIN_INTERVAL_NS`]).
    fn due(&mut self, c: usize, t: i64) -> bool {
        if self.last_ns[c].is_some_and(|l| t >= l && t - l < MIN_INTERVAL_NS[c]) {
            return false;
        }
        self.last_ns[c] = Some(t);
        true
    }

    /// A plan, with its whole input sequence.
    pub fn plan(&mut self, p: &Plan) {
        if !self.due(1, p.header.stamp_ns) {
            return;
        }
        let (n, k) = (dof(p.n_dof), (p.n_knots as usize).min(p.u.len()));
        let u: Vec<&[f64]> = p.u[..k].iter().map(|row| &row[..n]).collect();
        let v = json!({"stamp_ns": p.header.stamp_ns, "producer": p.header.producer_id,
            "seq": p.header.seq, "t0_ns": p.t0_ns, "dt_ns": p.dt_ns, "u": u});
        self.write(1, p.header.stamp_ns, &v);
    }

    /// A tracker command.
    pub fn command(&mut self, c: &Command) {
        if !self.due(2, c.header.stamp_ns) {
            return;
        }
        let n = dof(c.n_dof);
        let v = json!({"stamp_ns": c.header.stamp_ns, "velocity": &c.velocity[..n],
            "effort": &c.effort[..n], "safe_stop": c.safe_stop != 0,
            "plan_stamp_ns": c.plan_stamp_ns});
        self.write(2, c.header.stamp_ns, &v);
    }

    /// The planner's statistics of one iteration.
    pub fn planner_stats(&mut self, s: &PlannerStats) {
        let v = json!({"stamp_ns": s.header.stamp_ns, "iterations": s.iterations,
            "iteration_ms": s.iteration_ms, "cost_min": s.cost_min,
            "cost_nominal": s.cost_nominal, "stage_us": s.stage_us, "phase": s.phase,
            "contact_losses": s.contact_losses, "tracking_error_m": s.tracking_error_m});
        self.write(3, s.header.stamp_ns, &v);
    }

    /// The tracker's statistics.
    pub fn tracker_stats(&mut self, s: &TrackerStats) {
        let v = json!({"clock_ns": s.clock_ns, "ticks": s.ticks, "overruns": s.overruns,
            "rejected_plans": s.rejected_plans, "safe_stops": s.safe_stops,
            "lateness_us": s.lateness_us, "plan_age_ms": s.plan_age_ms,
            "in_safe_stop": s.in_safe_stop != 0});
        self.write(4, s.clock_ns, &v);
    }

    /// Writes the summary and closes the file; returns its path and message count.
    pub fn finish(mut self) -> Result<(PathBuf, u32), String> {
        self.writer
            .finish()
            .map_err(|e| format!("recording {}: {e}", self.path.display()))?;
        Ok((self.path, self.sequence))
    }
}

/// What `pathwise replay` prints: per topic the message count, the time span, and the newest
/// message.
pub fn summarise(path: &Path) -> Result<Value, String> {
    let bytes = std::fs::read(path).map_err(|e| format!("{}: {e}", path.display()))?;
    let stream = mcap::MessageStream::new(&bytes)
        .map_err(|e| format!("{}: not a readable MCAP file: {e}", path.display()))?;
    let mut topics: BTreeMap<String, (u64, u64, u64, Value)> = BTreeMap::new();
    for m in stream {
        let m = m.map_err(|e| format!("{}: not a readable MCAP file: {e}", path.display()))?;
        let v: Value = serde_json::from_slice(&m.data).map_err(|e| {
            format!(
                "{}: a message on {} is not JSON: {e}",
                path.display(),
                m.channel.topic
            )
        })?;
        let e = topics
            .entry(m.channel.topic.clone())
            .or_insert((0, u64::MAX, 0, Value::Null));
        e.0 += 1;
        e.1 = e.1.min(m.log_time);
        e.2 = e.2.max(m.log_time);
        e.3 = v;
    }
    Ok(json!({
        "file": path.display().to_string(),
        "topics": topics.iter().map(|(t, (count, first, last, newest))| (t.clone(), json!({
            "messages": count,
            "first_s": *first as f64 * 1e-9,
            "last_s": *last as f64 * 1e-9,
            "rate_hz": if last > first { (*count as f64 - 1.0) / ((last - first) as f64 * 1e-9) } else { 0.0 },
            "newest": newest,
        }))).collect::<serde_json::Map<String, Value>>(),
    }))
}
