//! iceoryx2 ports with the stack's newest-value semantics: history 1, subscriber buffer 1,
//! safe overflow. A sample that arrives while an older one is unread replaces it. The one
//! exception is a reader of the bridge's states that must see every one of them, in order
//! ([`ordered_state_subscriber`]): the launcher, which judges a run and records it.

use iceoryx2::port::publisher::Publisher;
use iceoryx2::port::subscriber::Subscriber;
use iceoryx2::prelude::*;
use std::fmt::Debug;

/// The iceoryx2 service flavour used by every pathwise process (inter-process).
pub type Ipc = ipc::Service;
/// A publisher of `T` over [`Ipc`].
pub type LatestPublisher<T> = Publisher<Ipc, T, ()>;
/// A subscriber of `T` over [`Ipc`].
pub type LatestSubscriber<T> = Subscriber<Ipc, T, ()>;

/// Failure to set up a port. Carries the service name and the underlying error text.
#[derive(Debug, thiserror::Error)]
pub enum IpcError {
    /// The node could not be created.
    #[error("cannot create iceoryx2 node '{name}': {reason}")]
    Node {
        /// Node name.
        name: String,
        /// Underlying error.
        reason: String,
    },
    /// The service could not be opened or created (e.g. a payload type mismatch between
    /// binaries of different versions).
    #[error("cannot open service '{service}': {reason}")]
    Service {
        /// Service name.
        service: String,
        /// Underlying error.
        reason: String,
    },
    /// Another process already holds the single publisher slot of this service.
    #[error(
        "service '{service}' already has a publisher: another process in the same role is running \
         (use a different --prefix to run a second stack)"
    )]
    RoleTaken {
        /// Service name.
        service: String,
    },
    /// Any other port creation failure.
    #[error("cannot create a port on '{service}': {reason}")]
    Port {
        /// Service name.
        service: String,
        /// Underlying error.
        reason: String,
    },
}

/// Subscribers a state-like service accepts (tracker, controller, launcher, recorder, tools).
const MAX_SUBSCRIBERS: usize = 16;
/// Nodes a service accepts.
const MAX_NODES: usize = 32;

/// States an [`ordered_state_subscriber`] holds unread. On the simulated clock the bridge
/// publishes as fast as the planner lets it, up to about 2.5 states per wall millisecond with
/// the reduced model, so 512 cover a reader held up for some 200 ms; beyond that the oldest are
/// lost, and the reader can count them by their sequence numbers. The state service's data
/// segment grows with it (16 subscribers x 514 samples of 512 bytes and their headers, some
/// 4 MB).
pub const STATE_ORDERED_DEPTH: usize = 512;

/// The largest buffer a subscriber of `T` may ask for: [`STATE_ORDERED_DEPTH`] for the states,
/// 1 for every other service.
fn subscriber_max_buffer<T: 'static>() -> usize {
    if std::any::TypeId::of::<T>() == std::any::TypeId::of::<crate::messages::RobotState>() {
        STATE_ORDERED_DEPTH
    } else {
        1
    }
}

/// A node that leaves signal handling to the process (pathwise installs its own handlers).
pub fn node(name: &str) -> Result<Node<Ipc>, IpcError> {
    let err = |e: &dyn Debug| IpcError::Node {
        name: name.to_string(),
        reason: format!("{e:?}"),
    };
    let node_name = NodeName::new(name).map_err(|e| err(&e))?;
    // iceoryx2 warns about its (absent) global config file on every start; keep errors only
    iceoryx2::prelude::set_log_level(LogLevel::Error);
    let node = NodeBuilder::new()
        .name(&node_name)
        .signal_handling_mode(SignalHandlingMode::Disabled)
        .create::<Ipc>()
        .map_err(|e| err(&e))?;
    // A process killed with SIGKILL leaves its node's files and port registrations behind;
    // whoever starts next (typically its own restart) removes them, so restart cycles leak
    // nothing and a restarted sole publisher finds its slot free.
    // Once per process: a second node of the same process (a reporter thread's) cleaning at
    // the same time would race the first over the same dead nodes.
    static CLEANED: std::sync::Once = std::sync::Once::new();
    CLEANED.call_once(|| {
        let cleaned = node.try_cleanup_dead_nodes();
        if cleaned.cleanups > 0 || cleaned.failed_cleanups > 0 {
            tracing::info!(
                "{name}: removed the resources of {} dead iceoryx2 node(s) ({} could not be \
                 removed)",
                cleaned.cleanups,
                cleaned.failed_cleanups
            );
        }
    });
    Ok(node)
}

fn service<T: ZeroCopySend + Debug + Copy + 'static>(
    node: &Node<Ipc>,
    name: &str,
    max_publishers: usize,
) -> Result<iceoryx2::service::port_factory::publish_subscribe::PortFactory<Ipc, T, ()>, IpcError> {
    let err = |e: &dyn Debug| IpcError::Service {
        service: name.to_string(),
        reason: format!("{e:?}"),
    };
    let service_name: ServiceName = name.try_into().map_err(|e| err(&e))?;
    node.service_builder(&service_name)
        .publish_subscribe::<T>()
        .history_size(1)
        .subscriber_max_buffer_size(subscriber_max_buffer::<T>())
        .enable_safe_overflow(true)
        .max_publishers(max_publishers)
        .max_subscribers(MAX_SUBSCRIBERS)
        .max_nodes(MAX_NODES)
        .open_or_create()
        .map_err(|e| err(&e))
}

