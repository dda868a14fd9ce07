use super::{clamp_velocity_to_position_limits, interpolate, slew, Interpolated, PlanGate};
use pathwise_shared::config::{ConfigError, PathwiseConfig};
use pathwise_shared::messages::{PlanLimits, PlanRejection};
use pathwise_shared::model::{JointLimits, SerialChain};
use pathwise_shared::{Command, Plan, RobotState, MAX_DOF};
use std::path::Path;

/// Everything the tracker needs to know, resolved from configuration and robot model once at
/// start. Per-joint arrays are in the chain's joint order.
#[derive(Debug, Clone)]
pub struct TrackerParams {
    /// Number of joints.
    pub n_dof: usize,
    /// Position, velocity and effort limits per joint.
    pub limits: [JointLimits; MAX_DOF],
    /// Acceleration limit per joint.
    pub accel: [f64; MAX_DOF],
    /// True for torque-controlled joints (PI); false for velocity-controlled ones.
    pub torque_joint: [bool; MAX_DOF],
    /// Proportional gain per joint (0 for velocity joints).
    pub kp: [f64; MAX_DOF],
    /// Integral gain per joint (0 for velocity joints).
    pub ki: [f64; MAX_DOF],
    /// Largest |Ki * integral| (Nm).
    pub integral_limit: f64,
    /// Largest torque change per tick (Nm).
    pub torque_rate_limit: f64,
    /// Tick period (s).
    pub dt: f64,
    /// Ramp-to-zero time (s).
    pub ramp_time: f64,
    /// Largest plan age (ns).
    pub plan_max_age_ns: i64,
    /// What the plan gate accepts.
    pub plan_limits: PlanLimits,
}

impl TrackerParams {
    /// Resolves the configuration against the chain; `file` names the configuration in errors.
    pub fn from_config(
        cfg: &PathwiseConfig,
        chain: &SerialChain,
        file: &Path,
    ) -> Result<Self, ConfigError> {
        let n = chain.dof();
        if n > MAX_DOF {
            return Err(ConfigError::invalid(
                file,
                "robot.tip_link",
                &cfg.robot.tip_link,
                format!("a chain of at most {MAX_DOF} actuated joints (this one has {n})"),
            ));
        }
        cfg.robot.check_against(file, chain)?;
        let mut p = Self {
            n_dof: n,
            limits: [JointLimits {
                lower: 0.0,
                upper: 0.0,
                velocity: 0.0,
                effort: 0.0,
            }; MAX_DOF],
            accel: [0.0; MAX_DOF],
            torque_joint: [false; MAX_DOF],
            kp: [0.0; MAX_DOF],
            ki: [0.0; MAX_DOF],
            integral_limit: cfg.tracker.integral_limit,
            torque_rate_limit: cfg.tracker.torque_rate_limit,
            dt: 1.0 / cfg.tracker.rate_hz,
            ramp_time: cfg.tracker.ramp_time_s,
            plan_max_age_ns: (cfg.tracker.plan_max_age_s * 1e9) as i64,
            plan_limits: PlanLimits {
                n_dof: n,
                time_tolerance_ns: (cfg.tracker.plan_time_tolerance_s * 1e9) as i64,
                velocity_sanity_factor: 4.0,
            },
        };
        for (name, lim) in chain.joint_names.iter().zip(&chain.limits) {
            if lim.velocity <= 0.0 {
                return Err(ConfigError::invalid(
                    file,
                    "robot.urdf",
                    format!("joint '{name}' has no velocity limit"),
                    "every driven joint needs <limit velocity=\"...\"> in the URDF",
                ));
            }
        }
        let mut k = 0;
        for (j, name) in chain.joint_names.iter().enumerate() {
            p.limits[j] = chain.limits[j];
            p.accel[j] = cfg.robot.acceleration_limits[j];
            if !cfg.robot.velocity_joints.contains(name) {
                p.torque_joint[j] = true;
                if k >= cfg.tracker.kp.len() {
                    return Err(ConfigError::invalid(
                        file,
                        "tracker.kp",
                        cfg.tracker.kp.len(),
                        "one gain per torque-controlled joint (too few)",
                    ));
                }
                p.kp[j] = cfg.tracker.kp[k];
                p.ki[j] = cfg.tracker.ki[k];
                k += 1;
            }
        }
        if k != cfg.tracker.kp.len() {
            return Err(ConfigError::invalid(
                file,
                "tracker.kp",
                cfg.tracker.kp.len(),
                format!("one gain per torque-controlled joint ({k})"),
            ));
        }
        Ok(p)
    }

