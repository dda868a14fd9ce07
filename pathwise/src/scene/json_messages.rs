//! The stack's own messages as JSON with JSON schemas, on the recording's and the live
//! server's channels: robot and object state, the plans (whole optimal sequences), the
//! tracker's commands, the planner's statistics (costs, phase, rate) and the tracker's.
//! Foxglove decodes them (plots, raw messages); `pathwise replay` and `pathwise plot` read
//! them back.

use pathwise_shared::{Command, Plan, PlannerStats, RobotState, TrackerStats, MAX_DOF};
use serde_json::{json, Value};

/// Topics of the JSON channels, with their JSON schemas' titles.
pub const JSON_TOPICS: [(&str, &str); 5] = [
    ("/robot_state", "pathwise.RobotState"),
    ("/plan", "pathwise.Plan"),
    ("/command", "pathwise.Command"),
    ("/planner_stats", "pathwise.PlannerStats"),
    ("/tracker_stats", "pathwise.TrackerStats"),
];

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

/// The JSON schema of `topic` (one of [`JSON_TOPICS`]).
pub fn schema(topic: &str) -> Value {
    let t = JSON_TOPICS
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

/// A state as JSON.
pub fn state_json(s: &RobotState) -> Value {
    let n = dof(s.n_dof);
    json!({"stamp_ns": s.header.stamp_ns, "seq": s.header.seq,
        "q": &s.q[..n], "qdot": &s.qdot[..n], "effort": &s.effort[..n],
        "object_q": s.object_q[0], "object_qdot": s.object_qdot[0],
        "watchdog_stop": s.watchdog_stop != 0})
}

/// A plan, with its whole input sequence, as JSON.
pub fn plan_json(p: &Plan) -> Value {
    let (n, k) = (dof(p.n_dof), (p.n_knots as usize).min(p.u.len()));
    let u: Vec<&[f64]> = p.u[..k].iter().map(|row| &row[..n]).collect();
    json!({"stamp_ns": p.header.stamp_ns, "producer": p.header.producer_id,
        "seq": p.header.seq, "t0_ns": p.t0_ns, "dt_ns": p.dt_ns, "u": u})
}

/// A tracker command as JSON.
pub fn command_json(c: &Command) -> Value {
    let n = dof(c.n_dof);
    json!({"stamp_ns": c.header.stamp_ns, "velocity": &c.velocity[..n],
        "effort": &c.effort[..n], "safe_stop": c.safe_stop != 0,
        "plan_stamp_ns": c.plan_stamp_ns})
}

/// The planner's statistics of one iteration as JSON.
pub fn planner_stats_json(s: &PlannerStats) -> Value {
    json!({"stamp_ns": s.header.stamp_ns, "iterations": s.iterations,
        "iteration_ms": s.iteration_ms, "cost_min": s.cost_min,
        "cost_nominal": s.cost_nominal, "stage_us": s.stage_us, "phase": s.phase,
        "contact_losses": s.contact_losses, "tracking_error_m": s.tracking_error_m})
}

/// The tracker's statistics as JSON.
pub fn tracker_stats_json(s: &TrackerStats) -> Value {
    json!({"clock_ns": s.clock_ns, "ticks": s.ticks, "overruns": s.overruns,
        "rejected_plans": s.rejected_plans, "safe_stops": s.safe_stops,
        "lateness_us": s.lateness_us, "plan_age_ms": s.plan_age_ms,
        "in_safe_stop": s.in_safe_stop != 0})
}
