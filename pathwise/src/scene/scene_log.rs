//! The channels every viewer of a run gets, on one Foxglove context: the recording (an MCAP
//! sink) and the live server (a WebSocket sink) take the same messages.
//!
//! | topic | schema | at most |
//! |---|---|---|
//! | `/tf` | `foxglove.FrameTransforms`: every joint of the description | 50 Hz of the clock |
//! | `/scene` | `foxglove.SceneUpdate`: the object's boxes at its configuration | 50 Hz |
//! | `/scene` | the robot's collision shapes on their links | 1 Hz |
//! | `/optimal_path` | `foxglove.SceneUpdate`: the plan's tip path | 20 Hz |
//! | `/robot_description` | JSON `{"data": URDF}` | 1 Hz |
//! | `/robot_state`, `/command` | JSON (see `json_messages`) | 200 Hz |
//! | `/plan` | JSON, the whole sequence | 20 Hz |
//! | `/planner_stats`, `/tracker_stats` | JSON | as they come |
//!
//! The caller samples the newest message of each service, so the channels hold what it saw,
//! not every 1 kHz message. The static parts are sent again every second so that a viewer
//! joining late, or seeking in a recording, has them.

use super::json_messages::{self, JSON_TOPICS};
use super::robot_frames::RobotFrames;
use super::scene_messages as msg;
use foxglove::messages::{FrameTransforms, SceneUpdate};
use foxglove::{Channel, Context, PartialMetadata, RawChannel, Schema};
use nalgebra::Isometry3;
use pathwise_shared::config::ObjectConfig;
use pathwise_shared::{Command, Plan, PlannerStats, RobotState, TrackerStats};
use serde_json::Value;
use std::sync::Arc;

/// What a [`SceneLog`] sends, each at most once per its [`MIN_INTERVAL_NS`].
#[derive(Debug, Clone, Copy)]
enum Slot {
    State = 0,
    Plan = 1,
    Command = 2,
    Transforms = 3,
    Object = 4,
    Statics = 5,
    Path = 6,
    Obstacles = 7,
}

/// Shortest clock time between two messages of each [`Slot`] (ns).
const MIN_INTERVAL_NS: [i64; 8] = [
    5_000_000,
    50_000_000,
    5_000_000,
    20_000_000,
    20_000_000,
    1_000_000_000,
    50_000_000,
    50_000_000,
];

/// Topic of the frame transforms.
pub const TF_TOPIC: &str = "/tf";
/// Topic of the robot's and the object's scene entities.
pub const SCENE_TOPIC: &str = "/scene";
/// Topic of the optimal path.
pub const PATH_TOPIC: &str = "/optimal_path";
/// Topic of the URDF.
pub const DESCRIPTION_TOPIC: &str = "/robot_description";

/// The scene and the stack's messages, logged to a Foxglove context.
pub struct SceneLog {
    ctx: Arc<Context>,
    frames: RobotFrames,
    object: ObjectConfig,
    urdf: String,
    json: Vec<Arc<RawChannel>>,
    tf: Channel<FrameTransforms>,
    scene: Channel<SceneUpdate>,
    path: Channel<SceneUpdate>,
    description: Arc<RawChannel>,
    last_ns: [Option<i64>; 8],
    messages: u64,
    state: Option<RobotState>,
    tips: Vec<Isometry3<f64>>,
}

