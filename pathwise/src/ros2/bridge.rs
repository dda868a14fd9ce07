//! `pathwise ros2`: the stack as the ROS 2 tools around it see it, over DDS (ros2-client on
//! RustDDS, no ROS installation). Its own process and systemd unit, at normal priority off the
//! tracker's core: it only reads iceoryx2 (newest values, never waiting) and sends tasks, so
//! nothing of it runs in or blocks the 1 kHz loop or the planner.
//!
//! Publishes `sensor_msgs/JointState` on `joint_states`, every joint's transform on `tf`
//! (`tf2_msgs/TFMessage`, from the model's kinematics at the measured joints), the planner's
//! optimal end-effector path as `nav_msgs/Path` on `pathwise/plan_path` (the plan's joint
//! velocities integrated from the measured state), and the stack's health as
//! `diagnostic_msgs/DiagnosticArray` on `diagnostics` once a second. Takes
//! `geometry_msgs/PoseStamped` goals on `goal_pose` (RViz's and Foxglove's goal tools) as reach
//! tasks; a goal with a frame other than the world or the base, or a non-finite or non-unit
//! value, is refused and counted in the diagnostics, never planned. With `--obstacles FILE`,
//! obstacles from ROS 2 pose topics for the planner ([`super::obstacles`]).

use super::messages::{
    DiagnosticArray, DiagnosticStatus, Header, JointState, KeyValue, Path, Point, Pose,
    PoseStamped, Quaternion, TfMessage, Time, Transform, TransformStamped, Vector3,
};
use super::obstacles::Ros2Obstacles;
use crate::scene::RobotFrames;
use crate::status_cmd::StackObserver;
use crate::task_client::{TaskClient, TaskView};
use nalgebra::Isometry3;
use pathwise_hwbridge::hardware::ros2_node::{node, topic};
use pathwise_shared::config::{config_path, PathwiseConfig};
use pathwise_shared::ipc;
use pathwise_shared::services::{ServiceNames, DEFAULT_PREFIX};
use pathwise_shared::{Plan, Task};
use std::path::PathBuf;
use std::sync::atomic::Ordering;
use std::time::{Duration, Instant};

/// Arguments of `pathwise ros2`.
#[derive(Debug, Clone, clap::Args)]
pub struct Ros2Args {
    /// Service prefix of the stack.
    #[arg(long, default_value = DEFAULT_PREFIX, env = "PATHWISE_PREFIX")]
    pub prefix: String,
    /// Configuration (the robot's description and joints); default `$PATHWISE_CONFIG`, else
    /// the built-in defaults.
    #[arg(long)]
    pub config: Option<PathBuf>,
    /// ROS namespace of every topic (e.g. `/cell1`); default none: `/joint_states`, `/tf`,
    /// `/diagnostics`, `/goal_pose`, `/pathwise/plan_path`.
    #[arg(long, default_value = "")]
    pub namespace: String,
    /// Rate of joint states and transforms (Hz of wall time).
    #[arg(long, default_value_t = 50.0)]
    pub rate: f64,
    /// A name goals may give for the world frame besides the description's root link.
    #[arg(long, default_value = "world")]
    pub world_frame: String,
    /// Seconds of the stack's clock a goal may take before the controller fails it.
    #[arg(long, default_value_t = 60.0)]
    pub goal_timeout: f64,
    /// Obstacles for the planner from ROS 2: a file of `[[obstacle]]` tables (as `sim reach
    /// --scene FILE` takes them), those with a `mocap_topic` from that
    /// `geometry_msgs/PoseStamped` topic; published on `<prefix>/external_obstacles` at
    /// `--rate` and planned with the bridge's.
    #[arg(long)]
    pub obstacles: Option<String>,
}

/// A pose as a ROS transform.
fn ros_transform(t: &Isometry3<f64>) -> Transform {
    let (p, r) = (t.translation.vector, t.rotation);
    Transform {
        translation: Vector3 {
            x: p.x,
            y: p.y,
            z: p.z,
        },
        rotation: Quaternion {
            x: r.i,
            y: r.j,
            z: r.k,
            w: r.w,
        },
    }
}

