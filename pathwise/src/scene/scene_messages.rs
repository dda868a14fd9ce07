//! The scene in Foxglove's own schemas: every joint's transform (`foxglove.FrameTransforms`),
//! the robot's collision shapes fixed to their links, the object's boxes at its measured
//! configuration and the planner's optimal tip path (`foxglove.SceneUpdate`).

use super::robot_frames::{object_part_poses, RobotFrames};
use foxglove::messages::{
    line_primitive, Color, CubePrimitive, CylinderPrimitive, FrameTransform, FrameTransforms,
    KeyValuePair, LinePrimitive, Point3, Pose, Quaternion, SceneEntity, SceneUpdate,
    SpherePrimitive, Timestamp, Vector3,
};
use nalgebra::{Isometry3, Translation3, UnitQuaternion};
use pathwise_shared::config::ObjectConfig;
use pathwise_shared::model::CollisionShape;

/// Id of the optimal path's entity.
pub const OPTIMAL_PATH_ENTITY: &str = "plan/optimal_tip_path";
/// Metadata key of the object's configuration on its entity (rad or m).
pub const CONFIGURATION_KEY: &str = "configuration";

const fn rgba(r: f64, g: f64, b: f64, a: f64) -> Color {
    Color { r, g, b, a }
}

const ROBOT_COLOR: Color = rgba(0.30, 0.42, 0.75, 1.0);
const PANEL_COLOR: Color = rgba(0.78, 0.59, 0.24, 0.85);
const HANDLE_COLOR: Color = rgba(0.35, 0.22, 0.08, 1.0);
const PATH_COLOR: Color = rgba(0.85, 0.15, 0.15, 1.0);
const OBSTACLE_COLOR: Color = rgba(0.55, 0.55, 0.58, 0.8);

/// Id of the obstacles' entity.
pub const OBSTACLES_ENTITY: &str = "obstacles";

/// A clock time (ns) as a Foxglove timestamp (times before the epoch become zero).
pub fn timestamp(ns: i64) -> Timestamp {
    let ns = ns.max(0) as u64;
    Timestamp::new((ns / 1_000_000_000) as u32, (ns % 1_000_000_000) as u32)
}

fn vector(v: &nalgebra::Vector3<f64>) -> Vector3 {
    Vector3 {
        x: v.x,
        y: v.y,
        z: v.z,
    }
}

fn quaternion(q: &UnitQuaternion<f64>) -> Quaternion {
    Quaternion {
        x: q.i,
        y: q.j,
        z: q.k,
        w: q.w,
    }
}

/// An isometry as a Foxglove pose.
pub fn pose(p: &Isometry3<f64>) -> Pose {
    Pose {
        position: Some(vector(&p.translation.vector)),
        orientation: Some(quaternion(&p.rotation)),
    }
}

/// Every joint's transform (parent link -> child link) at the measured joints `q`.
pub fn frame_transforms(frames: &RobotFrames, q: &[f64], stamp_ns: i64) -> FrameTransforms {
    FrameTransforms {
        transforms: frames
            .joint_transforms(q)
            .map(|(j, t)| FrameTransform {
                timestamp: Some(timestamp(stamp_ns)),
                parent_frame_id: j.parent.clone(),
                child_frame_id: j.child.clone(),
                translation: Some(vector(&t.translation.vector)),
                rotation: Some(quaternion(&t.rotation)),
            })
            .collect(),
    }
}

fn add_shape(e: &mut SceneEntity, at: &Isometry3<f64>, shape: &CollisionShape) {
    add_shape_coloured(e, at, shape, ROBOT_COLOR)
}

fn add_shape_coloured(
    e: &mut SceneEntity,
    at: &Isometry3<f64>,
    shape: &CollisionShape,
    colour: Color,
) {
    let color = Some(colour);
    match shape {
        CollisionShape::Box { size } => e.cubes.push(CubePrimitive {
            pose: Some(pose(at)),
            size: Some(vector(size)),
            color,
        }),
        CollisionShape::Sphere { radius } => e.spheres.push(SpherePrimitive {
            pose: Some(pose(at)),
            size: Some(vector(&nalgebra::Vector3::repeat(2.0 * radius))),
            color,
        }),
        CollisionShape::Cylinder { radius, length } => e.cylinders.push(CylinderPrimitive {
            pose: Some(pose(at)),
            size: Some(Vector3 {
                x: 2.0 * radius,
                y: 2.0 * radius,
                z: *length,
            }),
            bottom_scale: 1.0,
            top_scale: 1.0,
            color,
        }),
        // a capsule: its straight part and a sphere at each end, along its z
        CollisionShape::Capsule { radius, length } => {
            add_shape_coloured(
                e,
                at,
                &CollisionShape::Cylinder {
                    radius: *radius,
                    length: *length,
                },
                colour,
            );
            for end in [-0.5, 0.5] {
                let c = at * Translation3::new(0.0, 0.0, end * length);
                add_shape_coloured(e, &c, &CollisionShape::Sphere { radius: *radius }, colour);
            }
        }
        // meshes are kept by name only (the model never loads them)
        CollisionShape::Mesh { .. } => {}
    }
}