impl SceneLog {
    /// The channels on a new context, for the robot `frames` and the world's `object`.
    pub fn new(frames: RobotFrames, object: ObjectConfig) -> Result<Self, String> {
        let ctx = Context::new();
        let err = |e: foxglove::FoxgloveError| format!("foxglove channel: {e}");
        let json = JSON_TOPICS
            .iter()
            .map(|(topic, title)| {
                let s = serde_json::to_vec(&json_messages::schema(topic)).expect("serialises");
                ctx.channel_builder(*topic)
                    .message_encoding("json")
                    .schema(Schema::new(*title, "jsonschema", s))
                    .build_raw()
                    .map_err(err)
            })
            .collect::<Result<Vec<_>, _>>()?;
        let description_schema = serde_json::json!({
            "title": "std_msgs/String", "type": "object",
            "properties": {"data": {"type": "string"}}});
        let description = ctx
            .channel_builder(DESCRIPTION_TOPIC)
            .message_encoding("json")
            .schema(Schema::new(
                "std_msgs/String",
                "jsonschema",
                serde_json::to_vec(&description_schema).expect("serialises"),
            ))
            .build_raw()
            .map_err(err)?;
        let urdf = frames.desc.to_urdf();
        Ok(Self {
            tf: ctx.channel_builder(TF_TOPIC).build(),
            scene: ctx.channel_builder(SCENE_TOPIC).build(),
            path: ctx.channel_builder(PATH_TOPIC).build(),
            ctx,
            frames,
            object,
            urdf,
            json,
            description,
            last_ns: [None; 8],
            messages: 0,
            state: None,
            tips: Vec::new(),
        })
    }

    /// The base's x and y in the newest state logged (none before the first), the point the
    /// viewers merge the obstacle sources around, as the planner does
    /// ([`RobotFrames::base_xy`]): a viewer draws the obstacles the planner plans with.
    pub fn robot_base_xy(&self) -> Option<[f64; 2]> {
        let s = self.state.as_ref()?;
        let n = (s.n_dof as usize).min(s.q.len());
        Some(self.frames.base_xy(&s.q[..n]))
    }

    /// The context the sinks attach to.
    pub fn context(&self) -> &Arc<Context> {
        &self.ctx
    }

    /// The robot as URDF (the recording attaches it).
    pub fn urdf(&self) -> &str {
        &self.urdf
    }

    /// Messages logged so far.
    pub fn messages(&self) -> u64 {
        self.messages
    }

    /// True when `slot` takes a message stamped `t` (see [`MIN_INTERVAL_NS`]).
    fn due(&mut self, slot: Slot, t: i64) -> bool {
        let i = slot as usize;
        if self.last_ns[i].is_some_and(|l| t >= l && t - l < MIN_INTERVAL_NS[i]) {
            return false;
        }
        self.last_ns[i] = Some(t);
        true
    }

    fn json(&mut self, topic: usize, t_ns: i64, v: &Value) {
        let data = serde_json::to_vec(v).expect("serialises");
        self.json[topic].log_with_meta(&data, Self::meta(t_ns));
        self.messages += 1;
    }

    fn meta(t_ns: i64) -> PartialMetadata {
        PartialMetadata::with_log_time(t_ns.max(0) as u64)
    }

    /// A state sample: the JSON state, the transforms and the object's boxes, and the static
    /// parts when due.
    pub fn state(&mut self, s: &RobotState) {
        let t = s.header.stamp_ns;
        self.state = Some(*s);
        if self.due(Slot::State, t) {
            self.json(0, t, &json_messages::state_json(s));
        }
        let n = (s.n_dof as usize).min(s.q.len());
        if self.due(Slot::Transforms, t) {
            self.tf.log_with_meta(
                &msg::frame_transforms(&self.frames, &s.q[..n], t),
                Self::meta(t),
            );
            self.messages += 1;
        }
        if s.n_object > 0 && s.object_q[0].is_finite() && self.due(Slot::Object, t) {
            let root = self.frames.root().to_string();
            let e = msg::object_entity(&self.object, s.object_q[0], &root, t);
            self.scene
                .log_with_meta(&msg::update(vec![e]), Self::meta(t));
            self.messages += 1;
        }
        if self.due(Slot::Statics, t) {
            self.scene.log_with_meta(
                &msg::update(msg::robot_entities(&self.frames, t)),
                Self::meta(t),
            );
            let d =
                serde_json::to_vec(&serde_json::json!({"data": self.urdf})).expect("serialises");
            self.description.log_with_meta(&d, Self::meta(t));
            self.messages += 2;
        }
    }

    /// The obstacles the bridge publishes, at most every 50 ms of their clock.
    pub fn obstacles(&mut self, o: &pathwise_shared::ObstacleStates) {
        let t = o.header.stamp_ns;
        if o.n == 0 || !self.due(Slot::Obstacles, t) {
            return;
        }
        let root = self.frames.root().to_string();
        let e = msg::obstacles_entity(o, &root, t);
        self.scene
            .log_with_meta(&msg::update(vec![e]), Self::meta(t));
        self.messages += 1;
    }