fn ros_pose(t: &Isometry3<f64>) -> Pose {
    let tr = ros_transform(t);
    Pose {
        position: Point {
            x: tr.translation.x,
            y: tr.translation.y,
            z: tr.translation.z,
        },
        orientation: tr.rotation,
    }
}

/// ROS time: the system clock, as ROS nodes stamp their messages.
fn ros_now() -> Time {
    let d = std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .unwrap_or_default();
    Time::from_ns(d.as_nanos() as i64)
}

/// A goal checked: the reach task's frame, position and orientation; the reason otherwise.
pub fn goal_to_task(
    goal: &PoseStamped,
    world_frames: &[&str],
    base_frame: &str,
) -> Result<(u32, [f64; 3], [f64; 4]), String> {
    let frame = goal.header.frame_id.trim_start_matches('/');
    let kind = if world_frames.contains(&frame) {
        Task::FRAME_WORLD
    } else if frame == base_frame {
        Task::FRAME_BASE
    } else {
        return Err(format!(
            "frame '{frame}' is unknown, allowed: {} (world) or {base_frame} (base)",
            world_frames.join(", ")
        ));
    };
    let p = goal.pose.position;
    let o = goal.pose.orientation;
    let pos = [p.x, p.y, p.z];
    let quat = [o.x, o.y, o.z, o.w];
    if pos.iter().chain(&quat).any(|v| !v.is_finite()) {
        return Err(format!("non-finite value in {pos:?} / {quat:?}"));
    }
    let n = quat.iter().map(|v| v * v).sum::<f64>().sqrt();
    if (n - 1.0).abs() > 0.01 {
        return Err(format!(
            "orientation has norm {n:.4}, allowed: a unit quaternion"
        ));
    }
    Ok((kind, pos, quat))
}

/// Counters of the goals taken from ROS.
#[derive(Debug, Default)]
struct Goals {
    received: u64,
    refused: u64,
    last_refusal: String,
    pending: Option<(Task, Instant, bool)>,
}

