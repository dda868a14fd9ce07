//! A planner iteration of the reaching task with the whole-body clearance term (every link
//! against moving obstacles, and the self-collision pairs), the obstacles taken anew from a
//! message before each iteration, allocates nothing after warm-up (counting global
//! allocator), with the rollouts running on the thread pool.

use pathwise_controller::collision::WholeBodyClearance;
use pathwise_controller::kinematic::KinematicManipulator;
use pathwise_controller::mppi::Mppi;
use pathwise_controller::reach::ReachTaskCost;
use pathwise_shared::config::{ObstacleConfig, ObstacleShapeKind, PathwiseConfig};
use pathwise_shared::{Header, ObstacleStates};

mod common;

#[global_allocator]
static A: common::Counting = common::Counting;

// One test only in this file: the counter is process-wide.
#[test]
fn a_whole_body_iteration_allocates_nothing_after_warm_up() {
    let mut cfg = PathwiseConfig::default();
    cfg.collision.self_collision = true;
    cfg.scene.obstacle = vec![
        ObstacleConfig {
            name: "table".into(),
            size: [0.7, 1.4, 0.72],
            position: Some([1.3, 0.0, 0.36]),
            ..Default::default()
        },
        ObstacleConfig {
            name: "person".into(),
            shape: ObstacleShapeKind::Capsule,
            radius: 0.15,
            height: 1.8,
            path: vec![[0.0, 0.8, -2.0, 0.9], [4.0, 0.8, 2.0, 0.9]],
            ..Default::default()
        },
    ];
    let desc = cfg.robot_description().unwrap();
    let model = KinematicManipulator::new(&desc, &cfg.robot).unwrap();
    let mut cost = ReachTaskCost::new(&cfg.reach, &model);
    cost.set_target([1.0, 0.3, 0.9], [1.0, 0.0, 0.0, 0.0]);
    cost.collision =
        WholeBodyClearance::from_config(&cfg, &desc, &model, &cfg.robot.start_q[3..]).unwrap();
    assert!(!cost.collision.as_ref().unwrap().pairs.is_empty());
    let x0 = model.state([0.0; 3], &cfg.robot.start_q[3..]);
    let mut params = cfg.planner.clone();
    params.pin_threads = false;
    let proto = model.clone();
    let mut mppi = Mppi::new(params, move || proto.clone());
    let scene = cfg.scene.clone();
    let allocs = mppi.with_pool(|mppi| {
        common::mark_planner_threads();
        let mut iterate = |i: usize| {
            let t = i as f64 * 0.01;
            // every fifth iteration on a state 0.7 s old: stale, with a growing margin
            let stamp = if i.is_multiple_of(5) { t - 0.7 } else { t };
            let o = ObstacleStates::from_scene(&scene, t, Header::new(1, 1, (stamp * 1e9) as i64));
            cost.collision.as_mut().unwrap().take_obstacles(Some(&o), t);
            mppi.iterate(&x0, t, &cost);
        };
        for i in 0..20 {
            iterate(i);
        }
        common::count_allocations(|| {
            for i in 20..220 {
                iterate(i);
            }
        })
    });
    assert_eq!(allocs, 0, "allocations in 200 iterations");
}
