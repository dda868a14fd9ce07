use super::{JointKind, JointLimits, ModelError, RobotDescription};
use nalgebra::{Isometry3, Matrix6xX, Translation3, Unit, UnitQuaternion, Vector3};

/// One element of a serial chain: a fixed transform followed by an optional 1-DOF motion.
#[derive(Debug, Clone, PartialEq)]
pub struct ChainElement {
    /// Joint name.
    pub name: String,
    /// Child link name.
    pub child: String,
    /// Pose of the joint frame in the parent frame.
    pub origin: Isometry3<f64>,
    /// Axis in the joint frame.
    pub axis: Unit<Vector3<f64>>,
    /// Joint type (revolute, continuous, prismatic or fixed).
    pub kind: JointKind,
    /// Index into q for actuated joints.
    pub dof: Option<usize>,
}

/// A serial kinematic chain from a root link to a tip link: forward kinematics and geometric
/// Jacobians for any chain of a URDF.
#[derive(Debug, Clone, PartialEq)]
pub struct SerialChain {
    /// Root link name.
    pub root: String,
    /// Tip link name.
    pub tip: String,
    /// Elements from root to tip.
    pub elements: Vec<ChainElement>,
    /// Names of the actuated joints in q order.
    pub joint_names: Vec<String>,
    /// Limits of the actuated joints in q order.
    pub limits: Vec<JointLimits>,
}

impl SerialChain {
    /// The chain of `desc` from `root` (default: the description's root) to `tip`.
    pub fn new(desc: &RobotDescription, root: Option<&str>, tip: &str) -> Result<Self, ModelError> {
        let root = match root {
            Some(r) => r.to_string(),
            None => desc.root_link()?.to_string(),
        };
        for (name, ctx) in [(&root, "chain root"), (&tip.to_string(), "chain tip")] {
            if desc.link(name).is_none() {
                return Err(ModelError::UnknownLink {
                    file: desc.source.clone(),
                    link_name: name.clone(),
                    context: ctx.to_string(),
                });
            }
        }
        let mut rev = Vec::new();
        let mut link = tip.to_string();
        while link != root {
            // a description built by hand may skip `check_tree`: a walk longer than the joint
            // count has met a cycle
            if rev.len() > desc.joints.len() {
                return Err(ModelError::NotATree {
                    file: desc.source.clone(),
                    reason: format!("the joints above link '{tip}' form a cycle"),
                });
            }
            let joint = desc
                .joints
                .iter()
                .find(|j| j.child == link)
                .ok_or_else(|| ModelError::NotATree {
                    file: desc.source.clone(),
                    reason: format!("link '{tip}' is not below '{root}'"),
                })?;
            if let JointKind::Other(kind) = joint.kind {
                return Err(ModelError::UnsupportedJoint {
                    file: desc.source.clone(),
                    joint_name: joint.name.clone(),
                    kind: kind.to_string(),
                    tip: tip.to_string(),
                });
            }
            rev.push(joint);
            link = joint.parent.clone();
        }
        rev.reverse();
        let mut elements = Vec::with_capacity(rev.len());
        let mut joint_names = Vec::new();
        let mut limits = Vec::new();
        for j in rev {
            let dof = j.kind.is_actuated().then(|| {
                joint_names.push(j.name.clone());
                limits.push(j.limits);
                joint_names.len() - 1
            });
            elements.push(ChainElement {
                name: j.name.clone(),
                child: j.child.clone(),
                origin: j.origin,
                axis: j.axis,
                kind: j.kind,
                dof,
            });
        }
        Ok(Self {
            root,
            tip: tip.to_string(),
            elements,
            joint_names,
            limits,
        })
    }

