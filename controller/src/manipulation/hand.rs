//! The end effector's collision shapes as capsules in the tip frame, read from the robot
//! description (the links from the last one with collision shapes down to the tip).

use super::geometry::Capsule;
use crate::kinematic::Frame;
use pathwise_shared::model::{ModelError, RobotDescription, SerialChain};

/// Most hand capsules a model keeps.
pub const MAX_HAND_CAPSULES: usize = 6;

/// The hand's capsules, in the tip frame.
#[derive(Debug, Clone, PartialEq)]
pub struct HandGeometry {
    /// Capsules (first `n` valid).
    pub capsules: [Capsule; MAX_HAND_CAPSULES],
    /// Number of capsules.
    pub n: usize,
    /// Name of the link carrying them.
    pub link: String,
}

impl HandGeometry {
    /// The hand of `desc` on the chain to `tip`: the collision shapes of `hand_link`
    /// (`manipulation.hand_link`). Boxes and cylinders become the capsule along their long
    /// side; spheres zero-length capsules; meshes are skipped.
    pub fn from_description(
        desc: &RobotDescription,
        tip: &str,
        hand_link: &str,
    ) -> Result<Self, ModelError> {
        let chain = SerialChain::new(desc, None, tip)?;
        if !chain.elements.iter().any(|e| e.child == hand_link) {
            return Err(ModelError::NotATree {
                file: desc.source.clone(),
                reason: format!(
                    "the hand link '{hand_link}' (manipulation.hand_link) is not on the chain to \
                     '{tip}'; allowed: a link between the arm's last joint and the tool with \
                     primitive collision shapes"
                ),
            });
        }
        let hand_to_tip = SerialChain::new(desc, Some(hand_link), tip)?.forward_kinematics(&[]);
        let tip_from_hand = hand_to_tip.inverse();
        let mut capsules = [Capsule {
            a: [0.0; 3],
            b: [0.0; 3],
            radius: 0.0,
        }; MAX_HAND_CAPSULES];
        let mut n = 0;
        for (origin, shape) in &desc.link(hand_link).expect("on the chain").collisions {
            if n == MAX_HAND_CAPSULES {
                break;
            }
            let f = Frame::from_isometry(&(tip_from_hand * origin));
            let Some(c) = Capsule::from_shape(&f, shape) else {
                continue;
            };
            capsules[n] = c;
            n += 1;
        }
        if n == 0 {
            return Err(ModelError::NotATree {
                file: desc.source.clone(),
                reason: format!(
                    "the hand link '{hand_link}' (manipulation.hand_link) has no box, cylinder, \
                     capsule or sphere collision shape (meshes are not loaded); allowed: a link \
                     with primitive collision shapes"
                ),
            });
        }
        Ok(Self {
            capsules,
            n,
            link: hand_link.to_string(),
        })
    }

    /// The capsules placed by the tip frame `tip`.
    #[inline]
    pub fn placed(&self, tip: &Frame, out: &mut [Capsule; MAX_HAND_CAPSULES]) {
        for i in 0..self.n {
            let c = &self.capsules[i];
            out[i] = Capsule {
                a: tip.apply(&c.a),
                b: tip.apply(&c.b),
                radius: c.radius,
            };
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_royal_pandas_finger_and_hook() {
        let h = HandGeometry::from_description(
            &RobotDescription::royal_panda(),
            "hand_tip",
            "panda_hand",
        )
        .unwrap();
        assert_eq!(h.n, 2);
        assert_eq!(h.link, "panda_hand");
        // the finger ends 1 cm (its radius) short of the tip, along the tip's z
        let f = h.capsules[0];
        assert!((f.b[2] + 0.01).abs() < 1e-9 && f.b[0].abs() < 1e-9);
        assert!((f.radius - 0.01).abs() < 1e-12);
    }
}
