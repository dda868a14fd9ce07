//! Service names. Every process derives its names from one prefix, so that stacks (and tests)
//! with different prefixes run side by side without seeing each other.

/// Default service prefix.
pub const DEFAULT_PREFIX: &str = "pathwise";

/// The names of the services of one stack.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct ServiceNames {
    prefix: String,
}

impl ServiceNames {
    /// Names under `prefix` (e.g. `pathwise` or a unique test prefix).
    pub fn new(prefix: &str) -> Self {
        Self {
            prefix: prefix.trim_end_matches('/').to_string(),
        }
    }
    /// The prefix.
    pub fn prefix(&self) -> &str {
        &self.prefix
    }
    /// Robot and world state, published by the bridge at 1 kHz; also the simulated clock.
    pub fn state(&self) -> String {
        format!("{}/state", self.prefix)
    }
    /// Tracker commands to the bridge.
    pub fn command(&self) -> String {
        format!("{}/command", self.prefix)
    }
    /// Optimal input sequences, from the controller or the plan tool.
    pub fn plan(&self) -> String {
        format!("{}/plan", self.prefix)
    }
    /// Tasks for the controller.
    pub fn task(&self) -> String {
        format!("{}/task", self.prefix)
    }
    /// The controller's answers to tasks ([`crate::TaskStatus`]).
    pub fn task_status(&self) -> String {
        format!("{}/task_status", self.prefix)
    }
    /// Planner statistics.
    pub fn planner_stats(&self) -> String {
        format!("{}/planner_stats", self.prefix)
    }
    /// Pushes on the simulated robot (simbridge only).
    pub fn disturbance(&self) -> String {
        format!("{}/disturbance", self.prefix)
    }
    /// The obstacles around the robot ([`crate::ObstacleStates`]), from the bridge.
    pub fn obstacles(&self) -> String {
        format!("{}/obstacles", self.prefix)
    }
    /// Obstacles from outside the bridge ([`crate::ObstacleStates`]), from `pathwise ros2`:
    /// the planner plans with these and the bridge's together.
    pub fn external_obstacles(&self) -> String {
        format!("{}/external_obstacles", self.prefix)
    }
    /// Tracker statistics.
    pub fn tracker_stats(&self) -> String {
        format!("{}/tracker_stats", self.prefix)
    }
}
