//! Clocks. Every process on one machine stamps with CLOCK_MONOTONIC, or, in simulated-clock
//! mode, follows the time stamps the bridge publishes with its state.

use serde::{Deserialize, Serialize};

/// Which clock the stack follows.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "lowercase")]
pub enum ClockMode {
    /// The bridge publishes simulated time and advances it in lock-step with the tracker;
    /// runs are independent of machine load (as ROS's use_sim_time).
    #[default]
    Sim,
    /// Wall-clock CLOCK_MONOTONIC; the bridge steps at 1 kHz of real time.
    Realtime,
}

impl std::str::FromStr for ClockMode {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        Self::ALL
            .into_iter()
            .find(|m| m.as_str() == s)
            .ok_or_else(|| {
                let names: Vec<_> = Self::ALL.iter().map(|m| m.as_str()).collect();
                format!("clock '{s}' is not one of: {}", names.join(", "))
            })
    }
}

impl ClockMode {
    /// Every mode, in the order the error of [`str::parse`] lists them.
    pub const ALL: [ClockMode; 2] = [Self::Sim, Self::Realtime];

    /// Name as used in configuration and reports.
    pub fn as_str(self) -> &'static str {
        match self {
            Self::Sim => "sim",
            Self::Realtime => "realtime",
        }
    }
}

/// CLOCK_MONOTONIC in nanoseconds.
pub fn monotonic_ns() -> i64 {
    let mut ts = libc::timespec {
        tv_sec: 0,
        tv_nsec: 0,
    };
    // SAFETY: clock_gettime writes into the valid timespec we pass.
    unsafe { libc::clock_gettime(libc::CLOCK_MONOTONIC, &mut ts) };
    ts.tv_sec * 1_000_000_000 + ts.tv_nsec
}

/// CLOCK_MONOTONIC time (ns) this process started: the process's start time from
/// `/proc/self/stat`, read on the first call (falls back to the first call's time where /proc
/// is not readable). Reported in every process's statistics, so `pathwise status` gives
/// uptimes.
pub fn process_started_ns() -> i64 {
    static STARTED: std::sync::OnceLock<i64> = std::sync::OnceLock::new();
    *STARTED.get_or_init(|| start_time_from_proc().unwrap_or_else(monotonic_ns))
}

/// Field 22 of `/proc/self/stat` (start time in clock ticks since boot; CLOCK_MONOTONIC counts
/// from boot too, less the time suspended, which a robot PC does not do while it runs).
fn start_time_from_proc() -> Option<i64> {
    let stat = std::fs::read_to_string("/proc/self/stat").ok()?;
    // the command name (field 2) is in parentheses and may hold spaces
    let rest = &stat[stat.rfind(')')? + 2..];
    let ticks: i64 = rest.split(' ').nth(19)?.parse().ok()?;
    // SAFETY: sysconf has no memory effects.
    let hz = unsafe { libc::sysconf(libc::_SC_CLK_TCK) };
    (hz > 0).then(|| ticks * (1_000_000_000 / hz as i64))
}

/// Sleeps until the absolute CLOCK_MONOTONIC time `deadline_ns` (clock_nanosleep with
/// TIMER_ABSTIME), so that the period does not drift with the work done in each cycle.
pub fn sleep_until_ns(deadline_ns: i64) {
    let ts = libc::timespec {
        tv_sec: (deadline_ns / 1_000_000_000) as libc::time_t,
        tv_nsec: (deadline_ns % 1_000_000_000) as libc::c_long,
    };
    loop {
        // SAFETY: valid timespec; a null remainder is allowed with TIMER_ABSTIME.
        let rc = unsafe {
            libc::clock_nanosleep(
                libc::CLOCK_MONOTONIC,
                libc::TIMER_ABSTIME,
                &ts,
                std::ptr::null_mut(),
            )
        };
        if rc != libc::EINTR {
            break;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_clock_parses_from_its_name_and_a_wrong_one_is_told_the_names() {
        for m in ClockMode::ALL {
            assert_eq!(m.as_str().parse::<ClockMode>(), Ok(m));
        }
        assert_eq!(
            "wall".parse::<ClockMode>(),
            Err("clock 'wall' is not one of: sim, realtime".to_string())
        );
    }
}
