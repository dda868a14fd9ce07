//! The robot's links as shapes: every primitive collision shape of the links from the base
//! to the tool, each fixed in the frame of the actuated joint before it (or the base), and
//! placed for a kinematic state by one forward pass over the arm. A box on the base that
//! stands upright (a mobile base's footprint) stays a box, exactly; every other shape becomes
//! a capsule (a box the capsule along its long side, which leaves its edges out: fine for the
//! arm's slender links, not for a base 0.95 x 0.90 m whose corners it would miss by 0.2 m).

use super::distance::PlacedShape;
use crate::kinematic::{FastChain, Frame, KinematicState, MAX_ARM_DOF};
use crate::manipulation::geometry::{norm, sub, V3};
use crate::manipulation::{Capsule, OrientedBox};
use pathwise_shared::config::RobotConfig;
use pathwise_shared::model::CollisionShape;
use pathwise_shared::model::{ModelError, RobotDescription, SerialChain};

/// Largest number of shapes a robot's body is made of (more are refused).
pub const MAX_BODY_SHAPES: usize = 32;

/// A shape in its frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum LocalShape {
    /// A capsule.
    Capsule(Capsule),
    /// A box on the base frame, upright: centre, half extents, turn about z.
    UprightBox {
        /// Centre in the base frame.
        centre: V3,
        /// Half extents.
        half: V3,
        /// (sin, cos) of its turn about z in the base frame.
        yaw: (f64, f64),
    },
}

/// One shape of the body, in its frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BodyPart {
    /// 0: the base frame; k + 1: the child link frame of arm joint k.
    pub frame: usize,
    /// The shape in that frame.
    pub local: LocalShape,
    /// Index of its link in [`RobotBody::links`].
    pub link: usize,
    /// Radius of a sphere about the placed shape's [`PlacedShape::centre`] that holds it (m).
    pub bound: f64,
}

/// A placeholder for a shape array before placement.
pub const NO_SHAPE: PlacedShape = PlacedShape::Capsule(Capsule {
    a: [0.0; 3],
    b: [0.0; 3],
    radius: 0.0,
});

/// The robot's collision shapes, from the description.
#[derive(Debug, Clone)]
pub struct RobotBody {
    arm: FastChain,
    n: usize,
    parts: [BodyPart; MAX_BODY_SHAPES],
    n_parts: usize,
    /// Names of the links that have shapes, indexed by [`BodyPart::link`].
    pub links: Vec<String>,
    /// Links on the way whose collision shapes are all meshes (not loaded): not kept clear.
    pub links_without_primitives: Vec<String>,
    /// No shape reaches farther than this from the base frame's origin, in any
    /// configuration (m): the joint offsets summed up to each shape's frame, plus the
    /// shape's own extent (a prismatic joint adds its largest travel).
    pub radius: f64,
}

impl RobotBody {
    /// The links from `robot.base_link` over `robot.arm_root` to `robot.tip_link` with
    /// their box, cylinder, capsule and sphere collision shapes (boxes as the capsule along
    /// their long side).
    pub fn new(desc: &RobotDescription, robot: &RobotConfig) -> Result<Self, ModelError> {
        let mount_chain = SerialChain::new(desc, Some(&robot.base_link), &robot.arm_root)?;
        let arm = SerialChain::new(desc, Some(&robot.arm_root), &robot.tip_link)?;
        let mut mount = nalgebra::Isometry3::identity();
        let mut body = Self {
            arm: FastChain::new(&arm),
            n: arm.dof(),
            parts: [BodyPart {
                frame: 0,
                local: LocalShape::Capsule(Capsule {
                    a: [0.0; 3],
                    b: [0.0; 3],
                    radius: 0.0,
                }),
                link: 0,
                bound: 0.0,
            }; MAX_BODY_SHAPES],
            n_parts: 0,
            links: Vec::new(),
            links_without_primitives: Vec::new(),
            radius: 0.0,
        };
        body.add_link(desc, &robot.base_link, 0, 0.0, &mount)?;
        for e in &mount_chain.elements {
            mount *= e.origin;
            body.add_link(desc, &e.child, 0, 0.0, &mount)?;
        }
        // the arm's chain starts at its mount in the base frame
        body.arm = FastChain::with_prefix(&arm, &Frame::from_isometry(&mount));
        let mut frame = 0;
        let mut to_link = mount;
        // the joint offsets summed up to the frame (the base frame's shapes: their own extent)
        let mut reach = mount.translation.vector.norm();
        let mut frame_reach = 0.0;
        for e in &arm.elements {
            reach += e.origin.translation.vector.norm();
            if let Some(k) = e.dof {
                if e.kind == pathwise_shared::model::JointKind::Prismatic {
                    let l = &arm.limits[k];
                    reach += l.lower.abs().max(l.upper.abs());
                }
                frame = k + 1;
                frame_reach = reach;
                to_link = nalgebra::Isometry3::identity();
            } else {
                to_link *= e.origin;
            }
            body.add_link(desc, &e.child, frame, frame_reach, &to_link)?;
        }
        Ok(body)
    }

