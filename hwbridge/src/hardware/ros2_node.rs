//! What the ROS 2 drivers share: a node on its own DDS participant, topic names, QoS.

use ros2_client::dds::rustdds::Topic;
use ros2_client::qos::Reliability;
use ros2_client::{Context, MessageTypeName, Name, Node, NodeName, NodeOptions, QosProfile};

/// A node named `name` on a new DDS participant (kept alive by the returned context).
pub fn node(name: &str) -> Result<(Context, Node), String> {
    let ctx = Context::new().map_err(|e| format!("DDS: {e:?}"))?;
    let node = ctx
        .new_node(
            NodeName::new("/", name).map_err(|e| format!("{e:?}"))?,
            NodeOptions::new(),
        )
        .map_err(|e| format!("ROS 2 node: {e:?}"))?;
    Ok((ctx, node))
}

/// The topic `name` (absolute, validated by the configuration) of type `pkg/ty`. `reliable`
/// for what we publish; best effort for what we read, which matches both reliable and
/// best-effort writers (vrpn_mocap's are the latter).
pub fn topic(
    node: &mut Node,
    name: &str,
    pkg: &str,
    ty: &str,
    reliable: bool,
) -> Result<Topic, String> {
    let (ns, base) = name.rsplit_once('/').unwrap_or(("", name));
    let n = Name::new(if ns.is_empty() { "/" } else { ns }, base)
        .map_err(|e| format!("topic {name}: {e:?}"))?;
    let qos = if reliable {
        QosProfile::publisher_default()
    } else {
        QosProfile::publisher_default().reliability(Reliability::BestEffort)
    };
    node.create_topic(&n, MessageTypeName::new(pkg, ty), &qos)
        .map_err(|e| format!("topic {name}: {e:?}"))
}

/// Starts thread `name`: `setup` makes its node and subscriptions there, then `run` reads
/// them until it is told to stop. Returns the thread once `setup` succeeded, or why it did
/// not (or why the thread could not start).
pub fn spawn_reader<T: 'static>(
    name: &str,
    setup: impl FnOnce() -> Result<T, String> + Send + 'static,
    run: impl FnOnce(T) + Send + 'static,
) -> Result<std::thread::JoinHandle<()>, String> {
    let (ready_tx, ready_rx) = std::sync::mpsc::channel::<Result<(), String>>();
    let thread = std::thread::Builder::new()
        .name(name.into())
        .spawn(move || match setup() {
            Ok(x) => {
                let _ = ready_tx.send(Ok(()));
                run(x);
            }
            Err(e) => {
                let _ = ready_tx.send(Err(e));
            }
        })
        .map_err(|e| format!("cannot start its thread: {e}"))?;
    match ready_rx.recv() {
        Ok(Ok(())) => Ok(thread),
        Ok(Err(e)) => Err(e),
        Err(_) => Err("its thread ended at start".into()),
    }
}
