//! The scene's obstacles as rapier bodies: a static one fixed, a moving one kinematic
//! (position-based), moved along its scripted path every step so that the robot's links
//! really hit it (the robot's colliders are filtered to meet obstacles and the object).

use super::robot::{OBSTACLE_GROUP, ROBOT_GROUP};
use pathwise_shared::config::{ObstacleConfig, ObstacleShapeKind, SceneConfig};
use rapier3d::prelude::*;

/// The shape of an obstacle (in its own frame: a capsule along z).
pub fn obstacle_shape(o: &ObstacleConfig) -> SharedShape {
    match o.shape {
        ObstacleShapeKind::Box => SharedShape::cuboid(
            o.size[0] as f32 / 2.0,
            o.size[1] as f32 / 2.0,
            o.size[2] as f32 / 2.0,
        ),
        ObstacleShapeKind::Sphere => SharedShape::ball(o.radius as f32),
        ObstacleShapeKind::Capsule => {
            SharedShape::capsule_z((o.height / 2.0 - o.radius) as f32, o.radius as f32)
        }
    }
}

/// The pose of obstacle `o` `t` seconds after the start of the run.
pub fn obstacle_pose(o: &ObstacleConfig, t: f64) -> Pose {
    let (p, _) = o.motion_at(t);
    Pose::from_parts(
        Vector::new(p[0] as f32, p[1] as f32, p[2] as f32),
        Rotation::from_rotation_z(o.yaw as f32),
    )
}

/// The obstacles in the physics world.
pub struct ObstaclesSim {
    scene: SceneConfig,
    bodies: Vec<RigidBodyHandle>,
}

impl ObstaclesSim {
    /// Inserts every obstacle of `scene` at its start pose.
    pub fn build(world: &mut PhysicsWorld, scene: &SceneConfig) -> Self {
        let groups = InteractionGroups::new(OBSTACLE_GROUP, ROBOT_GROUP, InteractionTestMode::And);
        let mut bodies = Vec::new();
        for o in &scene.obstacle {
            let builder = if o.moves() {
                RigidBodyBuilder::kinematic_position_based()
            } else {
                RigidBodyBuilder::fixed()
            };
            let body = world.insert_body(builder.pose(obstacle_pose(o, 0.0)));
            world.insert_collider(
                ColliderBuilder::new(obstacle_shape(o))
                    .collision_groups(groups)
                    .friction(0.5),
                Some(body),
            );
            bodies.push(body);
        }
        Self {
            scene: scene.clone(),
            bodies,
        }
    }

    /// Sets each moving obstacle's pose for the end of the step that reaches `t_next`
    /// seconds from the start of the run.
    pub fn move_to(&self, world: &mut PhysicsWorld, t_next: f64) {
        for (o, b) in self.scene.obstacle.iter().zip(&self.bodies) {
            if !o.moves() {
                continue;
            }
            if let Some(body) = world.bodies.get_mut(*b) {
                body.set_next_kinematic_position(obstacle_pose(o, t_next));
            }
        }
    }
}