    /// The diagonal of the joint-space inertia matrix at `q` (kg m^2 or kg): for each actuated
    /// joint, the inertia of every chain link after it about its axis (along it for a
    /// prismatic joint) with the other joints held, from the links' masses, centres of mass
    /// and principal inertias in `desc`. Links that branch off the chain are not counted.
    pub fn joint_inertia_diagonal(&self, desc: &RobotDescription, q: &[f64]) -> Vec<f64> {
        let mut poses = Vec::new();
        self.link_poses(q, &mut poses);
        let mut out = vec![0.0; self.dof()];
        for (j, e) in self.elements.iter().enumerate() {
            let Some(dof) = e.dof else {
                continue;
            };
            let axis = poses[j].rotation * e.axis.into_inner();
            let p = poses[j].translation.vector;
            let mut m = 0.0;
            for (pose, el) in poses[j..].iter().zip(&self.elements[j..]) {
                let Some(link) = desc.link(&el.child) else {
                    continue;
                };
                if e.kind == JointKind::Prismatic {
                    m += link.mass;
                    continue;
                }
                let com = pose * link.com;
                let r = com.translation.vector - p;
                let inertia = com.rotation.to_rotation_matrix().matrix()
                    * nalgebra::Matrix3::from_diagonal(&link.inertia_diagonal)
                    * com.rotation.to_rotation_matrix().matrix().transpose();
                m += link.mass * axis.cross(&r).norm_squared() + axis.dot(&(inertia * axis));
            }
            out[dof] = m;
        }
        out
    }

    /// Number of actuated joints.
    pub fn dof(&self) -> usize {
        self.joint_names.len()
    }

    fn motion(e: &ChainElement, q: &[f64]) -> Isometry3<f64> {
        match e.dof {
            Some(i) => joint_motion(e.kind, &e.axis, q[i]),
            None => Isometry3::identity(),
        }
    }

    /// Pose of the tip in the root frame at `q` (length [`Self::dof`]).
    pub fn forward_kinematics(&self, q: &[f64]) -> Isometry3<f64> {
        assert_eq!(q.len(), self.dof(), "q has the wrong length for this chain");
        self.elements.iter().fold(Isometry3::identity(), |t, e| {
            t * e.origin * Self::motion(e, q)
        })
    }

    /// Poses of every element's child link in the root frame, written into `out` (cleared
    /// first; reuse it to avoid allocation).
    pub fn link_poses(&self, q: &[f64], out: &mut Vec<Isometry3<f64>>) {
        out.clear();
        let mut t = Isometry3::identity();
        for e in &self.elements {
            t = t * e.origin * Self::motion(e, q);
            out.push(t);
        }
    }

    /// Tip pose and geometric Jacobian (rows: linear velocity, then angular velocity, both in
    /// the root frame; columns: actuated joints).
    pub fn jacobian(&self, q: &[f64]) -> (Isometry3<f64>, Matrix6xX<f64>) {
        assert_eq!(q.len(), self.dof(), "q has the wrong length for this chain");
        let mut axes = Vec::with_capacity(self.dof());
        let mut t = Isometry3::identity();
        for e in &self.elements {
            let frame = t * e.origin;
            if let Some(i) = e.dof {
                axes.push((i, e.kind, frame.translation.vector, frame.rotation * e.axis));
            }
            t = frame * Self::motion(e, q);
        }
        let tip = t.translation.vector;
        let mut jac = Matrix6xX::zeros(self.dof());
        for (i, kind, p, z) in axes {
            let z = z.into_inner();
            let (lin, ang) = match kind {
                JointKind::Prismatic => (z, Vector3::zeros()),
                _ => (z.cross(&(tip - p)), z),
            };
            jac.fixed_view_mut::<3, 1>(0, i).copy_from(&lin);
            jac.fixed_view_mut::<3, 1>(3, i).copy_from(&ang);
        }
        (t, jac)
    }

    /// True if every entry of `q` is within its joint's position limits.
    pub fn within_limits(&self, q: &[f64]) -> bool {
        q.iter().zip(&self.limits).all(|(q, l)| l.contains(*q))
    }
}

/// The motion of a joint of `kind` about or along `axis` at joint value `q` (identity for a
/// fixed joint), in the joint frame.
pub fn joint_motion(kind: JointKind, axis: &Unit<Vector3<f64>>, q: f64) -> Isometry3<f64> {
    match kind {
        JointKind::Revolute | JointKind::Continuous => Isometry3::from_parts(
            Translation3::identity(),
            UnitQuaternion::from_axis_angle(axis, q),
        ),
        JointKind::Prismatic => Isometry3::from_parts(
            Translation3::from(axis.into_inner() * q),
            UnitQuaternion::identity(),
        ),
        _ => Isometry3::identity(),
    }
}
