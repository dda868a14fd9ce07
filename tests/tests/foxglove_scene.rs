//! The scene in Foxglove. A drawer run's recording, read with the `mcap` crate and the SDK's
//! protobuf types (not the launcher's reader): every joint's transform, composing to the
//! model's forward kinematics of the recorded joints at the same time; the robot's shapes on
//! their links; the object's boxes at the configuration the report gives; the optimal tip
//! path; the URDF attached. The same run served with `--live` over the Foxglove WebSocket
//! protocol to a client that reads (transforms with advancing times) while another never
//! reads (the run still succeeds). `pathwise view` serves a running stack and records it, and
//! the stack's report counts no service of its as left over because a viewer still holds it.
//! Bad input: a port in use, no stack under the prefix.

use foxglove::messages::{FrameTransforms, SceneUpdate};
use foxglove::Decode;
use nalgebra::{Isometry3, Quaternion, Translation3, UnitQuaternion};
use pathwise::scene::LiveClient;
use pathwise_shared::config::{object_catalogue, PathwiseConfig};
use pathwise_shared::model::{RobotDescription, SerialChain};
use pathwise_tests::{f, test_env, TestEnv};
use std::collections::HashMap;
use std::io::{BufRead, BufReader};
use std::process::Child;
use std::sync::mpsc;
use std::time::{Duration, Instant};

/// Spawns `pathwise <args>`; returns the child, the address it printed after `marker`
/// (`ws://HOST:PORT`), and a receiver of all its standard error once it closes.
fn spawn_serving(
    env: &TestEnv,
    args: &[&str],
    marker: &str,
) -> (Child, String, mpsc::Receiver<String>) {
    let mut child = env.command(args).spawn().expect("spawn pathwise");
    let stderr = child.stderr.take().expect("piped stderr");
    let (addr_tx, addr_rx) = mpsc::channel();
    let (all_tx, all_rx) = mpsc::channel();
    let needle = marker.to_string();
    std::thread::spawn(move || {
        let mut all = String::new();
        for line in BufReader::new(stderr).lines().map_while(Result::ok) {
            if let Some(rest) = line.split(needle.as_str()).nth(1) {
                let addr = rest
                    .split_whitespace()
                    .next()
                    .unwrap_or_default()
                    .to_string();
                let _ = addr_tx.send(addr);
            }
            all.push_str(&line);
            all.push('\n');
        }
        let _ = all_tx.send(all);
    });
    let address = addr_rx
        .recv_timeout(Duration::from_secs(60))
        .unwrap_or_else(|_| {
            let _ = child.kill();
            panic!("pathwise {args:?} printed no '{marker}' address")
        });
    (child, address, all_rx)
}

fn iso(t: &foxglove::messages::Vector3, r: &foxglove::messages::Quaternion) -> Isometry3<f64> {
    Isometry3::from_parts(
        Translation3::new(t.x, t.y, t.z),
        UnitQuaternion::from_quaternion(Quaternion::new(r.w, r.x, r.y, r.z)),
    )
}

fn pose_of(p: &Option<foxglove::messages::Pose>) -> Isometry3<f64> {
    let p = p.as_ref().expect("a pose");
    iso(
        p.position.as_ref().unwrap(),
        p.orientation.as_ref().unwrap(),
    )
}

/// Receives transforms on `/tf` until `n` came; checks their times advance. Returns them.
fn transforms_received(c: &mut LiveClient, n: usize) -> Vec<(u64, FrameTransforms)> {
    c.subscribe(&["/tf"], Duration::from_secs(30))
        .expect("subscribes");
    let start = Instant::now();
    let mut got = Vec::new();
    while got.len() < n && start.elapsed() < Duration::from_secs(60) {
        if let Some(m) = c.next_message(Duration::from_secs(1)).expect("reads") {
            assert_eq!(m.topic, "/tf");
            let tf = FrameTransforms::decode(m.payload.as_slice()).expect("FrameTransforms");
            got.push((m.log_time_ns, tf));
        }
    }
    assert!(got.len() >= n, "{} transforms received live", got.len());
    for w in got.windows(2) {
        assert!(
            w[1].0 >= w[0].0,
            "live times go back: {} then {}",
            w[0].0,
            w[1].0
        );
    }
    assert!(got.last().unwrap().0 > got[0].0, "live times advance");
    got
}

