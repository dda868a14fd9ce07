use super::ModelError;
use nalgebra::{Isometry3, Translation3, Unit, UnitQuaternion, Vector3};
use std::collections::HashMap;
use std::path::{Path, PathBuf};

/// How a joint moves.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum JointKind {
    /// Rotation about the axis, within limits.
    Revolute,
    /// Rotation about the axis, unlimited position.
    Continuous,
    /// Translation along the axis.
    Prismatic,
    /// No motion.
    Fixed,
    /// Any other URDF type (floating, planar, spherical); allowed outside chains only.
    Other(&'static str),
}

impl JointKind {
    /// True for joints with one degree of freedom.
    pub fn is_actuated(self) -> bool {
        matches!(self, Self::Revolute | Self::Continuous | Self::Prismatic)
    }
    /// URDF name of the type.
    pub fn as_str(self) -> &'static str {
        match self {
            Self::Revolute => "revolute",
            Self::Continuous => "continuous",
            Self::Prismatic => "prismatic",
            Self::Fixed => "fixed",
            Self::Other(s) => s,
        }
    }
}

/// Position, velocity and effort limits of one joint.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct JointLimits {
    /// Lowest position (rad or m); -inf for continuous joints.
    pub lower: f64,
    /// Highest position; +inf for continuous joints.
    pub upper: f64,
    /// Largest |velocity| (rad/s or m/s), positive; 0 only for a continuous joint whose URDF
    /// gives no `<limit>` (such a joint cannot be driven until a limit is configured).
    pub velocity: f64,
    /// Largest |effort| (Nm or N), non-negative.
    pub effort: f64,
}

impl JointLimits {
    /// `v` clamped to the velocity limit.
    pub fn clamp_velocity(&self, v: f64) -> f64 {
        v.clamp(-self.velocity, self.velocity)
    }
    /// `tau` clamped to the effort limit.
    pub fn clamp_effort(&self, tau: f64) -> f64 {
        tau.clamp(-self.effort, self.effort)
    }
    /// True if `q` lies within the position limits.
    pub fn contains(&self, q: f64) -> bool {
        q >= self.lower && q <= self.upper
    }
}

/// One joint of the description.
#[derive(Debug, Clone, PartialEq)]
pub struct JointSpec {
    /// Joint name.
    pub name: String,
    /// Joint type.
    pub kind: JointKind,
    /// Parent link name.
    pub parent: String,
    /// Child link name.
    pub child: String,
    /// Pose of the joint frame in the parent link frame.
    pub origin: Isometry3<f64>,
    /// Unit axis in the joint frame.
    pub axis: Unit<Vector3<f64>>,
    /// Limits (meaningful for actuated joints).
    pub limits: JointLimits,
    /// Viscous damping from `<dynamics>` (0 when absent).
    pub damping: f64,
}

/// A primitive collision shape of a link (meshes are kept by name and never loaded).
#[derive(Debug, Clone, PartialEq)]
pub enum CollisionShape {
    /// Box with full side lengths.
    Box {
        /// Full extents (m).
        size: Vector3<f64>,
    },
    /// Cylinder along z.
    Cylinder {
        /// Radius (m).
        radius: f64,
        /// Length (m).
        length: f64,
    },
    /// Capsule along z (length of the straight part).
    Capsule {
        /// Radius (m).
        radius: f64,
        /// Length (m).
        length: f64,
    },
    /// Sphere.
    Sphere {
        /// Radius (m).
        radius: f64,
    },
    /// A mesh file, resolved but not loaded.
    Mesh {
        /// The URI as written in the URDF.
        uri: String,
    },
}

/// One link: its mass properties and collision shapes.
#[derive(Debug, Clone, PartialEq)]
pub struct LinkSpec {
    /// Link name.
    pub name: String,
    /// Mass (kg).
    pub mass: f64,
    /// Pose of the centre of mass in the link frame.
    pub com: Isometry3<f64>,
    /// Principal-axis inertia diagonal (kg m^2), from the URDF's diagonal terms.
    pub inertia_diagonal: Vector3<f64>,
    /// Collision shapes with their poses in the link frame.
    pub collisions: Vec<(Isometry3<f64>, CollisionShape)>,
}

