//! Where the planner model's coordinates sit in the tracker's joint vector.

use super::ControllerError;
use pathwise_shared::config::PathwiseConfig;
use pathwise_shared::model::{RobotDescription, SerialChain};
use std::path::Path;

/// Base (x, y, yaw) and arm joints as indices into the tracker's chain.
#[derive(Debug, Clone)]
pub struct JointMap {
    /// The base's x, y and yaw joints.
    pub base: [usize; 3],
    /// The arm's joints, in the model's order.
    pub arm: Vec<usize>,
    /// Joints of the tracker's chain.
    pub n: usize,
}

impl JointMap {
    /// From the configuration's velocity joints (base first) and the arm of the kinematic
    /// model (`[kinematic]` arm root to tip).
    pub fn new(
        cfg: &PathwiseConfig,
        desc: &RobotDescription,
        file: &Path,
    ) -> Result<Self, ControllerError> {
        let input = |e: pathwise_shared::model::ModelError| ControllerError::Input(e.to_string());
        let tracker = SerialChain::new(desc, Some(&cfg.robot.root_link), &cfg.robot.tip_link)
            .map_err(input)?;
        let arm = SerialChain::new(desc, Some(&cfg.kinematic.arm_root), &cfg.kinematic.tip_link)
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
        if cfg.robot.velocity_joints.len() < 3 {
            return Err(ControllerError::Input(format!(
                "{}: robot.velocity_joints must name the base's x, y and yaw joints first",
                file.display()
            )));
        }
        Ok(Self {
            base: [
                find(&cfg.robot.velocity_joints[0])?,
                find(&cfg.robot.velocity_joints[1])?,
                find(&cfg.robot.velocity_joints[2])?,
            ],
            arm: arm
                .joint_names
                .iter()
                .map(|j| find(j))
                .collect::<Result<_, _>>()?,
            n: tracker.dof(),
        })
    }

    /// The base pose and arm joints of a measured joint vector.
    #[inline]
    pub fn split(&self, q: &[f64], arm_q: &mut [f64]) -> [f64; 3] {
        for (i, &j) in self.arm.iter().enumerate() {
            arm_q[i] = q[j];
        }
        [q[self.base[0]], q[self.base[1]], q[self.base[2]]]
    }
}
