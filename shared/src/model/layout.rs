//! What a description says about the robot's structure without being told: its tool link, and
//! whether it carries a planar base of its own.

use super::{JointKind, ModelError, RobotDescription, SerialChain};

/// A branch with at most this many actuated joints below a link, next to a branch of fixed
/// joints only, is a gripper's fingers: the default tip is the fixed branch (the tool frame).
const FINGER_JOINTS: usize = 2;

impl RobotDescription {
    /// The tool link a user most likely means: the end of the path from the root through the
    /// most actuated joints, where gripper fingers do not count. Going down from the root, the
    /// branch with the most actuated joints below it is taken; where no branch has more than
    /// two (the fingers of a gripper, or the tool frames after the last arm joints), a fixed
    /// joint whose subtree still moves (a gripper's base) is taken first, then a fixed joint
    /// (a tool frame), then the deepest branch.
    pub fn default_tip(&self) -> Result<String, ModelError> {
        let mut link = self.root_link()?.to_string();
        // a tree has at most as many levels as joints; the bound keeps a bad description finite
        for _ in 0..=self.joints.len() {
            let children: Vec<_> = self.joints.iter().filter(|j| j.parent == link).collect();
            if children.is_empty() {
                return Ok(link);
            }
            let below = |j: &super::JointSpec| {
                usize::from(j.kind.is_actuated()) + self.most_actuated_below(&j.child)
            };
            let top = children.iter().map(|j| below(j)).max().unwrap_or(0);
            let deepest = children.iter().find(|j| below(j) == top).copied();
            let next = if top > FINGER_JOINTS {
                deepest
            } else {
                children
                    .iter()
                    .find(|j| j.kind == JointKind::Fixed && below(j) > 0)
                    .or_else(|| children.iter().find(|j| j.kind == JointKind::Fixed))
                    .copied()
                    .or(deepest)
            };
            link = next
                .expect("a link with children has a first child")
                .child
                .clone();
        }
        Err(ModelError::NotATree {
            file: self.source.clone(),
            reason: "the joints below the root form a cycle".into(),
        })
    }

    /// The largest number of actuated joints on a path from `link` down to a leaf.
    fn most_actuated_below(&self, link: &str) -> usize {
        let mut best = 0;
        // (link, actuated joints above it, depth): iterative, bounded by the joint count
        let mut stack = vec![(link, 0usize, 0usize)];
        while let Some((l, n, depth)) = stack.pop() {
            best = best.max(n);
            if depth > self.joints.len() {
                continue;
            }
            for j in self.joints.iter().filter(|j| j.parent == l) {
                stack.push((&j.child, n + usize::from(j.kind.is_actuated()), depth + 1));
            }
        }
        best
    }
}

/// The description's own planar base, if it has one: the first three actuated joints of
/// `chain` are a prismatic joint along x, a prismatic joint along y and a revolute joint about
/// z (the RoyalPanda's `base_x`, `base_y`, `base_yaw`). Returns their names.
pub fn planar_base_joints(chain: &SerialChain) -> Option<[String; 3]> {
    let actuated: Vec<_> = chain.elements.iter().filter(|e| e.dof.is_some()).collect();
    let [x, y, yaw, ..] = actuated.as_slice() else {
        return None;
    };
    let along = |e: &super::ChainElement, axis: nalgebra::Vector3<f64>| {
        (e.axis.into_inner() - axis).norm() < 1e-9
    };
    let ok = x.kind == JointKind::Prismatic
        && along(x, nalgebra::Vector3::x())
        && y.kind == JointKind::Prismatic
        && along(y, nalgebra::Vector3::y())
        && matches!(yaw.kind, JointKind::Revolute | JointKind::Continuous)
        && along(yaw, nalgebra::Vector3::z());
    ok.then(|| [x.name.clone(), y.name.clone(), yaw.name.clone()])
}

/// Where the planar base's joints ([`planar_base_joints`]) sit in `chain`'s joint vector: the
/// indices of x, y and yaw in a measured state's `q` (none: no planar base, a fixed stand).
pub fn planar_base_indices(chain: &SerialChain) -> Option<[usize; 3]> {
    let names = planar_base_joints(chain)?;
    let at = |name: &str| chain.joint_names.iter().position(|j| j == name);
    Some([at(&names[0])?, at(&names[1])?, at(&names[2])?])
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_royal_pandas_tip_and_base_are_found() {
        let d = RobotDescription::royal_panda();
        assert_eq!(d.default_tip().unwrap(), "hand_tip");
        let chain = SerialChain::new(&d, None, "hand_tip").unwrap();
        assert_eq!(
            planar_base_joints(&chain).unwrap(),
            ["base_x", "base_y", "base_yaw"]
        );
        assert_eq!(planar_base_indices(&chain), Some([0, 1, 2]));
        let arm = SerialChain::new(&d, Some("panda_link0"), "hand_tip").unwrap();
        assert!(planar_base_joints(&arm).is_none());
        assert!(planar_base_indices(&arm).is_none());
    }
}
