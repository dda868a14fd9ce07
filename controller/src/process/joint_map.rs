//! Where the planner model's coordinates sit in the tracker's joint vector.

use super::ControllerError;
use pathwise_shared::config::PathwiseConfig;
use pathwise_shared::model::{planar_base_indices, RobotDescription, SerialChain};
use std::path::Path;

/// Base (x, y, yaw) and arm joints as indices into the tracker's chain.
#[derive(Debug, Clone)]
pub struct JointMap {
    /// The base's x, y and yaw joints; none on a fixed stand.
    pub base: Option<[usize; 3]>,
    /// The arm's joints, in the model's order.
    pub arm: Vec<usize>,
    /// Joints of the tracker's chain.
    pub n: usize,
}

impl JointMap {
    /// From the tracker's chain (its planar base, if any) and the arm of the kinematic model
    /// (`robot.arm_root` to the tip).
    pub fn new(
        cfg: &PathwiseConfig,
        desc: &RobotDescription,
        file: &Path,
    ) -> Result<Self, ControllerError> {
        let input = |e: pathwise_shared::model::ModelError| ControllerError::Input(e.to_string());
        let tracker = cfg.robot_chain(desc).map_err(input)?;
        let arm = SerialChain::new(desc, Some(&cfg.robot.arm_root), &cfg.robot.tip_link)
            .map_err(input)?;
        let find = |name: &str| {
            tracker
                .joint_names
                .iter()
                .position(|j| j == name)
                .ok_or_else(|| {
                    ControllerError::Input(format!(
                    "{}: joint '{name}' of the planner's model is not in the tracker's chain {:?}",
                    file.display(),
                    tracker.joint_names
                ))
                })
        };
        Ok(Self {
            base: planar_base_indices(&tracker),
            arm: arm
                .joint_names
                .iter()
                .map(|j| find(j))
                .collect::<Result<_, _>>()?,
            n: tracker.dof(),
        })
    }

    /// The base pose (zero on a fixed stand) and arm joints of a measured joint vector.
    #[inline]
    pub fn split(&self, q: &[f64], arm_q: &mut [f64]) -> [f64; 3] {
        for (i, &j) in self.arm.iter().enumerate() {
            arm_q[i] = q[j];
        }
        self.base_pose(q)
    }

    /// The base pose of a measured joint vector: x, y and yaw (zero on a fixed stand).
    #[inline]
    pub fn base_pose(&self, q: &[f64]) -> [f64; 3] {
        match self.base {
            Some(b) => [q[b[0]], q[b[1]], q[b[2]]],
            None => [0.0; 3],
        }
    }
}
