//! The signals by which `--fault` reaches into a running controller (besides SIGKILL,
//! SIGSTOP and SIGCONT), defined once for the launcher that sends them and the controller
//! that handles them.

/// The controller publishes corrupt plans for one second of the clock.
pub const CORRUPT_PLANS: i32 = libc::SIGUSR1;

/// How many times longer each planner iteration takes while slowed down.
pub const SLOW_PLANNER_FACTOR: i64 = 10;

/// The controller's iterations take [`SLOW_PLANNER_FACTOR`] times as long from now on.
pub fn slow_planner() -> i32 {
    libc::SIGRTMIN() + 1
}

/// The controller iterates at its normal rate again.
pub fn normal_planner() -> i32 {
    libc::SIGRTMIN() + 2
}
