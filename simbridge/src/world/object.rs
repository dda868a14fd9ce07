use super::convert::x_to;
use super::robot::{OBJECT_GROUP, ROBOT_GROUP};
use pathwise_shared::config::{ObjectConfig, ObjectKind};
use rapier3d::prelude::*;

/// An articulated object: a fixed frame and a moving panel (with its handle) on a one-DOF
/// multibody joint with viscous damping and limits.
pub struct ObjectSim {
    /// The configuration it was built from.
    pub config: ObjectConfig,
    /// The panel body.
    pub panel: RigidBodyHandle,
    /// The joint.
    pub joint: MultibodyJointHandle,
    /// Panel and handle colliders (and the handle's standoffs, when it has them).
    pub colliders: Vec<ColliderHandle>,
    /// What each of `colliders` is: "panel", "handle" or "standoff".
    pub collider_parts: Vec<&'static str>,
    /// The handle's collider.
    pub handle: ColliderHandle,
}

impl ObjectSim {
    /// Builds the object into `world`.
    pub fn build(world: &mut PhysicsWorld, cfg: &ObjectConfig) -> Self {
        let origin = Vector::new(
            cfg.joint_position[0] as f32,
            cfg.joint_position[1] as f32,
            cfg.joint_position[2] as f32,
        );
        let frame = world.insert_body(RigidBodyBuilder::fixed().translation(origin));
        // The panel body's frame sits on the joint origin; its shapes are offset from it.
        let panel = world.insert_body(
            RigidBodyBuilder::dynamic()
                .translation(origin)
                .can_sleep(false),
        );
        let groups = InteractionGroups::new(OBJECT_GROUP, ROBOT_GROUP, InteractionTestMode::And);
        let half =
            |s: [f64; 3]| Vector::new(s[0] as f32 / 2.0, s[1] as f32 / 2.0, s[2] as f32 / 2.0);
        let at = |o: [f64; 3]| Vector::new(o[0] as f32, o[1] as f32, o[2] as f32);
        let volume: f64 = cfg.panel_size.iter().product();
        let panel_collider = world.insert_collider(
            ColliderBuilder::cuboid(
                half(cfg.panel_size).x,
                half(cfg.panel_size).y,
                half(cfg.panel_size).z,
            )
            .translation(at(cfg.panel_offset))
            .density((cfg.panel_mass / volume) as f32)
            .collision_groups(groups),
            Some(panel),
        );
        // The handle: a bar standing off the panel's face, held by a standoff at each end.
        let h = half(cfg.handle_size);
        let handle = world.insert_collider(
            ColliderBuilder::cuboid(h.x, h.y, h.z)
                .translation(at(cfg.handle_offset))
                .density(0.0)
                .collision_groups(groups),
            Some(panel),
        );
        let mut colliders = vec![panel_collider, handle];
        let face_x = cfg.panel_offset[0]
            - cfg.panel_size[0] / 2.0 * (cfg.handle_offset[0] - cfg.panel_offset[0]).signum();
        let gap = (cfg.handle_offset[0] - face_x).abs() as f32;
        // the standoffs sit at the ends of the bar's long axis
        let long = if cfg.handle_size[1] > cfg.handle_size[2] {
            1
        } else {
            2
        };
        if gap > h.x * 2.0 {
            for end in [-1.0f32, 1.0] {
                let mut c = at(cfg.handle_offset);
                c.x = ((cfg.handle_offset[0] + face_x) / 2.0) as f32;
                let mut ext = Vector::new(gap / 2.0, h.y, h.z);
                if long == 1 {
                    c.y += end * (h.y - 0.01).max(0.0);
                    ext.y = 0.01;
                } else {
                    c.z += end * (h.z - 0.01).max(0.0);
                    ext.z = 0.01;
                }
                colliders.push(
                    world.insert_collider(
                        ColliderBuilder::cuboid(ext.x, ext.y, ext.z)
                            .translation(c)
                            .density(0.0)
                            .collision_groups(groups),
                        Some(panel),
                    ),
                );
            }
        }
        let axis = nalgebra::Vector3::from(cfg.joint_axis);
        let align = Pose::from_rotation(x_to(&axis));
        let (mask, ax) = match cfg.kind {
            ObjectKind::Revolute => (JointAxesMask::LOCKED_REVOLUTE_AXES, JointAxis::AngX),
            ObjectKind::Prismatic => (JointAxesMask::LOCKED_PRISMATIC_AXES, JointAxis::LinX),
        };
        let joint = GenericJointBuilder::new(mask)
            .local_frame1(align)
            .local_frame2(align)
            .limits(ax, [cfg.limits[0] as f32, cfg.limits[1] as f32])
            .build();
        let jh = world
            .insert_multibody_joint(frame, panel, joint)
            .expect("object joint");
        let (mb, _) = world.multibody_joints.get_mut(jh).unwrap();
        for d in mb.damping_mut().iter_mut() {
            *d = cfg.damping as f32;
        }
        let mut collider_parts = vec!["panel", "handle"];
        collider_parts.resize(colliders.len(), "standoff");
        Self {
            config: cfg.clone(),
            panel,
            joint: jh,
            colliders,
            collider_parts,
            handle,
        }
    }

    /// Applies the joint spring (towards the lower limit) and the counterbalance (the
    /// configured share of gravity's torque about the joint, cancelled) for the next step: a
    /// torque (force) on the panel about (along) the joint axis.
    pub fn apply_passive_forces(&self, world: &mut PhysicsWorld) {
        let cfg = &self.config;
        if cfg.spring == 0.0 && cfg.counterbalance == 0.0 {
            return;
        }
        let (q, _) = self.read(world);
        let a = cfg.axis();
        let axis = Vector::new(a[0] as f32, a[1] as f32, a[2] as f32);
        let g = world.gravity;
        let Some(b) = world.bodies.get_mut(self.panel) else {
            return;
        };
        // gravity's generalised force: m g . (the centre of mass's velocity per unit q)
        let along = match cfg.kind {
            ObjectKind::Revolute => {
                let o = cfg.joint_position;
                let r = b.center_of_mass() - Vector::new(o[0] as f32, o[1] as f32, o[2] as f32);
                axis.cross(r)
            }
            ObjectKind::Prismatic => axis,
        };
        let gravity_force = (b.mass() * g.dot(along)) as f64;
        let tau = -cfg.spring * (q - cfg.limits[0]) - cfg.counterbalance * gravity_force;
        b.reset_torques(false);
        b.reset_forces(false);
        match cfg.kind {
            ObjectKind::Revolute => b.add_torque(axis * tau as f32, true),
            ObjectKind::Prismatic => b.add_force(axis * tau as f32, true),
        }
    }

    /// Object configuration and velocity.
    pub fn read(&self, world: &PhysicsWorld) -> (f64, f64) {
        let (mb, link_id) = world
            .multibody_joints
            .get(self.joint)
            .expect("object multibody");
        let link = mb.link(link_id).expect("object link");
        let c = link.joint().coords();
        let q = match self.config.kind {
            ObjectKind::Revolute => c[3],
            ObjectKind::Prismatic => c[0],
        };
        (q as f64, mb.joint_velocity(link)[0] as f64)
    }
}
