//! The manipulation models and costs as units: the reduced model's contact moves the object
//! only where a hand can push it, it agrees with the rapier world on a pull, and each cost term
//! and phase does what the paper's section IV-A says.

#[path = "scene/mod.rs"]
mod scene;

use pathwise_controller::manipulation::{
    ManipulationCost, ManipulationState, ObjectModel, Phase, RapierManipulation,
    ReducedManipulation,
};
use pathwise_controller::model::{Cost, Dynamics};
use pathwise_shared::config::{
    object_catalogue, HandShapeKind, ManipulationConfig, PathwiseConfig,
};
use scene::setup_at;

fn setup(object: &str) -> (PathwiseConfig, ReducedManipulation, Vec<f64>) {
    setup_at(object, 0.3)
}

fn start(m: &ReducedManipulation, q: &[f64], oq: f64) -> ManipulationState {
    m.state(m.robot.state([q[0], q[1], q[2]], &q[3..]), oq, 0.0)
}

/// The task's cost with the weights of `manip`, in `phase`.
fn phase_cost(
    manip: &ManipulationConfig,
    cfg: &PathwiseConfig,
    m: &ReducedManipulation,
    phase: Phase,
) -> ManipulationCost {
    let mut cost =
        ManipulationCost::new(manip, m.object.clone(), &m.robot, &cfg.robot.start_q[3..]);
    cost.phase = phase;
    cost
}

/// Inputs moving the base (and with it the hand) by `v` in the world.
fn base_velocity(v: [f64; 2]) -> Vec<f64> {
    let mut u = vec![0.0; 10];
    u[0] = v[0];
    u[1] = v[1];
    u
}

/// The pull direction at the handle: the door's tangent at the grasp.
fn pull_direction(m: &ReducedManipulation, oq: f64) -> [f64; 2] {
    let g = m.object.grasp_at(oq);
    let j = m.object.point_jacobian(g.p);
    let n = (j[0] * j[0] + j[1] * j[1]).sqrt();
    [j[0] / n, j[1] / n]
}

#[test]
fn pulling_the_hooked_bar_opens_the_door_and_pushing_the_closed_door_does_not() {
    let (_, mut m, q) = setup("door");
    let d = pull_direction(&m, 0.3);
    let mut s = start(&m, &q, 0.3);
    let u = base_velocity([0.1 * d[0], 0.1 * d[1]]);
    for _ in 0..40 {
        m.step(&mut s, &u, 0.015);
    }
    assert!(
        s.object_q > 0.35,
        "the door follows the hand: {}",
        s.object_q
    );
    assert!(
        s.contact_depth > -0.005,
        "still in contact: {}",
        s.contact_depth
    );
    // the other way the finger leaves the bar, reaches the panel about 5 cm on and pushes
    // it: the door closes, as fast as the hand moves (0.1 m/s, 0.7 m from the hinge) ...
    let mut s = start(&m, &q, 0.3);
    let u = base_velocity([-0.1 * d[0], -0.1 * d[1]]);
    for _ in 0..60 {
        m.step(&mut s, &u, 0.015);
    }
    assert!(s.object_q < 0.27, "door at {}", s.object_q);
    // ... never past its limit: a closed door blocks the hand that pushes it, and the arm
    // stalls against it (`stall_depth`) ...
    let (_, mut m0, q0) = setup_at("door", 0.0);
    let d0 = pull_direction(&m0, 0.0);
    let mut s = start(&m0, &q0, 0.0);
    let u = base_velocity([-0.1 * d0[0], -0.1 * d0[1]]);
    let mut blocked: f64 = 0.0;
    for _ in 0..40 {
        m0.step(&mut s, &u, 0.015);
        assert!(s.object_q >= 0.0);
        blocked = blocked.max(s.blocked);
    }
    assert_eq!(s.object_q, 0.0);
    assert!(
        blocked > 0.0 && blocked <= m0.stall_depth,
        "blocked {blocked}, stall depth {}",
        m0.stall_depth
    );
    // ... or, with the stall off, pushes on through the panel
    m0.stall_depth = 0.0;
    let mut s = start(&m0, &q0, 0.0);
    for _ in 0..40 {
        m0.step(&mut s, &u, 0.015);
        blocked = blocked.max(s.blocked);
    }
    assert_eq!(s.object_q, 0.0);
    assert!(blocked > 0.005, "blocked {blocked}");
}

