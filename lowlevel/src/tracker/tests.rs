use super::*;
use pathwise_shared::config::PathwiseConfig;
use pathwise_shared::model::{RobotDescription, SerialChain};
use pathwise_shared::{Command, Header, Plan, RobotState};
use std::path::Path;

const MS: i64 = 1_000_000;

fn tracker() -> Tracker {
    let cfg = PathwiseConfig::default();
    let chain = SerialChain::new(&RobotDescription::royal_panda(), None, "hand_tip").unwrap();
    Tracker::new(TrackerParams::from_config(&cfg, &chain, Path::new("<defaults>")).unwrap())
}

fn state() -> RobotState {
    let mut s = RobotState {
        n_dof: 10,
        ..RobotState::default()
    };
    s.q[..10].copy_from_slice(&PathwiseConfig::default().robot.start_q);
    s
}

/// A constant-velocity plan of 1 s starting at `t0`.
fn constant_plan(seq: u64, t0: i64, v: f64) -> Plan {
    let mut p = Plan {
        header: Header::new(seq, 42, t0),
        t0_ns: t0,
        dt_ns: 10 * MS,
        n_knots: 101,
        n_dof: 10,
        ..Plan::default()
    };
    for k in 0..101 {
        p.u[k][..10].fill(v);
    }
    p
}

fn run(t: &mut Tracker, s: &RobotState, from: i64, to: i64, out: &mut Command) -> Vec<TickOutcome> {
    (from..to)
        .map(|ms| {
            t.tick(
                TickInput {
                    now_ns: ms * MS,
                    state: s,
                    state_fresh: true,
                },
                out,
            )
        })
        .collect()
}

#[test]
fn without_a_plan_the_tracker_commands_zero() {
    let mut t = tracker();
    let mut out = Command::default();
    let o = run(&mut t, &state(), 0, 10, &mut out);
    assert!(o.iter().all(|o| o.safe_stop));
    assert!(out.velocity.iter().all(|v| *v == 0.0));
    assert_eq!(
        t.safe_stops(),
        0,
        "the initial hold is not a safe-stop event"
    );
}

#[test]
fn tracks_a_plan_within_acceleration_limits() {
    let mut t = tracker();
    let mut out = Command::default();
    t.offer_plan(&constant_plan(1, 0, 0.1), 0).unwrap();
    run(&mut t, &state(), 0, 200, &mut out);
    for j in 0..10 {
        assert!(
            (out.velocity[j] - 0.1).abs() < 1e-12,
            "joint {j}: {}",
            out.velocity[j]
        );
    }
    // the arm's PI pushes towards the reference (qdot = 0 in this state)
    assert!(out.effort[3] > 0.0);
    assert_eq!(out.effort[0], 0.0, "base joints are velocity-commanded");
}

#[test]
fn commands_never_exceed_velocity_or_effort_limits() {
    let mut t = tracker();
    let mut out = Command::default();
    // 3.9x the base limit passes the sanity bound (4x) but must be clamped
    t.offer_plan(&constant_plan(1, 0, 3.9), 0).unwrap();
    let outcomes = run(&mut t, &state(), 0, 2000, &mut out);
    let p = t.params().clone();
    assert!(outcomes.iter().all(|o| o.velocity_ratio <= 1.0 + 1e-12));
    for j in 0..10 {
        assert!(out.velocity[j].abs() <= p.limits[j].velocity + 1e-12);
        assert!(out.effort[j].abs() <= p.limits[j].effort + 1e-12);
    }
}

#[test]
fn a_stale_plan_ramps_to_zero_within_the_ramp_time() {
    let mut t = tracker();
    let mut out = Command::default();
    let mut p = constant_plan(1, 0, 0.1);
    p.n_knots = 31; // knots up to 300 ms
    t.offer_plan(&p, 0).unwrap();
    run(&mut t, &state(), 0, 300, &mut out);
    assert!(out.velocity[3] > 0.09);
    // past the last knot: ramp down
    let o = run(&mut t, &state(), 301, 302, &mut out);
    assert!(o[0].entered_safe_stop);
    // every joint is at zero after max(ramp time, v / a_max): the ramp never decelerates
    // beyond a joint's acceleration limit
    let p = t.params().clone();
    let bound_ms: Vec<i64> = (0..10)
        .map(|j| (1000.0 * (0.05f64).max(0.1 / p.accel[j])).ceil() as i64 + 1)
        .collect();
    let mut stopped_at = [None; 10];
    for ms in 302..600 {
        t.tick(
            TickInput {
                now_ns: ms * MS,
                state: &state(),
                state_fresh: true,
            },
            &mut out,
        );
        for j in 0..10 {
            if stopped_at[j].is_none() && out.velocity[j].abs() < 1e-9 {
                stopped_at[j] = Some(ms - 301);
            }
        }
    }
    for j in 0..10 {
        let at = stopped_at[j].expect("joint stopped");
        assert!(
            at <= bound_ms[j],
            "joint {j} stopped after {at} ms, bound {}",
            bound_ms[j]
        );
    }
    assert!(
        stopped_at[3..].iter().all(|s| s.unwrap() <= 51),
        "arm within the 50 ms ramp"
    );
    assert_eq!(t.safe_stops(), 1);
    assert_eq!(out.safe_stop, 1);
}

