use super::*;
use pathwise_shared::Header;

const MS: i64 = 1_000_000;

fn gate() -> CommandGate {
    let mut velocity_joint = [false; MAX_DOF];
    velocity_joint[0] = true;
    CommandGate::new(GateParams {
        n: 2,
        velocity_joint,
        limits: vec![
            JointLimits {
                lower: -10.0,
                upper: 10.0,
                velocity: 0.5,
                effort: 0.0,
            },
            JointLimits {
                lower: -2.0,
                upper: 2.0,
                velocity: 2.0,
                effort: 12.0,
            },
        ],
        timeout_ns: 5 * MS,
        hold_damping: 10.0,
        torque_rate_limit: 1.0,
    })
}

fn command(stamp_ns: i64, v: f64, tau: f64) -> Command {
    let mut c = Command {
        header: Header::new(1, 9, stamp_ns),
        n_dof: 2,
        ..Command::default()
    };
    c.velocity[0] = v;
    c.effort[1] = tau;
    c
}

fn state(qdot: f64) -> RobotState {
    let mut s = RobotState {
        n_dof: 2,
        ..RobotState::default()
    };
    s.qdot[1] = qdot;
    s
}

#[test]
fn a_command_older_than_its_deadline_is_never_sent() {
    let mut g = gate();
    let (mut v, mut e) = ([0.0; MAX_DOF], [0.0; MAX_DOF]);
    let c = command(0, 0.3, 0.5);
    let o = g.apply(5 * MS, Some(&c), &state(0.0), &mut v, &mut e);
    assert_eq!(o.stale, None);
    assert_eq!((v[0], e[1]), (0.3, 0.5));
    // 6 ms old: the base stops and the arm is damped against its velocity (-10 * 0.2)
    let o = g.apply(6 * MS, Some(&c), &state(0.2), &mut v, &mut e);
    assert_eq!(o.stale, Some(StaleCommand::TooOld));
    assert_eq!(v[0], 0.0);
    assert!(e[1] < 0.5, "rate-limited towards the hold: {}", e[1]);
    for _ in 0..10 {
        g.apply(7 * MS, Some(&c), &state(0.2), &mut v, &mut e);
    }
    assert!((e[1] + 2.0).abs() < 1e-12, "{}", e[1]);
}

#[test]
fn commands_beyond_a_limit_are_clamped_and_counted() {
    let mut g = gate();
    let (mut v, mut e) = ([0.0; MAX_DOF], [0.0; MAX_DOF]);
    let mut o = g.apply(0, Some(&command(0, 3.0, 50.0)), &state(0.0), &mut v, &mut e);
    for _ in 0..20 {
        o = g.apply(0, Some(&command(0, 3.0, 50.0)), &state(0.0), &mut v, &mut e);
    }
    assert_eq!(o.clamped, 2);
    assert_eq!(v[0], 0.5);
    assert_eq!(e[1], 12.0, "effort limit, reached at the rate limit");
}

#[test]
fn the_torque_never_changes_faster_than_the_rate_limit() {
    let mut g = gate();
    let (mut v, mut e) = ([0.0; MAX_DOF], [0.0; MAX_DOF]);
    let o = g.apply(0, Some(&command(0, 0.0, 10.0)), &state(0.0), &mut v, &mut e);
    assert_eq!(o.clamped, 0, "within the effort limit");
    assert_eq!(e[1], 1.0);
}

#[test]
fn no_command_wrong_dimensions_or_nan_hold_the_robot() {
    let mut g = gate();
    let (mut v, mut e) = ([0.0; MAX_DOF], [0.0; MAX_DOF]);
    let o = g.apply(0, None, &state(0.0), &mut v, &mut e);
    assert_eq!(o.stale, Some(StaleCommand::Missing));
    let mut c = command(0, 0.3, 0.5);
    c.n_dof = 3;
    let o = g.apply(0, Some(&c), &state(0.0), &mut v, &mut e);
    assert_eq!(o.stale, Some(StaleCommand::WrongDof));
    let c = command(0, f64::NAN, 0.5);
    let o = g.apply(0, Some(&c), &state(f64::NAN), &mut v, &mut e);
    assert_eq!(o.stale, Some(StaleCommand::NonFinite));
    assert!(v.iter().chain(&e).all(|x| *x == 0.0));
}
