//! `pathwise task`: gives a running stack (the deployed one, or any under a prefix) its tasks —
//! reach a pose, open the object, a sequence of both, hold, stop — and follows the
//! controller's status until the task is reached, failed, refused or superseded.
//!
//! Exit codes: 0 reached (with `--no-wait`: accepted), 1 failed, superseded, stopped, or no
//! controller answering under the prefix, 2 bad input, or refused by the controller
//! (rejected, unreachable).

use crate::task_client::{exit_code, TaskClient, TaskView};
use pathwise_shared::config::object_catalogue;
use pathwise_shared::ipc;
use pathwise_shared::services::{ServiceNames, DEFAULT_PREFIX};
use pathwise_shared::{Task, TaskState, TaskStatus};
use serde::Deserialize;
use std::path::PathBuf;
use std::time::{Duration, Instant};

/// How long to wait for the controller's first status (s of wall time).
const ANSWER_WAIT: Duration = Duration::from_secs(3);
/// A controller whose status stops for this long is gone.
const SILENCE: Duration = Duration::from_secs(2);

/// Arguments of `pathwise task`.
#[derive(Debug, Clone, clap::Args)]
pub struct TaskArgs {
    /// Service prefix of the stack (the installed units use `pathwise`).
    #[arg(long, default_value = DEFAULT_PREFIX, env = "PATHWISE_PREFIX", global = true)]
    pub prefix: String,
    /// Return once the controller has accepted the task instead of following it.
    #[arg(long, global = true)]
    pub no_wait: bool,
    /// Seconds of the stack's clock the controller allows the task before it fails; default
    /// 60 for reach, 120 for open, none for hold and stop.
    #[arg(long, global = true)]
    pub timeout: Option<f64>,
    /// Print the final status as one JSON object on standard output.
    #[arg(long, global = true)]
    pub json: bool,
    /// What to do.
    #[command(subcommand)]
    pub what: TaskWhat,
}

/// The task kinds.
#[derive(Debug, Clone, clap::Subcommand)]
pub enum TaskWhat {
    /// Bring the end effector to a pose.
    Reach(ReachArgs),
    /// Open the controller's object (its configuration as the bridge measures it).
    Open(OpenArgs),
    /// Targets one after the other from a TOML file (`[[target]]` tables: `position` with
    /// `rpy`, `quat` and `frame`, or `object` with `target`); an unreachable target is
    /// skipped, a failed one ends the sequence.
    Sequence {
        /// The targets file.
        file: PathBuf,
    },
    /// Keep the end effector where it is now.
    Hold,
    /// Stop now: the plans end, the tracker ramps the robot to rest; done when at rest.
    Stop,
}

/// `pathwise task reach`.
#[derive(Debug, Clone, clap::Args)]
pub struct ReachArgs {
    /// Target position X,Y,Z (m), e.g. `--position 0.8,-0.2,0.6`.
    #[arg(long, allow_hyphen_values = true, value_parser = floats::<3>)]
    pub position: [f64; 3],
    /// Target orientation as roll, pitch, yaw R,P,Y (rad, URDF convention); default pointing
    /// down (pi, 0, 0).
    #[arg(long, allow_hyphen_values = true, value_parser = floats::<3>, conflicts_with = "quat")]
    pub rpy: Option<[f64; 3]>,
    /// Target orientation as a unit quaternion X,Y,Z,W.
    #[arg(long, allow_hyphen_values = true, value_parser = floats::<4>)]
    pub quat: Option<[f64; 4]>,
    /// Frame of the pose: world, or base (the robot's base frame when the task is accepted).
    #[arg(long, default_value = "world")]
    pub frame: FrameArg,
}

/// `N` comma-separated numbers (negative ones as written: `-0.3,0.2,0.5`).
pub fn floats<const N: usize>(text: &str) -> Result<[f64; N], String> {
    let parts: Vec<&str> = text.split(',').map(str::trim).collect();
    if parts.len() != N {
        return Err(format!(
            "'{text}' has {} values, allowed: {N} comma-separated numbers",
            parts.len()
        ));
    }
    let mut out = [0.0; N];
    for (o, p) in out.iter_mut().zip(&parts) {
        *o = p
            .parse()
            .map_err(|_| format!("'{p}' is not a number (in '{text}')"))?;
    }
    Ok(out)
}

