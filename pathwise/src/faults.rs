//! `--fault LIST`: scheduled fault injection, `EVENT@TIME` in simulated seconds.

/// A fault event.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum FaultKind {
    /// SIGKILL the controller (or the plan tool standing in for it).
    KillController,
    /// SIGSTOP the controller.
    StopController,
    /// SIGCONT the controller.
    ContController,
    /// Every controller iteration takes [`SLOW_PLANNER_FACTOR`](pathwise_shared::fault_signals::SLOW_PLANNER_FACTOR) times as long: on the simulated clock
    /// it plans every tenth period (in simulated time), on the realtime clock it sleeps nine
    /// iteration times after each (SIGRTMIN+1 to the controller).
    SlowController,
    /// The controller iterates at its normal rate again (SIGRTMIN+2).
    NormalController,
    /// SIGKILL the tracker.
    KillLowlevel,
    /// SIGKILL the bridge.
    KillSimbridge,
    /// Start again every process killed so far.
    Restart,
    /// The controller publishes corrupt plans (NaN, wrong dimensions, a time base far off)
    /// for one second of the clock (SIGUSR1 to the controller).
    CorruptPlan,
}

/// One scheduled fault.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct Fault {
    /// What happens.
    pub kind: FaultKind,
    /// When, in seconds of the clock from the start of the run.
    pub at_s: f64,
    /// When it was actually injected (seconds of the clock), once done.
    pub injected_at_s: Option<f64>,
}

/// Parses `kill-controller@5s,restart@7` (the `s` is optional).
pub fn parse_faults(list: &str) -> Result<Vec<Fault>, String> {
    let mut out = Vec::new();
    for item in list.split(',').map(str::trim).filter(|s| !s.is_empty()) {
        let (event, time) = item.split_once('@').ok_or_else(|| {
            format!("--fault: '{item}' is not EVENT@TIME (e.g. kill-controller@5s)")
        })?;
        let kind = match event {
            "kill-controller" => FaultKind::KillController,
            "stop-controller" => FaultKind::StopController,
            "cont-controller" => FaultKind::ContController,
            "slow-controller" => FaultKind::SlowController,
            "normal-controller" => FaultKind::NormalController,
            "kill-lowlevel" => FaultKind::KillLowlevel,
            "kill-simbridge" => FaultKind::KillSimbridge,
            "restart" => FaultKind::Restart,
            "corrupt-plan" => FaultKind::CorruptPlan,
            other => {
                return Err(format!(
                    "--fault: unknown event '{other}'; allowed: kill-controller, stop-controller, \
                     cont-controller, slow-controller, normal-controller, kill-lowlevel, kill-simbridge, restart, corrupt-plan"
                ))
            }
        };
        let t = time.trim_end_matches('s');
        let at_s: f64 = t
            .parse()
            .ok()
            .filter(|v: &f64| v.is_finite() && *v >= 0.0)
            .ok_or_else(|| {
                format!("--fault: time '{time}' of '{item}' is not a number of seconds >= 0")
            })?;
        out.push(Fault {
            kind,
            at_s,
            injected_at_s: None,
        });
    }
    out.sort_by(|a, b| a.at_s.total_cmp(&b.at_s));
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parses_a_list_in_time_order() {
        let f = parse_faults("restart@7s,kill-controller@5").unwrap();
        assert_eq!(f[0].kind, FaultKind::KillController);
        assert_eq!(f[0].at_s, 5.0);
        assert_eq!(f[1].kind, FaultKind::Restart);
    }

    #[test]
    fn names_the_bad_part() {
        assert!(parse_faults("explode@1s").unwrap_err().contains("explode"));
        assert!(parse_faults("restart@soon").unwrap_err().contains("soon"));
        assert!(parse_faults("restart").unwrap_err().contains("EVENT@TIME"));
    }
}