    /// Adds the shapes of link `name`, `to_link` from frame `frame`, whose origin is at most
    /// `frame_reach` from the base frame's.
    fn add_link(
        &mut self,
        desc: &RobotDescription,
        name: &str,
        frame: usize,
        frame_reach: f64,
        to_link: &nalgebra::Isometry3<f64>,
    ) -> Result<(), ModelError> {
        let Some(link) = desc.link(name) else {
            return Ok(());
        };
        let index = self.links.len();
        let mut added = false;
        for (origin, shape) in &link.collisions {
            let f = Frame::from_isometry(&(to_link * origin));
            let local = match shape {
                // upright on the base: z along the base frame's
                CollisionShape::Box { size } if frame == 0 && (f.r[8] - 1.0).abs() < 1e-9 => {
                    LocalShape::UprightBox {
                        centre: f.p,
                        half: [size.x / 2.0, size.y / 2.0, size.z / 2.0],
                        yaw: (f.r[3], f.r[0]),
                    }
                }
                _ => match Capsule::from_shape(&f, shape) {
                    Some(c) => LocalShape::Capsule(c),
                    None => continue,
                },
            };
            if self.n_parts == MAX_BODY_SHAPES {
                return Err(ModelError::NotATree {
                    file: desc.source.clone(),
                    reason: format!(
                        "more than {MAX_BODY_SHAPES} primitive collision shapes from the base to the tool (at link '{name}'); allowed: at most {MAX_BODY_SHAPES}"
                    ),
                });
            }
            // how far the shape reaches from its frame's origin, and its bounding sphere
            let (extent, bound) = match local {
                LocalShape::Capsule(c) => (
                    norm(c.a).max(norm(c.b)) + c.radius,
                    norm(sub(c.b, c.a)) / 2.0 + c.radius,
                ),
                LocalShape::UprightBox { centre, half, .. } => {
                    (norm(centre) + norm(half), norm(half))
                }
            };
            self.radius = self.radius.max(frame_reach + extent);
            self.parts[self.n_parts] = BodyPart {
                frame,
                local,
                link: index,
                bound,
            };
            self.n_parts += 1;
            added = true;
        }
        if added {
            self.links.push(name.to_string());
        } else if !link.collisions.is_empty() {
            self.links_without_primitives.push(name.to_string());
        }
        Ok(())
    }

    /// The shapes, in their frames.
    #[inline]
    pub fn parts(&self) -> &[BodyPart] {
        &self.parts[..self.n_parts]
    }

    /// Arm joints.
    pub fn arm_dof(&self) -> usize {
        self.n
    }

    /// Places every shape for the base pose and arm joints of `x` (its sines and cosines)
    /// into `out`; returns how many. No allocation: one forward pass over the arm.
    #[inline]
    pub fn place(&self, x: &KinematicState, out: &mut [PlacedShape; MAX_BODY_SHAPES]) -> usize {
        let (sy, cy) = x.sin_cos[MAX_ARM_DOF];
        let base = Frame {
            r: [cy, -sy, 0.0, sy, cy, 0.0, 0.0, 0.0, 1.0],
            p: [x.base[0], x.base[1], 0.0],
        };
        // the parts are in the order of their frames: each placed as its frame comes
        let mut next = 0;
        let parts = self.parts();
        self.arm
            .for_each_joint_frame(&base, &x.q[..self.n], &x.sin_cos[..self.n], |k, f| {
                while next < parts.len() && parts[next].frame == k {
                    out[next] = place_part(&parts[next].local, f, (sy, cy));
                    next += 1;
                }
            });
        self.n_parts
    }
}

