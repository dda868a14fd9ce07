use super::Header;
use iceoryx2::prelude::ZeroCopySend;

/// Longest object name a [`Task`] carries (bytes of UTF-8).
pub const OBJECT_NAME_LEN: usize = 32;

/// What the controller is asked to do, from an operator (`pathwise task`), a ROS goal or a
/// launcher. Any number of senders may publish tasks; the newest new task supersedes the one
/// in progress, and the controller answers each with a [`super::TaskStatus`].
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, ZeroCopySend)]
#[type_name("pathwise::Task::v2")]
pub struct Task {
    /// Sender (its producer id names the sender), sequence number and the clock time the task
    /// was sent.
    pub header: Header,
    /// Identifier of this task, chosen by its sender: a task is new when its
    /// (`header.producer_id`, `task_id`) pair is; repeating a task does not restart it.
    pub task_id: u64,
    /// [`Task::HOLD`], [`Task::REACH`], [`Task::MANIPULATE`] or [`Task::STOP`].
    pub kind: u32,
    /// Frame of the target pose: [`Task::FRAME_WORLD`] or [`Task::FRAME_BASE`] (the robot's
    /// base frame at the moment the controller accepts the task; fixed in the world from then
    /// on).
    pub frame: u32,
    /// Target end-effector position (m), in `frame`.
    pub target_position: [f64; 3],
    /// Target end-effector orientation, unit quaternion (x, y, z, w), in `frame`.
    pub target_quaternion: [f64; 4],
    /// Target object configuration (rad or m) for manipulation; NaN: the object's configured
    /// target.
    pub object_target: f64,
    /// Seconds of the stack's clock after which an unfinished task fails; 0: no limit.
    pub timeout_s: f64,
    /// The object to manipulate (UTF-8, zero-padded); empty: the controller's object.
    pub object_name: [u8; OBJECT_NAME_LEN],
}

impl Default for Task {
    fn default() -> Self {
        Self {
            header: Header::default(),
            task_id: 0,
            kind: Self::HOLD,
            frame: Self::FRAME_WORLD,
            target_position: [0.0; 3],
            target_quaternion: [0.0, 0.0, 0.0, 1.0],
            object_target: f64::NAN,
            timeout_s: 0.0,
            object_name: [0; OBJECT_NAME_LEN],
        }
    }
}

impl Task {
    /// Keep the end effector where it is when the task is accepted.
    pub const HOLD: u32 = 0;
    /// Bring the end effector to the target pose.
    pub const REACH: u32 = 1;
    /// Bring the object to its target configuration.
    pub const MANIPULATE: u32 = 2;
    /// Stop now: the plans end and the tracker ramps the robot to rest.
    pub const STOP: u32 = 3;
    /// Target pose in the world frame.
    pub const FRAME_WORLD: u32 = 0;
    /// Target pose in the robot's base frame at acceptance.
    pub const FRAME_BASE: u32 = 1;

    /// Name of a task kind (`"unknown"` for a code that is none).
    pub fn kind_name(kind: u32) -> &'static str {
        match kind {
            Self::HOLD => "hold",
            Self::REACH => "reach",
            Self::MANIPULATE => "open",
            Self::STOP => "stop",
            _ => "unknown",
        }
    }

    /// The object name, if it is set and valid UTF-8.
    pub fn object(&self) -> Option<&str> {
        fixed_str(&self.object_name).filter(|s| !s.is_empty())
    }

    /// Sets the object name; false (and unchanged) when it is longer than
    /// [`OBJECT_NAME_LEN`] bytes.
    pub fn set_object(&mut self, name: &str) -> bool {
        write_fixed_str(&mut self.object_name, name)
    }
}

/// The UTF-8 text of a zero-padded byte field (`None` when it is not UTF-8).
pub fn fixed_str(bytes: &[u8]) -> Option<&str> {
    let end = bytes.iter().position(|&b| b == 0).unwrap_or(bytes.len());
    std::str::from_utf8(&bytes[..end]).ok()
}

/// Writes `text` into a zero-padded byte field; false (field unchanged) when it does not fit.
pub fn write_fixed_str(field: &mut [u8], text: &str) -> bool {
    if text.len() > field.len() {
        return false;
    }
    field.fill(0);
    field[..text.len()].copy_from_slice(text.as_bytes());
    true
}

/// Writes as much of `text` as fits (cut at a character boundary) into a zero-padded field.
pub fn write_fixed_str_truncated(field: &mut [u8], text: &str) {
    let mut end = text.len().min(field.len());
    while !text.is_char_boundary(end) {
        end -= 1;
    }
    field.fill(0);
    field[..end].copy_from_slice(&text.as_bytes()[..end]);
}

/// The planner's statistics, published with every plan.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Default, ZeroCopySend)]
#[type_name("pathwise::PlannerStats::v3")]
pub struct PlannerStats {
    /// Producer, sequence number, clock time of the state the iteration started from.
    pub header: Header,
    /// Iterations so far.
    pub iterations: u64,
    /// Task being worked on.
    pub task_id: u64,
    /// Wall time of the last iteration (ms).
    pub iteration_ms: f64,
    /// Lowest rollout cost of the last iteration.
    pub cost_min: f64,
    /// Cost of the noise-free rollout.
    pub cost_nominal: f64,
    /// Stage times of the last iteration (us): shift, rollout, weights, update, filter.
    pub stage_us: [f64; 5],
    /// Rollouts and horizon steps.
    pub rollouts: u32,
    /// Horizon steps.
    pub horizon_steps: u32,
    /// Threads.
    pub threads: u32,
    /// 1 when the current target lies outside the robot's reach.
    pub unreachable: u32,
    /// Manipulation phase: 0 none (reaching task), 1 approach, 2 insert, 3 manipulate.
    pub phase: u32,
    /// Times the manipulation lost the handle and went back to reaching.
    pub contact_losses: u32,
    /// Process id of the controller.
    pub pid: u32,
    /// Reserved (alignment).
    pub _reserved: u32,
    /// Distance of the tip to the frame the current phase tracks (m).
    pub tracking_error_m: f64,
    /// CLOCK_MONOTONIC time the controller process started (ns).
    pub started_wall_ns: i64,
    /// CLOCK_MONOTONIC time of this message (ns).
    pub wall_ns: i64,
}