/// Runs the process until SIGINT/SIGTERM; returns the exit code.
pub fn run(args: &Ros2Args) -> Result<i32, String> {
    if !(args.rate.is_finite() && (1.0..=1000.0).contains(&args.rate)) {
        return Err(format!("--rate = {}, allowed: 1 ..= 1000 Hz", args.rate));
    }
    if !(args.goal_timeout.is_finite() && (0.0..=86_400.0).contains(&args.goal_timeout)) {
        return Err(format!(
            "--goal-timeout = {}, allowed: 0 (none) ..= 86400 s",
            args.goal_timeout
        ));
    }
    let ns = args.namespace.trim_end_matches('/');
    if !ns.is_empty() && !ns.starts_with('/') {
        return Err(format!(
            "--namespace = '{}', allowed: empty or an absolute name such as /cell1",
            args.namespace
        ));
    }
    let cfg = PathwiseConfig::load(config_path(args.config.clone()).as_deref())
        .map_err(|e| e.to_string())?;
    let mut frames = RobotFrames::from_config(&cfg)?;
    let root = frames.root().to_string();
    let base_frame = cfg
        .robot
        .velocity_joints
        .last()
        .and_then(|j| frames.desc.joint(j))
        .map(|j| j.child.clone())
        .unwrap_or_else(|| root.clone());
    let world_frames = [root.as_str(), args.world_frame.as_str()];
    let names = ServiceNames::new(&args.prefix);
    let ipc_node = ipc::node("ros2").map_err(|e| e.to_string())?;
    let mut observer = StackObserver::open(&ipc_node, &args.prefix)?;
    let plan_sub =
        ipc::latest_subscriber::<Plan>(&ipc_node, &names.plan()).map_err(|e| e.to_string())?;
    let mut tasks = TaskClient::open(&ipc_node, &names)?;
    let mut obstacles = args
        .obstacles
        .as_deref()
        .map(|f| Ros2Obstacles::start(&ipc_node, &names, f))
        .transpose()?;

    let t = |name: &str| format!("{ns}/{name}");
    let (_ctx, mut ros) = node("pathwise")?;
    let joint_topic = topic(
        &mut ros,
        &t("joint_states"),
        "sensor_msgs",
        "JointState",
        true,
    )?;
    let tf_topic = topic(&mut ros, &t("tf"), "tf2_msgs", "TFMessage", true)?;
    let path_topic = topic(&mut ros, &t("pathwise/plan_path"), "nav_msgs", "Path", true)?;
    let diag_topic = topic(
        &mut ros,
        &t("diagnostics"),
        "diagnostic_msgs",
        "DiagnosticArray",
        true,
    )?;
    let goal_topic = topic(
        &mut ros,
        &t("goal_pose"),
        "geometry_msgs",
        "PoseStamped",
        false,
    )?;
    let e = |e: &dyn std::fmt::Debug| format!("{e:?}");
    let joint_pub = ros
        .create_publisher::<JointState>(&joint_topic, None)
        .map_err(|x| e(&x))?;
    let tf_pub = ros
        .create_publisher::<TfMessage>(&tf_topic, None)
        .map_err(|x| e(&x))?;
    let path_pub = ros
        .create_publisher::<Path>(&path_topic, None)
        .map_err(|x| e(&x))?;
    let diag_pub = ros
        .create_publisher::<DiagnosticArray>(&diag_topic, None)
        .map_err(|x| e(&x))?;
    let goal_sub = ros
        .create_subscription::<PoseStamped>(&goal_topic, None)
        .map_err(|x| e(&x))?;
    tracing::info!(
        "ros2: {} joints, frames from '{root}', goals in '{}' or '{base_frame}' on {}, stack '{}'",
        frames.chain.dof(),
        args.world_frame,
        t("goal_pose"),
        args.prefix
    );

    let stop = pathwise_shared::rt::termination_flag();
    let period = Duration::from_secs_f64(1.0 / args.rate);
    let mut next = Instant::now();
    let mut last_state_seq = 0;
    let mut last_plan: Option<(u64, u64)> = None;
    let mut last_path = Instant::now() - Duration::from_secs(1);
    let mut last_diag = Instant::now() - Duration::from_secs(2);
    let mut goals = Goals::default();
    let n = frames.chain.dof();
    // systemd (Type=notify): ready once a state from the bridge came in, watchdog per loop
    let mut notifier = pathwise_shared::sd_notify::Notifier::from_env();
    let joint_names = frames.chain.joint_names.clone();
    let mut tips = Vec::new();
    while !stop.load(Ordering::Relaxed) {
        next += period;
        if let Some(w) = next.checked_duration_since(Instant::now()) {
            std::thread::sleep(w);
        } else {
            next = Instant::now();
        }
        observer.poll();
        let _ = tasks.poll();
        let stamp = ros_now();
        let state = observer.state().copied();
        if state.is_some() {
            notifier.ready("publishing on ROS 2");
        }
        notifier.watchdog();
        if let (Some(o), Some(s)) = (obstacles.as_mut(), state) {
            o.publish(s.header.stamp_ns);
        }
        if let Some(s) = state.filter(|s| s.header.seq != last_state_seq) {
            last_state_seq = s.header.seq;
            let k = (s.n_dof as usize).min(n);
            let _ = joint_pub.publish(JointState {
                header: Header {
                    stamp,
                    frame_id: String::new(),
                },
                name: joint_names[..k].to_vec(),
                position: s.q[..k].to_vec(),
                velocity: s.qdot[..k].to_vec(),
                effort: s.effort[..k].to_vec(),
            });
            let transforms = frames
                .joint_transforms(&s.q[..k])
                .map(|(j, t)| TransformStamped {
                    header: Header {
                        stamp,
                        frame_id: j.parent.clone(),
                    },
                    child_frame_id: j.child.clone(),
                    transform: ros_transform(&t),
                })
                .collect();
            let _ = tf_pub.publish(TfMessage { transforms });
        }
        // the optimal path, at most 10 times a second
        if let (Some(p), Some(s)) = (ipc::take_latest(&plan_sub), state) {
            let id = (p.header.producer_id, p.header.seq);
            if last_plan != Some(id) && last_path.elapsed() > Duration::from_millis(100) {
                last_plan = Some(id);
                last_path = Instant::now();
                let k = (s.n_dof as usize).min(s.q.len());
                frames.optimal_tip_path(&s.q[..k], &p, &mut tips);
                let header = Header {
                    stamp,
                    frame_id: root.clone(),
                };
                let path = Path {
                    poses: tips
                        .iter()
                        .map(|tip| PoseStamped {
                            header: header.clone(),
                            pose: ros_pose(tip),
                        })
                        .collect(),
                    header,
                };
                let _ = path_pub.publish(path);
            }
        }
        // goals from RViz / Foxglove
        while let Ok(Some((g, _))) = goal_sub.take() {
            goals.received += 1;
            match goal_to_task(&g, &world_frames, &base_frame) {
                Ok((frame, pos, quat)) => {
                    let mut task = tasks.new_task(Task::REACH);
                    task.frame = frame;
                    task.target_position = pos;
                    task.target_quaternion = quat;
                    task.timeout_s = args.goal_timeout;
                    tracing::info!(
                        "ros2: goal {pos:?} in '{}' sent as task {}",
                        g.header.frame_id,
                        task.task_id
                    );
                    goals.pending = Some((task, Instant::now() - Duration::from_secs(1), false));
                }
                Err(reason) => {
                    goals.refused += 1;
                    tracing::warn!("ros2: goal refused: {reason}");
                    goals.last_refusal = reason;
                }
            }
        }
        // a goal is sent until the controller answers it (repeats change nothing)
        let stack_stamp = observer
            .task_status()
            .map(|s| s.header.stamp_ns)
            .unwrap_or(0);
        if let Some((task, last_sent, answered)) = goals.pending.as_mut() {
            if let Some(st) = tasks.last().copied() {
                match tasks.view(&st, task, *answered) {
                    TaskView::InForce(_) => *answered = true,
                    TaskView::Ended(o) => {
                        if !*answered && o.state().is_final() {
                            goals.refused += 1;
                            goals.last_refusal = o.text().to_string();
                        }
                        *answered = true;
                    }
                    _ => {}
                }
            }
            if !*answered && last_sent.elapsed() > Duration::from_millis(100) {
                tasks.send(task, stack_stamp);
                *last_sent = Instant::now();
            }
        }
        if last_diag.elapsed() >= Duration::from_secs(1) {
            last_diag = Instant::now();
            let _ = diag_pub.publish(diagnostics(&observer, &goals, obstacles.as_ref(), stamp));
            observer.new_window();
        }
    }
    Ok(0)
}

