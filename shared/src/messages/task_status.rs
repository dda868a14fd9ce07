use super::task::{fixed_str, write_fixed_str_truncated};
use super::Header;
use iceoryx2::prelude::ZeroCopySend;

/// Length of a status's reason text (bytes of UTF-8).
pub const STATUS_TEXT_LEN: usize = 160;

/// Where a task stands, as the controller judges it.
#[repr(u32)]
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum TaskState {
    /// No task (the controller has not been given one, or it was stopped).
    #[default]
    None = 0,
    /// Accepted and being worked on.
    Active = 1,
    /// The goal is met (the controller keeps it so until the next task).
    Reached = 2,
    /// Not met within its time limit; the plans ended, the robot ramps to rest.
    Failed = 3,
    /// Outside the robot's reach or workspace; nothing moved for it.
    Unreachable = 4,
    /// Replaced by a newer task.
    Superseded = 5,
    /// Refused at the boundary (bad value, unknown object, a kind this controller does not
    /// serve); nothing moved for it.
    Rejected = 6,
    /// Ended by a stop task.
    Stopped = 7,
}

impl TaskState {
    /// From its wire code (unknown codes read as [`TaskState::None`]).
    pub fn from_code(code: u32) -> Self {
        match code {
            1 => Self::Active,
            2 => Self::Reached,
            3 => Self::Failed,
            4 => Self::Unreachable,
            5 => Self::Superseded,
            6 => Self::Rejected,
            7 => Self::Stopped,
            _ => Self::None,
        }
    }

    /// Name, as printed and in JSON.
    pub fn as_str(self) -> &'static str {
        match self {
            Self::None => "none",
            Self::Active => "active",
            Self::Reached => "reached",
            Self::Failed => "failed",
            Self::Unreachable => "unreachable",
            Self::Superseded => "superseded",
            Self::Rejected => "rejected",
            Self::Stopped => "stopped",
        }
    }

    /// True when the task will not change any more (everything but active; a reached task is
    /// final too, though the controller goes on holding its goal).
    pub fn is_final(self) -> bool {
        !matches!(self, Self::Active | Self::None)
    }
}

/// A task's identity and outcome, as carried in a status.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, ZeroCopySend)]
#[type_name("pathwise::TaskOutcome::v1")]
pub struct TaskOutcome {
    /// The sender's producer id (`Task::header.producer_id`).
    pub producer_id: u64,
    /// The sender's task id.
    pub task_id: u64,
    /// The task's kind (`Task::kind`).
    pub kind: u32,
    /// [`TaskState`] code.
    pub state: u32,
    /// Why (UTF-8, zero-padded): the reason of a rejection or failure, or progress.
    pub text: [u8; STATUS_TEXT_LEN],
}

impl Default for TaskOutcome {
    fn default() -> Self {
        Self {
            producer_id: 0,
            task_id: 0,
            kind: 0,
            state: 0,
            text: [0; STATUS_TEXT_LEN],
        }
    }
}

impl TaskOutcome {
    /// The state.
    pub fn state(&self) -> TaskState {
        TaskState::from_code(self.state)
    }

    /// The reason text.
    pub fn text(&self) -> &str {
        fixed_str(&self.text).unwrap_or("")
    }

    /// Sets the reason text (cut to [`STATUS_TEXT_LEN`] bytes).
    pub fn set_text(&mut self, text: &str) {
        write_fixed_str_truncated(&mut self.text, text);
    }

    /// True when this outcome is about the task `(producer_id, task_id)`.
    pub fn is(&self, producer_id: u64, task_id: u64) -> bool {
        self.producer_id == producer_id && self.task_id == task_id && task_id != 0
    }
}

/// The controller's answer to tasks, published on every change and with every planner
/// iteration (at least 10 times a second while idle), to any number of watchers.
///
/// `current` is the task in force; `other` the newest event about another one (the task it
/// superseded, or a task refused while `current` went on).
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Default, ZeroCopySend)]
#[type_name("pathwise::TaskStatus::v1")]
pub struct TaskStatus {
    /// Controller instance, sequence number, time of the newest state it judged from.
    pub header: Header,
    /// The task in force.
    pub current: TaskOutcome,
    /// The newest event about another task (superseded or rejected).
    pub other: TaskOutcome,
    /// Kind code of the task kinds this controller serves, as a bit set (1 << kind).
    pub serves: u32,
    /// Manipulation phase: 0 none, 1 approach, 2 insert, 3 manipulate.
    pub phase: u32,
    /// Stack clock time the current task was accepted (ns).
    pub accepted_ns: i64,
    /// Seconds since the current task was accepted (stack clock).
    pub elapsed_s: f64,
    /// Tip's distance from the target (reach, hold) or from the frame the phase tracks (m).
    pub position_error_m: f64,
    /// Tip's rotation angle from the target (rad; reach and hold).
    pub orientation_error_rad: f64,
    /// The object's measured configuration (rad or m; NaN without an object).
    pub object_q: f64,
    /// The object's target configuration (manipulation).
    pub object_target: f64,
    /// The resolved target position in the world (m; reach and hold).
    pub target_position: [f64; 3],
    /// The resolved target orientation in the world (x, y, z, w).
    pub target_quaternion: [f64; 4],
    /// Tasks received, refused and superseded since the controller started.
    pub tasks_received: u64,
    /// Tasks refused at the boundary since the controller started.
    pub tasks_rejected: u64,
    /// Process id of the controller.
    pub pid: u32,
    /// Reserved (alignment).
    pub _reserved: u32,
    /// CLOCK_MONOTONIC time the controller process started (ns).
    pub started_wall_ns: i64,
    /// CLOCK_MONOTONIC time of this status (ns).
    pub wall_ns: i64,
}