/// `pathwise task open`.
#[derive(Debug, Clone, clap::Args)]
pub struct OpenArgs {
    /// The object (of the catalogue; it must be the one the controller loaded); default the
    /// configuration's.
    #[arg(long)]
    pub object: Option<String>,
    /// Target configuration (rad or m); default the object's.
    #[arg(long, allow_hyphen_values = true)]
    pub target: Option<f64>,
}

/// A pose's frame.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum FrameArg {
    /// The world.
    World,
    /// The robot's base at acceptance.
    Base,
}

/// One `[[target]]` of a sequence file.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
struct Step {
    position: Option<[f64; 3]>,
    rpy: Option<[f64; 3]>,
    quat: Option<[f64; 4]>,
    frame: Option<FrameArg>,
    object: Option<String>,
    target: Option<f64>,
    timeout_s: Option<f64>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct SequenceFile {
    target: Vec<Step>,
}

/// A checked task and a label for messages.
struct Prepared {
    task: Task,
    label: String,
}

fn quaternion_from_rpy(rpy: [f64; 3]) -> [f64; 4] {
    let q = nalgebra::UnitQuaternion::from_euler_angles(rpy[0], rpy[1], rpy[2]);
    [q.i, q.j, q.k, q.w]
}

fn finite(name: &str, v: &[f64]) -> Result<(), String> {
    match v.iter().position(|x| !x.is_finite()) {
        Some(i) => Err(format!("{name}[{i}] = {}, allowed: a finite number", v[i])),
        None => Ok(()),
    }
}

fn check_timeout(t: f64) -> Result<f64, String> {
    if t.is_finite() && (0.0..=86_400.0).contains(&t) {
        Ok(t)
    } else {
        Err(format!("timeout = {t} s, allowed: 0 (none) ..= 86400"))
    }
}

/// A reach task from its values (checked: finite, unit quaternion).
fn reach_task(
    client: &mut TaskClient,
    position: [f64; 3],
    rpy: Option<[f64; 3]>,
    quat: Option<[f64; 4]>,
    frame: FrameArg,
    timeout: f64,
) -> Result<Prepared, String> {
    finite("position", &position)?;
    let q = match (rpy, quat) {
        (Some(_), Some(_)) => return Err("give rpy or quat, not both".into()),
        (_, Some(q)) => {
            finite("quat", &q)?;
            let n = q.iter().map(|v| v * v).sum::<f64>().sqrt();
            if (n - 1.0).abs() > 0.01 {
                return Err(format!(
                    "quat = {q:?} has norm {n:.4}, allowed: a unit quaternion X,Y,Z,W (norm 1 +- 0.01)"
                ));
            }
            q
        }
        (Some(r), None) => {
            finite("rpy", &r)?;
            quaternion_from_rpy(r)
        }
        (None, None) => quaternion_from_rpy([std::f64::consts::PI, 0.0, 0.0]),
    };
    let mut t = client.new_task(Task::REACH);
    t.target_position = position;
    t.target_quaternion = q;
    t.frame = match frame {
        FrameArg::World => Task::FRAME_WORLD,
        FrameArg::Base => Task::FRAME_BASE,
    };
    t.timeout_s = timeout;
    Ok(Prepared {
        task: t,
        label: format!(
            "reach ({:.3}, {:.3}, {:.3}) in the {}",
            position[0],
            position[1],
            position[2],
            if frame == FrameArg::Base {
                "base frame"
            } else {
                "world"
            }
        ),
    })
}

/// An open task, the object's name checked against the catalogue (the controller checks that
/// it is the object it loaded, and the target against that object's limits).
fn open_task(
    client: &mut TaskClient,
    object: Option<&str>,
    target: Option<f64>,
    timeout: f64,
) -> Result<Prepared, String> {
    let mut t = client.new_task(Task::MANIPULATE);
    if let Some(name) = object {
        let catalogue = object_catalogue(None).map_err(|e| e.to_string())?;
        if !catalogue.iter().any(|o| o.name == name) {
            let names: Vec<&str> = catalogue.iter().map(|o| o.name.as_str()).collect();
            return Err(format!(
                "object '{name}' is unknown, allowed: {}",
                names.join(", ")
            ));
        }
        if !t.set_object(name) {
            return Err(format!("object name '{name}' is longer than 32 bytes"));
        }
    }
    if let Some(v) = target {
        if !v.is_finite() {
            return Err(format!("target = {v}, allowed: a finite number (rad or m)"));
        }
    }
    t.object_target = target.unwrap_or(f64::NAN);
    t.timeout_s = timeout;
    Ok(Prepared {
        task: t,
        label: format!(
            "open {}{}",
            object.unwrap_or("the controller's object"),
            target.map(|v| format!(" to {v:.3}")).unwrap_or_default()
        ),
    })
}

fn read_sequence(
    file: &std::path::Path,
    client: &mut TaskClient,
    timeout: Option<f64>,
) -> Result<Vec<Prepared>, String> {
    let name = file.display();
    let text = std::fs::read_to_string(file).map_err(|e| format!("{name}: {e}"))?;
    let f: SequenceFile = toml::from_str(&text).map_err(|e| format!("{name}: {e}"))?;
    if f.target.is_empty() {
        return Err(format!("{name}: no [[target]] tables"));
    }
    let mut out = Vec::new();
    for (i, s) in f.target.iter().enumerate() {
        let at = |e: String| format!("{name}: target[{i}]: {e}");
        let step_timeout = s.timeout_s.or(timeout);
        let p = match (&s.position, &s.object) {
            (Some(p), None) => {
                if s.target.is_some() {
                    return Err(at("`target` belongs to an object step".into()));
                }
                let t = check_timeout(step_timeout.unwrap_or(60.0)).map_err(at)?;
                reach_task(
                    client,
                    *p,
                    s.rpy,
                    s.quat,
                    s.frame.unwrap_or(FrameArg::World),
                    t,
                )
                .map_err(at)?
            }
            (None, Some(o)) => {
                if s.rpy.is_some() || s.quat.is_some() || s.frame.is_some() {
                    return Err(at(
                        "an object step takes `object`, `target`, `timeout_s`".into()
                    ));
                }
                let t = check_timeout(step_timeout.unwrap_or(120.0)).map_err(at)?;
                open_task(client, Some(o), s.target, t).map_err(at)?
            }
            _ => {
                return Err(at(
                    "give `position` (a reach) or `object` (an open), one of the two".into(),
                ))
            }
        };
        out.push(p);
    }
    Ok(out)
}

/// Runs `pathwise task`; returns the exit code.
pub fn run(args: &TaskArgs) -> Result<i32, String> {
    if let Some(t) = args.timeout {
        check_timeout(t)?;
    }
    let names = ServiceNames::new(&args.prefix);
    let node = ipc::node("task-cli").map_err(|e| e.to_string())?;
    let mut client = TaskClient::open(&node, &names)
        .map_err(|e| format!("cannot open the task service under '{}': {e}", args.prefix))?;
    let steps = match &args.what {
        TaskWhat::Reach(r) => {
            vec![reach_task(
                &mut client,
                r.position,
                r.rpy,
                r.quat,
                r.frame,
                check_timeout(args.timeout.unwrap_or(60.0))?,
            )?]
        }
        TaskWhat::Open(o) => vec![open_task(
            &mut client,
            o.object.as_deref(),
            o.target,
            check_timeout(args.timeout.unwrap_or(120.0))?,
        )?],
        TaskWhat::Sequence { file } => read_sequence(file, &mut client, args.timeout)?,
        TaskWhat::Hold => {
            let t = client.new_task(Task::HOLD);
            vec![Prepared {
                task: t,
                label: "hold the end effector's pose".into(),
            }]
        }
        TaskWhat::Stop => {
            let mut t = client.new_task(Task::STOP);
            t.timeout_s = args.timeout.unwrap_or(0.0);
            vec![Prepared {
                task: t,
                label: "stop".into(),
            }]
        }
    };
    // the controller answers at least 10 times a second: no status, no stack
    let start = Instant::now();
    let first = loop {
        if let Some(s) = client.poll() {
            break s;
        }
        if start.elapsed() > ANSWER_WAIT {
            eprintln!(
                "task: no controller answers under prefix '{}' (no task status within {} s); is the stack running?",
                args.prefix,
                ANSWER_WAIT.as_secs()
            );
            return Ok(1);
        }
        std::thread::sleep(Duration::from_millis(10));
    };
    let mut worst = 0;
    let mut finals = Vec::new();
    let n = steps.len();
    for (i, step) in steps.iter().enumerate() {
        if n > 1 {
            eprintln!("task: [{}/{n}] {}", i + 1, step.label);
        }
        let (state, status) = follow(&mut client, step, &first, args)?;
        let code = match state {
            // accepted and followed no further, or holding: what was asked
            Some(TaskState::Active) => 0,
            Some(s) => exit_code(s),
            None => 1,
        };
        finals.push(status_json(&status, &step.task, state));
        worst = worst.max(code);
        match state {
            // skipped: the next target
            Some(TaskState::Unreachable) if n > 1 => continue,
            Some(TaskState::Reached) => continue,
            Some(TaskState::Active) if args.no_wait => continue,
            _ => break,
        }
    }
    if args.json {
        let v = if finals.len() == 1 {
            finals.pop().expect("one")
        } else {
            serde_json::Value::Array(finals)
        };
        println!("{v}");
    }
    Ok(worst)
}

/// Sends `step` and follows it; the final state (`Active` with `--no-wait` once accepted;
/// `None` when the controller went away) and the last status.
fn follow(
    client: &mut TaskClient,
    step: &Prepared,
    first: &TaskStatus,
    args: &TaskArgs,
) -> Result<(Option<TaskState>, TaskStatus), String> {
    let task = &step.task;
    let mut status = client.last().copied().unwrap_or(*first);
    let controller = status.header.producer_id;
    let mut answered = false;
    let mut last_heard = Instant::now();
    let mut last_print = Instant::now() - Duration::from_secs(1);
    let mut last_send: Option<Instant> = None;
    loop {
        if !answered && last_send.is_none_or(|t| t.elapsed() > Duration::from_millis(100)) {
            // until the controller answers (repeats of one task change nothing)
            client.send(task, status.header.stamp_ns);
            last_send = Some(Instant::now());
        }
        if let Some(s) = client.poll() {
            status = s;
            last_heard = Instant::now();
        } else if last_heard.elapsed() > SILENCE {
            eprintln!(
                "task: the controller stopped answering (no status for {} s); the task's outcome is unknown",
                SILENCE.as_secs()
            );
            return Ok((None, status));
        }
        if status.header.producer_id != controller && answered {
            eprintln!("task: the controller restarted; the task was lost with its old instance");
            return Ok((None, status));
        }
        match client.view(&status, task, answered) {
            TaskView::Unanswered => {}
            TaskView::InForce(o) => {
                if !answered {
                    eprintln!("task: {} — accepted (task {})", step.label, task.task_id);
                }
                answered = true;
                let st = o.state();
                if args.no_wait {
                    return Ok((Some(TaskState::Active), status));
                }
                if st.is_final() || (task.kind == Task::HOLD && st == TaskState::Active) {
                    eprintln!("task: {} — {}: {}", step.label, st.as_str(), o.text());
                    return Ok((Some(st), status));
                }
                if last_print.elapsed() > Duration::from_millis(500) {
                    eprintln!("task: {}", progress_line(&status));
                    last_print = Instant::now();
                }
            }
            TaskView::Ended(o) => {
                let st = o.state();
                eprintln!("task: {} — {}: {}", step.label, st.as_str(), o.text());
                return Ok((Some(st), status));
            }
            TaskView::Replaced => {
                eprintln!("task: {} — superseded by another task", step.label);
                return Ok((Some(TaskState::Superseded), status));
            }
        }
        std::thread::sleep(Duration::from_millis(10));
    }
}

/// One line of progress: elapsed time, phase, errors, object.
pub fn progress_line(s: &TaskStatus) -> String {
    let kind = Task::kind_name(s.current.kind);
    let mut line = format!("{kind} {} {:.1} s", s.current.state().as_str(), s.elapsed_s);
    if s.current.kind == Task::MANIPULATE {
        line += &format!(
            ", phase {}, object {:.3} (target {:.3}), tip {:.3} m from the tracked frame",
            phase_name(s.phase),
            tidy(s.object_q, 3),
            s.object_target,
            s.position_error_m
        );
    } else if s.current.kind != Task::STOP {
        line += &format!(
            ", {:.3} m and {:.3} rad from the target",
            s.position_error_m, s.orientation_error_rad
        );
        if s.object_q.is_finite() {
            line += &format!(", object {:.3}", tidy(s.object_q, 3));
        }
    }
    line
}

/// `x`, with a magnitude below the precision of `digits` decimals shown as zero (no
/// "-0.000").
pub fn tidy(x: f64, digits: usize) -> f64 {
    if x.abs() < 0.5 * 10f64.powi(-(digits as i32)) {
        0.0
    } else {
        x
    }
}

/// Name of a manipulation phase code.
pub fn phase_name(code: u32) -> &'static str {
    match code {
        1 => "approach",
        2 => "insert",
        3 => "manipulate",
        _ => "none",
    }
}

