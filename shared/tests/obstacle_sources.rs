//! The two obstacle services merged over real iceoryx2 shared memory: obstacles the merged
//! message has no room for are counted, not lost without a trace.

use pathwise_shared::config::MAX_OBSTACLES;
use pathwise_shared::ipc;
use pathwise_shared::obstacle_sources::ObstacleSources;
use pathwise_shared::services::ServiceNames;
use pathwise_shared::{ObstacleState, ObstacleStates};

fn people(n: usize, x: f64, stamp_ns: i64) -> ObstacleStates {
    let mut m = ObstacleStates::default();
    m.header.stamp_ns = stamp_ns;
    for i in 0..n {
        m.push(ObstacleState {
            shape: 3,
            half_extents: [0.15, 0.15, 0.9],
            position: [x, i as f64, 0.9],
            ..Default::default()
        });
    }
    m
}

#[test]
fn obstacles_beyond_what_a_merged_message_holds_are_counted_per_merge() {
    let names = ServiceNames::new(&format!("pathwise-test-obstacles-{}", std::process::id()));
    let node = ipc::node("obstacle-sources-test").unwrap();
    let mut sources = ObstacleSources::open(&node, &names).unwrap();
    let bridge = ipc::sole_publisher::<ObstacleStates>(&node, &names.obstacles()).unwrap();
    let external =
        ipc::sole_publisher::<ObstacleStates>(&node, &names.external_obstacles()).unwrap();

    // 10 + 10: the external source's last 4 do not fit
    bridge.send_copy(people(10, 1.0, 1_000)).unwrap();
    external.send_copy(people(10, 2.0, 1_000)).unwrap();
    assert_eq!(sources.poll(), (true, None));
    let merged = sources.merged().expect("both sources sent");
    assert_eq!(merged.valid().len(), MAX_OBSTACLES);
    assert_eq!(merged.valid()[..10], people(10, 1.0, 1_000).valid()[..]);
    assert_eq!((sources.full_merges, sources.most_dropped), (1, 4));

    // a fuller external message: one more full merge, the most left out grows
    external.send_copy(people(15, 2.0, 2_000)).unwrap();
    sources.poll();
    assert_eq!((sources.full_merges, sources.most_dropped), (2, 9));

    // room for all: counted as before
    external.send_copy(people(3, 2.0, 3_000)).unwrap();
    sources.poll();
    assert_eq!(sources.merged().unwrap().valid().len(), 13);
    assert_eq!((sources.full_merges, sources.most_dropped), (2, 9));
    assert_eq!(sources.rejected, 0);
}
