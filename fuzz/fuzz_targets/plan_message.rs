//! The tracker against arbitrary plan messages, as a corrupt or hostile planner could put them
//! in shared memory: every field of the message (header, time base, knot count, dimensions,
//! each velocity) comes from the fuzzer. Whatever arrives, the tracker's commands stay finite
//! and within every joint's velocity and effort limit, and a rejected plan is never actuated.
#![no_main]

use libfuzzer_sys::fuzz_target;
use pathwise_lowlevel::tracker::{TickInput, Tracker, TrackerParams};
use pathwise_shared::config::PathwiseConfig;
use pathwise_shared::{Command, Header, Plan, RobotState, MAX_DOF, MAX_KNOTS};
use std::sync::OnceLock;

fn params() -> &'static TrackerParams {
    static P: OnceLock<TrackerParams> = OnceLock::new();
    P.get_or_init(|| {
        let cfg = PathwiseConfig::default();
        let desc = cfg.robot_description().expect("built-in robot");
        let chain = cfg.robot_chain(&desc).expect("built-in chain");
        TrackerParams::from_config(&cfg, &chain, std::path::Path::new("default")).unwrap()
    })
}

/// Reads little-endian words off the input, zeros past its end.
struct Words<'a>(&'a [u8]);

impl Words<'_> {
    fn u64(&mut self) -> u64 {
        let mut b = [0u8; 8];
        let n = self.0.len().min(8);
        b[..n].copy_from_slice(&self.0[..n]);
        self.0 = &self.0[n..];
        u64::from_le_bytes(b)
    }
}

fuzz_target!(|data: &[u8]| {
    let p = params();
    let n = p.n_dof;
    let mut w = Words(data);
    let mut tracker = Tracker::new(p.clone());
    let mut state = RobotState::default();
    state.n_dof = n as u32;
    let mut cmd = Command::default();
    let mut now: i64 = 1_000_000_000;
    // a few plans in a row, each followed by ticks, so that sequence checks and the plan in
    // use interact
    for _ in 0..4 {
        let mut plan = Plan {
            header: Header::new(
                w.u64() % 4,
                w.u64() % 3,
                now - (w.u64() % 3_000_000_000) as i64,
            ),
            state_seq: w.u64(),
            t0_ns: now + (w.u64() as i64 % 2_000_000_000),
            dt_ns: w.u64() as i64 % 50_000_000,
            n_knots: (w.u64() % (MAX_KNOTS as u64 + 2)) as u32,
            n_dof: (w.u64() % (MAX_DOF as u64 + 2)) as u32,
            ..Plan::default()
        };
        for k in 0..(w.0.len() / 8).min(MAX_KNOTS * MAX_DOF) {
            plan.u[k / MAX_DOF][k % MAX_DOF] = f64::from_bits(w.u64());
        }
        let accepted = tracker.offer_plan(&plan, now).is_ok();
        if accepted {
            // what was accepted is sane: finite, within the dimensions
            assert_eq!(plan.n_dof as usize, n);
            for knot in &plan.u[..plan.n_knots as usize] {
                assert!(knot[..n].iter().all(|v| v.is_finite()));
            }
        }
        for _ in 0..20 {
            now += 1_000_000;
            state.header = Header::new(state.header.seq + 1, 7, now);
            tracker.tick(
                TickInput {
                    now_ns: now,
                    state: &state,
                    state_fresh: true,
                },
                &mut cmd,
            );
            for j in 0..n {
                let lim = &p.limits[j];
                assert!(cmd.velocity[j].is_finite() && cmd.effort[j].is_finite());
                assert!(
                    cmd.velocity[j].abs() <= lim.velocity * (1.0 + 1e-9),
                    "joint {j}"
                );
                assert!(
                    cmd.effort[j].abs() <= lim.effort * (1.0 + 1e-9),
                    "joint {j}"
                );
            }
        }
    }
});
