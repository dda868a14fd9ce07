use super::{FastChain, Frame};
use crate::model::Dynamics;
use pathwise_shared::config::{BaseKind, RobotConfig};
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
/// exact to 1e-12 there), without calling `sin_cos`; the series' factorials as products with
/// their reciprocals (a division costs several multiplications' time).
#[inline]
pub(crate) fn sin_cos_after(sc: (f64, f64), d: f64) -> (f64, f64) {
    if d.abs() > 0.1 {
        // a large step (not a rollout step): no shortcut
        let (s, c) = sc;
        let (sd, cd) = d.sin_cos();
        return (s * cd + c * sd, c * cd - s * sd);
    }
    let d2 = d * d;
    let sd = d * (1.0 - d2 * (1.0 / 6.0) * (1.0 - d2 * (1.0 / 20.0) * (1.0 - d2 * (1.0 / 42.0))));
    let cd = 1.0 - d2 * 0.5 * (1.0 - d2 * (1.0 / 12.0) * (1.0 - d2 * (1.0 / 30.0)));
    let (s, c) = sc;
    (s * cd + c * sd, c * cd - s * sd)
}

/// x' = cos(theta) v, y' = sin(theta) v, theta' = omega, q' = u_arm (eq. 34). Inputs:
/// [v, omega, arm joint velocities...]. A holonomic base takes world velocities instead:
/// [x', y', theta', arm joint velocities...]; an arm on a fixed stand only its joints'.
#[derive(Debug, Clone)]
pub struct KinematicManipulator {
    base: BaseKind,
    arm: FastChain,
    mount: Frame,
    n: usize,
    reach: f64,
    /// Arm joint names, in q order.
    pub arm_joints: Vec<String>,
    /// Arm joint limits.
    pub limits: Vec<pathwise_shared::model::JointLimits>,
}

impl KinematicManipulator {
    /// The arm of `desc` from `robot.arm_root` to `robot.tip_link`, mounted where
    /// `robot.base_link` -> `robot.arm_root` puts it, on the base `robot.base` names.
    pub fn new(desc: &RobotDescription, robot: &RobotConfig) -> Result<Self, ModelError> {
        Self::with_base(desc, robot, robot.base)
    }

    /// The same arm on a base of kind `base`.
    pub fn with_base(
        desc: &RobotDescription,
        robot: &RobotConfig,
        base: BaseKind,
    ) -> Result<Self, ModelError> {
        let mount_chain = SerialChain::new(desc, Some(&robot.base_link), &robot.arm_root)?;
        let arm = SerialChain::new(desc, Some(&robot.arm_root), &robot.tip_link)?;
        let n = arm.dof();
        if n > MAX_ARM_DOF || mount_chain.dof() != 0 {
            return Err(ModelError::NotATree {
                file: desc.source.clone(),
                reason: format!(
                    "the kinematic model needs a fixed mount '{}' -> '{}' and at most {MAX_ARM_DOF} arm joints (found {} mount and {n} arm joints)",
                    robot.base_link,
                    robot.arm_root,
                    mount_chain.dof()
                ),
            });
        }
        let mount = Frame::from_isometry(&mount_chain.forward_kinematics(&[]));
        let reach = sampled_reach(&arm);
        Ok(Self {
            base,
            reach,
            arm: FastChain::with_prefix(&arm, &mount),
            mount,
            n,
            arm_joints: arm.joint_names.clone(),
            limits: arm.limits.clone(),
        })
    }

    /// How far the tool gets from the arm's mount (m): see [`sampled_reach`].
    pub fn reach_bound(&self) -> f64 {
        self.reach
    }

    /// How the arm is carried.
    pub fn base(&self) -> BaseKind {
        self.base
    }

    /// Number of base inputs: 0 (fixed stand), 2 (v, omega) or 3 (holonomic x', y', theta').
    pub fn base_inputs(&self) -> usize {
        self.base.inputs()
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
        let w = match self.base {
            BaseKind::Holonomic => {
                s.base[0] += u[0] * dt;
                s.base[1] += u[1] * dt;
                u[2]
            }
            BaseKind::Differential => {
                let (sin, cos) = s.sin_cos[MAX_ARM_DOF];
                s.base[0] += cos * u[0] * dt;
                s.base[1] += sin * u[0] * dt;
                u[1]
            }
            BaseKind::Fixed => 0.0,
        };
        s.base[2] += w * dt;
        s.sin_cos[MAX_ARM_DOF] = sin_cos_after(s.sin_cos[MAX_ARM_DOF], w * dt);
        let b = self.base_inputs();
        for i in 0..self.n {
            let d = u[b + i] * dt;
            s.q[i] += d;
            s.sin_cos[i] = sin_cos_after(s.sin_cos[i], d);
        }
        self.update_frames(s);
    }
}

