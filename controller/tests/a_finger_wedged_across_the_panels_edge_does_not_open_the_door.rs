//! Regression: the reduced model let a finger wedged across the panel's edge pull the door
//! open.
//!
//! The hand's capsules met the panel only at their end spheres. Near a door's target the
//! manipulation phase holds the hand about 0.9 rad off the grasp frame: the finger runs
//! diagonally from beside the panel's free edge, across its front corner, to the bar, both
//! ends clear of the panel. In the simulated world that finger is pinched between the bar
//! and the corner (the two contact normals opposite, 40-50 N each), and the door stays put;
//! the model saw a free finger, and its rollouts opened the door. Jittered door runs crawled
//! at 1.4-1.5 rad for 10-20 s, and one of ten hung there for its last 23 s.
//!
//! The capsule's point nearest the panel counts now too
//! (`OrientedBox::nearest_interior_point`). Pressing the wedged finger into the bar here
//! opened the model's door 0.09 rad in 0.3 s before (the aligned finger: 0.04); now the
//! corner's contact pushes the panel back and the door does not open. (Until the model's arm
//! stalled against what cannot give way, `stall_depth`, the rigid finger pushed it shut;
//! now it moves 0.004 rad and the arm stops, as the world's does.)

#[path = "scene/mod.rs"]
mod scene;

use pathwise_controller::kinematic::Frame;
use pathwise_controller::manipulation::{
    capsule_capsule, inverse_kinematics, Capsule, ManipulationState, MAX_HAND_CAPSULES,
};
use pathwise_controller::model::Dynamics;

#[test]
fn a_finger_wedged_across_the_panels_edge_does_not_open_the_door() {
    let oq = 1.3;
    let (cfg, mut m, q) = scene::setup_at("door", oq);
    let desc = cfg.robot_description().unwrap();
    let chain = cfg.robot_chain(&desc).unwrap();
    let motion = m.object.motion(oq);
    let panel = m.panel_at(&motion);
    let half = panel.half;
    // in the panel's frame (x through its thickness, the hand on -x; y across it, the free
    // edge at +y; z up): the line 2 cm (the two radii) from the bar's axis and 7 mm from the
    // front corner of the free edge, between them
    let h = &m.object.handle;
    let world_bar = motion.apply(&[0, 1, 2].map(|i| (h.a[i] + h.b[i]) / 2.0));
    let local = |w: [f64; 3]| {
        let d = [0, 1, 2].map(|i| w[i] - panel.centre[i]);
        [0, 1, 2].map(|k| (0..3).map(|i| d[i] * panel.axes[3 * i + k]).sum::<f64>())
    };
    let world = |l: [f64; 3]| {
        [0, 1, 2]
            .map(|i| panel.centre[i] + (0..3).map(|k| panel.axes[3 * i + k] * l[k]).sum::<f64>())
    };
    let bar = local(world_bar);
    let corner = [-half[0], half[1]];
    let cb = [corner[0] - bar[0], corner[1] - bar[1]];
    let dist = (cb[0] * cb[0] + cb[1] * cb[1]).sqrt();
    let (to_bar, to_corner) = (2.0 * m.hand.capsules[0].radius, 0.007);
    // the normal n with n.(corner - bar) = to_bar + to_corner, turned towards -y
    let phi = cb[1].atan2(cb[0]) - ((to_bar + to_corner) / dist).acos();
    let n = [phi.cos(), phi.sin()];
    let c = n[0] * corner[0] + n[1] * corner[1] - to_corner;
    let u = [n[1], -n[0]]; // along the line, towards the bar from beside the edge
    assert!(u[0] < 0.0 && u[1] < 0.0, "{u:?}");
    let s_bar = u[0] * bar[0] + u[1] * bar[1];
    let on_line = |s: f64| [c * n[0] + s * u[0], c * n[1] + s * u[1], bar[2]];
    let finger = m.hand.capsules[0];
    let core = ((0..3)
        .map(|i| (finger.b[i] - finger.a[i]).powi(2))
        .sum::<f64>())
    .sqrt();
    let (b, a) = (on_line(s_bar + 0.005), on_line(s_bar + 0.005 - core));
    let (wa, wb) = (world(a), world(b));
    assert!(
        panel.signed_distance(wa) > finger.radius && panel.signed_distance(wb) > finger.radius,
        "both ends clear of the panel: {a:?} {b:?}"
    );
    // the tip frame: z along the finger, y along the bar (up), the tip 1 cm past `b`
    let z = [0, 1, 2].map(|i| (wb[i] - wa[i]) / core);
    let y0 = [panel.axes[2], panel.axes[5], panel.axes[8]];
    let yz = (0..3).map(|i| y0[i] * z[i]).sum::<f64>();
    let y = [0, 1, 2].map(|i| y0[i] - yz * z[i]);
    let yn = (y[0] * y[0] + y[1] * y[1] + y[2] * y[2]).sqrt();
    let y = y.map(|v| v / yn);
    let x = [
        y[1] * z[2] - y[2] * z[1],
        y[2] * z[0] - y[0] * z[2],
        y[0] * z[1] - y[1] * z[0],
    ];
    let tip = Frame {
        r: [x[0], y[0], z[0], x[1], y[1], z[1], x[2], y[2], z[2]],
        p: [0, 1, 2].map(|i| wb[i] - finger.b[2] * z[i]),
    };
    let qw = inverse_kinematics(&chain, &q, &tip, 1e-4).expect("the wedged hand is reachable");
    let aligned = m.state(m.robot.state([q[0], q[1], q[2]], &q[3..]), oq, 0.0);
    let wedged = m.state(m.robot.state([qw[0], qw[1], qw[2]], &qw[3..]), oq, 0.0);
    // the finger pressed into the bar along their contact normal, by the base, for 0.3 s:
    // the aligned finger pulls the door open; the wedged one also presses the corner
    let handle = Capsule {
        a: motion.apply(&h.a),
        b: motion.apply(&h.b),
        radius: h.radius,
    };
    let mut pull = |mut s: ManipulationState| {
        let mut placed = [finger; MAX_HAND_CAPSULES];
        m.hand.placed(&s.robot.ee, &mut placed);
        let n = capsule_capsule(&placed[0], &handle).normal;
        let nn = (n[0] * n[0] + n[1] * n[1]).sqrt();
        let mut v = vec![0.0; 10];
        v[0] = 0.1 * n[0] / nn;
        v[1] = 0.1 * n[1] / nn;
        for _ in 0..20 {
            m.step(&mut s, &v, 0.015);
        }
        s.object_q - oq
    };
    let opened_aligned = pull(aligned);
    let opened_wedged = pull(wedged);
    assert!(
        opened_aligned > 0.02,
        "the aligned finger opens it: {opened_aligned} rad"
    );
    assert!(
        opened_wedged < 0.25 * opened_aligned,
        "the finger across the edge: the door opened {opened_wedged} rad (aligned \
         {opened_aligned})"
    );
}
