//! One hardware cycle of the bridge: read the state (blocking on the hardware's clock),
//! publish it, take the newest command, check it, send it. Allocation-free after warm-up
//! (`tests/tests/hwbridge_no_alloc.rs`).

use crate::bridge_loop::{track_safety, HwbridgeSummary};
use crate::command_gate::CommandGate;
use crate::hardware::{HardwareError, HardwareInterface};
use crate::obstacle_feed::ObstacleFeed;
use pathwise_shared::clock::monotonic_ns;
use pathwise_shared::ipc::{self, Ipc, IpcError, LatestPublisher, LatestSubscriber};
use pathwise_shared::model::SerialChain;
use pathwise_shared::services::ServiceNames;
use pathwise_shared::{Command, Header, RobotState, MAX_DOF};

/// The loop's ports, checks and buffers, all made before the hardware starts (once an arm's
/// torque control runs it needs a command every millisecond).
pub struct BridgeLoop {
    state_pub: LatestPublisher<RobotState>,
    cmd_sub: LatestSubscriber<Command>,
    gate: CommandGate,
    cycle_us: Vec<f64>,
    notifier: pathwise_shared::sd_notify::Notifier,
    producer: u64,
    state: RobotState,
    cmd: Option<Command>,
    velocity: [f64; MAX_DOF],
    effort: [f64; MAX_DOF],
    in_hold: bool,
    first_ns: Option<i64>,
    last_ns: Option<i64>,
    obstacles: Option<ObstacleFeed>,
}

impl BridgeLoop {
    /// Opens the state publisher and the command subscriber under `names` on `node`.
    pub fn open(
        node: &iceoryx2::node::Node<Ipc>,
        names: &ServiceNames,
        gate: CommandGate,
    ) -> Result<Self, IpcError> {
        Ok(Self {
            state_pub: ipc::sole_publisher::<RobotState>(node, &names.state())?,
            cmd_sub: ipc::latest_subscriber::<Command>(node, &names.command())?,
            gate,
            // statistics for 17 minutes of cycles, touched now rather than in the loop
            cycle_us: pathwise_shared::rt::prefaulted_vec(1 << 20),
            notifier: pathwise_shared::sd_notify::Notifier::from_env(),
            producer: ipc::new_producer_id(),
            state: RobotState::default(),
            cmd: None,
            velocity: [0.0; MAX_DOF],
            effort: [0.0; MAX_DOF],
            in_hold: false,
            first_ns: None,
            last_ns: None,
            obstacles: None,
        })
    }

    /// Publishes `feed`'s obstacles from the loop (every tenth cycle).
    pub fn with_obstacles(mut self, feed: Option<ObstacleFeed>) -> Self {
        self.obstacles = feed;
        self
    }

    /// The obstacle feed, if any.
    pub fn obstacles(&self) -> Option<&ObstacleFeed> {
        self.obstacles.as_ref()
    }

    /// One cycle; an error is the hardware's (the caller stops and exits).
    pub fn cycle(
        &mut self,
        hw: &mut dyn HardwareInterface,
        chain: &SerialChain,
        summary: &mut HwbridgeSummary,
    ) -> Result<(), HardwareError> {
        hw.read_state(&mut self.state)?;
        let now = monotonic_ns();
        let t0 = *self.first_ns.get_or_insert(now);
        if let Some(prev) = self.last_ns.replace(now) {
            summary.max_state_gap_us = summary.max_state_gap_us.max((now - prev) as f64 * 1e-3);
        }
        summary.cycles += 1;
        self.state.header = Header::new(summary.cycles, self.producer, now);
        self.state.watchdog_stop = u32::from(self.in_hold);
        self.state.watchdog_stops = summary.watchdog_stops as u32;
        self.state.pid = std::process::id();
        self.state.started_wall_ns = pathwise_shared::clock::process_started_ns();
        self.state.wall_ns = now;
        let _ = self.state_pub.send_copy(self.state);
        if let Some(f) = self.obstacles.as_mut() {
            f.cycle(summary.cycles, (now - t0) as f64 * 1e-9, now);
        }
        self.notifier.ready("publishing state");
        self.notifier.watchdog();
        track_safety(chain, &self.state, summary);
        summary.object_final = self.state.object_q[0];
        if let Some(c) = ipc::take_latest(&self.cmd_sub) {
            self.cmd = Some(c);
        }
        let o = self.gate.apply(
            now,
            self.cmd.as_ref(),
            &self.state,
            &mut self.velocity,
            &mut self.effort,
        );
        summary.clamped_values += u64::from(o.clamped);
        match o.stale {
            Some(reason) => {
                summary.watchdog_cycles += 1;
                if !self.in_hold && self.cmd.is_some() {
                    tracing::warn!("hwbridge: command {reason:?}; holding the robot");
                    summary.watchdog_stops += 1;
                }
                self.in_hold = true;
            }
            None => {
                if self.in_hold && summary.watchdog_stops > 0 {
                    tracing::info!("hwbridge: commands fresh again; hold released");
                }
                self.in_hold = false;
            }
        }
        let n = chain.dof();
        hw.write_command(&self.velocity[..n], &self.effort[..n])?;
        if self.cycle_us.len() < self.cycle_us.capacity() {
            self.cycle_us.push((monotonic_ns() - now) as f64 * 1e-3);
        }
        summary.seconds = (now - t0) as f64 * 1e-9;
        Ok(())
    }

    /// Tells systemd the bridge is stopping and writes the cycle-time percentiles.
    pub fn finish(&mut self, summary: &mut HwbridgeSummary) {
        self.notifier.stopping();
        let c = &mut self.cycle_us;
        c.sort_by(f64::total_cmp);
        let pick = |q: f64| {
            c.get(((c.len() as f64 * q) as usize).min(c.len().saturating_sub(1)))
                .copied()
                .unwrap_or(0.0)
        };
        summary.cycle_us_p50 = pick(0.5);
        summary.cycle_us_p99 = pick(0.99);
        summary.cycle_us_max = pick(1.0);
    }
}
