//! The rapier model steps the rollouts of a batch together, each in its own copy of the object
//! and the hand in one world (`manipulation.rapier_batch`): the copies stand far apart, so a
//! rollout stepped in a batch moves the object as the same rollout stepped alone, whatever
//! the other rollouts of its batch do, for a hinge and for a slide.

#[path = "scene/mod.rs"]
mod scene;

use pathwise_controller::manipulation::RapierManipulation;
use pathwise_controller::model::Dynamics;
use scene::setup_at;

/// The largest difference of the object's configuration between `batch` rollouts stepped
/// together and each stepped alone from `object` at `oq`, and the largest travel of the object.
fn batched_against_alone(object: &str, oq: f64, batch: usize) -> (f64, f64) {
    let (mut cfg, reduced, q) = setup_at(object, oq);
    cfg.manipulation.rapier_batch = batch;
    let x0 = reduced.state(reduced.robot.state([q[0], q[1], q[2]], &q[3..]), oq, 0.0);
    let mut batched = RapierManipulation::new(&reduced, &cfg).unwrap();
    assert_eq!(batched.batch_size(), batch);
    // the handle's path at the grasp: the way the hooked bar pulls the object open
    let g = reduced.object.grasp_at(oq);
    let j = reduced.object.point_jacobian(g.p);
    let n = (j[0] * j[0] + j[1] * j[1]).sqrt();
    let nu = batched.input_dim();
    // each copy's base moves the hand its own way: pulling at 0.05 to 0.25 m/s, pushing, aside
    let mut u = vec![0.0; batch * nu];
    for c in 0..batch {
        let speed = match c % 3 {
            0 => 0.05 * (c + 1) as f64,
            1 => -0.1,
            _ => 0.0,
        };
        let aside = if c % 3 == 2 { 0.1 } else { 0.0 };
        u[c * nu] = speed * j[0] / n - aside * j[1] / n;
        u[c * nu + 1] = speed * j[1] / n + aside * j[0] / n;
    }
    let mut xs = vec![x0; batch];
    for _ in 0..60 {
        batched.step_batch(&mut xs, &u, nu, cfg.planner.dt);
    }
    let mut alone = RapierManipulation::new(&reduced, &cfg).unwrap();
    let (mut worst, mut moved): (f64, f64) = (0.0, 0.0);
    for (c, x) in xs.iter().enumerate() {
        let mut s = x0;
        for _ in 0..60 {
            alone.step(&mut s, &u[c * nu..(c + 1) * nu], cfg.planner.dt);
        }
        moved = moved.max((s.object_q - oq).abs());
        worst = worst.max((s.object_q - x.object_q).abs());
    }
    (worst, moved)
}

#[test]
fn a_rollout_stepped_in_a_batch_moves_the_object_as_it_does_alone() {
    for (object, oq) in [("door", 0.3), ("drawer", 0.1)] {
        let (worst, moved) = batched_against_alone(object, oq, 5);
        // the pulls moved the object: the copies were in contact, not in free space
        assert!(moved > 0.05, "{object}: moved at most {moved}");
        // the copies differ from the object's own place only in rounding (f32 positions
        // some metres away): 1.8e-6 rad for the door, 4.2e-7 m for the drawer
        assert!(worst < 1e-4, "{object}: {worst} between a batch and alone");
    }
}