/// A robot description: links and joints forming a tree.
#[derive(Debug, Clone, PartialEq)]
pub struct RobotDescription {
    /// Robot name.
    pub name: String,
    /// The file it came from (for error messages), or `<builtin>`.
    pub source: PathBuf,
    /// Links in file order.
    pub links: Vec<LinkSpec>,
    /// Joints in file order.
    pub joints: Vec<JointSpec>,
}

/// Largest URDF file read (bytes); the largest description shipped with ROS packages is a few
/// hundred kilobytes.
pub const MAX_URDF_BYTES: u64 = 16 << 20;

fn pose(p: &urdf_rs::Pose) -> Isometry3<f64> {
    Isometry3::from_parts(
        Translation3::new(p.xyz[0], p.xyz[1], p.xyz[2]),
        // URDF rpy: fixed-axis roll about x, then pitch about y, then yaw about z.
        UnitQuaternion::from_euler_angles(p.rpy[0], p.rpy[1], p.rpy[2]),
    )
}

impl RobotDescription {
    /// Parses a URDF file. `package://` and `file://` URIs are kept as written (see
    /// [`resolve_package_uri`]); no ROS tool is ever called.
    pub fn from_urdf_file(path: impl AsRef<Path>) -> Result<Self, ModelError> {
        let path = path.as_ref();
        // a description is a text file of kilobytes: refuse devices, pipes and giants before
        // reading (a configuration naming /dev/zero must not hang the start)
        let meta = std::fs::metadata(path).map_err(|e| ModelError::Io {
            file: path.to_path_buf(),
            reason: e.to_string(),
        })?;
        if !meta.is_file() || meta.len() > MAX_URDF_BYTES {
            return Err(ModelError::Io {
                file: path.to_path_buf(),
                reason: format!(
                    "not a regular file of at most {MAX_URDF_BYTES} bytes ({} bytes)",
                    meta.len()
                ),
            });
        }
        let text = std::fs::read_to_string(path).map_err(|e| ModelError::Io {
            file: path.to_path_buf(),
            reason: e.to_string(),
        })?;
        Self::from_urdf_str(&text, path)
    }

    /// Parses URDF text; `source` names it in errors.
    pub fn from_urdf_str(text: &str, source: impl AsRef<Path>) -> Result<Self, ModelError> {
        let source = source.as_ref().to_path_buf();
        let robot = urdf_rs::read_from_string(text).map_err(|e| ModelError::Parse {
            file: source.clone(),
            reason: e.to_string(),
        })?;
        Self::try_from((robot, source))
    }

    /// The shipped RoyalPanda (parsed once per process).
    pub fn royal_panda() -> Self {
        static PARSED: std::sync::OnceLock<RobotDescription> = std::sync::OnceLock::new();
        PARSED
            .get_or_init(|| {
                Self::from_urdf_str(super::ROYAL_PANDA_URDF, "<builtin royal_panda.urdf>")
                    .expect("the shipped RoyalPanda URDF is valid")
            })
            .clone()
    }