#[test]
fn the_reduced_model_agrees_with_the_rapier_world_on_a_pull() {
    let (cfg, mut reduced, q) = setup("door");
    let mut rapier = RapierManipulation::new(&reduced, &cfg).unwrap();
    let d = pull_direction(&reduced, 0.3);
    let u = base_velocity([0.1 * d[0], 0.1 * d[1]]);
    let (mut a, mut b) = (start(&reduced, &q, 0.3), start(&reduced, &q, 0.3));
    for _ in 0..40 {
        reduced.step(&mut a, &u, 0.015);
        rapier.step(&mut b, &u, 0.015);
    }
    // 0.6 s at 0.1 m/s, 0.6 m from the hinge: both near 0.1 rad of opening
    assert!(b.object_q > 0.35, "rapier: {}", b.object_q);
    assert!(
        (a.object_q - b.object_q).abs() < 0.03,
        "reduced {} vs rapier {}",
        a.object_q,
        b.object_q
    );
}

#[test]
fn every_hand_shape_of_the_rapier_model_pulls_the_door_open() {
    let (mut cfg, mut reduced, q) = setup("door");
    let d = pull_direction(&reduced, 0.3);
    let u = base_velocity([0.1 * d[0], 0.1 * d[1]]);
    let mut a = start(&reduced, &q, 0.3);
    for _ in 0..40 {
        reduced.step(&mut a, &u, 0.015);
    }
    for shape in HandShapeKind::ALL {
        cfg.manipulation.hand_shape = shape;
        let mut rapier = RapierManipulation::new(&reduced, &cfg).unwrap();
        let mut b = start(&reduced, &q, 0.3);
        for _ in 0..40 {
            rapier.step(&mut b, &u, 0.015);
        }
        // the hull fills the hook's gap and the capsules round it: all still hold the bar
        // on a pull, within a few hundredths of a radian of the reduced model
        assert!(b.object_q > 0.35, "{}: {}", shape.as_str(), b.object_q);
        assert!(
            (a.object_q - b.object_q).abs() < 0.05,
            "{}: reduced {} vs rapier {}",
            shape.as_str(),
            a.object_q,
            b.object_q
        );
    }
}

#[test]
fn a_drawer_follows_the_hook_along_its_slide() {
    let (_, mut m, q) = setup("drawer");
    let d = pull_direction(&m, 0.3);
    assert!(d[0] < -0.99, "a drawer opens towards the robot");
    let mut s = start(&m, &q, 0.3);
    let u = base_velocity([-0.1, 0.0]);
    for _ in 0..40 {
        m.step(&mut s, &u, 0.015);
    }
    assert!(
        (s.object_q - 0.36).abs() < 0.01,
        "0.6 s at 0.1 m/s: {}",
        s.object_q
    );
}

#[test]
fn each_phase_weighs_what_the_paper_says() {
    let (cfg, m, q) = setup("door");
    let mut cost = ManipulationCost::new(
        &cfg.manipulation,
        m.object.clone(),
        &m.robot,
        &cfg.robot.start_q[3..],
    );
    let at_handle = start(&m, &q, 0.3);
    // reaching: tracking of the pre-grasp frame dominates; at the grasp, the pre-grasp is
    // 16 cm away
    cost.phase = Phase::Approach;
    let approach = cost.stage(&at_handle, &[], 0);
    cost.phase = Phase::Insert;
    let insert = cost.stage(&at_handle, &[], 0);
    assert!(
        approach > insert + 1.0,
        "approach {approach} insert {insert}"
    );
    // touching the object while reaching costs the contact indicator, less while inserting
    // the finger into the gap
    let mut touching = at_handle;
    touching.contact_depth = 0.001;
    assert!(
        (cost.stage(&touching, &[], 0) - insert - cfg.manipulation.insert_contact_weight).abs()
            < 1e-9
    );
    cost.phase = Phase::Approach;
    assert!(
        (cost.stage(&touching, &[], 0) - approach - cfg.manipulation.contact_weight).abs() < 1e-9
    );
    // manipulation: the object's error counts, contact does not
    cost.phase = Phase::Manipulate;
    let far = cost.stage(&at_handle, &[], 0);
    let mut nearer = at_handle;
    nearer.set_object(&m.object, 1.0, 0.0);
    nearer.robot.ee = m
        .object
        .motion(1.0)
        .mul(&m.object.motion(0.3).inverse_rigid())
        .mul(&at_handle.robot.ee);
    assert!(
        cost.stage(&nearer, &[], 0) < far,
        "a more open door costs less"
    );
    assert_eq!(cost.stage(&touching, &[], 0), far);
    // blocked penetration and a panel in the base's footprint are penalised
    let mut blocked = at_handle;
    blocked.blocked = 0.01;
    assert!(cost.stage(&blocked, &[], 0) > far);
    let mut hit = at_handle;
    hit.base_collision = 0.02;
    assert!(cost.stage(&hit, &[], 0) > far + cfg.manipulation.base_collision_weight * 0.05);
}