fn status_json(s: &TaskStatus, task: &Task, state: Option<TaskState>) -> serde_json::Value {
    let own = if s.current.task_id == task.task_id {
        &s.current
    } else {
        &s.other
    };
    serde_json::json!({
        "task_id": task.task_id,
        "kind": Task::kind_name(task.kind),
        "state": state.map(|s| s.as_str()).unwrap_or("unknown"),
        "reason": own.text(),
        "elapsed_s": s.elapsed_s,
        "phase": phase_name(s.phase),
        "position_error_m": s.position_error_m,
        "orientation_error_rad": s.orientation_error_rad,
        "object_q": s.object_q.is_finite().then_some(s.object_q),
        "object_target": s.object_target.is_finite().then_some(s.object_target),
        "target_position": s.target_position,
        "target_quaternion": s.target_quaternion,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn client() -> Option<TaskClient> {
        let node = ipc::node("task-cmd-test").ok()?;
        let names = ServiceNames::new(&format!("task-cmd-test-{}", std::process::id()));
        let c = TaskClient::open(&node, &names).ok()?;
        std::mem::forget(node);
        Some(c)
    }

    #[test]
    fn numbers_parse_as_written_negative_ones_too() {
        assert_eq!(floats::<3>("-0.3,0.2,-1e-2").unwrap(), [-0.3, 0.2, -0.01]);
        assert!(floats::<3>("1,2").unwrap_err().contains("2 values"));
        assert!(floats::<4>("1,2,x,4").unwrap_err().contains("'x'"));
    }

    #[test]
    fn a_sequence_file_takes_reaches_and_objects_and_names_what_is_wrong() {
        let Some(mut c) = client() else {
            return;
        };
        let dir = std::env::temp_dir().join(format!("pw-seq-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let file = dir.join("seq.toml");
        std::fs::write(
            &file,
            "[[target]]\nposition = [0.7, 0.2, 0.6]\nrpy = [3.14159, 0, 0]\n\
             [[target]]\nposition = [0.5, -0.2, 0.8]\nframe = \"base\"\ntimeout_s = 20\n\
             [[target]]\nobject = \"drawer\"\ntarget = 0.4\n",
        )
        .unwrap();
        let steps = read_sequence(&file, &mut c, None).unwrap();
        assert_eq!(steps.len(), 3);
        assert_eq!(steps[0].task.kind, Task::REACH);
        assert_eq!(steps[0].task.timeout_s, 60.0);
        assert_eq!(steps[1].task.frame, Task::FRAME_BASE);
        assert_eq!(steps[1].task.timeout_s, 20.0);
        assert_eq!(steps[2].task.kind, Task::MANIPULATE);
        assert_eq!(steps[2].task.object(), Some("drawer"));
        assert_eq!(steps[2].task.object_target, 0.4);
        // each task its own id
        assert!(steps[0].task.task_id != steps[1].task.task_id);
        for (text, word) in [
            ("[[target]]\nposition = [0.7, 0.2]\n", "position"),
            ("[[target]]\nobject = \"fridge\"\n", "fridge"),
            (
                "[[target]]\nposition = [0.7, 0.2, 0.6]\nobject = \"door\"\n",
                "one of the two",
            ),
            (
                "[[target]]\nposition = [0.7, 0.2, 0.6]\nquat = [0, 0, 0, 3]\n",
                "unit quaternion",
            ),
            (
                "[[target]]\nobject = \"door\"\nrpy = [0, 0, 0]\n",
                "object step",
            ),
            (
                "[[target]]\nposition = [0.7, 0.2, 0.6]\ntimeout_s = -1\n",
                "timeout",
            ),
        ] {
            std::fs::write(&file, text).unwrap();
            let e = read_sequence(&file, &mut c, None).err().unwrap_or_default();
            assert!(e.contains(word) && e.contains("seq.toml"), "{word}: {e}");
        }
    }
}
