use super::convert::{pose, vector, x_to};
use pathwise_shared::model::{
    CollisionShape, JointKind, JointLimits, RobotDescription, SerialChain,
};
use rapier3d::prelude::*;

/// Collision group of the robot's colliders.
pub const ROBOT_GROUP: Group = Group::GROUP_1;
/// Collision group of the object's colliders.
pub const OBJECT_GROUP: Group = Group::GROUP_2;
/// Collision group of the scene's obstacles.
pub const OBSTACLE_GROUP: Group = Group::GROUP_3;

/// Gain of the base's velocity motors (1/s): the platform's own velocity loop, about 50 Hz
/// bandwidth / 20 ms time constant.
const BASE_MOTOR_GAIN: f32 = 50.0;

/// One actuated joint of the simulated robot.
#[derive(Debug, Clone, Copy)]
pub struct SimJoint {
    /// Multibody link id (index within the multibody).
    pub link_id: usize,
    /// Rapier body of the child link.
    pub child: RigidBodyHandle,
    /// Rapier body of the parent link.
    pub parent: RigidBodyHandle,
    /// Revolute (true) or prismatic.
    pub revolute: bool,
    /// Velocity-commanded (base) rather than torque-commanded (arm).
    pub velocity_commanded: bool,
    /// Limits from the model.
    pub limits: JointLimits,
    /// Joint axis in the child body frame.
    pub local_axis: Vector,
}

/// The robot as one rapier multibody on a fixed world body.
pub struct RobotSim {
    /// Multibody joint handle of the first joint (identifies the multibody).
    pub first_joint: MultibodyJointHandle,
    /// Actuated joints in chain (q) order.
    pub joints: Vec<SimJoint>,
    /// Colliders that belong to the end effector (the hand / finger / hook).
    pub hand_colliders: Vec<ColliderHandle>,
    /// Every robot collider.
    pub colliders: Vec<ColliderHandle>,
    /// The link each of `colliders` belongs to, by index into `contact_links`.
    pub collider_link: Vec<usize>,
    /// The links that have colliders, in chain order.
    pub contact_links: Vec<String>,
}

