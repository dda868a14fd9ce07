//! The controller's side of tasks: every task that arrives is checked at the boundary,
//! resolved into the world (a base-frame target, a hold at the tip's pose), accepted or
//! refused, judged each iteration (reached, failed on its time limit) and answered with a
//! [`TaskStatus`] that any number of watchers follow.
//!
//! A task is new when its (sender, task id) pair is; repeats of the task in force, or of one
//! that has ended, change nothing, so a sender may republish its task (a launcher does, for a
//! controller that restarts). A refused task leaves the task in force as it was.

use crate::kinematic::Frame;
use pathwise_shared::config::TaskConfig;
use pathwise_shared::{Header, RobotState, Task, TaskOutcome, TaskState, TaskStatus};
use std::fmt::Write as _;

/// Ended or refused tasks remembered, so that their repeats are ignored.
const ENDED: usize = 32;

/// Longest time limit a task may carry (s): one day.
const MAX_TIMEOUT_S: f64 = 86_400.0;

/// A task's progress from the measured state, as the problem judges it.
#[derive(Debug, Clone, Copy, Default)]
pub struct TaskProgress {
    /// Tip to target (reach, hold) or to the frame the phase tracks (m).
    pub position_error_m: f64,
    /// Tip's rotation angle from the target (rad).
    pub orientation_error_rad: f64,
    /// The object's configuration (NaN without an object).
    pub object_q: f64,
    /// The object's target and tolerance (manipulation).
    pub object_target: f64,
    /// The object's success tolerance.
    pub object_tolerance: f64,
    /// Manipulation phase code (0 none).
    pub phase: u32,
}

/// What the server needs to know of the problem to judge tasks.
pub trait TaskJudge {
    /// Task kinds served, as a bit set (1 << kind).
    fn serves(&self) -> u32;
    /// Problem-specific checks of a task (object name, target range); the reason otherwise.
    fn check_task(&self, task: &Task) -> Result<(), String>;
    /// The tip's pose in the world and the arm mount's position at the measured state.
    fn tip_and_mount(&mut self, s: &RobotState) -> (Frame, [f64; 3]);
    /// The base's (x, y, yaw) at the measured state.
    fn base_pose(&mut self, s: &RobotState) -> [f64; 3];
    /// How far above or below its mount the arm reaches (m); on a fixed stand, how far in
    /// any direction.
    fn vertical_reach(&self) -> f64;
    /// The arm stands on a fixed base: no target beyond its reach can be brought closer.
    fn on_fixed_stand(&self) -> bool {
        false
    }
}

/// What the loop does after a task event.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum TaskAction {
    /// Nothing changed.
    None,
    /// A new goal: give the problem this (resolved) task and reset the solver.
    NewGoal(Task),
    /// The plans end now (stop, failure): publish an ending plan, then plan no more.
    EndPlans,
}

/// The controller's task bookkeeping and status publisher state.
pub struct TaskServer {
    cfg: TaskConfig,
    serves: u32,
    status: TaskStatus,
    current: Option<Task>,
    ended: [(u64, u64); ENDED],
    ended_next: usize,
    pending: Option<Task>,
    within_since_ns: Option<i64>,
    producer: u64,
    seq: u64,
}

/// Writes formatted text into a status text field (no allocation).
struct TextField<'a>(&'a mut [u8], usize);

impl std::fmt::Write for TextField<'_> {
    fn write_str(&mut self, s: &str) -> std::fmt::Result {
        for &b in s.as_bytes() {
            if self.1 < self.0.len() {
                self.0[self.1] = b;
                self.1 += 1;
            }
        }
        Ok(())
    }
}

fn set_text(outcome: &mut TaskOutcome, args: std::fmt::Arguments<'_>) {
    outcome.text.fill(0);
    let mut w = TextField(&mut outcome.text, 0);
    let _ = w.write_fmt(args);
    // a cut inside a multi-byte character would make the field unreadable
    let n = w.1;
    let valid = match std::str::from_utf8(&outcome.text[..n]) {
        Ok(_) => n,
        Err(e) => e.valid_up_to(),
    };
    outcome.text[valid..].fill(0);
}

fn outcome_of(t: &Task, state: TaskState) -> TaskOutcome {
    TaskOutcome {
        producer_id: t.header.producer_id,
        task_id: t.task_id,
        kind: t.kind,
        state: state as u32,
        ..TaskOutcome::default()
    }
}

