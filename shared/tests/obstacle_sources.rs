//! The two obstacle services merged over real iceoryx2 shared memory: obstacles the merged
//! message has no room for are counted, not lost without a trace.

use pathwise_shared::config::MAX_OBSTACLES;
use pathwise_shared::ipc::{self, Ipc, LatestPublisher};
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

/// Both sources' publishers and the merging subscriber under a prefix of this test's own.
struct Sources {
    _node: iceoryx2::node::Node<Ipc>,
    sources: ObstacleSources,
    bridge: LatestPublisher<ObstacleStates>,
    external: LatestPublisher<ObstacleStates>,
}

fn open(test: &str) -> Sources {
    let names = ServiceNames::new(&format!("pathwise-test-{test}-{}", std::process::id()));
    let node = ipc::node(test).unwrap();
    Sources {
        sources: ObstacleSources::open(&node, &names).unwrap(),
        bridge: ipc::sole_publisher(&node, &names.obstacles()).unwrap(),
        external: ipc::sole_publisher(&node, &names.external_obstacles()).unwrap(),
        _node: node,
    }
}

#[test]
fn obstacles_beyond_what_a_merged_message_holds_are_counted_per_merge() {
    // the node bound, not dropped, for as long as its ports are used
    let Sources {
        _node,
        mut sources,
        bridge,
        external,
    } = open("obstacles");

    // 10 + 10: the external source's last 4 do not fit
    bridge.send_copy(people(10, 1.0, 1_000)).unwrap();
    external.send_copy(people(10, 2.0, 1_000)).unwrap();
    assert_eq!(sources.poll(None), (true, None));
    let merged = sources.merged().expect("both sources sent");
    assert_eq!(merged.valid().len(), MAX_OBSTACLES);
    assert_eq!(merged.valid()[..10], people(10, 1.0, 1_000).valid()[..]);
    assert_eq!((sources.full_merges, sources.most_dropped), (1, 4));

    // a fuller external message: one more full merge, the most left out grows
    external.send_copy(people(15, 2.0, 2_000)).unwrap();
    sources.poll(None);
    assert_eq!((sources.full_merges, sources.most_dropped), (2, 9));

    // room for all: counted as before
    external.send_copy(people(3, 2.0, 3_000)).unwrap();
    sources.poll(None);
    assert_eq!(sources.merged().unwrap().valid().len(), 13);
    assert_eq!((sources.full_merges, sources.most_dropped), (2, 9));
    assert_eq!(sources.rejected, 0);
}

#[test]
fn with_the_robot_s_base_given_the_obstacles_left_out_are_the_farthest_from_it() {
    // the node bound, not dropped, for as long as its ports are used
    let Sources {
        _node,
        mut sources,
        bridge,
        external,
    } = open("nearest");

    // the bridge's ten 20 m away along x, the external ten along the base's side, x = 0.5
    bridge.send_copy(people(10, 20.0, 1_000)).unwrap();
    external.send_copy(people(10, 0.5, 1_000)).unwrap();
    sources.poll(Some([0.0, 0.0]));
    let kept = sources.merged().unwrap().valid();
    assert_eq!(kept.len(), MAX_OBSTACLES);
    // every one beside the base is kept; of the far ones those with the largest y went
    let near = kept.iter().filter(|o| o.position[0] == 0.5).count();
    assert_eq!(near, 10);
    let far_ys: Vec<f64> = kept
        .iter()
        .filter(|o| o.position[0] == 20.0)
        .map(|o| o.position[1])
        .collect();
    assert_eq!(far_ys, [0.0, 1.0, 2.0, 3.0, 4.0, 5.0]);
    // in their sources' order
    assert_eq!(kept[0].position, [20.0, 0.0, 0.9]);
    assert_eq!(kept[6].position, [0.5, 0.0, 0.9]);
    assert_eq!((sources.full_merges, sources.most_dropped), (1, 4));
}