/// Uniform numbers in [0, 1) from a fixed `seed` (xorshift64*: enough for spreading
/// configuration samples; deterministic).
pub(crate) fn uniform_samples(seed: u64) -> impl FnMut() -> f64 {
    let mut state = seed;
    move || {
        state ^= state >> 12;
        state ^= state << 25;
        state ^= state >> 27;
        (state.wrapping_mul(0x2545_f491_4f6c_dd1d) >> 11) as f64 / (1u64 << 53) as f64
    }
}

/// Draws each of `q` uniformly within its joint's `limits` (a continuous joint over one
/// turn) from `uniform`.
pub(crate) fn draw_within(
    q: &mut [f64],
    limits: &[pathwise_shared::model::JointLimits],
    uniform: &mut impl FnMut() -> f64,
) {
    for (v, l) in q.iter_mut().zip(limits) {
        let (lo, hi) = if l.lower.is_finite() && l.upper.is_finite() {
            (l.lower, l.upper)
        } else {
            (-std::f64::consts::PI, std::f64::consts::PI)
        };
        *v = lo + (hi - lo) * uniform();
    }
}

/// Configurations [`sampled_reach`] tries.
const REACH_SAMPLES: usize = 4096;
/// Margin on the farthest sampled tool distance: the farthest point lies between samples.
const REACH_MARGIN: f64 = 1.05;

/// The arm's reach from its first link: the farthest tool distance over [`REACH_SAMPLES`]
/// configurations drawn uniformly within the joint limits (a continuous joint over one turn),
/// times [`REACH_MARGIN`]. Deterministic (a fixed-seed generator). It gives 1.35 m for the
/// RoyalPanda's arm from `panda_link0` to the hook's tip and 1.08 m for a UR5 from `base_link`
/// to `ee_link`, where the sums of the joint offsets, a strict bound, are 1.44 m and 1.33 m
/// (`cargo test -p pathwise-controller sampled_reach -- --nocapture` prints them).
pub fn sampled_reach(arm: &SerialChain) -> f64 {
    let mut uniform = uniform_samples(0x9e37_79b9_7f4a_7c15);
    let mut q = vec![0.0; arm.dof()];
    let mut best: f64 = 0.0;
    for _ in 0..REACH_SAMPLES {
        draw_within(&mut q, &arm.limits, &mut uniform);
        best = best.max(arm.forward_kinematics(&q).translation.vector.norm());
    }
    best * REACH_MARGIN
}

#[cfg(test)]
mod tests {
    use super::*;
    use pathwise_shared::model::RobotDescription;

    #[test]
    fn incremental_sines_match_recomputed_frames_over_a_long_rollout() {
        let cfg = pathwise_shared::config::PathwiseConfig::default();
        let m0 = KinematicManipulator::with_base(
            &RobotDescription::royal_panda(),
            &cfg.robot,
            BaseKind::Differential,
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

    #[test]
    fn sampled_reach_is_the_arms_reach_and_tighter_than_the_offsets() {
        let d = RobotDescription::royal_panda();
        let arm = SerialChain::new(&d, Some("panda_link0"), "hand_tip").unwrap();
        let offsets = |c: &SerialChain| -> f64 {
            c.elements
                .iter()
                .map(|e| e.origin.translation.vector.norm())
                .sum()
        };
        let r = sampled_reach(&arm);
        println!("panda {r} offsets {}", offsets(&arm));
        let ur5 = RobotDescription::from_urdf_file(concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/../tests/fixtures/robots/ur5/ur5_robot.urdf"
        ))
        .unwrap();
        let ur5 = SerialChain::new(&ur5, Some("base_link"), "ee_link").unwrap();
        println!("ur5 {} offsets {}", sampled_reach(&ur5), offsets(&ur5));
        // the stretched-out Panda: joint 2 0.333 m above link 0, then 0.316 + 0.384 m of arm,
        // the 0.088 m wrist offset, the flange and the hook
        assert!(r > 1.2 && r < 1.45, "{r}");
        assert!(sampled_reach(&ur5) < offsets(&ur5));
    }
}