/// The pose of `link` in the root of the transforms `parent` (child -> (parent, transform)),
/// and that root's name.
fn composed<'a>(
    parent: &HashMap<&'a str, (&'a str, Isometry3<f64>)>,
    link: &'a str,
) -> (&'a str, Isometry3<f64>) {
    let (mut link, mut pose) = (link, Isometry3::identity());
    while let Some((p, t)) = parent.get(link) {
        pose = t * pose;
        link = p;
    }
    (link, pose)
}

/// The default robot's description and chain.
fn robot() -> (RobotDescription, SerialChain) {
    let cfg = PathwiseConfig::default();
    let desc = cfg.robot_description().unwrap();
    let chain = cfg.robot_chain(&desc).unwrap();
    (desc, chain)
}

#[test]
fn a_drawer_run_is_served_live_and_recorded_with_the_scene() {
    let env = test_env!("foxglove-live");
    let report = env.path("report.json");
    let (mut child, address, stderr) = spawn_serving(
        &env,
        &[
            "sim",
            "door",
            "--object",
            "drawer",
            "--seconds",
            "12",
            "--live",
            "127.0.0.1:0",
            "--report",
            report.to_str().unwrap(),
            "--prefix",
            &env.prefix,
            "--wall-limit",
            "300",
        ],
        "live: ws://",
    );
    // one viewer subscribes to everything and never reads again; another reads transforms
    let mut stalled = LiveClient::connect(&address, Duration::from_secs(20)).expect("connects");
    let n = stalled
        .subscribe(&[], Duration::from_secs(20))
        .expect("subscribes");
    assert!(n >= 9, "{n} channels advertised");
    let mut reader = LiveClient::connect(&address, Duration::from_secs(20)).expect("connects");
    let live = transforms_received(&mut reader, 40);
    let (desc, chain) = robot();
    assert_eq!(live[0].1.transforms.len(), desc.joints.len());
    let status = child.wait().unwrap();
    let err = stderr
        .recv_timeout(Duration::from_secs(30))
        .unwrap_or_default();
    drop(stalled);
    let r: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&report).unwrap_or_default())
            .unwrap_or_else(|_| panic!("no report ({status}); stderr:\n{err}"));
    assert_eq!(r["success"], true, "{err}");

    // the recording, read with the mcap crate and the SDK's protobuf types
    let file = r["artifacts"]["recording"].as_str().unwrap();
    let bytes = std::fs::read(file).unwrap();
    let mut states: HashMap<u64, Vec<f64>> = HashMap::new();
    let mut tfs: Vec<(u64, FrameTransforms)> = Vec::new();
    let mut scenes: Vec<SceneUpdate> = Vec::new();
    let mut paths: Vec<SceneUpdate> = Vec::new();
    for m in mcap::MessageStream::new(&bytes).unwrap() {
        let m = m.unwrap();
        match m.channel.topic.as_str() {
            "/robot_state" => {
                let v: serde_json::Value = serde_json::from_slice(&m.data).unwrap();
                let q = v["q"]
                    .as_array()
                    .unwrap()
                    .iter()
                    .map(|x| x.as_f64().unwrap())
                    .collect();
                states.insert(m.log_time, q);
            }
            "/tf" => {
                assert_eq!(
                    m.channel.schema.as_ref().unwrap().name,
                    "foxglove.FrameTransforms"
                );
                tfs.push((m.log_time, FrameTransforms::decode(&m.data[..]).unwrap()));
            }
            "/scene" => scenes.push(SceneUpdate::decode(&m.data[..]).unwrap()),
            "/optimal_path" => paths.push(SceneUpdate::decode(&m.data[..]).unwrap()),
            _ => {}
        }
    }
    let sim_s = f(&r, "sim_seconds");
    assert!(
        tfs.len() as f64 >= 40.0 * sim_s,
        "{} transforms for {sim_s} s",
        tfs.len()
    );
    // every link but the root is the child of a transform, in every message
    let children: Vec<&str> = desc.joints.iter().map(|j| j.child.as_str()).collect();
    assert_eq!(children.len() + 1, desc.links.len());
    for (_, tf) in &tfs {
        let got: Vec<&str> = tf
            .transforms
            .iter()
            .map(|t| t.child_frame_id.as_str())
            .collect();
        assert_eq!(got, children);
    }
    // a link's pose composed from the transforms equals the kinematics of the state recorded
    // at the same time
    let mut compared = 0;
    let mut poses = Vec::new();
    for (t, tf) in &tfs {
        let Some(q) = states.get(t) else { continue };
        let parent: HashMap<&str, (&str, Isometry3<f64>)> = tf
            .transforms
            .iter()
            .map(|x| {
                let p = iso(
                    x.translation.as_ref().unwrap(),
                    x.rotation.as_ref().unwrap(),
                );
                (x.child_frame_id.as_str(), (x.parent_frame_id.as_str(), p))
            })
            .collect();
        let in_world = |link: &str| {
            let (root, pose) = composed(&parent, link);
            assert_eq!(root, chain.root);
            pose
        };
        chain.link_poses(&q[..chain.dof()], &mut poses);
        for (e, fk) in chain.elements.iter().zip(&poses) {
            let got = in_world(&e.child);
            assert!(
                (got.translation.vector - fk.translation.vector).norm() < 1e-9
                    && got.rotation.angle_to(&fk.rotation) < 1e-9,
                "{} at {t}: transforms {got} vs kinematics {fk}",
                e.child
            );
        }
        compared += 1;
    }
    assert!(
        compared >= 20,
        "{compared} transforms had a state at the same time"
    );

    // the robot's shapes on their links; the object at the report's final configuration
    let robot_links: Vec<&str> = desc
        .links
        .iter()
        .filter(|l| !l.collisions.is_empty())
        .map(|l| l.name.as_str())
        .collect();
    let robot_update = scenes
        .iter()
        .find(|s| s.entities.iter().any(|e| e.id.starts_with("robot/")))
        .expect("the robot's shapes");
    for link in &robot_links {
        let e = robot_update
            .entities
            .iter()
            .find(|e| e.id == format!("robot/{link}"))
            .unwrap_or_else(|| panic!("no entity for {link}"));
        assert_eq!(e.frame_id, *link);
        assert!(e.frame_locked);
        assert!(
            e.cubes.len() + e.spheres.len() + e.cylinders.len() > 0,
            "{link}"
        );
    }
    let object = scenes
        .iter()
        .rev()
        .flat_map(|s| &s.entities)
        .find(|e| e.id == "object/drawer")
        .expect("the drawer's entity");
    let q: f64 = object
        .metadata
        .iter()
        .find(|k| k.key == "configuration")
        .unwrap()
        .value
        .parse()
        .unwrap();
    let q_report = f(&r, "task.object_final");
    assert!(
        (q - q_report).abs() < 0.005,
        "scene {q} vs report {q_report}"
    );
    // a drawer slides along its axis: the panel's centre is where its offset is, moved by q
    let drawer = object_catalogue(None)
        .unwrap()
        .into_iter()
        .find(|o| o.name == "drawer")
        .unwrap();
    let panel = pose_of(&object.cubes[0].pose).translation.vector;
    let axis = nalgebra::Vector3::from(drawer.joint_axis).normalize();
    let expected = nalgebra::Vector3::from(drawer.joint_position)
        + nalgebra::Vector3::from(drawer.panel_offset)
        + axis * q;
    assert!(
        (panel - expected).norm() < 1e-9,
        "panel at {panel}, expected {expected}"
    );
    assert!(object.cubes.len() >= 2, "panel and handle (and standoffs)");

    // the optimal path: a line of the plan's knots
    let path = paths.last().expect("optimal paths");
    let line = &path.entities[0].lines[0];
    assert!(line.points.len() > 20, "{} points", line.points.len());
    assert!(line
        .points
        .iter()
        .all(|p| p.x.is_finite() && p.y.is_finite() && p.z.is_finite()));

    // the URDF, attached: the same robot
    let summary = mcap::Summary::read(&bytes).unwrap().expect("a summary");
    let index = summary
        .attachment_indexes
        .iter()
        .find(|a| a.name == "robot.urdf")
        .expect("robot.urdf attached");
    let attachment = mcap::read::attachment(&bytes, index).unwrap();
    let text = std::str::from_utf8(&attachment.data).unwrap();
    let back = RobotDescription::from_urdf_str(text, "robot.urdf").unwrap();
    assert_eq!(back.links.len(), desc.links.len());
    assert_eq!(back.joints.len(), desc.joints.len());
}