/// `local` placed by its frame `f`; an upright box also turned by the base's yaw, whose
/// (sin, cos) is `base_yaw`.
#[inline(always)]
fn place_part(local: &LocalShape, f: &Frame, base_yaw: (f64, f64)) -> PlacedShape {
    match *local {
        LocalShape::Capsule(c) => PlacedShape::Capsule(Capsule {
            a: f.apply(&c.a),
            b: f.apply(&c.b),
            radius: c.radius,
        }),
        LocalShape::UprightBox { centre, half, yaw } => {
            let (sy, cy) = base_yaw;
            let (s, c) = (sy * yaw.1 + cy * yaw.0, cy * yaw.1 - sy * yaw.0);
            PlacedShape::UprightBox(OrientedBox {
                centre: f.apply(&centre),
                axes: [c, -s, 0.0, s, c, 0.0, 0.0, 0.0, 1.0],
                half,
            })
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::kinematic::KinematicManipulator;
    use pathwise_shared::config::PathwiseConfig;

    #[test]
    fn the_capsules_sit_where_the_full_kinematics_put_their_links() {
        let cfg = PathwiseConfig::default();
        let desc = cfg.robot_description().unwrap();
        let body = RobotBody::new(&desc, &cfg.robot).unwrap();
        assert!(
            body.links.contains(&"base_link".to_string()),
            "{:?}",
            body.links
        );
        assert!(body.links.contains(&"panda_hand".to_string()));
        assert!(body.links.contains(&"panda_link4".to_string()));
        let model = KinematicManipulator::new(&desc, &cfg.robot).unwrap();
        let q = [0.3, -0.5, 0.2, -2.0, 0.4, 1.8, -0.7];
        let base = [0.4, -0.2, 0.7];
        let x = model.state(base, &q);
        let mut placed = [NO_SHAPE; MAX_BODY_SHAPES];
        let n = body.place(&x, &mut placed);
        // link 4's capsule against the reference chain's pose of link 4
        let chain = cfg.robot_chain(&desc).unwrap();
        let mut full = vec![base[0], base[1], base[2]];
        full.extend_from_slice(&q);
        let mut poses = Vec::new();
        chain.link_poses(&full, &mut poses);
        let link4 = chain
            .elements
            .iter()
            .position(|e| e.child == "panda_link4")
            .unwrap();
        let l4 = body.links.iter().position(|l| l == "panda_link4").unwrap();
        let i = (0..n).find(|i| body.parts()[*i].link == l4).unwrap();
        let (origin, shape) = &desc.link("panda_link4").unwrap().collisions[0];
        let want =
            Capsule::from_shape(&Frame::from_isometry(&(poses[link4] * origin)), shape).unwrap();
        let PlacedShape::Capsule(got) = placed[i] else {
            panic!("link 4 is a capsule");
        };
        for k in 0..3 {
            assert!((got.a[k] - want.a[k]).abs() < 1e-9, "{got:?} {want:?}");
            assert!((got.b[k] - want.b[k]).abs() < 1e-9);
        }
        // the base's box stays a box, turned with the base
        let b = body.links.iter().position(|l| l == "base_link").unwrap();
        let j = (0..n).find(|i| body.parts()[*i].link == b).unwrap();
        let PlacedShape::UprightBox(bx) = placed[j] else {
            panic!("the base is an upright box");
        };
        assert!((bx.half[0] - 0.475).abs() < 1e-12 && (bx.centre[2] - 0.25).abs() < 1e-12);
        assert!((bx.axes[3] - 0.7f64.sin()).abs() < 1e-12, "{bx:?}");
    }
}
