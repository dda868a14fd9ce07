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
        let volume: f64 = cfg.panel_size.iter().product();
        let mut colliders = Vec::new();
        let mut collider_parts = Vec::new();
        let mut handle = None;
        // the panel carries the mass; the handle bar and its standoffs none
        for part in cfg.parts() {
            let [hx, hy, hz] = part.size.map(|s| s as f32 / 2.0);
            let density = if part.name == "panel" {
                (cfg.panel_mass / volume) as f32
            } else {
                0.0
            };
            let o = part.offset;
            let c = world.insert_collider(
                ColliderBuilder::cuboid(hx, hy, hz)
                    .translation(Vector::new(o[0] as f32, o[1] as f32, o[2] as f32))
                    .density(density)
                    .collision_groups(groups),
                Some(panel),
            );
            if part.name == "handle" {
                handle = Some(c);
            }
            colliders.push(c);
            collider_parts.push(part.name);
        }
        let handle = handle.expect("an object has a handle");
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

    /// Sets the object's configuration to `q` and its velocity to `qd` (the inverse of
    /// [`Self::read`]), the panel's body moved with it.
    pub fn set(&self, world: &mut PhysicsWorld, q: f64, qd: f64) {
        let Some((mb, link_id)) = world.multibody_joints.get_mut(self.joint) else {
            return;
        };
        // a new multibody has a free root until its kinematics are computed once
        mb.forward_kinematics(&world.bodies, true);
        let now = mb
            .link(link_id)
            .map(|l| l.joint().coords())
            .unwrap_or_default();
        let cur = match self.config.kind {
            ObjectKind::Revolute => now[3],
            ObjectKind::Prismatic => now[0],
        };
        mb.apply_displacements(&[q as f32 - cur]);
        mb.generalized_velocity_mut()[0] = qd as f32;
        mb.forward_kinematics(&world.bodies, true);
        mb.update_rigid_bodies(&mut world.bodies, false);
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
