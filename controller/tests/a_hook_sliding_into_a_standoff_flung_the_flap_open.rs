//! The rapier rollout model's hand sliding along the dishwasher flap's bar into a standoff
//! (its face normal along the hinge) flung the flap from 0.30 rad to 1068 rad in one step,
//! then to its stop: rapier solved the contact by turning the flap as fast as the depth over
//! n . J asked of it, against a kinematic hand nothing stops. The planner's samples found the
//! flap at its target that way and steered the world's hand into a standoff. Such a contact
//! jams: it leaves the flap where it is and counts as blocked.

#[path = "scene/mod.rs"]
mod scene;

use pathwise_controller::manipulation::RapierManipulation;
use pathwise_controller::model::Dynamics;
use scene::setup_at;

#[test]
fn a_hook_sliding_into_a_standoff_leaves_the_flap_where_it_is_and_counts_as_blocked() {
    let (cfg, reduced, q) = setup_at("dishwasher", 0.3);
    let mut rapier = RapierManipulation::new(&reduced, &cfg).unwrap();
    // the base along the hinge (world y), the hook first: 0.1 m/s for 1.5 s, 0.15 m, past
    // where the hook meets the standoff (about 0.12 m on)
    let mut u = vec![0.0; 10];
    u[1] = 0.1;
    let mut s = reduced.state(reduced.robot.state([q[0], q[1], q[2]], &q[3..]), 0.3, 0.0);
    let mut blocked: f64 = 0.0;
    for k in 0..100 {
        rapier.step(&mut s, &u, 0.015);
        assert!(
            (s.object_q - 0.3).abs() < 0.01,
            "step {k}: the flap at {} rad, velocity {}",
            s.object_q,
            s.object_qd
        );
        blocked = blocked.max(s.blocked);
    }
    assert!(blocked > 0.01, "blocked at most {blocked} m");
}