    /// A plan: the JSON plan with its whole sequence, and the optimal tip path from the newest
    /// state.
    pub fn plan(&mut self, p: &Plan) {
        let t = p.header.stamp_ns;
        if self.due(Slot::Plan, t) {
            self.json(1, t, &json_messages::plan_json(p));
        }
        let Some(s) = self.state else {
            return;
        };
        if !self.due(Slot::Path, t) {
            return;
        }
        let n = (s.n_dof as usize).min(s.q.len());
        self.frames.optimal_tip_path(&s.q[..n], p, &mut self.tips);
        if self.tips.is_empty() {
            return;
        }
        let root = self.frames.root().to_string();
        let e = msg::optimal_path_entity(&self.tips, &root, t);
        self.path
            .log_with_meta(&msg::update(vec![e]), Self::meta(t));
        self.messages += 1;
    }

    /// A tracker command.
    pub fn command(&mut self, c: &Command) {
        if self.due(Slot::Command, c.header.stamp_ns) {
            self.json(2, c.header.stamp_ns, &json_messages::command_json(c));
        }
    }

    /// The planner's statistics of one iteration.
    pub fn planner_stats(&mut self, s: &PlannerStats) {
        self.json(3, s.header.stamp_ns, &json_messages::planner_stats_json(s));
    }

    /// The tracker's statistics.
    pub fn tracker_stats(&mut self, s: &TrackerStats) {
        self.json(4, s.clock_ns, &json_messages::tracker_stats_json(s));
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use pathwise_shared::config::PathwiseConfig;

    /// The Foxglove layout in docs/ draws channels and fields that the log sends, in the
    /// default robot's world frame.
    #[test]
    fn the_documented_layout_names_channels_and_fields_that_exist() {
        let layout: Value =
            serde_json::from_str(include_str!("../../../docs/foxglove-layout.json")).unwrap();
        let scene_topics = [TF_TOPIC, SCENE_TOPIC, PATH_TOPIC, DESCRIPTION_TOPIC];
        let mut checked = 0;
        for (id, cfg) in layout["configById"].as_object().unwrap() {
            if id.starts_with("3D!") {
                assert_eq!(
                    cfg["followTf"],
                    PathwiseConfig::default()
                        .robot_description()
                        .unwrap()
                        .root_link()
                        .unwrap()
                );
                for topic in cfg["topics"].as_object().unwrap().keys() {
                    assert!(scene_topics.contains(&topic.as_str()), "{id}: {topic}");
                    checked += 1;
                }
            }
            for path in cfg["paths"].as_array().into_iter().flatten() {
                let value = path["value"].as_str().unwrap();
                let (topic, field) = value.split_once('.').unwrap();
                let field = field.split(".@").next().unwrap();
                assert!(JSON_TOPICS.iter().any(|t| t.0 == topic), "{id}: {topic}");
                let schema = json_messages::schema(topic);
                assert!(
                    schema["properties"].get(field).is_some(),
                    "{id}: {topic} has no field {field}"
                );
                checked += 1;
            }
        }
        assert!(checked >= 5, "{checked} references checked");
    }

    /// The viewers keep the obstacles nearest the base the state puts the robot at, as the
    /// planner does: the RoyalPanda's planar base joints, not its arm's.
    #[test]
    fn the_obstacles_are_merged_around_the_base_of_the_newest_state() {
        let cfg = PathwiseConfig::default();
        let mut log = SceneLog::new(
            RobotFrames::from_config(&cfg).unwrap(),
            cfg.sim.object.clone(),
        )
        .unwrap();
        assert_eq!(log.robot_base_xy(), None);
        let mut s = RobotState {
            n_dof: 10,
            ..RobotState::default()
        };
        s.q[..4].copy_from_slice(&[1.5, -2.0, 0.7, 0.3]);
        log.state(&s);
        assert_eq!(log.robot_base_xy(), Some([1.5, -2.0]));
    }
}