#[test]
fn withdrawing_the_finger_out_of_the_gap_costs_only_beyond_the_free_length() {
    let (cfg, m, q) = setup("door");
    let cost = phase_cost(&cfg.manipulation, &cfg, &m, Phase::Manipulate);
    let at_handle = start(&m, &q, 0.3);
    let g = m.object.grasp_at(0.3);
    let finger = [g.r[2], g.r[5], g.r[8]];
    // the tip moved by `d` along the finger (negative: out of the gap), nothing else changed
    let moved = |d: f64| {
        let mut s = at_handle;
        s.robot.ee = g;
        for i in 0..3 {
            s.robot.ee.p[i] += d * finger[i];
        }
        s
    };
    let mut without = cfg.manipulation.clone();
    without.manip_withdrawal_weight = 0.0;
    let plain = phase_cost(&without, &cfg, &m, Phase::Manipulate);
    let extra = |d: f64| cost.stage(&moved(d), &[], 0) - plain.stage(&moved(d), &[], 0);
    let free = cfg.manipulation.manip_withdrawal_free_m;
    // deeper into the gap, or out by less than the free length: nothing
    for d in [0.01, 0.0, -0.5 * free] {
        assert!(extra(d).abs() < 1e-9, "{d}: {}", extra(d));
    }
    // beyond it: the barrier, quadratic in the excess
    let out = 0.02;
    let want = cfg.manipulation.manip_withdrawal_weight * out * out;
    assert!(
        (extra(-(free + out)) - want).abs() < 1e-6,
        "{} vs {want}",
        extra(-(free + out))
    );
}

#[test]
fn stretching_the_arm_past_its_comfortable_reach_costs_only_while_manipulating() {
    let (cfg, m, q) = setup("door");
    let mut on = cfg.manipulation.clone();
    on.reach_comfort_weight = 300.0;
    let mut off = on.clone();
    off.reach_comfort_weight = 0.0;
    let at_handle = start(&m, &q, 0.3);
    let mount = at_handle.robot.mount;
    // the tip `r` from the mount, along the line from the mount to where it is now
    let at = |r: f64| {
        let mut s = at_handle;
        let d: Vec<f64> = (0..3).map(|i| s.robot.ee.p[i] - mount[i]).collect();
        let n = d.iter().map(|v| v * v).sum::<f64>().sqrt();
        for i in 0..3 {
            s.robot.ee.p[i] = mount[i] + r * d[i] / n;
        }
        s
    };
    let extra = |phase: Phase, r: f64| {
        phase_cost(&on, &cfg, &m, phase).stage(&at(r), &[], 0)
            - phase_cost(&off, &cfg, &m, phase).stage(&at(r), &[], 0)
    };
    let comfort = on.reach_comfort_m;
    assert!(extra(Phase::Manipulate, comfort - 0.05).abs() < 1e-9);
    let want = 300.0 * 0.1 * 0.1;
    let got = extra(Phase::Manipulate, comfort + 0.1);
    assert!((got - want).abs() < 1e-6, "{got} vs {want}");
    for phase in [Phase::Approach, Phase::Insert] {
        assert!(extra(phase, comfort + 0.1).abs() < 1e-9, "{phase:?}");
    }
}

#[test]
fn the_hook_may_point_either_way_along_the_bar() {
    let (cfg, m, _) = setup("door");
    let cost = phase_cost(&cfg.manipulation, &cfg, &m, Phase::Insert);
    let g = m.object.grasp_at(0.3);
    let mut turned = g;
    for row in 0..3 {
        turned.r[row * 3] = -turned.r[row * 3];
        turned.r[row * 3 + 1] = -turned.r[row * 3 + 1];
    }
    assert!(cost.tracking_cost(0.3, &g) < 1e-12);
    assert!(cost.tracking_cost(0.3, &turned) < 1e-12);
    assert_eq!(cost.nearest_tracked_frame(0.3, &turned).r, turned.r);
    // a quarter turn is not a grasp
    let mut quarter = g;
    for row in 0..3 {
        quarter.r[row * 3] = g.r[row * 3 + 1];
        quarter.r[row * 3 + 1] = -g.r[row * 3];
    }
    assert!(cost.tracking_cost(0.3, &quarter) > 1.0);
}

#[test]
fn the_handle_position_motion_capture_inverts_is_where_the_object_model_puts_it() {
    for c in object_catalogue(None).unwrap() {
        let m = ObjectModel::from(&c);
        let h0 = c.handle_at(0.0);
        for i in 0..=10 {
            let q = c.limits[1] * i as f64 / 10.0;
            let model = m.motion(q).apply(&h0);
            let config = c.handle_at(q);
            for k in 0..3 {
                assert!((model[k] - config[k]).abs() < 1e-9, "{} at {q}", c.name);
            }
        }
    }
}
