use super::{FastChain, Frame};
use crate::model::Dynamics;
pub use pathwise_shared::config::KinematicConfig;
use pathwise_shared::model::{ModelError, RobotDescription, SerialChain};

/// Largest arm this model rolls out.
pub const MAX_ARM_DOF: usize = 12;

/// Rolled-out state: base pose, arm joints, and the end effector's frame after each step.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct KinematicState {
    /// Base x, y (m) and yaw (rad).
    pub base: [f64; 3],
    /// Arm joints (first `n` valid).
    pub q: [f64; MAX_ARM_DOF],
    /// End effector in the world.
    pub ee: Frame,
    /// Arm mount position in the world.
    pub mount: [f64; 3],
}

/// x' = cos(theta) v, y' = sin(theta) v, theta' = omega, q' = u_arm (eq. 34). Inputs:
/// [v, omega, arm joint velocities...].
#[derive(Debug, Clone)]
pub struct KinematicManipulator {
    arm: FastChain,
    mount: Frame,
    n: usize,
    /// Arm joint names, in q order.
    pub arm_joints: Vec<String>,
    /// Arm joint limits.
    pub limits: Vec<pathwise_shared::model::JointLimits>,
}

impl KinematicManipulator {
    /// The arm of `desc` from `cfg.arm_root` to `cfg.tip_link`, mounted where
    /// `cfg.base_link` -> `cfg.arm_root` puts it.
    pub fn new(desc: &RobotDescription, cfg: &KinematicConfig) -> Result<Self, ModelError> {
        let mount_chain = SerialChain::new(desc, Some(&cfg.base_link), &cfg.arm_root)?;
        let arm = SerialChain::new(desc, Some(&cfg.arm_root), &cfg.tip_link)?;
        let n = arm.dof();
        if n > MAX_ARM_DOF || mount_chain.dof() != 0 {
            return Err(ModelError::NotATree {
                file: desc.source.clone(),
                reason: format!(
                    "the kinematic model needs a fixed mount '{}' -> '{}' and at most {MAX_ARM_DOF} arm joints (found {} mount and {n} arm joints)",
                    cfg.base_link,
                    cfg.arm_root,
                    mount_chain.dof()
                ),
            });
        }
        let mount = Frame::from_isometry(&mount_chain.forward_kinematics(&[]));
        Ok(Self {
            arm: FastChain::with_prefix(&arm, &mount),
            mount,
            n,
            arm_joints: arm.joint_names.clone(),
            limits: arm.limits.clone(),
        })
    }

    /// Arm joints.
    pub fn arm_dof(&self) -> usize {
        self.n
    }

    /// A state at base pose `base` and arm configuration `q`, with its frames computed.
    pub fn state(&self, base: [f64; 3], q: &[f64]) -> KinematicState {
        let mut s = KinematicState {
            base,
            q: [0.0; MAX_ARM_DOF],
            ee: Frame::IDENTITY,
            mount: [0.0; 3],
        };
        s.q[..self.n].copy_from_slice(&q[..self.n]);
        self.update_frames(&mut s);
        s
    }

    #[inline]
    fn update_frames(&self, s: &mut KinematicState) {
        let base = Frame::planar(s.base[0], s.base[1], s.base[2]);
        s.mount = base.apply(&self.mount.p);
        s.ee = self.arm.forward(&base, &s.q[..self.n]);
    }
}

impl Dynamics for KinematicManipulator {
    type State = KinematicState;

    fn input_dim(&self) -> usize {
        2 + self.n
    }

    #[inline]
    fn step(&mut self, s: &mut KinematicState, u: &[f64], dt: f64) {
        let (v, w) = (u[0], u[1]);
        let (sin, cos) = s.base[2].sin_cos();
        s.base[0] += cos * v * dt;
        s.base[1] += sin * v * dt;
        s.base[2] += w * dt;
        for i in 0..self.n {
            s.q[i] += u[2 + i] * dt;
        }
        self.update_frames(s);
    }
}