impl RobotSim {
    /// Builds the chain of `desc` into `world` at configuration `q0`. `velocity_joints` are
    /// driven by velocity motors; every other actuated joint takes torques. Colliders of
    /// `hand_link` and below get friction `hand_friction`.
    pub fn build(
        world: &mut PhysicsWorld,
        desc: &RobotDescription,
        chain: &SerialChain,
        velocity_joints: &[String],
        hand_link: &str,
        hand_friction: f32,
        q0: &[f64],
    ) -> Self {
        let root = world.insert_body(RigidBodyBuilder::fixed());
        let mut poses = Vec::new();
        chain.link_poses(q0, &mut poses);
        let mut parent = root;
        let mut joints = Vec::new();
        let mut first_joint = None;
        let mut hand_colliders = Vec::new();
        let mut colliders = Vec::new();
        let mut collider_link = Vec::new();
        let mut contact_links: Vec<String> = Vec::new();
        let mut below_hand = false;
        for (e, link_pose) in chain.elements.iter().zip(&poses) {
            let spec = desc.link(&e.child).expect("chain links exist");
            let mprops = MassProperties::new(
                vector(&spec.com.translation.vector),
                (spec.mass as f32).max(1e-3),
                vector(&spec.inertia_diagonal.map(|i| i.max(1e-6))),
            );
            let body = world.insert_body(
                RigidBodyBuilder::dynamic()
                    .pose(pose(link_pose))
                    .gravity_scale(0.0) // ideal gravity compensation by the arm itself
                    .additional_mass_properties(mprops)
                    .can_sleep(false),
            );
            below_hand |= e.child == hand_link;
            for (origin, shape) in &spec.collisions {
                // meshes are not loaded
                let Some(builder) = shape_collider(shape) else {
                    continue;
                };
                let mut c = builder
                    .position(pose(origin) * builder_rotation_fix(shape))
                    .density(0.0)
                    .collision_groups(InteractionGroups::new(
                        ROBOT_GROUP,
                        OBJECT_GROUP | OBSTACLE_GROUP,
                        InteractionTestMode::And,
                    ));
                if below_hand {
                    c = c
                        .friction(hand_friction)
                        .friction_combine_rule(CoefficientCombineRule::Min);
                }
                let h = world.insert_collider(c, Some(body));
                colliders.push(h);
                if contact_links.last() != Some(&e.child) {
                    contact_links.push(e.child.clone());
                }
                collider_link.push(contact_links.len() - 1);
                if below_hand {
                    hand_colliders.push(h);
                }
            }
            let joint: GenericJoint = match e.kind {
                JointKind::Revolute | JointKind::Continuous | JointKind::Prismatic => {
                    let align = x_to(&e.axis.into_inner());
                    let revolute = e.kind != JointKind::Prismatic;
                    let (mask, axis) = if revolute {
                        (JointAxesMask::LOCKED_REVOLUTE_AXES, JointAxis::AngX)
                    } else {
                        (JointAxesMask::LOCKED_PRISMATIC_AXES, JointAxis::LinX)
                    };
                    let dof = e.dof.expect("actuated joints have a dof");
                    let lim = chain.limits[dof];
                    let velocity_commanded = velocity_joints.contains(&e.name);
                    let mut b = GenericJointBuilder::new(mask)
                        .local_frame1(pose(&e.origin) * Pose::from_rotation(align))
                        .local_frame2(Pose::from_rotation(align));
                    if lim.lower.is_finite() {
                        b = b.limits(axis, [lim.lower as f32, lim.upper as f32]);
                    }
                    if velocity_commanded {
                        b = b
                            .motor_model(axis, MotorModel::AccelerationBased)
                            .motor_velocity(axis, 0.0, BASE_MOTOR_GAIN)
                            .motor_max_force(axis, lim.effort as f32);
                    }
                    joints.push(SimJoint {
                        link_id: 0,
                        child: body,
                        parent,
                        revolute,
                        velocity_commanded,
                        limits: lim,
                        local_axis: vector(&e.axis.into_inner()),
                    });
                    b.build()
                }
                _ => GenericJointBuilder::new(JointAxesMask::LOCKED_FIXED_AXES)
                    .local_frame1(pose(&e.origin))
                    .build(),
            };
            let h = world
                .insert_multibody_joint(parent, body, joint)
                .expect("a serial chain forms a valid multibody");
            first_joint.get_or_insert(h);
            parent = body;
        }
        let first_joint = first_joint.expect("the chain has at least one joint");
        let mut robot = Self {
            first_joint,
            joints,
            hand_colliders,
            colliders,
            collider_link,
            contact_links,
        };
        robot.finish(world, desc, chain, q0);
        robot
    }

    fn finish(
        &mut self,
        world: &mut PhysicsWorld,
        desc: &RobotDescription,
        chain: &SerialChain,
        q0: &[f64],
    ) {
        let (mb, _) = world
            .multibody_joints
            .get_mut(self.first_joint)
            .expect("multibody exists");
        let mut disp = vec![0.0f32; mb.ndofs()];
        let mut damping = vec![0.0f32; mb.ndofs()];
        let mut k = 0;
        for e in &chain.elements {
            if let Some(dof) = e.dof {
                let sj = &mut self.joints[k];
                let link_id = world
                    .multibody_joints
                    .rigid_body_link(sj.child)
                    .expect("link of a multibody body")
                    .id;
                sj.link_id = link_id;
                let (mb, _) = world.multibody_joints.get_mut(self.first_joint).unwrap();
                let a = mb.link(link_id).unwrap().assembly_id();
                disp[a] = q0[dof] as f32;
                damping[a] = desc.joint(&e.name).map(|j| j.damping as f32).unwrap_or(0.0);
                k += 1;
            }
        }
        let (mb, _) = world.multibody_joints.get_mut(self.first_joint).unwrap();
        mb.apply_displacements(&disp);
        // replace rapier's default joint damping (0.1) by the model's
        for (d, v) in mb.damping_mut().iter_mut().zip(&damping) {
            *d = *v;
        }
        mb.forward_kinematics(&world.bodies, true);
        mb.update_rigid_bodies(&mut world.bodies, true);
    }

    /// Sets the reflected rotor inertia (kg m^2, MuJoCo's armature) of every torque-commanded
    /// joint; the velocity-commanded ones (the base) keep none.
    pub fn set_arm_armature(&self, world: &mut PhysicsWorld, armature: f32) {
        let (mb, _) = world
            .multibody_joints
            .get_mut(self.first_joint)
            .expect("multibody");
        for j in self.joints.iter().filter(|j| !j.velocity_commanded) {
            let a = mb.link(j.link_id).expect("link").assembly_id();
            mb.armature_mut()[a] = armature;
        }
    }

