//! A task sender and status follower: what `pathwise task`, the ROS 2 goal bridge and the
//! `sim` launchers use to give the controller its tasks, so that a simulated run drives the
//! stack exactly as an operator drives the robot.

use iceoryx2::prelude::Node;
use pathwise_shared::ipc::{self, Ipc, LatestPublisher, LatestSubscriber};
use pathwise_shared::services::ServiceNames;
use pathwise_shared::{Header, Task, TaskOutcome, TaskState, TaskStatus};

/// One sender of tasks and follower of the controller's status.
pub struct TaskClient {
    publisher: LatestPublisher<Task>,
    status_sub: LatestSubscriber<TaskStatus>,
    producer: u64,
    seq: u64,
    next_id: u64,
    newest: Option<TaskStatus>,
}

/// Where one sent task stands, from the newest status.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum TaskView {
    /// The controller has not answered it yet.
    Unanswered,
    /// The task in force, with its outcome so far.
    InForce(TaskOutcome),
    /// Ended or refused (superseded, stopped, rejected, unreachable).
    Ended(TaskOutcome),
    /// Neither in force nor the controller's latest event, though it had been answered
    /// (a later task replaced it, and a still later event is what the status carries).
    Replaced,
}

impl TaskClient {
    /// Opens a task publisher and a status subscriber on `node` under `names`.
    pub fn open(node: &Node<Ipc>, names: &ServiceNames) -> Result<Self, String> {
        let publisher = ipc::task_publisher(node, &names.task()).map_err(|e| e.to_string())?;
        let status_sub = ipc::latest_subscriber::<TaskStatus>(node, &names.task_status())
            .map_err(|e| e.to_string())?;
        let producer = ipc::new_producer_id();
        Ok(Self {
            publisher,
            status_sub,
            producer,
            seq: 0,
            // ids that tell one sender's tasks from another's in logs and messages
            next_id: 1 + (producer >> 40) % 9_000 * 100,
            newest: None,
        })
    }

    /// A new task of `kind` with this sender's next id (its targets left at their defaults).
    pub fn new_task(&mut self, kind: u32) -> Task {
        let id = self.next_id;
        self.next_id += 1;
        Task {
            header: Header::new(0, self.producer, 0),
            task_id: id,
            kind,
            ..Task::default()
        }
    }

    /// Sends (or sends again) `task`, stamped `stamp_ns` on the stack's clock.
    pub fn send(&mut self, task: &Task, stamp_ns: i64) {
        self.seq += 1;
        let mut t = *task;
        t.header = Header::new(self.seq, self.producer, stamp_ns);
        let _ = self.publisher.send_copy(t);
    }

    /// The newest status, if one arrived since the last call (kept for [`TaskClient::last`]).
    pub fn poll(&mut self) -> Option<TaskStatus> {
        let s = ipc::take_latest(&self.status_sub)?;
        self.newest = Some(s);
        Some(s)
    }

    /// The newest status received so far.
    pub fn last(&self) -> Option<&TaskStatus> {
        self.newest.as_ref()
    }

    /// This sender's producer id.
    pub fn producer(&self) -> u64 {
        self.producer
    }

    /// Where `task` stands in `status`; `answered` tells whether it was answered before.
    pub fn view(&self, status: &TaskStatus, task: &Task, answered: bool) -> TaskView {
        let (p, id) = (self.producer, task.task_id);
        if status.current.is(p, id) {
            TaskView::InForce(status.current)
        } else if status.other.is(p, id) {
            TaskView::Ended(status.other)
        } else if answered {
            TaskView::Replaced
        } else {
            TaskView::Unanswered
        }
    }
}

/// Exit code of a task's final state: 0 reached, 1 failed, superseded or stopped, 2 refused
/// (rejected, unreachable).
pub fn exit_code(state: TaskState) -> i32 {
    match state {
        TaskState::Reached => 0,
        TaskState::Rejected | TaskState::Unreachable => 2,
        _ => 1,
    }
}
