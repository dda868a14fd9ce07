//! Regression: the reduced model opened a closed door that the hand pressed from the front.
//!
//! Nothing stops the velocity-tracked hand in the reduced model, so a sample that keeps
//! pressing a closed door (at its limit) sinks the finger into the 1.6 cm panel, past its
//! middle and out behind it. The sphere-box contact then took the nearest face — the back, or
//! the edge face across the door's path — and moved the door open by up to its whole range in
//! one step. The planner learned to press on the shelf door's front to open it, and pressed
//! for the whole minute while the real door, rightly, stayed shut (3 of 10 jittered seeds).
//!
//! Since the model's arm stalls against what cannot give way (`stall_depth`), the finger
//! stops at the panel; with the stall off it still sinks through, and must not open it.

#[path = "scene/mod.rs"]
mod scene;

use pathwise_controller::model::Dynamics;

#[test]
fn pressing_a_closed_door_through_its_panel_does_not_open_it() {
    let stalls = [
        0.0,
        pathwise_shared::config::ManipulationConfig::default().stall_depth_m,
    ];
    for (object, stall) in ["shelf_door", "door", "microwave", "dishwasher"]
        .into_iter()
        .flat_map(|o| stalls.map(|s| (o, s)))
    {
        let (_, mut m, q) = scene::setup_at(object, 0.0);
        m.stall_depth = stall;
        let mut s = m.state(m.robot.state([q[0], q[1], q[2]], &q[3..]), 0.0, 0.0);
        // into the panel: against the pull, the object's motion at the grasp
        let g = m.object.grasp_at(0.0);
        let j = m.object.point_jacobian(g.p);
        let n = (j[0] * j[0] + j[1] * j[1]).sqrt();
        let mut u = vec![0.0; 10];
        u[0] = -0.15 * j[0] / n;
        u[1] = -0.15 * j[1] / n;
        let mut blocked: f64 = 0.0;
        // 1.5 s at 0.15 m/s: across the gap, into the panel and 15 cm past it
        for step in 0..100 {
            m.step(&mut s, &u, 0.015);
            assert!(
                s.object_q <= 1e-9,
                "{object}: the door opened to {} at step {step}",
                s.object_q
            );
            blocked = blocked.max(s.blocked);
        }
        if stall == 0.0 {
            assert!(blocked > 0.1, "{object}: blocked only {blocked} m");
        } else {
            assert!(
                blocked > 0.0 && blocked <= stall,
                "{object}: the arm stalls at the panel, blocked {blocked} m (stall {stall})"
            );
        }
    }
}