/// The robot's collision shapes: one entity per link with shapes, in the link's frame
/// (frame-locked, so the transforms move them), kept until replaced.
pub fn robot_entities(frames: &RobotFrames, stamp_ns: i64) -> Vec<SceneEntity> {
    frames
        .desc
        .links
        .iter()
        .filter(|l| !l.collisions.is_empty())
        .map(|l| {
            let mut e = SceneEntity {
                timestamp: Some(timestamp(stamp_ns)),
                frame_id: l.name.clone(),
                id: format!("robot/{}", l.name),
                frame_locked: true,
                ..Default::default()
            };
            for (at, shape) in &l.collisions {
                add_shape(&mut e, at, shape);
            }
            e
        })
        .collect()
}

/// The object's boxes (panel, handle, standoffs) at configuration `q`, in the world frame
/// `world`, with `q` in the entity's metadata under [`CONFIGURATION_KEY`].
pub fn object_entity(object: &ObjectConfig, q: f64, world: &str, stamp_ns: i64) -> SceneEntity {
    let cubes = object_part_poses(object, q)
        .into_iter()
        .map(|(name, at, size)| CubePrimitive {
            pose: Some(pose(&at)),
            size: Some(vector(&nalgebra::Vector3::from(size))),
            color: Some(if name == "panel" {
                PANEL_COLOR
            } else {
                HANDLE_COLOR
            }),
        })
        .collect();
    SceneEntity {
        timestamp: Some(timestamp(stamp_ns)),
        frame_id: world.to_string(),
        id: format!("object/{}", object.name),
        metadata: vec![
            KeyValuePair {
                key: CONFIGURATION_KEY.into(),
                value: format!("{q}"),
            },
            KeyValuePair {
                key: "name".into(),
                value: object.name.clone(),
            },
        ],
        cubes,
        ..Default::default()
    }
}

/// The obstacles the bridge publishes, where they are now, in the world frame `world`:
/// boxes, spheres and upright capsules (a cylinder with a sphere at each end).
pub fn obstacles_entity(
    o: &pathwise_shared::ObstacleStates,
    world: &str,
    stamp_ns: i64,
) -> SceneEntity {
    use pathwise_shared::config::ObstacleShapeKind;
    let mut e = SceneEntity {
        timestamp: Some(timestamp(stamp_ns)),
        frame_id: world.to_string(),
        id: OBSTACLES_ENTITY.into(),
        ..Default::default()
    };
    for ob in o.valid() {
        let p = ob.position;
        let at = Isometry3::from_parts(
            Translation3::new(p[0], p[1], p[2]),
            UnitQuaternion::from_euler_angles(0.0, 0.0, ob.yaw),
        );
        let h = ob.half_extents;
        let shape = match ObstacleShapeKind::from_code(ob.shape) {
            Some(ObstacleShapeKind::Box) => CollisionShape::Box {
                size: nalgebra::Vector3::new(2.0 * h[0], 2.0 * h[1], 2.0 * h[2]),
            },
            Some(ObstacleShapeKind::Sphere) => CollisionShape::Sphere { radius: h[0] },
            Some(ObstacleShapeKind::Capsule) => CollisionShape::Capsule {
                radius: h[0],
                length: 2.0 * (h[2] - h[0]),
            },
            None => continue,
        };
        add_shape_coloured(&mut e, &at, &shape, OBSTACLE_COLOR);
    }
    e
}

/// The planner's optimal tip path as a line in the world frame `world`.
pub fn optimal_path_entity(tips: &[Isometry3<f64>], world: &str, stamp_ns: i64) -> SceneEntity {
    SceneEntity {
        timestamp: Some(timestamp(stamp_ns)),
        frame_id: world.to_string(),
        id: OPTIMAL_PATH_ENTITY.into(),
        lines: vec![LinePrimitive {
            r#type: line_primitive::Type::LineStrip as i32,
            pose: Some(pose(&Isometry3::identity())),
            thickness: 4.0,
            scale_invariant: true,
            points: tips
                .iter()
                .map(|t| {
                    let p = t.translation.vector;
                    Point3 {
                        x: p.x,
                        y: p.y,
                        z: p.z,
                    }
                })
                .collect(),
            color: Some(PATH_COLOR),
            ..Default::default()
        }],
        ..Default::default()
    }
}

/// A scene update of `entities`.
pub fn update(entities: Vec<SceneEntity>) -> SceneUpdate {
    SceneUpdate {
        deletions: Vec::new(),
        entities,
    }
}
