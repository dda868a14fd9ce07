//! Regression: in CI the ten-times-slower-planner fault test failed on
//! `simbridge.max_measured_velocity_ratio <= 1`. The wrist (Panda link 7, its capsule 4 cm
//! around joint 7's axis) struck the drawer's handle; rapier's contact impulses on it were
//! 0.2-0.9 N s in one 1 ms step, and the world's joint 7, with only the link's own 5 g m^2 about
//! its axis, jumped by up to 2.3 rad/s (its limit is 2.61). The robot's tracker had commanded a
//! third of the limit throughout. A real Panda's joint carries its motor's rotor through a
//! gear of about 1:100 (reflected inertia of the order of 0.1 kg m^2, the MuJoCo Menagerie's
//! `armature`), which the world lacked; `sim.arm_armature` adds it to the mass matrix.
//!
//! The strike here is that measured impulse at its largest, 0.9 N s, tangential on the wrist
//! capsule's surface: with the default armature the wrist stays well inside its limit, and
//! without it (armature 0, the old world) the same strike spins it past the limit, which is
//! what makes this test able to fail.

use pathwise_shared::config::PathwiseConfig;
use pathwise_shared::RobotState;
use pathwise_simbridge::SimWorld;
use rapier3d::prelude::*;

/// Largest |joint velocity| / limit over the arm's joints, `steps` steps after a 0.9 N s strike
/// on the wrist at 4 cm from joint 7's axis, in a world with armature `armature`.
fn peak_ratio_after_strike(armature: f64, steps: usize) -> f64 {
    let mut cfg = PathwiseConfig::default();
    cfg.sim.arm_armature = armature;
    let mut w = SimWorld::new(&cfg).unwrap();
    let n = w.dof();
    let wrist = w.robot.joints[n - 1];
    let mut peak: f64 = 0.0;
    let zero = vec![0.0; n];
    for k in 0..steps {
        w.robot.apply(&mut w.physics, &zero, &zero);
        if k == 0 {
            let body = w.physics.bodies.get_mut(wrist.child).unwrap();
            let pose = *body.position();
            // on the capsule's surface (radius 4 cm), pushed along the link's y: a torque
            // about the joint's z axis
            let point = pose * Vector::new(0.04, 0.0, 0.05);
            let force = pose.rotation * Vector::new(0.0, 0.9 / cfg.sim.dt as f32, 0.0);
            body.add_force_at_point(force, point, true);
        }
        w.physics.step();
        let mut s = RobotState::default();
        w.read_state(&mut s);
        for (j, lim) in w.chain.limits.iter().enumerate() {
            peak = peak.max(s.qdot[j].abs() / lim.velocity);
        }
    }
    peak
}

#[test]
fn a_strike_on_the_wrist_keeps_it_inside_its_velocity_limit() {
    let default_armature = PathwiseConfig::default().sim.arm_armature;
    let with = peak_ratio_after_strike(default_armature, 20);
    assert!(with < 0.5, "peak velocity ratio {with} with armature");
}

#[test]
fn without_armature_the_same_strike_spins_the_wrist_past_its_limit() {
    let without = peak_ratio_after_strike(0.0, 20);
    assert!(
        without > 1.0,
        "peak velocity ratio {without} without armature"
    );
}
