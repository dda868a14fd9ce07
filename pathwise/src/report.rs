//! The run report (DESIGN.md section 7): the keys every tool and CI reads, plus whatever a
//! command adds.

use crate::stack::StackOutcome;
use serde_json::{json, Value};
use std::path::Path;

/// The report's common part; `task` and `planner` are the command's own.
pub fn build(
    command: &str,
    success: bool,
    scenario: Value,
    task: Value,
    planner: Value,
    o: &StackOutcome,
    run_dir: &Path,
) -> Value {
    let plots = match crate::plots::render_run_dir(
        run_dir,
        o.config.as_deref(),
        task["object_target"].as_f64(),
        o.tracker.as_ref(),
    ) {
        Ok(paths) => json!(paths
            .iter()
            .map(|p| p.display().to_string())
            .collect::<Vec<_>>()),
        Err(e) => {
            tracing::warn!("plots: {e}");
            json!({ "error": e })
        }
    };
    let t = o.tracker.clone().unwrap_or_default();
    let b = o.bridge.clone().unwrap_or_default();
    let logs: Vec<String> = o
        .roles
        .iter()
        .map(|r| run_dir.join(format!("{}.log", r.0)).display().to_string())
        .collect();
    json!({
        "command": command,
        "success": success,
        "sim_seconds": o.sim_seconds,
        "wall_seconds": o.wall_seconds,
        "scenario": scenario,
        "task": task,
        "planner": planner,
        "lowlevel": {
            "ticks": t.ticks,
            "sched": t.sched,
            "clock": t.clock,
            "lateness_us": t.lateness_us,
            "compute_us": t.compute_us,
            "overruns": t.overruns,
            "plan_age_ms": t.plan_age_ms,
            "rejected_plans": t.rejected_plans,
            "rejections": t.rejections,
            "safe_stops": t.safe_stops,
            "world_changes": t.world_changes,
            "named_plans_missed": t.named_plans_missed,
            "max_motion_without_plan_ms": t.max_motion_without_plan_ms,
            "max_velocity_ratio": t.max_velocity_ratio,
            "stats_available": o.tracker.is_some(),
        },
        "simbridge": {
            "sched": if b.sched_fifo { "fifo" } else { "other" },
            "steps": b.steps,
            "step_us_p50": b.step_us_p50,
            "watchdog_stops": b.watchdog_stops,
            "watchdog_steps": b.watchdog_steps,
            "pushes": b.pushes,
            "planner_missed_periods": b.planner_missed_periods,
            "max_measured_velocity_ratio": b.max_measured_velocity_ratio,
            "max_measured_velocity_joint": b.max_measured_velocity_joint,
            "max_measured_velocity_at_s": b.max_measured_velocity_at_s,
            "link_contact_s": b.link_contact_s,
            "obstacles": b.obstacles,
            "self_contacts": b.self_contacts,
            "max_position_limit_violation": b.max_position_limit_violation,
            "stats_available": o.bridge.is_some(),
        },
        "hwbridge": o.hw_bridge,
        "ipc": {
            "state_to_lowlevel_us": {"p50": t.state_to_lowlevel_us.p50, "p99": t.state_to_lowlevel_us.p99},
            "state_to_command_via_plan_us": t.state_to_command_us,
            "states_missed_by_launcher": o.states_missed,
            "leftover_services": o.leftover_services,
        },
        "processes": o.roles.iter().map(|(name, pid, code, restarts, killed)| json!({
            "name": name, "pid": pid, "exit_code": code, "restarts": restarts,
            "killed_by_fault": killed,
        })).collect::<Vec<_>>(),
        "faults": o.faults,
        "interrupted": o.interrupted,
        "timed_out": o.timed_out,
        "artifacts": {
            "logs": logs,
            "recording": o.recording.0.display().to_string(),
            "recording_messages": o.recording.1,
            "config": o.config.as_ref().map(|c| c.display().to_string()),
            "plots": plots,
        },
    })
}

/// Writes `report` to `path` (creating folders), and a copy into the run folder (where the
/// recording is) when `path` is elsewhere, so a run folder always holds its own report.
pub fn write(path: &Path, report: &Value) -> Result<(), String> {
    if let Some(dir) = path.parent() {
        std::fs::create_dir_all(dir)
            .map_err(|e| format!("cannot create {}: {e}", dir.display()))?;
    }
    let text = serde_json::to_string_pretty(report).expect("serialises");
    std::fs::write(path, &text).map_err(|e| format!("cannot write {}: {e}", path.display()))?;
    let run_dir = report["artifacts"]["recording"]
        .as_str()
        .and_then(|r| Path::new(r).parent());
    if let Some(copy) = run_dir.map(|d| d.join("report.json")) {
        let same = |a: &Path, b: &Path| match (a.canonicalize(), b.canonicalize()) {
            (Ok(a), Ok(b)) => a == b,
            _ => false,
        };
        if !same(&copy, path) {
            std::fs::write(&copy, &text)
                .map_err(|e| format!("cannot write {}: {e}", copy.display()))?;
        }
    }
    Ok(())
}

/// The report's `planner` section from the controller's summary.
pub fn planner_json(
    c: &pathwise_controller::process::ControllerSummary,
    available: bool,
    sim_rate_hz: f64,
) -> Value {
    json!({
        "model": c.model,
        "iterations": c.iterations,
        "rollouts": c.rollouts,
        "horizon_steps": c.horizon_steps,
        "threads": c.threads,
        "rate_hz": {"p50": c.rate_hz_p50, "min": if c.iteration_ms[2] > 0.0 { 1e3 / c.iteration_ms[2] } else { 0.0 }},
        "iteration_ms": {"p50": c.iteration_ms[0], "p99": c.iteration_ms[1], "max": c.iteration_ms[2]},
        "stage_us_p50": {"shift": c.stage_us_p50[0], "rollout": c.stage_us_p50[1],
                         "weights": c.stage_us_p50[2], "update": c.stage_us_p50[3],
                         "filter": c.stage_us_p50[4]},
        "sim_rate_hz": sim_rate_hz,
        "obstacles_rejected": c.obstacles_rejected,
        "obstacles_full_merges": c.obstacles_full_merges,
        "obstacles_most_dropped": c.obstacles_most_dropped,
        "obstacles_stale_plans": c.obstacles_stale_plans,
        "plans_in_contact": c.plans_in_contact,
        "stats_available": available,
    })
}