    /// This description (a bare arm, say) mounted at `mount` on a generated holonomic base:
    /// links `world` -> `base_x_link` -> `base_y_link` -> `mobile_base_link`, joints `base_x`,
    /// `base_y` (prismatic, +-50 m, 1 m/s) and `base_yaw` (revolute, +-4 turns, 1.5 rad/s), and a
    /// fixed `arm_mount` from `mobile_base_link` to the description's root. A root named
    /// `world` (a ROS description's fixed anchor) is replaced by the base: its joints hang from
    /// `mobile_base_link`, `mount` first. Refuses other names that clash with the generated ones.
    pub fn on_planar_base(mut self, mount: Isometry3<f64>) -> Result<Self, ModelError> {
        let root = self.root_link()?.to_string();
        let world_root = root == "world";
        if world_root {
            self.links.retain(|l| l.name != "world");
            for j in self.joints.iter_mut().filter(|j| j.parent == "world") {
                j.parent = "mobile_base_link".into();
                j.origin = mount * j.origin;
            }
        }
        let links = ["world", "base_x_link", "base_y_link", "mobile_base_link"];
        let joints = ["base_x", "base_y", "base_yaw", "arm_mount"];
        for name in links {
            if self.link(name).is_some() {
                return Err(ModelError::NotATree {
                    file: self.source.clone(),
                    reason: format!("link '{name}' clashes with the generated planar base"),
                });
            }
        }
        for name in joints {
            if self.joint(name).is_some() {
                return Err(ModelError::NotATree {
                    file: self.source.clone(),
                    reason: format!("joint '{name}' clashes with the generated planar base"),
                });
            }
        }
        let light = |name: &str| LinkSpec {
            name: name.to_string(),
            mass: 1.0,
            com: Isometry3::identity(),
            inertia_diagonal: Vector3::new(0.01, 0.01, 0.01),
            collisions: Vec::new(),
        };
        let mut base = light("mobile_base_link");
        base.mass = 100.0;
        base.inertia_diagonal = Vector3::new(10.0, 10.0, 15.0);
        self.links.splice(
            0..0,
            [
                light("world"),
                light("base_x_link"),
                light("base_y_link"),
                base,
            ],
        );
        let joint =
            |name: &str, kind, parent: &str, child: &str, axis: Vector3<f64>, limits| JointSpec {
                name: name.to_string(),
                kind,
                parent: parent.to_string(),
                child: child.to_string(),
                origin: Isometry3::identity(),
                axis: Unit::new_normalize(axis),
                limits,
                damping: 0.0,
            };
        let lin = JointLimits {
            lower: -50.0,
            upper: 50.0,
            velocity: 1.0,
            effort: 1000.0,
        };
        let yaw = JointLimits {
            lower: -12.566,
            upper: 12.566,
            velocity: 1.5,
            effort: 500.0,
        };
        let mut mount_joint = joint(
            "arm_mount",
            JointKind::Fixed,
            "mobile_base_link",
            &root,
            Vector3::z(),
            lin,
        );
        mount_joint.origin = mount;
        let mut generated = vec![
            joint(
                "base_x",
                JointKind::Prismatic,
                "world",
                "base_x_link",
                Vector3::x(),
                lin,
            ),
            joint(
                "base_y",
                JointKind::Prismatic,
                "base_x_link",
                "base_y_link",
                Vector3::y(),
                lin,
            ),
            joint(
                "base_yaw",
                JointKind::Revolute,
                "base_y_link",
                "mobile_base_link",
                Vector3::z(),
                yaw,
            ),
        ];
        if !world_root {
            generated.push(mount_joint);
        }
        self.joints.splice(0..0, generated);
        self.check_tree()?;
        Ok(self)
    }

    /// Link by name.
    pub fn link(&self, name: &str) -> Option<&LinkSpec> {
        self.links.iter().find(|l| l.name == name)
    }

    /// Joint by name.
    pub fn joint(&self, name: &str) -> Option<&JointSpec> {
        self.joints.iter().find(|j| j.name == name)
    }

    /// The single link that is no joint's child.
    pub fn root_link(&self) -> Result<&str, ModelError> {
        let children: std::collections::HashSet<&str> =
            self.joints.iter().map(|j| j.child.as_str()).collect();
        let roots: Vec<&str> = self
            .links
            .iter()
            .map(|l| l.name.as_str())
            .filter(|n| !children.contains(n))
            .collect();
        match roots.as_slice() {
            [one] => Ok(one),
            _ => Err(ModelError::NotATree {
                file: self.source.clone(),
                reason: format!("expected exactly one root link, found {roots:?}"),
            }),
        }
    }

    /// One root, and every link reachable from it. With one parent per link (checked on
    /// loading) a link that is not reachable sits on a cycle of joints, or below one, which
    /// would make a walk from it towards the root never end.
    pub fn check_tree(&self) -> Result<(), ModelError> {
        let root = self.root_link()?;
        let mut reached: std::collections::HashSet<&str> = std::collections::HashSet::new();
        let mut frontier = vec![root];
        while let Some(link) = frontier.pop() {
            if reached.insert(link) {
                frontier.extend(
                    self.joints
                        .iter()
                        .filter(|j| j.parent == link)
                        .map(|j| j.child.as_str()),
                );
            }
        }
        let cut_off: Vec<&str> = self
            .links
            .iter()
            .map(|l| l.name.as_str())
            .filter(|n| !reached.contains(n))
            .collect();
        if cut_off.is_empty() {
            Ok(())
        } else {
            Err(ModelError::NotATree {
                file: self.source.clone(),
                reason: format!(
                    "links {cut_off:?} are not below the root link '{root}': their joints form a \
                     cycle"
                ),
            })
        }
    }