/// The stack's health as ROS diagnostics: one status per process, the task, the goals.
fn diagnostics(
    observer: &StackObserver,
    goals: &Goals,
    obstacles: Option<&Ros2Obstacles>,
    stamp: Time,
) -> DiagnosticArray {
    let (v, _) = observer.report(1.0);
    let flatten = |prefix: &str, v: &serde_json::Value, out: &mut Vec<KeyValue>| {
        fn walk(prefix: &str, v: &serde_json::Value, out: &mut Vec<KeyValue>) {
            match v {
                serde_json::Value::Object(m) => {
                    for (k, x) in m {
                        let key = if prefix.is_empty() {
                            k.clone()
                        } else {
                            format!("{prefix}.{k}")
                        };
                        walk(&key, x, out);
                    }
                }
                serde_json::Value::Null => {}
                serde_json::Value::String(s) => out.push(KeyValue {
                    key: prefix.to_string(),
                    value: s.clone(),
                }),
                other => out.push(KeyValue {
                    key: prefix.to_string(),
                    value: other.to_string(),
                }),
            }
        }
        walk(prefix, v, out);
    };
    let mut status = Vec::new();
    for name in ["bridge", "lowlevel", "controller"] {
        let p = &v["processes"][name];
        let health = p["health"].as_str().unwrap_or("missing");
        let mut values = Vec::new();
        flatten("", &p["details"], &mut values);
        status.push(DiagnosticStatus {
            level: if health == "up" {
                DiagnosticStatus::OK
            } else {
                DiagnosticStatus::ERROR
            },
            name: format!("pathwise: {name}"),
            message: health.to_string(),
            hardware_id: p["details"]["pid"].to_string(),
            values,
        });
    }
    let mut values = Vec::new();
    flatten("", &v["task"], &mut values);
    let state = v["task"]["state"].as_str().unwrap_or("none");
    status.push(DiagnosticStatus {
        level: if state == "failed" {
            DiagnosticStatus::WARN
        } else {
            DiagnosticStatus::OK
        },
        name: "pathwise: task".into(),
        message: format!("{} {}", v["task"]["kind"].as_str().unwrap_or("none"), state),
        hardware_id: String::new(),
        values,
    });
    status.push(DiagnosticStatus {
        level: if goals.refused > 0 {
            DiagnosticStatus::WARN
        } else {
            DiagnosticStatus::OK
        },
        name: "pathwise: ros2 goals".into(),
        message: format!("{} received, {} refused", goals.received, goals.refused),
        hardware_id: String::new(),
        values: vec![
            KeyValue {
                key: "received".into(),
                value: goals.received.to_string(),
            },
            KeyValue {
                key: "refused".into(),
                value: goals.refused.to_string(),
            },
            KeyValue {
                key: "last_refusal".into(),
                value: goals.last_refusal.clone(),
            },
        ],
    });
    if let Some(o) = obstacles {
        let (all, seen) = o.counts();
        status.push(DiagnosticStatus {
            level: if seen < all {
                DiagnosticStatus::WARN
            } else {
                DiagnosticStatus::OK
            },
            name: "pathwise: ros2 obstacles".into(),
            message: format!(
                "{seen} of {all} published ({} messages); a tracked one is left out until its first pose",
                o.messages()
            ),
            hardware_id: String::new(),
            values: vec![
                KeyValue {
                    key: "obstacles".into(),
                    value: all.to_string(),
                },
                KeyValue {
                    key: "published".into(),
                    value: seen.to_string(),
                },
                KeyValue {
                    key: "messages".into(),
                    value: o.messages().to_string(),
                },
            ],
        });
    }
    DiagnosticArray {
        header: Header {
            stamp,
            frame_id: String::new(),
        },
        status,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    use crate::ros2::messages::pose_stamped as goal;

    #[test]
    fn goals_in_an_unknown_frame_or_with_bad_values_are_refused() {
        let frames = ["world", "map"];
        let up = [0.0, 0.0, 0.0, 1.0];
        assert_eq!(
            goal_to_task(&goal("map", [1.0, 0.0, 0.5], up), &frames, "base_link")
                .unwrap()
                .0,
            Task::FRAME_WORLD
        );
        assert_eq!(
            goal_to_task(
                &goal("/base_link", [1.0, 0.0, 0.5], up),
                &frames,
                "base_link"
            )
            .unwrap()
            .0,
            Task::FRAME_BASE
        );
        let e = goal_to_task(&goal("odom", [1.0, 0.0, 0.5], up), &frames, "base_link").unwrap_err();
        assert!(e.contains("'odom'"), "{e}");
        let e = goal_to_task(
            &goal("world", [f64::NAN, 0.0, 0.5], up),
            &frames,
            "base_link",
        )
        .unwrap_err();
        assert!(e.contains("non-finite"), "{e}");
        let e = goal_to_task(
            &goal("world", [1.0, 0.0, 0.5], [0.0; 4]),
            &frames,
            "base_link",
        )
        .unwrap_err();
        assert!(e.contains("unit quaternion"), "{e}");
    }
}