impl TaskServer {
    /// A server judging by `cfg`, for a problem serving the kinds in `serves`.
    pub fn new(cfg: &TaskConfig, serves: u32, producer: u64) -> Self {
        Self {
            cfg: cfg.clone(),
            serves,
            status: TaskStatus {
                serves,
                object_q: f64::NAN,
                object_target: f64::NAN,
                ..TaskStatus::default()
            },
            current: None,
            ended: [(0, 0); ENDED],
            ended_next: 0,
            pending: None,
            within_since_ns: None,
            producer,
            seq: 0,
        }
    }

    /// The task in force and planned for: active or reached (hold and reach keep their goal,
    /// an opened object is kept at its target).
    pub fn planning(&self) -> bool {
        self.current.is_some_and(|t| {
            t.kind != Task::STOP
                && matches!(
                    self.status.current.state(),
                    TaskState::Active | TaskState::Reached
                )
        })
    }

    /// The task in force.
    pub fn current(&self) -> Option<&Task> {
        self.current.as_ref()
    }

    /// The status as it stands (stamp it with [`TaskServer::stamped`] before sending).
    pub fn status(&self) -> &TaskStatus {
        &self.status
    }

    /// The status with a new header at clock time `stamp_ns`.
    pub fn stamped(&mut self, stamp_ns: i64) -> TaskStatus {
        self.seq += 1;
        self.status.header = Header::new(self.seq, self.producer, stamp_ns);
        self.status.pid = std::process::id();
        self.status.started_wall_ns = pathwise_shared::clock::process_started_ns();
        self.status.wall_ns = pathwise_shared::clock::monotonic_ns();
        self.status
    }

    fn remember_ended(&mut self, t: &Task) {
        self.ended[self.ended_next] = (t.header.producer_id, t.task_id);
        self.ended_next = (self.ended_next + 1) % ENDED;
    }

    fn is_known(&self, t: &Task) -> bool {
        let id = (t.header.producer_id, t.task_id);
        self.current
            .is_some_and(|c| (c.header.producer_id, c.task_id) == id)
            || self
                .pending
                .is_some_and(|c| (c.header.producer_id, c.task_id) == id)
            || self.ended.contains(&id)
    }

    /// A task sample arrived. Tasks that come before the first state wait for it (the newest
    /// one only).
    pub fn receive(&mut self, t: &Task) {
        if self.is_known(t) {
            return;
        }
        self.pending = Some(*t);
    }

    /// Handles the pending task, if any, against the measured state `s`.
    pub fn accept_pending<J: TaskJudge>(&mut self, judge: &mut J, s: &RobotState) -> TaskAction {
        if s.header.seq == 0 {
            return TaskAction::None;
        }
        let Some(t) = self.pending.take() else {
            return TaskAction::None;
        };
        self.status.tasks_received += 1;
        match self.resolve(judge, &t, s) {
            Err((state, reason)) => {
                self.status.tasks_rejected += 1;
                let mut o = outcome_of(&t, state);
                o.set_text(&reason);
                tracing::warn!(
                    "controller: task {} ({}) {}: {reason}",
                    t.task_id,
                    Task::kind_name(t.kind),
                    state.as_str()
                );
                self.status.other = o;
                self.remember_ended(&t);
                TaskAction::None
            }
            Ok(resolved) => {
                if let Some(old) = self.current.take() {
                    let mut o = self.status.current;
                    if o.state() == TaskState::Active || old.kind == Task::HOLD {
                        o.state = if t.kind == Task::STOP {
                            TaskState::Stopped
                        } else {
                            TaskState::Superseded
                        } as u32;
                        let verb = o.state().as_str();
                        set_text(
                            &mut o,
                            format_args!(
                                "{verb} by task {} ({})",
                                t.task_id,
                                Task::kind_name(t.kind)
                            ),
                        );
                    }
                    self.status.other = o;
                    self.remember_ended(&old);
                }
                tracing::info!(
                    "controller: task {} ({}) accepted",
                    t.task_id,
                    Task::kind_name(t.kind)
                );
                self.current = Some(resolved);
                let mut o = outcome_of(&resolved, TaskState::Active);
                set_text(&mut o, format_args!("accepted"));
                self.status.current = o;
                self.status.accepted_ns = s.header.stamp_ns;
                self.status.elapsed_s = 0.0;
                self.status.target_position = resolved.target_position;
                self.status.target_quaternion = resolved.target_quaternion;
                self.status.object_target = resolved.object_target;
                self.within_since_ns = None;
                if t.kind == Task::STOP {
                    TaskAction::EndPlans
                } else {
                    TaskAction::NewGoal(resolved)
                }
            }
        }
    }