    /// Links that are no joint's parent (chain tips), in file order.
    pub fn leaf_links(&self) -> Vec<&str> {
        let parents: std::collections::HashSet<&str> =
            self.joints.iter().map(|j| j.parent.as_str()).collect();
        self.links
            .iter()
            .map(|l| l.name.as_str())
            .filter(|n| !parents.contains(n))
            .collect()
    }
}

impl TryFrom<(urdf_rs::Robot, PathBuf)> for RobotDescription {
    type Error = ModelError;

    fn try_from((robot, file): (urdf_rs::Robot, PathBuf)) -> Result<Self, Self::Error> {
        let mut links = Vec::with_capacity(robot.links.len());
        for l in &robot.links {
            let mass = l.inertial.mass.value;
            if !(mass.is_finite() && mass >= 0.0) {
                return Err(ModelError::Link {
                    file,
                    link_name: l.name.clone(),
                    field: "inertial.mass",
                    value: mass.to_string(),
                    allowed: "a finite value >= 0",
                });
            }
            let collisions = l
                .collision
                .iter()
                .map(|c| {
                    let shape = match &c.geometry {
                        urdf_rs::Geometry::Box { size } => CollisionShape::Box {
                            size: Vector3::new(size[0], size[1], size[2]),
                        },
                        urdf_rs::Geometry::Cylinder { radius, length } => {
                            CollisionShape::Cylinder {
                                radius: *radius,
                                length: *length,
                            }
                        }
                        urdf_rs::Geometry::Capsule { radius, length } => CollisionShape::Capsule {
                            radius: *radius,
                            length: *length,
                        },
                        urdf_rs::Geometry::Sphere { radius } => {
                            CollisionShape::Sphere { radius: *radius }
                        }
                        urdf_rs::Geometry::Mesh { filename, .. } => CollisionShape::Mesh {
                            uri: filename.clone(),
                        },
                    };
                    (pose(&c.origin), shape)
                })
                .collect();
            let i = &l.inertial.inertia;
            links.push(LinkSpec {
                name: l.name.clone(),
                mass,
                com: pose(&l.inertial.origin),
                inertia_diagonal: Vector3::new(i.ixx, i.iyy, i.izz),
                collisions,
            });
        }
        let link_names: HashMap<&str, ()> =
            robot.links.iter().map(|l| (l.name.as_str(), ())).collect();
        let mut joints = Vec::with_capacity(robot.joints.len());
        let mut seen_child: HashMap<String, String> = HashMap::new();
        for j in &robot.joints {
            let bad =
                |field: &'static str, value: String, allowed: &'static str| ModelError::Joint {
                    file: file.clone(),
                    joint_name: j.name.clone(),
                    field,
                    value,
                    allowed,
                };
            for (link, role) in [(&j.parent.link, "parent"), (&j.child.link, "child")] {
                if !link_names.contains_key(link.as_str()) {
                    return Err(ModelError::UnknownLink {
                        file,
                        link_name: link.clone(),
                        context: format!("{role} of joint '{}'", j.name),
                    });
                }
            }
            if let Some(other) = seen_child.insert(j.child.link.clone(), j.name.clone()) {
                return Err(ModelError::NotATree {
                    file,
                    reason: format!(
                        "link '{}' is the child of both '{other}' and '{}'",
                        j.child.link, j.name
                    ),
                });
            }
            let kind = match j.joint_type {
                urdf_rs::JointType::Revolute => JointKind::Revolute,
                urdf_rs::JointType::Continuous => JointKind::Continuous,
                urdf_rs::JointType::Prismatic => JointKind::Prismatic,
                urdf_rs::JointType::Fixed => JointKind::Fixed,
                urdf_rs::JointType::Floating => JointKind::Other("floating"),
                urdf_rs::JointType::Planar => JointKind::Other("planar"),
                urdf_rs::JointType::Spherical => JointKind::Other("spherical"),
            };
            let origin_vals = j.origin.xyz.iter().chain(j.origin.rpy.iter());
            if origin_vals.clone().any(|v| !v.is_finite()) {
                return Err(bad(
                    "origin",
                    format!("xyz {:?} rpy {:?}", j.origin.xyz.0, j.origin.rpy.0),
                    "finite numbers",
                ));
            }
            let a = Vector3::new(j.axis.xyz[0], j.axis.xyz[1], j.axis.xyz[2]);
            let axis = if kind.is_actuated() {
                if !(a.iter().all(|v| v.is_finite()) && a.norm() > 1e-9) {
                    return Err(bad(
                        "axis.xyz",
                        format!("{:?}", j.axis.xyz.0),
                        "a finite non-zero vector",
                    ));
                }
                Unit::new_normalize(a)
            } else {
                Vector3::z_axis()
            };
            let lim = &j.limit;
            let limits = match kind {
                JointKind::Revolute | JointKind::Prismatic => {
                    if !(lim.lower.is_finite() && lim.upper.is_finite() && lim.lower <= lim.upper) {
                        return Err(bad(
                            "limit.lower/upper",
                            format!("[{}, {}]", lim.lower, lim.upper),
                            "finite numbers with lower <= upper",
                        ));
                    }
                    JointLimits {
                        lower: lim.lower,
                        upper: lim.upper,
                        velocity: lim.velocity,
                        effort: lim.effort,
                    }
                }
                _ => JointLimits {
                    lower: f64::NEG_INFINITY,
                    upper: f64::INFINITY,
                    velocity: lim.velocity,
                    effort: lim.effort,
                },
            };
            // continuous joints often come without <limit>: velocity 0 then means "not given",
            // and a controller refuses to drive such a joint (see the tracker's parameters)
            let velocity_optional = kind == JointKind::Continuous && limits.velocity == 0.0;
            if kind.is_actuated() {
                if !(velocity_optional || limits.velocity.is_finite() && limits.velocity > 0.0) {
                    return Err(bad(
                        "limit.velocity",
                        limits.velocity.to_string(),
                        "a finite value > 0",
                    ));
                }
                if !(limits.effort.is_finite() && limits.effort >= 0.0) {
                    return Err(bad(
                        "limit.effort",
                        limits.effort.to_string(),
                        "a finite value >= 0",
                    ));
                }
            }
            let damping = j.dynamics.as_ref().map(|d| d.damping).unwrap_or(0.0);
            joints.push(JointSpec {
                name: j.name.clone(),
                kind,
                parent: j.parent.link.clone(),
                child: j.child.link.clone(),
                origin: pose(&j.origin),
                axis,
                limits,
                damping,
            });
        }
        let desc = Self {
            name: robot.name,
            source: file,
            links,
            joints,
        };
        desc.check_tree()?;
        Ok(desc)
    }
}

/// Resolves `package://NAME/rest` against `search_paths` (each a folder that holds package
/// folders, as in ROS_PACKAGE_PATH), `file://` and relative paths against `base_dir`. Returns
/// `None` when no candidate exists. Package names may contain hyphens. No ROS tool is called.
pub fn resolve_package_uri(
    uri: &str,
    base_dir: &Path,
    search_paths: &[PathBuf],
) -> Option<PathBuf> {
    if let Some(rest) = uri.strip_prefix("package://") {
        let (package, rel) = rest.split_once('/')?;
        return search_paths
            .iter()
            .flat_map(|p| [p.join(package).join(rel), p.join(rel)])
            .chain(std::iter::once(base_dir.join(rel)))
            .find(|c| c.exists());
    }
    let path = uri.strip_prefix("file://").unwrap_or(uri);
    let p = Path::new(path);
    let candidate = if p.is_absolute() {
        p.to_path_buf()
    } else {
        base_dir.join(p)
    };
    candidate.exists().then_some(candidate)
}