    /// Sets the viscous damping of the torque-commanded joints: `Some(d)` holds the arm (rapier
    /// integrates multibody damping implicitly, so any `d` is stable, unlike a torque -d qdot
    /// applied explicitly to a light wrist link), `None` restores the model's damping.
    pub fn set_hold_damping(
        &self,
        world: &mut PhysicsWorld,
        desc_damping: &[f32],
        hold: Option<f32>,
    ) {
        let (mb, _) = world
            .multibody_joints
            .get_mut(self.first_joint)
            .expect("multibody");
        for (i, j) in self.joints.iter().enumerate() {
            if j.velocity_commanded {
                continue;
            }
            let a = mb.link(j.link_id).expect("link").assembly_id();
            mb.damping_mut()[a] = hold.unwrap_or(desc_damping[i]);
        }
    }

    /// Joint positions and velocities in q order.
    pub fn read(&self, world: &PhysicsWorld, q: &mut [f64], qdot: &mut [f64]) {
        let (mb, _) = world
            .multibody_joints
            .get(self.first_joint)
            .expect("multibody");
        for (i, j) in self.joints.iter().enumerate() {
            let link = mb.link(j.link_id).expect("link");
            let coords = link.joint().coords();
            q[i] = if j.revolute { coords[3] } else { coords[0] } as f64;
            qdot[i] = mb.joint_velocity(link)[0] as f64;
        }
    }

    /// Applies one step's commands: `velocity` to velocity-commanded joints (their motors),
    /// `effort` as a joint torque (or force) to the others. Both are clamped to the model's
    /// limits here too (defence in depth). Torques persist in rapier, so they are reset first.
    pub fn apply(&self, world: &mut PhysicsWorld, velocity: &[f64], effort: &[f64]) {
        for j in &self.joints {
            for h in [j.child, j.parent] {
                if let Some(b) = world.bodies.get_mut(h) {
                    b.reset_torques(false);
                    b.reset_forces(false);
                }
            }
        }
        for (i, j) in self.joints.iter().enumerate() {
            if j.velocity_commanded {
                let v = j.limits.clamp_velocity(velocity[i]) as f32;
                let (mb, _) = world.multibody_joints.get_mut(self.first_joint).unwrap();
                let axis = if j.revolute {
                    JointAxis::AngX
                } else {
                    JointAxis::LinX
                };
                mb.link_mut(j.link_id)
                    .unwrap()
                    .joint
                    .data
                    .set_motor_velocity(axis, v, BASE_MOTOR_GAIN);
            } else {
                let tau = j.limits.clamp_effort(effort[i]) as f32;
                let world_axis = world.bodies[j.child].rotation() * j.local_axis;
                let w = world_axis * tau;
                if j.revolute {
                    world.bodies[j.child].add_torque(w, true);
                    world.bodies[j.parent].add_torque(-w, true);
                } else {
                    world.bodies[j.child].add_force(w, true);
                    world.bodies[j.parent].add_force(-w, true);
                }
            }
        }
    }
}

/// A collider for a URDF collision shape, in the shape's own frame (place it with
/// `pose(origin) * builder_rotation_fix(shape)`); `None` for meshes, which are not loaded.
pub fn shape_collider(shape: &CollisionShape) -> Option<ColliderBuilder> {
    Some(match shape {
        CollisionShape::Box { size } => ColliderBuilder::cuboid(
            size.x as f32 / 2.0,
            size.y as f32 / 2.0,
            size.z as f32 / 2.0,
        ),
        CollisionShape::Capsule { radius, length } => {
            ColliderBuilder::capsule_z(*length as f32 / 2.0, *radius as f32)
        }
        CollisionShape::Cylinder { radius, length } => {
            ColliderBuilder::cylinder(*length as f32 / 2.0, *radius as f32)
        }
        CollisionShape::Sphere { radius } => ColliderBuilder::ball(*radius as f32),
        CollisionShape::Mesh { .. } => return None,
    })
}

/// Rapier's cylinder is along y, URDF's along z; boxes, capsules (built along z) and spheres
/// need nothing.
pub fn builder_rotation_fix(shape: &CollisionShape) -> Pose {
    match shape {
        CollisionShape::Cylinder { .. } => {
            Pose::from_rotation(Rotation::from_rotation_x(std::f32::consts::FRAC_PI_2))
        }
        _ => Pose::IDENTITY,
    }
}
