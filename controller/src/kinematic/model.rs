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
    /// Sine and cosine of each arm joint and (last slot) of the base yaw, kept current by the
    /// rollout step.
    pub sin_cos: [(f64, f64); MAX_ARM_DOF + 1],
}

/// (sin, cos) of `a + d` from those of `a` and a small `d` (|d| <= 0.1 rad: the series is
/// exact to 1e-12 there), without calling `sin_cos`.
#[inline]
fn rotate(sc: (f64, f64), d: f64) -> (f64, f64) {
    if d.abs() > 0.1 {
        // a large step (not a rollout step): no shortcut
        let (s, c) = sc;
        let (sd, cd) = d.sin_cos();
        return (s * cd + c * sd, c * cd - s * sd);
    }
    let d2 = d * d;
    let sd = d * (1.0 - d2 / 6.0 * (1.0 - d2 / 20.0 * (1.0 - d2 / 42.0)));
    let cd = 1.0 - d2 / 2.0 * (1.0 - d2 / 12.0 * (1.0 - d2 / 30.0));
    let (s, c) = sc;
    (s * cd + c * sd, c * cd - s * sd)
}

/// x' = cos(theta) v, y' = sin(theta) v, theta' = omega, q' = u_arm (eq. 34). Inputs:
/// [v, omega, arm joint velocities...]. A holonomic base ([`Self::holonomic`]) takes world
/// velocities instead: [x', y', theta', arm joint velocities...].
#[derive(Debug, Clone)]
pub struct KinematicManipulator {
    holonomic: bool,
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
            holonomic: false,
            arm: FastChain::with_prefix(&arm, &mount),
            mount,
            n,
            arm_joints: arm.joint_names.clone(),
            limits: arm.limits.clone(),
        })
    }

    /// The same arm on a holonomic base (the RoyalPanda's Ridgeback): inputs are the base's
    /// world velocities x', y', theta' and the arm's joint velocities.
    pub fn holonomic(desc: &RobotDescription, cfg: &KinematicConfig) -> Result<Self, ModelError> {
        Ok(Self {
            holonomic: true,
            ..Self::new(desc, cfg)?
        })
    }

    /// Number of base inputs: 2 (v, omega) or 3 (holonomic x', y', theta').
    pub fn base_inputs(&self) -> usize {
        if self.holonomic {
            3
        } else {
            2
        }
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
            sin_cos: [(0.0, 1.0); MAX_ARM_DOF + 1],
        };
        s.q[..self.n].copy_from_slice(&q[..self.n]);
        for i in 0..self.n {
            s.sin_cos[i] = s.q[i].sin_cos();
        }
        s.sin_cos[MAX_ARM_DOF] = base[2].sin_cos();
        self.update_frames(&mut s);
        s
    }

    #[inline]
    fn update_frames(&self, s: &mut KinematicState) {
        let (sy, cy) = s.sin_cos[MAX_ARM_DOF];
        let base = Frame {
            r: [cy, -sy, 0.0, sy, cy, 0.0, 0.0, 0.0, 1.0],
            p: [s.base[0], s.base[1], 0.0],
        };
        s.mount = base.apply(&self.mount.p);
        s.ee = self
            .arm
            .forward_sin_cos(&base, &s.q[..self.n], &s.sin_cos[..self.n]);
    }
}

impl Dynamics for KinematicManipulator {
    type State = KinematicState;

    fn input_dim(&self) -> usize {
        self.base_inputs() + self.n
    }

    #[inline]
    fn step(&mut self, s: &mut KinematicState, u: &[f64], dt: f64) {
        let w = if self.holonomic {
            s.base[0] += u[0] * dt;
            s.base[1] += u[1] * dt;
            u[2]
        } else {
            let (sin, cos) = s.sin_cos[MAX_ARM_DOF];
            s.base[0] += cos * u[0] * dt;
            s.base[1] += sin * u[0] * dt;
            u[1]
        };
        s.base[2] += w * dt;
        s.sin_cos[MAX_ARM_DOF] = rotate(s.sin_cos[MAX_ARM_DOF], w * dt);
        let b = self.base_inputs();
        for i in 0..self.n {
            let d = u[b + i] * dt;
            s.q[i] += d;
            s.sin_cos[i] = rotate(s.sin_cos[i], d);
        }
        self.update_frames(s);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use pathwise_shared::model::RobotDescription;

    #[test]
    fn incremental_sines_match_recomputed_frames_over_a_long_rollout() {
        let m0 = KinematicManipulator::new(
            &RobotDescription::royal_panda(),
            &KinematicConfig::default(),
        )
        .unwrap();
        let mut m = m0.clone();
        let q0 = [0.0, -0.785, 0.0, -2.356, 0.0, 1.571, 0.785];
        let mut s = m.state([0.1, -0.2, 0.3], &q0);
        let u = [0.4, -0.5, 1.0, -1.0, 0.7, 0.3, -0.9, 1.0, 0.5];
        for _ in 0..1000 {
            m.step(&mut s, &u, 0.01);
        }
        let fresh = m0.state(s.base, &s.q[..7]);
        for i in 0..9 {
            assert!((s.ee.r[i] - fresh.ee.r[i]).abs() < 1e-10);
        }
        for i in 0..3 {
            assert!((s.ee.p[i] - fresh.ee.p[i]).abs() < 1e-10);
        }
    }
}