    /// Checks `t` and resolves it into the world; the refusal's state and reason otherwise.
    fn resolve<J: TaskJudge>(
        &self,
        judge: &mut J,
        t: &Task,
        s: &RobotState,
    ) -> Result<Task, (TaskState, String)> {
        let reject = |r: String| Err((TaskState::Rejected, r));
        if t.task_id == 0 || t.header.producer_id == 0 {
            return reject("task id and sender id must be non-zero".into());
        }
        if t.kind > Task::STOP {
            return reject(format!(
                "kind {} is unknown, allowed: 0 hold, 1 reach, 2 open, 3 stop",
                t.kind
            ));
        }
        if self.serves & (1 << t.kind) == 0 {
            return reject(format!(
                "this controller does not serve {} tasks",
                Task::kind_name(t.kind)
            ));
        }
        if !(t.timeout_s.is_finite() && (0.0..=MAX_TIMEOUT_S).contains(&t.timeout_s)) {
            return reject(format!(
                "timeout = {} s, allowed: 0 (none) ..= {MAX_TIMEOUT_S}",
                t.timeout_s
            ));
        }
        let mut r = *t;
        match t.kind {
            Task::STOP => return Ok(r),
            Task::HOLD => {
                let (tip, _) = judge.tip_and_mount(s);
                let q = frame_quaternion(&tip);
                r.target_position = tip.p;
                r.target_quaternion = q;
                r.frame = Task::FRAME_WORLD;
                return Ok(r);
            }
            Task::MANIPULATE => {
                if !(t.object_target.is_nan() || t.object_target.is_finite()) {
                    return reject(format!("object target = {}", t.object_target));
                }
                judge.check_task(t).map_err(|e| (TaskState::Rejected, e))?;
                return Ok(r);
            }
            _ => {}
        }
        // reach
        if let Some(i) = t.target_position.iter().position(|v| !v.is_finite()) {
            return reject(format!(
                "position[{i}] = {}, allowed: a finite number (m)",
                t.target_position[i]
            ));
        }
        let qn = t
            .target_quaternion
            .iter()
            .map(|v| v * v)
            .sum::<f64>()
            .sqrt();
        if !(qn.is_finite() && (qn - 1.0).abs() <= 0.01) {
            return reject(format!(
                "orientation quaternion {:?} has norm {qn}, allowed: a unit quaternion (x, y, z, w), norm 1 +- 0.01",
                t.target_quaternion
            ));
        }
        if t.frame > Task::FRAME_BASE {
            return reject(format!(
                "frame {} is unknown, allowed: 0 world, 1 base",
                t.frame
            ));
        }
        judge.check_task(t).map_err(|e| (TaskState::Rejected, e))?;
        let quat = t.target_quaternion.map(|v| v / qn);
        let (pos, quat) = if t.frame == Task::FRAME_BASE {
            let [x, y, yaw] = judge.base_pose(s);
            let (sn, c) = yaw.sin_cos();
            let p = t.target_position;
            let world = [x + c * p[0] - sn * p[1], y + sn * p[0] + c * p[1], p[2]];
            // yaw about z, composed with the target's orientation
            let (hs, hc) = (yaw / 2.0).sin_cos();
            let q = quat_mul([0.0, 0.0, hs, hc], quat);
            (world, q)
        } else {
            (t.target_position, quat)
        };
        let (_, mount) = judge.tip_and_mount(s);
        let horizontal = ((pos[0] - mount[0]).powi(2) + (pos[1] - mount[1]).powi(2)).sqrt();
        if horizontal > self.cfg.max_distance_m {
            return Err((
                TaskState::Unreachable,
                format!(
                    "target ({:.3}, {:.3}, {:.3}) in the world is {horizontal:.2} m from the arm's mount, allowed: within task.max_distance_m = {} m",
                    pos[0], pos[1], pos[2], self.cfg.max_distance_m
                ),
            ));
        }
        let dz = pos[2] - mount[2];
        let reach = judge.vertical_reach();
        let distance = (horizontal.powi(2) + dz.powi(2)).sqrt();
        if judge.on_fixed_stand() && distance > reach {
            return Err((
                TaskState::Unreachable,
                format!(
                    "target ({:.3}, {:.3}, {:.3}) in the world is {distance:.2} m from the mount of an arm on a fixed stand, allowed: within the arm's reach of {reach:.2} m",
                    pos[0], pos[1], pos[2]
                ),
            ));
        }
        if dz.abs() > reach {
            return Err((
                TaskState::Unreachable,
                format!(
                    "target height {:.3} m is {:.2} m from the arm's mount at {:.3} m, allowed: within the arm's reach of {reach:.2} m",
                    pos[2], dz.abs(), mount[2]
                ),
            ));
        }
        r.target_position = pos;
        r.target_quaternion = quat;
        r.frame = Task::FRAME_WORLD;
        Ok(r)
    }

