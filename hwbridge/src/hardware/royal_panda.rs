//! The RoyalPanda as one piece of hardware: a Panda arm and a holonomic base, mapped onto the
//! model's joint order.

use super::{
    ArmDriver, ArmError, ArmReading, BaseDriver, BaseError, ObjectSource, ARM_DOF, BASE_DOF,
};
use pathwise_shared::{RobotState, MAX_DOF};

/// What the bridge loop drives: read the state, write a command, stop safely.
pub trait HardwareInterface {
    /// Joints, in the model's order.
    fn dof(&self) -> usize;
    /// Blocks until the hardware's next state (its clock clocks the bridge) and writes
    /// positions, velocities and measured efforts into `state`.
    fn read_state(&mut self, state: &mut RobotState) -> Result<(), HardwareError>;
    /// Applies this cycle's command: velocities to the velocity-commanded joints, efforts to
    /// the torque-commanded ones (both already checked and clamped by the bridge).
    fn write_command(&mut self, velocity: &[f64], effort: &[f64]) -> Result<(), HardwareError>;
    /// Stops everything: the base at zero velocity, the arm's motion ended. Idempotent.
    fn safe_stop(&mut self);
    /// Base velocity commands that could not be carried out.
    fn dropped_base_commands(&self) -> u64;
    /// States whose object configuration was older than [`OBJECT_STALE_NS`] (its last
    /// value was published).
    fn stale_object_states(&self) -> u64 {
        0
    }
}

/// An object measurement older than this (ns) counts as stale.
pub const OBJECT_STALE_NS: i64 = 100_000_000;

/// Why a hardware cycle failed.
#[derive(Debug, Clone, Copy, PartialEq, Eq, thiserror::Error)]
pub enum HardwareError {
    /// The arm failed.
    #[error("arm: {0}")]
    Arm(#[from] ArmError),
    /// The base failed.
    #[error("base: {0}")]
    Base(#[from] BaseError),
}

/// The hardware could not be brought up.
#[derive(Debug, thiserror::Error)]
#[error("cannot start the {device} at '{address}': {reason}")]
pub struct StartError {
    /// Which device ("arm", "base", "robot model").
    pub device: &'static str,
    /// Its address (or the configuration key that names it).
    pub address: String,
    /// What went wrong, and what to check.
    pub reason: String,
}

/// A Panda arm and a base, mapped onto the model's joints.
pub struct RoyalPandaHardware {
    arm: Box<dyn ArmDriver>,
    base: Box<dyn BaseDriver>,
    arm_joints: [usize; ARM_DOF],
    base_joints: [usize; BASE_DOF],
    n: usize,
    reading: ArmReading,
    stopped: bool,
    object: Option<Box<dyn ObjectSource>>,
    stale_object: u64,
}

impl RoyalPandaHardware {
    /// Maps `joint_names` (the model's order): the `velocity_joints` are the base (three of
    /// them, x, y, yaw in model order), the other seven the arm.
    pub fn new(
        joint_names: &[String],
        velocity_joints: &[String],
        arm: Box<dyn ArmDriver>,
        base: Box<dyn BaseDriver>,
    ) -> Result<Self, StartError> {
        let model_error = |reason: String| StartError {
            device: "robot model",
            address: "robot.velocity_joints".into(),
            reason,
        };
        let base_idx: Vec<usize> = (0..joint_names.len())
            .filter(|j| velocity_joints.contains(&joint_names[*j]))
            .collect();
        let arm_idx: Vec<usize> = (0..joint_names.len())
            .filter(|j| !velocity_joints.contains(&joint_names[*j]))
            .collect();
        if base_idx.len() != BASE_DOF || arm_idx.len() != ARM_DOF || joint_names.len() > MAX_DOF {
            return Err(model_error(format!(
                "hwbridge drives a 3-joint velocity-commanded base and a 7-joint torque-commanded \
                 Panda; the model has {} velocity joints and {} torque joints ({joint_names:?})",
                base_idx.len(),
                arm_idx.len()
            )));
        }
        Ok(Self {
            arm_joints: arm_idx.try_into().expect("checked length"),
            base_joints: base_idx.try_into().expect("checked length"),
            n: joint_names.len(),
            arm,
            base,
            reading: ArmReading::default(),
            stopped: false,
            object: None,
            stale_object: 0,
        })
    }

    /// Adds the object's configuration (motion capture) to every state.
    pub fn with_object(mut self, object: Box<dyn ObjectSource>) -> Self {
        self.object = Some(object);
        self
    }

    /// The arm's description and the base's, for logs.
    pub fn describe(&self) -> String {
        let object = self
            .object
            .as_ref()
            .map(|o| format!("; {}", o.describe()))
            .unwrap_or_default();
        format!(
            "arm: {}; base: {}{object}",
            self.arm.describe(),
            self.base.describe()
        )
    }
}

impl HardwareInterface for RoyalPandaHardware {
    fn dof(&self) -> usize {
        self.n
    }

    fn read_state(&mut self, state: &mut RobotState) -> Result<(), HardwareError> {
        self.arm.read(&mut self.reading)?;
        let (mut q, mut qd) = ([0.0; BASE_DOF], [0.0; BASE_DOF]);
        self.base.read(&mut q, &mut qd)?;
        state.n_dof = self.n as u32;
        for (k, &j) in self.arm_joints.iter().enumerate() {
            state.q[j] = self.reading.q[k];
            state.qdot[j] = self.reading.dq[k];
            state.effort[j] = self.reading.tau[k];
        }
        for (k, &j) in self.base_joints.iter().enumerate() {
            state.q[j] = q[k];
            state.qdot[j] = qd[k];
            state.effort[j] = 0.0;
        }
        if let Some(o) = self.object.as_mut() {
            let at = o.read(&mut state.object_q[0], &mut state.object_qdot[0]);
            if pathwise_shared::clock::monotonic_ns() - at > OBJECT_STALE_NS {
                self.stale_object += 1;
            }
        }
        Ok(())
    }

    fn write_command(&mut self, velocity: &[f64], effort: &[f64]) -> Result<(), HardwareError> {
        let mut tau = [0.0; ARM_DOF];
        for (k, &j) in self.arm_joints.iter().enumerate() {
            tau[k] = effort[j];
        }
        let mut v = [0.0; BASE_DOF];
        for (k, &j) in self.base_joints.iter().enumerate() {
            v[k] = velocity[j];
        }
        // the base first: an arm failure must not leave the base on its last velocity
        let base = self.base.write(&v);
        self.arm.write(&tau)?;
        base?;
        self.stopped = false;
        Ok(())
    }

    fn safe_stop(&mut self) {
        if !self.stopped {
            self.base.stop();
            self.arm.stop();
            self.stopped = true;
        }
    }

    fn dropped_base_commands(&self) -> u64 {
        self.base.dropped_commands()
    }

    fn stale_object_states(&self) -> u64 {
        self.stale_object
    }
}