    /// Velocity limits as a slice.
    pub fn velocity_limits(&self) -> [f64; MAX_DOF] {
        let mut v = [0.0; MAX_DOF];
        for (v, l) in v.iter_mut().zip(&self.limits) {
            *v = l.velocity;
        }
        v
    }
}

/// What one tick sees.
#[derive(Debug, Clone, Copy)]
pub struct TickInput<'a> {
    /// Current clock time (ns).
    pub now_ns: i64,
    /// Newest state.
    pub state: &'a RobotState,
    /// False when the state is older than its age limit (bridge dead or stalled).
    pub state_fresh: bool,
}

/// What one tick did.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TickOutcome {
    /// Age of the plan in use (ns), if there is one.
    pub plan_age_ns: Option<i64>,
    /// True while ramping down or holding.
    pub safe_stop: bool,
    /// True on the tick the safe-stop ramp began.
    pub entered_safe_stop: bool,
    /// Largest |velocity command| / limit of this tick.
    pub velocity_ratio: f64,
}

/// The tracker: plan gate, reference generation with the safety ramp, PI and clamps.
pub struct Tracker {
    params: TrackerParams,
    vel_limits: [f64; MAX_DOF],
    gate: PlanGate,
    u_ref: [f64; MAX_DOF],
    ramp_step: [f64; MAX_DOF],
    integral: [f64; MAX_DOF],
    tau: [f64; MAX_DOF],
    stopping: bool,
    safe_stops: u64,
    scratch: [f64; MAX_DOF],
    /// Producer of the states in use: a new one is a new bridge, hence a new world.
    state_producer: u64,
    /// Stamp of the first state of the current world; older plans are never acted on.
    world_start_ns: i64,
    world_changes: u64,
}

impl Tracker {
    /// A tracker that starts in safe stop (no plan yet).
    pub fn new(params: TrackerParams) -> Self {
        Self {
            vel_limits: params.velocity_limits(),
            gate: PlanGate::new(params.plan_limits),
            params,
            u_ref: [0.0; MAX_DOF],
            ramp_step: [0.0; MAX_DOF],
            integral: [0.0; MAX_DOF],
            tau: [0.0; MAX_DOF],
            stopping: true,
            safe_stops: 0,
            scratch: [0.0; MAX_DOF],
            state_producer: 0,
            world_start_ns: i64::MIN,
            world_changes: 0,
        }
    }

    /// The parameters.
    pub fn params(&self) -> &TrackerParams {
        &self.params
    }

    /// Offers a received plan to the gate (validated; never actuated if rejected).
    pub fn offer_plan(&mut self, plan: &Plan, now_ns: i64) -> Result<(), PlanRejection> {
        let n = self.params.n_dof;
        self.gate.offer(plan, &self.vel_limits[..n], now_ns)
    }

    /// Plans rejected so far.
    pub fn rejected_plans(&self) -> u64 {
        self.gate.rejected()
    }

    /// Transitions into safe stop so far (the initial one, before any plan, not counted).
    pub fn safe_stops(&self) -> u64 {
        self.safe_stops
    }

    /// Times the states' producer changed (a restarted bridge: a new world).
    pub fn world_changes(&self) -> u64 {
        self.world_changes
    }

    /// A state from a new producer is a new world (a restarted bridge): no plan computed
    /// before it is acted on, the reference restarts from the measured velocity and the
    /// integrators from zero.
    fn follow_world(&mut self, state: &RobotState, fresh: bool) {
        let producer = state.header.producer_id;
        if producer == self.state_producer || producer == 0 {
            return;
        }
        if self.state_producer != 0 {
            self.world_changes += 1;
            self.world_start_ns = state.header.stamp_ns;
            let n = self.params.n_dof;
            for j in 0..n {
                let measured = if fresh { state.qdot[j] } else { 0.0 };
                self.u_ref[j] = self.params.limits[j].clamp_velocity(measured);
                self.integral[j] = 0.0;
                if self.stopping {
                    self.ramp_step[j] = self.ramp_step_from(j);
                }
            }
        }
        self.state_producer = producer;
    }

