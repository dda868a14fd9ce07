//! The ROS 2 messages the stack's ROS process speaks besides the base driver's, as serde
//! structs in the field order of their IDL (RustDDS serialises them as CDR).

pub use pathwise_hwbridge::hardware::ros2_msgs::{
    Header, Point, Pose, PoseStamped, Quaternion, Time, Vector3,
};
use serde::{Deserialize, Serialize};

/// `sensor_msgs/JointState`.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct JointState {
    /// Stamp (and an empty frame).
    pub header: Header,
    /// Joint names.
    pub name: Vec<String>,
    /// Positions (rad or m).
    pub position: Vec<f64>,
    /// Velocities (rad/s or m/s).
    pub velocity: Vec<f64>,
    /// Efforts (Nm or N).
    pub effort: Vec<f64>,
}

/// `geometry_msgs/Transform`.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
pub struct Transform {
    /// Translation (m).
    pub translation: Vector3,
    /// Rotation.
    pub rotation: Quaternion,
}

/// `geometry_msgs/TransformStamped`: `child_frame_id`'s pose in `header.frame_id`.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct TransformStamped {
    /// Stamp and parent frame.
    pub header: Header,
    /// Child frame.
    pub child_frame_id: String,
    /// The transform.
    pub transform: Transform,
}

/// `tf2_msgs/TFMessage` (`/tf`).
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct TfMessage {
    /// The transforms.
    pub transforms: Vec<TransformStamped>,
}

/// `nav_msgs/Path`.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct Path {
    /// Stamp and frame.
    pub header: Header,
    /// The poses along the path.
    pub poses: Vec<PoseStamped>,
}

/// `diagnostic_msgs/KeyValue`.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct KeyValue {
    /// Key.
    pub key: String,
    /// Value.
    pub value: String,
}

/// `diagnostic_msgs/DiagnosticStatus`.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct DiagnosticStatus {
    /// [`DiagnosticStatus::OK`], `WARN`, `ERROR` or `STALE`.
    pub level: u8,
    /// What is reported on, e.g. `pathwise: lowlevel`.
    pub name: String,
    /// A one-line summary.
    pub message: String,
    /// The hardware or process id.
    pub hardware_id: String,
    /// The values.
    pub values: Vec<KeyValue>,
}

impl DiagnosticStatus {
    /// All is well.
    pub const OK: u8 = 0;
    /// Something to look at.
    pub const WARN: u8 = 1;
    /// Down or failing.
    pub const ERROR: u8 = 2;
    /// No information.
    pub const STALE: u8 = 3;
}

/// `diagnostic_msgs/DiagnosticArray` (`/diagnostics`).
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct DiagnosticArray {
    /// Stamp.
    pub header: Header,
    /// One status per part.
    pub status: Vec<DiagnosticStatus>,
}

/// A `PoseStamped` of `position` and the (x, y, z, w) `quaternion` in `frame`, stamped zero.
pub fn pose_stamped(frame: &str, position: [f64; 3], quaternion: [f64; 4]) -> PoseStamped {
    let [x, y, z] = position;
    let [qx, qy, qz, qw] = quaternion;
    PoseStamped {
        header: Header {
            stamp: Time::default(),
            frame_id: frame.into(),
        },
        pose: Pose {
            position: Point { x, y, z },
            orientation: Quaternion {
                x: qx,
                y: qy,
                z: qz,
                w: qw,
            },
        },
    }
}
