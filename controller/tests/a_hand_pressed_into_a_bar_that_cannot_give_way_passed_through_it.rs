//! Regression: the reduced model's hand passed through a bar that could not give way, where
//! the world's arm stalls against it.
//!
//! The model's robot follows its planned velocities exactly, and a contact only moves the
//! object. Pressed where the object cannot move — across the door's path, into the hinge —
//! the hand went on through the bar, at the price of `blocked_weight` per metre. Near a
//! shelf door's target the world held the bar pinched in the hook's crotch (the finger and
//! the hook on it, normals 100 degrees apart, 20 N each) for 40 s, while from the same
//! states the model's rollouts moved the hand on through the bar (two contacts 1.0 and 1.8
//! cm deep) and opened the door in a second. Two things hid it: the contacts' Gauss-Seidel
//! sweep scored each contact after its own move only (a pinch's two contacts each looked
//! cleared), and nothing stopped the robot. This test presses the finger on at the door's
//! limit, where the object cannot give way either.
//!
//! Now the residual is every contact's depth after the whole sweep, and a step that presses
//! deeper than `manipulation.stall_depth_m` into what cannot give way leaves the robot
//! where it was. Replaying the pinched shelf door's states with the world in the loop (five
//! states, two seeds, 8 s): 6 of 10 reached the target, none before.

#[path = "scene/mod.rs"]
mod scene;

use pathwise_controller::manipulation::{capsule_capsule, Capsule, MAX_HAND_CAPSULES};
use pathwise_controller::model::Dynamics;

/// The shelf door open at its limit, the finger pressing its bar from behind: pushes the
/// finger on along its contact normal by the base at 0.1 m/s for 0.3 s; returns the deepest
/// contact on the way, how far the tip went and how far the door moved.
fn press_at_the_limit(stall_depth: f64) -> (f64, f64, f64) {
    let (cfg, _, _) = scene::setup_at("shelf_door", 0.0);
    let oq = cfg.sim.object.limits[1];
    let (_, mut m, q) = scene::setup_at("shelf_door", oq);
    m.stall_depth = stall_depth;
    let mut s = m.state(m.robot.state([q[0], q[1], q[2]], &q[3..]), oq, 0.0);
    let motion = m.object.motion(oq);
    let h = &m.object.handle;
    let handle = Capsule {
        a: motion.apply(&h.a),
        b: motion.apply(&h.b),
        radius: h.radius,
    };
    let mut placed = [m.hand.capsules[0]; MAX_HAND_CAPSULES];
    m.hand.placed(&s.robot.ee, &mut placed);
    let c = capsule_capsule(&placed[0], &handle);
    assert!(c.depth > -0.005, "the finger is at the bar: {}", c.depth);
    let d = [c.normal[0], c.normal[1]];
    let dn = (d[0] * d[0] + d[1] * d[1]).sqrt();
    let mut v = vec![0.0; 10];
    v[0] = 0.1 * d[0] / dn;
    v[1] = 0.1 * d[1] / dn;
    let start = s.robot.ee.p;
    let mut deepest: f64 = f64::NEG_INFINITY;
    for _ in 0..20 {
        m.step(&mut s, &v, 0.015);
        deepest = deepest.max(s.contact_depth);
    }
    let moved = [0, 1, 2]
        .map(|i| (s.robot.ee.p[i] - start[i]).powi(2))
        .iter()
        .sum::<f64>()
        .sqrt();
    (deepest, moved, s.object_q - oq)
}

#[test]
fn a_hand_pressed_into_a_bar_that_cannot_give_way_passed_through_it() {
    // without the stall (stall_depth_m = 0) the hand goes 3 cm on, through the bar
    let (through, moved_through, _) = press_at_the_limit(0.0);
    assert!(
        through > 0.01 && moved_through > 0.025,
        "passes through: {through} m deep, tip moved {moved_through} m"
    );
    // with it, the arm stops within a step's travel (1.5 mm) past the stall depth
    let stall = pathwise_shared::config::ManipulationConfig::default().stall_depth_m;
    let (deepest, moved, opened) = press_at_the_limit(stall);
    assert!(
        deepest < stall + 0.0015 + 0.001,
        "stalls at the bar: {deepest} m deep (stall depth {stall})"
    );
    assert!(moved < 0.01, "the tip stopped: it moved {moved} m");
    assert!(
        opened.abs() < 1e-9,
        "the door stayed at its limit: {opened} rad"
    );
}
