use pathwise_shared::config::{BaseKind, PathwiseConfig};
use pathwise_shared::model::{planar_base_joints, ModelError, SerialChain};
use pathwise_shared::{RobotState, MAX_DOF};

/// A kinematic robot: every joint moves exactly at its (clamped) velocity command. With a
/// differential base the planar velocity is projected onto the heading (the base cannot move
/// sideways). For the target-reaching task (paper eq. 34); no object.
pub struct KinematicWorld {
    /// The controlled chain.
    pub chain: SerialChain,
    q: [f64; MAX_DOF],
    qdot: [f64; MAX_DOF],
    dt: f64,
    base: Option<[usize; 3]>,
}

impl KinematicWorld {
    /// From the configuration: start pose, step, base type.
    pub fn new(cfg: &PathwiseConfig) -> Result<Self, ModelError> {
        let desc = cfg.robot_description()?;
        let chain = cfg.robot_chain(&desc)?;
        let mut q = [0.0; MAX_DOF];
        for (i, v) in cfg.robot.start_q.iter().enumerate().take(chain.dof()) {
            q[i] = *v;
        }
        let base = match (cfg.robot.base, planar_base_joints(&chain)) {
            (BaseKind::Differential, Some(names)) => {
                let idx = |n: &str| chain.joint_names.iter().position(|j| j == n);
                match (idx(&names[0]), idx(&names[1]), idx(&names[2])) {
                    (Some(x), Some(y), Some(t)) => Some([x, y, t]),
                    _ => None,
                }
            }
            _ => None,
        };
        Ok(Self {
            chain,
            q,
            qdot: [0.0; MAX_DOF],
            dt: cfg.sim.dt,
            base,
        })
    }

    /// Joints.
    pub fn dof(&self) -> usize {
        self.chain.dof()
    }

    /// One step.
    pub fn step(&mut self, velocity: &[f64]) {
        let n = self.dof();
        for j in 0..n {
            self.qdot[j] = self.chain.limits[j].clamp_velocity(velocity[j]);
        }
        if let Some([x, y, t]) = self.base {
            let (s, c) = self.q[t].sin_cos();
            let v = self.qdot[x] * c + self.qdot[y] * s;
            self.qdot[x] = v * c;
            self.qdot[y] = v * s;
        }
        for j in 0..n {
            let l = &self.chain.limits[j];
            self.q[j] = (self.q[j] + self.qdot[j] * self.dt).clamp(l.lower, l.upper);
        }
    }

    /// The state (everything but header and wall time).
    pub fn read_state(&self, s: &mut RobotState) {
        s.n_dof = self.dof() as u32;
        s.q = self.q;
        s.qdot = self.qdot;
        s.effort = [0.0; MAX_DOF];
        s.n_object = 0;
        s.contact = 0;
    }
}