    /// Judges the task in force from `p` at clock time `now_ns`; [`TaskAction::EndPlans`]
    /// when it failed (its time limit passed) or a stop brought the robot to rest.
    pub fn judge(&mut self, now_ns: i64, p: &TaskProgress, s: &RobotState) -> TaskAction {
        let Some(t) = self.current else {
            return TaskAction::None;
        };
        let st = &mut self.status;
        st.elapsed_s = (now_ns - st.accepted_ns) as f64 * 1e-9;
        st.position_error_m = p.position_error_m;
        st.orientation_error_rad = p.orientation_error_rad;
        st.object_q = p.object_q;
        st.phase = p.phase;
        if st.current.state() != TaskState::Active {
            return TaskAction::None;
        }
        let cfg = &self.cfg;
        let reached = match t.kind {
            Task::REACH => {
                p.position_error_m < cfg.position_tolerance_m
                    && p.orientation_error_rad < cfg.orientation_tolerance_rad
            }
            Task::MANIPULATE => {
                st.object_target = p.object_target;
                if (p.object_q - p.object_target).abs() <= p.object_tolerance {
                    let since = *self.within_since_ns.get_or_insert(now_ns);
                    (now_ns - since) as f64 * 1e-9 >= cfg.object_hold_s
                } else {
                    self.within_since_ns = None;
                    false
                }
            }
            Task::STOP => s.qdot().iter().all(|v| v.abs() < 0.01),
            _ => false,
        };
        if reached {
            st.current.state = TaskState::Reached as u32;
            match t.kind {
                Task::MANIPULATE => set_text(
                    &mut st.current,
                    format_args!(
                        "object at {:.3} (target {:.3} +- {:.3}) after {:.1} s",
                        p.object_q, p.object_target, p.object_tolerance, st.elapsed_s
                    ),
                ),
                Task::STOP => set_text(
                    &mut st.current,
                    format_args!("at rest after {:.2} s", st.elapsed_s),
                ),
                _ => set_text(
                    &mut st.current,
                    format_args!(
                        "reached after {:.1} s ({:.4} m, {:.4} rad)",
                        st.elapsed_s, p.position_error_m, p.orientation_error_rad
                    ),
                ),
            }
            tracing::info!("controller: task {} reached", t.task_id);
            return TaskAction::None;
        }
        if t.timeout_s > 0.0 && st.elapsed_s > t.timeout_s {
            st.current.state = TaskState::Failed as u32;
            if t.kind == Task::MANIPULATE {
                set_text(
                    &mut st.current,
                    format_args!(
                        "not done within {} s: object at {:.3}, target {:.3} +- {:.3}",
                        t.timeout_s, p.object_q, p.object_target, p.object_tolerance
                    ),
                );
            } else {
                set_text(
                    &mut st.current,
                    format_args!(
                        "not reached within {} s: {:.3} m, {:.3} rad from the target",
                        t.timeout_s, p.position_error_m, p.orientation_error_rad
                    ),
                );
            }
            tracing::warn!("controller: task {} failed: time limit", t.task_id);
            return TaskAction::EndPlans;
        }
        TaskAction::None
    }
}

/// Hamilton product of two (x, y, z, w) quaternions.
fn quat_mul(a: [f64; 4], b: [f64; 4]) -> [f64; 4] {
    let [ax, ay, az, aw] = a;
    let [bx, by, bz, bw] = b;
    [
        aw * bx + ax * bw + ay * bz - az * by,
        aw * by - ax * bz + ay * bw + az * bx,
        aw * bz + ax * by - ay * bx + az * bw,
        aw * bw - ax * bx - ay * by - az * bz,
    ]
}

/// The (x, y, z, w) quaternion of a frame's rotation.
pub fn frame_quaternion(f: &Frame) -> [f64; 4] {
    let r = &f.r;
    let m = nalgebra::Matrix3::new(r[0], r[1], r[2], r[3], r[4], r[5], r[6], r[7], r[8]);
    let q = nalgebra::UnitQuaternion::from_rotation_matrix(
        &nalgebra::Rotation3::from_matrix_unchecked(m),
    );
    [q.i, q.j, q.k, q.w]
}

#[cfg(test)]
mod tests;