#[test]
fn view_serves_a_running_stack_and_records_it() {
    let env = test_env!("foxglove-view");
    let report = env.path("report.json");
    let mut sim = env
        .command(&[
            "sim",
            "track",
            "--seconds",
            "6",
            "--report",
            report.to_str().unwrap(),
            "--prefix",
            &env.prefix,
            "--wall-limit",
            "200",
        ])
        .spawn()
        .unwrap();
    let recording = env.path("view.mcap");
    let (view, address, view_err) = spawn_serving(
        &env,
        &[
            "view",
            "--prefix",
            &env.prefix,
            "--address",
            "127.0.0.1:0",
            "--record",
            recording.to_str().unwrap(),
            "--wait",
            "60",
        ],
        "view: ws://",
    );
    let mut c = LiveClient::connect(&address, Duration::from_secs(20)).expect("connects");
    transforms_received(&mut c, 20);
    let out = sim.wait().unwrap();
    let r: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&report).unwrap_or_default())
            .unwrap_or_else(|_| panic!("no report ({out})"));
    assert_eq!(r["success"], true, "{r}");
    // the viewer still holds the stack's services: not a leak of the stack's
    assert_eq!(r["ipc"]["leftover_services"], serde_json::json!([]));
    // SAFETY: kill only sends a signal to the child we started
    unsafe { libc::kill(view.id() as i32, libc::SIGTERM) };
    let mut view = view;
    let status = view.wait().unwrap();
    let err = view_err
        .recv_timeout(Duration::from_secs(30))
        .unwrap_or_default();
    assert_eq!(status.code(), Some(0), "{err}");
    let bytes = std::fs::read(&recording).unwrap();
    let tf = mcap::MessageStream::new(&bytes)
        .unwrap()
        .filter(|m| m.as_ref().is_ok_and(|m| m.channel.topic == "/tf"))
        .count();
    assert!(
        tf >= 20,
        "{tf} transforms recorded by the view; stderr:\n{err}"
    );
}

#[test]
fn a_port_in_use_or_no_stack_is_a_clear_error() {
    let env = test_env!("foxglove-bad");
    let taken = std::net::TcpListener::bind("127.0.0.1:0").unwrap();
    let address = taken.local_addr().unwrap().to_string();
    let o = env.run(
        &["view", "--address", &address, "--wait", "0.5"],
        Duration::from_secs(60),
    );
    let e = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{e}");
    assert!(e.contains(&address), "{e}");
    let (o, r) = env.sim(&["track", "--seconds", "1", "--live", &address], 60);
    let e = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{e}");
    assert!(e.contains(&address), "{e}");
    assert!(r.is_null(), "no run started");
    let o = env.run(
        &[
            "view",
            "--prefix",
            &format!("{}-none", env.prefix),
            "--address",
            "127.0.0.1:0",
            "--wait",
            "0.5",
        ],
        Duration::from_secs(60),
    );
    let e = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(1), "{e}");
    assert!(e.contains("no stack under prefix"), "{e}");
    drop(taken);
}
