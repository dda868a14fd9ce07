//! A description written back as URDF: what the processes use, generated planar base
//! included, so that a viewer (Foxglove, rviz) draws the robot the planner plans for. Each
//! collision shape is written as a collision and as a visual; capsules, which URDF viewers do
//! not draw, become cylinders of the same overall length in the visuals.

use super::{CollisionShape, JointKind, RobotDescription};
use nalgebra::Isometry3;
use std::fmt::Write;

fn escaped(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
        .replace('\'', "&apos;")
}

fn origin(p: &Isometry3<f64>) -> String {
    let t = p.translation.vector;
    // the inverse of the parser's from_euler_angles (fixed-axis roll, pitch, yaw)
    let (r, pi, y) = p.rotation.euler_angles();
    format!(
        "<origin xyz=\"{} {} {}\" rpy=\"{} {} {}\"/>",
        t.x, t.y, t.z, r, pi, y
    )
}

fn geometry(shape: &CollisionShape, visual: bool) -> String {
    match shape {
        CollisionShape::Box { size } => {
            format!("<box size=\"{} {} {}\"/>", size.x, size.y, size.z)
        }
        CollisionShape::Cylinder { radius, length } => {
            format!("<cylinder radius=\"{radius}\" length=\"{length}\"/>")
        }
        CollisionShape::Capsule { radius, length } if visual => format!(
            "<cylinder radius=\"{radius}\" length=\"{}\"/>",
            length + 2.0 * radius
        ),
        CollisionShape::Capsule { radius, length } => {
            format!("<capsule radius=\"{radius}\" length=\"{length}\"/>")
        }
        CollisionShape::Sphere { radius } => format!("<sphere radius=\"{radius}\"/>"),
        CollisionShape::Mesh { uri } => format!("<mesh filename=\"{}\"/>", escaped(uri)),
    }
}

impl RobotDescription {
    /// The description as URDF text. Parsing it again gives an equal description (up to
    /// rounding of the orientations through roll-pitch-yaw).
    pub fn to_urdf(&self) -> String {
        let mut out = String::new();
        let _ = writeln!(
            out,
            "<?xml version=\"1.0\"?>\n<robot name=\"{}\">",
            escaped(&self.name)
        );
        for l in &self.links {
            let i = l.inertia_diagonal;
            let _ = writeln!(
                out,
                "  <link name=\"{}\">\n    <inertial>{}<mass value=\"{}\"/><inertia ixx=\"{}\" ixy=\"0\" ixz=\"0\" iyy=\"{}\" iyz=\"0\" izz=\"{}\"/></inertial>",
                escaped(&l.name),
                origin(&l.com),
                l.mass,
                i.x,
                i.y,
                i.z
            );
            for (pose, shape) in &l.collisions {
                for (tag, visual) in [("visual", true), ("collision", false)] {
                    let _ = writeln!(
                        out,
                        "    <{tag}>{}<geometry>{}</geometry></{tag}>",
                        origin(pose),
                        geometry(shape, visual)
                    );
                }
            }
            out.push_str("  </link>\n");
        }
        for j in &self.joints {
            let a = j.axis;
            let lim = &j.limits;
            let bounds = if matches!(j.kind, JointKind::Revolute | JointKind::Prismatic) {
                format!(" lower=\"{}\" upper=\"{}\"", lim.lower, lim.upper)
            } else {
                String::new()
            };
            let _ = writeln!(
                out,
                "  <joint name=\"{}\" type=\"{}\">{}<parent link=\"{}\"/><child link=\"{}\"/><axis xyz=\"{} {} {}\"/><limit{bounds} velocity=\"{}\" effort=\"{}\"/><dynamics damping=\"{}\"/></joint>",
                escaped(&j.name),
                j.kind.as_str(),
                origin(&j.origin),
                escaped(&j.parent),
                escaped(&j.child),
                a.x,
                a.y,
                a.z,
                lim.velocity,
                lim.effort,
                j.damping
            );
        }
        out.push_str("</robot>\n");
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::config::PathwiseConfig;

    /// The written URDF parses into the same links, joints, limits and shapes.
    #[test]
    fn the_written_urdf_reads_back_as_the_same_description() {
        let desc = PathwiseConfig::default()
            .robot_description()
            .expect("the default robot");
        let text = desc.to_urdf();
        let back = RobotDescription::from_urdf_str(&text, "<written>").expect("parses");
        assert_eq!(back.name, desc.name);
        assert_eq!(back.links.len(), desc.links.len());
        assert_eq!(back.joints.len(), desc.joints.len());
        let close = |a: &Isometry3<f64>, b: &Isometry3<f64>| {
            (a.translation.vector - b.translation.vector).norm() < 1e-12
                && a.rotation.angle_to(&b.rotation) < 1e-9
        };
        for (a, b) in desc.links.iter().zip(&back.links) {
            assert_eq!(a.name, b.name);
            assert_eq!(a.mass, b.mass);
            assert_eq!(a.inertia_diagonal, b.inertia_diagonal);
            assert!(close(&a.com, &b.com), "{}", a.name);
            assert_eq!(a.collisions.len(), b.collisions.len());
            for ((pa, sa), (pb, sb)) in a.collisions.iter().zip(&b.collisions) {
                assert_eq!(sa, sb, "{}", a.name);
                assert!(close(pa, pb), "{}", a.name);
            }
        }
        for (a, b) in desc.joints.iter().zip(&back.joints) {
            assert_eq!(
                (&a.name, a.kind, &a.parent, &a.child),
                (&b.name, b.kind, &b.parent, &b.child)
            );
            assert_eq!(a.limits, b.limits, "{}", a.name);
            assert_eq!(a.damping, b.damping, "{}", a.name);
            assert!((a.axis.into_inner() - b.axis.into_inner()).norm() < 1e-12);
            assert!(close(&a.origin, &b.origin), "{}", a.name);
        }
        assert!(text.contains("<visual>"), "viewers get visuals");
    }
}