    /// Per-tick ramp decrement of joint `j` that brings its reference to zero within the ramp
    /// time, never decelerating beyond the limit.
    fn ramp_step_from(&self, j: usize) -> f64 {
        let p = &self.params;
        (self.u_ref[j].abs() * p.dt / p.ramp_time)
            .min(p.accel[j] * p.dt)
            .max(1e-9)
    }

    /// Takes the latest rejection reason, for once-per-burst logging.
    pub fn take_last_rejection(&mut self) -> Option<PlanRejection> {
        self.gate.take_last_rejection()
    }

    /// One tick: writes the command into `out`. Never allocates, never blocks.
    pub fn tick(&mut self, input: TickInput<'_>, out: &mut Command) -> TickOutcome {
        self.follow_world(input.state, input.state_fresh);
        let p = &self.params;
        let n = p.n_dof;
        let (q, qdot) = (&input.state.q, &input.state.qdot);
        // 1. Reference from the plan, if plan and state are healthy and of the same world.
        let mut plan_age_ns = None;
        let mut healthy = input.state_fresh;
        match self.gate.current() {
            Some(plan) => {
                let age = input.now_ns - plan.header.stamp_ns;
                plan_age_ns = Some(age);
                if age > p.plan_max_age_ns
                    || plan.header.stamp_ns < self.world_start_ns
                    || interpolate(plan, input.now_ns, &mut self.scratch) == Interpolated::PastEnd
                {
                    healthy = false;
                }
            }
            None => healthy = false,
        }
        let mut entered = false;
        out.plan_stamp_ns = match self.gate.current() {
            Some(plan) if healthy => plan.header.stamp_ns,
            _ => 0,
        };
        if healthy {
            self.stopping = false;
            for j in 0..n {
                // acceleration-limited reference, then velocity and position-limit clamps
                let target = slew(self.u_ref[j], self.scratch[j], p.accel[j] * p.dt);
                self.u_ref[j] =
                    clamp_velocity_to_position_limits(target, q[j], &p.limits[j], p.accel[j]);
            }
        } else {
            if !self.stopping {
                // ramp to zero within ramp_time, never decelerating beyond the limit
                self.stopping = true;
                self.safe_stops += 1;
                entered = true;
                for j in 0..n {
                    self.ramp_step[j] = self.ramp_step_from(j);
                }
            }
            for j in 0..n {
                let v = slew(self.u_ref[j], 0.0, self.ramp_step[j]);
                self.u_ref[j] = if input.state_fresh {
                    clamp_velocity_to_position_limits(v, q[j], &p.limits[j], p.accel[j])
                } else {
                    v
                };
            }
        }
        // 2. Commands: velocity joints take the reference; torque joints run PI (eq. 23).
        let mut ratio: f64 = 0.0;
        for j in 0..n {
            let lim = &p.limits[j];
            let v = lim.clamp_velocity(self.u_ref[j]);
            out.velocity[j] = v;
            ratio = ratio.max(v.abs() / lim.velocity);
            out.effort[j] = if p.torque_joint[j] {
                let tau = if input.state_fresh {
                    let e = v - qdot[j];
                    let i_max = if p.ki[j] > 0.0 {
                        p.integral_limit / p.ki[j]
                    } else {
                        0.0
                    };
                    self.integral[j] = (self.integral[j] + e * p.dt).clamp(-i_max, i_max);
                    p.kp[j] * e + p.ki[j] * self.integral[j]
                } else {
                    // never integrate against a frozen state: let go, the arm holds itself
                    self.integral[j] = 0.0;
                    0.0
                };
                self.tau[j] = lim.clamp_effort(slew(self.tau[j], tau, p.torque_rate_limit));
                self.tau[j]
            } else {
                0.0
            };
        }
        for j in n..MAX_DOF {
            out.velocity[j] = 0.0;
            out.effort[j] = 0.0;
        }
        out.n_dof = n as u32;
        out.safe_stop = u32::from(self.stopping);
        TickOutcome {
            plan_age_ns,
            safe_stop: self.stopping,
            entered_safe_stop: entered,
            velocity_ratio: ratio,
        }
    }
}
