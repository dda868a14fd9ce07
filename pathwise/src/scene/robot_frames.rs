//! What every viewer of the robot needs from the model: each joint's transform at the
//! measured joints (parent link -> child link, for `/tf` and Foxglove's frame transforms) and
//! the planner's optimal tip path (the plan's velocities integrated from the measured state
//! through the chain's forward kinematics).

use nalgebra::{Isometry3, Matrix3, Rotation3, Translation3, UnitQuaternion};
use pathwise_controller::manipulation::ObjectModel;
use pathwise_shared::config::{ObjectConfig, PathwiseConfig};
use pathwise_shared::model::{
    joint_motion, planar_base_indices, JointSpec, RobotDescription, SerialChain,
};
use pathwise_shared::{Plan, MAX_KNOTS};

/// The robot's kinematics for viewers: its description, its chain, and where each joint of the
/// description sits in the measured joint vector.
pub struct RobotFrames {
    /// The description (every link and joint, fixed ones included).
    pub desc: RobotDescription,
    /// The chain whose joints the state carries, root to tip.
    pub chain: SerialChain,
    /// For each joint of `desc`, its index in the state's joint vector (None: fixed, or not
    /// on the chain; drawn at zero).
    state_index: Vec<Option<usize>>,
    /// The planar base's x, y and yaw in the state's joint vector (none: a fixed stand).
    base: Option<[usize; 3]>,
    /// Scratch for the chain's link poses.
    poses: Vec<Isometry3<f64>>,
    /// Scratch for the integrated joints.
    q: Vec<f64>,
}

impl RobotFrames {
    /// The frames of `desc` with the state's joints in `chain` order.
    pub fn new(desc: RobotDescription, chain: SerialChain) -> Self {
        let state_index = desc
            .joints
            .iter()
            .map(|j| chain.joint_names.iter().position(|n| *n == j.name))
            .collect();
        let n = chain.dof();
        Self {
            desc,
            base: planar_base_indices(&chain),
            chain,
            state_index,
            poses: Vec::new(),
            q: vec![0.0; n],
        }
    }

    /// The robot of `cfg`: its description (URDF or the shipped RoyalPanda, on its base) and
    /// the chain from the description's root to `robot.tip_link`, as every process builds them.
    pub fn from_config(cfg: &PathwiseConfig) -> Result<Self, String> {
        let desc = cfg.robot_description().map_err(|e| e.to_string())?;
        let chain = cfg.robot_chain(&desc).map_err(|e| e.to_string())?;
        Ok(Self::new(desc, chain))
    }

    /// The world frame: the chain's root link.
    pub fn root(&self) -> &str {
        &self.chain.root
    }

    /// The base's x and y at the measured joints `q`, as the planner takes them to keep the
    /// obstacles nearest the robot ([`pathwise_shared::ObstacleStates::merge_keeping_nearest`]):
    /// the planar base's joints, zero on a fixed stand or when `q` is too short.
    pub fn base_xy(&self, q: &[f64]) -> [f64; 2] {
        match self.base {
            Some([x, y, _]) => [
                q.get(x).copied().unwrap_or(0.0),
                q.get(y).copied().unwrap_or(0.0),
            ],
            None => [0.0; 2],
        }
    }

    /// Every joint of the description with its transform (parent link -> child link) at the
    /// measured joints `q` (chain order; joints past `q.len()` are drawn at zero).
    pub fn joint_transforms<'a>(
        &'a self,
        q: &'a [f64],
    ) -> impl Iterator<Item = (&'a JointSpec, Isometry3<f64>)> + 'a {
        self.desc
            .joints
            .iter()
            .zip(&self.state_index)
            .map(|(j, i)| {
                let qj = i.and_then(|i| q.get(i).copied()).unwrap_or(0.0);
                (j, j.origin * joint_motion(j.kind, &j.axis, qj))
            })
    }

    /// The tip's pose along `plan` from the measured joints `q`: the pose now, then after each
    /// knot's velocities held for the plan's knot spacing. Empty when the plan or the state
    /// does not match the chain.
    pub fn optimal_tip_path(&mut self, q: &[f64], plan: &Plan, out: &mut Vec<Isometry3<f64>>) {
        out.clear();
        let n = self.chain.dof();
        let knots = plan.n_knots as usize;
        if plan.n_dof as usize != n || q.len() < n || knots > MAX_KNOTS {
            return;
        }
        self.q.copy_from_slice(&q[..n]);
        let dt = plan.dt_ns as f64 * 1e-9;
        for k in 0..=knots {
            self.chain.link_poses(&self.q, &mut self.poses);
            if let Some(tip) = self.poses.last() {
                out.push(*tip);
            }
            if k < knots {
                for (qj, u) in self.q.iter_mut().zip(plan.knot(k)) {
                    *qj += u * dt;
                }
            }
        }
    }
}

/// The pose of each box of `object` (its [`ObjectConfig::parts`]) in the world at
/// configuration `q`, moved by the planner's object model (a turn about the hinge axis through
/// the joint origin, or a slide along it), with the box's full extents.
pub fn object_part_poses(
    object: &ObjectConfig,
    q: f64,
) -> Vec<(&'static str, Isometry3<f64>, [f64; 3])> {
    let m = ObjectModel::from(object).motion(q);
    let r = UnitQuaternion::from_rotation_matrix(&Rotation3::from_matrix_unchecked(
        Matrix3::from_row_slice(&m.r),
    ));
    let motion = Isometry3::from_parts(Translation3::new(m.p[0], m.p[1], m.p[2]), r);
    let o = object.joint_position;
    object
        .parts()
        .into_iter()
        .map(|p| {
            let at_zero =
                Isometry3::translation(o[0] + p.offset[0], o[1] + p.offset[1], o[2] + p.offset[2]);
            (p.name, motion * at_zero, p.size)
        })
        .collect()
}
