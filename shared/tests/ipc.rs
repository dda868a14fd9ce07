//! Newest-value ports and service bookkeeping over real iceoryx2 shared memory.

use pathwise_shared::ipc;
use pathwise_shared::{Header, RobotState};

#[test]
fn a_subscriber_sees_only_the_newest_state_and_services_vanish_with_their_nodes() {
    let prefix = format!("pathwise-test-ipc-{}", std::process::id());
    let name = format!("{prefix}/state");
    {
        let node = ipc::node("ipc-test").unwrap();
        let publisher = ipc::sole_publisher::<RobotState>(&node, &name).unwrap();
        let subscriber = ipc::latest_subscriber::<RobotState>(&node, &name).unwrap();
        for seq in 1..=5 {
            let s = RobotState {
                header: Header::new(seq, 1, 0),
                ..RobotState::default()
            };
            publisher.send_copy(s).unwrap();
        }
        let newest = ipc::take_latest(&subscriber).unwrap();
        assert_eq!(
            newest.header.seq, 5,
            "buffer 1 with safe overflow keeps the newest"
        );
        assert!(ipc::take_latest(&subscriber).is_none());
        assert_eq!(ipc::services_under(&prefix), vec![name.clone()]);
        let second = ipc::sole_publisher::<RobotState>(&node, &name);
        assert!(matches!(second, Err(ipc::IpcError::RoleTaken { .. })));
    }
    assert!(
        ipc::services_under(&prefix).is_empty(),
        "no service left behind"
    );
}