#[test]
fn a_plan_older_than_its_age_limit_is_not_followed() {
    let mut t = tracker();
    let mut out = Command::default();
    let mut p = constant_plan(1, 0, 0.1);
    p.header.stamp_ns = 0;
    p.t0_ns = 400 * MS; // knots still ahead, but the plan was made at 0
    t.offer_plan(&p, 400 * MS).unwrap();
    let o = run(&mut t, &state(), 400, 450, &mut out);
    assert!(!o[0].safe_stop);
    let o = run(&mut t, &state(), 501, 560, &mut out);
    assert!(o[0].entered_safe_stop, "age limit 0.5 s");
    assert!(out.velocity.iter().all(|v| *v == 0.0));
}

#[test]
fn a_stale_state_stops_the_robot_without_integrating() {
    let mut t = tracker();
    let mut out = Command::default();
    t.offer_plan(&constant_plan(1, 0, 0.1), 0).unwrap();
    let s = state();
    run(&mut t, &s, 0, 100, &mut out);
    let mut last = TickOutcome {
        plan_age_ns: None,
        safe_stop: false,
        entered_safe_stop: false,
        velocity_ratio: 0.0,
    };
    for ms in 100..300 {
        last = t.tick(
            TickInput {
                now_ns: ms * MS,
                state: &s,
                state_fresh: false,
            },
            &mut out,
        );
    }
    assert!(last.safe_stop);
    assert!(out.velocity.iter().all(|v| *v == 0.0));
    assert!(
        out.effort.iter().all(|e| *e == 0.0),
        "arm let go, not integrating"
    );
}

#[test]
fn torque_changes_respect_the_rate_limit() {
    let mut t = tracker();
    let mut out = Command::default();
    t.offer_plan(&constant_plan(1, 0, 2.0), 0).unwrap();
    let mut prev = [0.0; 16];
    for ms in 0..300 {
        t.tick(
            TickInput {
                now_ns: ms * MS,
                state: &state(),
                state_fresh: true,
            },
            &mut out,
        );
        for j in 0..10 {
            assert!((out.effort[j] - prev[j]).abs() <= 1.0 + 1e-12);
        }
        prev = out.effort;
    }
}

#[test]
fn near_a_position_limit_the_reference_slows_down() {
    let mut t = tracker();
    let mut out = Command::default();
    let mut s = state();
    s.q[3 + 3] = -0.0698 + 1e-4; // Panda joint 4 just past its upper limit
    t.offer_plan(&constant_plan(1, 0, 0.5), 0).unwrap();
    run(&mut t, &s, 0, 100, &mut out);
    assert_eq!(out.velocity[6], 0.0, "no motion further past the limit");
    assert!(out.velocity[5] > 0.4);
}

#[test]
fn a_restarted_bridge_is_a_new_world_where_older_plans_are_not_followed() {
    let mut t = tracker();
    let mut out = Command::default();
    let mut s = state();
    s.header = Header::new(1, 7, 0);
    t.offer_plan(&constant_plan(1, 0, 0.1), 0).unwrap();
    run(&mut t, &s, 0, 200, &mut out);
    assert!((out.velocity[3] - 0.1).abs() < 1e-12);
    // a new bridge (producer 8) whose robot stands still, within the old plan's span
    s.header = Header::new(1, 8, 250 * MS);
    let o = run(&mut t, &s, 250, 251, &mut out);
    assert!(
        o[0].entered_safe_stop,
        "the old world's plan is not acted on"
    );
    assert_eq!(t.world_changes(), 1);
    // the ramp starts from the measured velocity (zero), not from the old command
    assert!(out.velocity[..10].iter().all(|v| *v == 0.0), "{out:?}");
    // a plan computed from the new world's state is followed
    t.offer_plan(&constant_plan(2, 250 * MS, 0.1), 250 * MS)
        .unwrap();
    let o = run(&mut t, &s, 251, 400, &mut out);
    assert!(!o.last().unwrap().safe_stop);
    assert!((out.velocity[3] - 0.1).abs() < 1e-12);
}