/// The single publisher of a service: a second process in the same role is refused with
/// [`IpcError::RoleTaken`].
pub fn sole_publisher<T: ZeroCopySend + Debug + Copy + 'static>(
    node: &Node<Ipc>,
    name: &str,
) -> Result<LatestPublisher<T>, IpcError> {
    let factory = service::<T>(node, name, 1)?;
    factory.publisher_builder().create().map_err(|e| match e {
        iceoryx2::port::publisher::PublisherCreateError::ExceedsMaxSupportedPublishers => {
            IpcError::RoleTaken {
                service: name.to_string(),
            }
        }
        other => IpcError::Port {
            service: name.to_string(),
            reason: format!("{other:?}"),
        },
    })
}

/// A newest-value subscriber.
pub fn latest_subscriber<T: ZeroCopySend + Debug + Copy + 'static>(
    node: &Node<Ipc>,
    name: &str,
) -> Result<LatestSubscriber<T>, IpcError> {
    subscriber_among::<T>(node, name, 1)
}

/// A newest-value subscriber of a service with up to `max_publishers` publishers.
fn subscriber_among<T: ZeroCopySend + Debug + Copy + 'static>(
    node: &Node<Ipc>,
    name: &str,
    max_publishers: usize,
) -> Result<LatestSubscriber<T>, IpcError> {
    subscriber_keeping::<T>(node, name, max_publishers, 1)
}

/// A subscriber of the bridge's states on `name` that keeps up to [`STATE_ORDERED_DEPTH`] of
/// them unread, for a reader that takes every state in order ([`take_next`]).
pub fn ordered_state_subscriber(
    node: &Node<Ipc>,
    name: &str,
) -> Result<LatestSubscriber<crate::messages::RobotState>, IpcError> {
    subscriber_keeping::<crate::messages::RobotState>(node, name, 1, STATE_ORDERED_DEPTH)
}

/// A subscriber that keeps up to `buffer` samples unread (at most the service's
/// [`subscriber_max_buffer`]).
fn subscriber_keeping<T: ZeroCopySend + Debug + Copy + 'static>(
    node: &Node<Ipc>,
    name: &str,
    max_publishers: usize,
    buffer: usize,
) -> Result<LatestSubscriber<T>, IpcError> {
    let factory = service::<T>(node, name, max_publishers)?;
    factory
        .subscriber_builder()
        .buffer_size(buffer)
        .create()
        .map_err(|e| IpcError::Port {
            service: name.to_string(),
            reason: format!("{e:?}"),
        })
}

/// Takes the oldest unread sample, if any.
pub fn take_next<T: ZeroCopySend + Debug + Copy + 'static>(sub: &LatestSubscriber<T>) -> Option<T> {
    match sub.receive() {
        Ok(Some(sample)) => Some(*sample.payload()),
        _ => None,
    }
}

/// Takes the newest sample, if any arrived since the last call (drains older ones).
/// Never blocks, never allocates.
pub fn take_latest<T: ZeroCopySend + Debug + Copy + 'static>(
    sub: &LatestSubscriber<T>,
) -> Option<T> {
    let mut newest = None;
    while let Some(sample) = take_next(sub) {
        newest = Some(sample);
    }
    newest
}

/// A random, non-zero producer id for this process instance.
pub fn new_producer_id() -> u64 {
    let mut x = std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .map(|d| d.as_nanos() as u64)
        .unwrap_or(0)
        ^ ((std::process::id() as u64) << 32);
    // splitmix64 finaliser
    x = x.wrapping_add(0x9E37_79B9_7F4A_7C15);
    x = (x ^ (x >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    x = (x ^ (x >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    (x ^ (x >> 31)).max(1)
}

/// Names of the services that still exist under `prefix` and that no other live process
/// holds: after a clean shutdown of a stack, none. A service an observer still reads (`pathwise
/// view`, `status --watch`, the ROS 2 process) is that observer's, not a leak; one left by a
/// process that died is.
pub fn services_under(prefix: &str) -> Vec<String> {
    use iceoryx2::node::{NodeState, NodeView};
    use iceoryx2::service::Service as _;
    let me = std::process::id() as i64;
    let mut out = Vec::new();
    let _ = Ipc::list(Config::global_config(), |details| {
        let name = details.static_details.name().as_str().to_string();
        let held_by_peer = details.dynamic_details.as_ref().is_some_and(|d| {
            d.nodes.iter().any(|n| match n {
                NodeState::Alive(v) => v.id().pid::<Ipc>().map_or(true, |p| p.value() as i64 != me),
                _ => false,
            })
        });
        if name.starts_with(prefix) && !held_by_peer {
            out.push(name);
        }
        CallbackProgression::Continue
    });
    out
}

/// Publishers the task service accepts at once: operators' `pathwise task` commands, the ROS 2
/// goal bridge, a launcher.
pub const TASK_PUBLISHERS: usize = 8;

/// A publisher of tasks, one of up to [`TASK_PUBLISHERS`] senders.
pub fn task_publisher(
    node: &Node<Ipc>,
    name: &str,
) -> Result<LatestPublisher<crate::Task>, IpcError> {
    let factory = service::<crate::Task>(node, name, TASK_PUBLISHERS)?;
    factory.publisher_builder().create().map_err(|e| match e {
        iceoryx2::port::publisher::PublisherCreateError::ExceedsMaxSupportedPublishers => {
            IpcError::Port {
                service: name.to_string(),
                reason: format!("{TASK_PUBLISHERS} task senders are connected already"),
            }
        }
        other => IpcError::Port {
            service: name.to_string(),
            reason: format!("{other:?}"),
        },
    })
}

/// The controller's subscriber of tasks: one sample buffered per sender.
pub fn task_subscriber(
    node: &Node<Ipc>,
    name: &str,
) -> Result<LatestSubscriber<crate::Task>, IpcError> {
    subscriber_among::<crate::Task>(node, name, TASK_PUBLISHERS)
}
