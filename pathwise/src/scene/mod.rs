//! The scene for viewers: the robot's frames and shapes, the object, the planner's optimal
//! path and the stack's messages, on Foxglove channels that the recording and the live
//! server share.

mod json_messages;
mod live_client;
mod live_server;
mod robot_frames;
mod scene_log;
mod scene_messages;

pub use json_messages::{schema as json_schema, JSON_TOPICS};
pub use live_client::{LiveChannel, LiveClient, LiveMessage, SUBPROTOCOL};
pub use live_server::{parse_address, LiveServer, BACKLOG, DEFAULT_ADDRESS};
pub use robot_frames::{object_part_poses, RobotFrames};
pub use scene_log::{SceneLog, DESCRIPTION_TOPIC, PATH_TOPIC, SCENE_TOPIC, TF_TOPIC};
pub use scene_messages::{CONFIGURATION_KEY, OPTIMAL_PATH_ENTITY};
