//! A planner iteration allocates nothing after warm-up (counting global allocator), with the
//! rollouts running on the thread pool.

use pathwise_controller::model::{Cost, Dynamics};
use pathwise_controller::mppi::{Mppi, MppiParams};

mod common;

#[global_allocator]
static A: common::Counting = common::Counting;

#[derive(Clone)]
struct Integrators;
impl Dynamics for Integrators {
    type State = Vec<f64>;
    fn input_dim(&self) -> usize {
        4
    }
    fn step(&mut self, x: &mut Vec<f64>, u: &[f64], dt: f64) {
        for (x, u) in x.iter_mut().zip(u) {
            *x += dt * u;
        }
    }
}

struct Quadratic;
impl Cost<Vec<f64>> for Quadratic {
    fn stage(&self, x: &Vec<f64>, u: &[f64], _: usize) -> f64 {
        x.iter().map(|x| x * x).sum::<f64>() + 0.1 * u.iter().map(|u| u * u).sum::<f64>()
    }
}

// One test only in this file: the counter is process-wide.
#[test]
fn an_iteration_allocates_nothing_after_warm_up() {
    let p = MppiParams {
        rollouts: 64,
        dt: 0.01,
        horizon_s: 0.5,
        input_cost_weight: 0.5,
        sigma: vec![0.25; 4],
        input_min: vec![-1.0; 4],
        input_max: vec![1.0; 4],
        filter_window: vec![10, 10, 20, 0],
        filter_order: vec![1, 1, 3, 0],
        threads: 2,
        pin_threads: false,
        ..MppiParams::default()
    };
    for (what, params) in [
        ("a fixed K", p.clone()),
        (
            "K sized to a time budget",
            MppiParams {
                iteration_budget_ms: 0.5,
                max_rollouts: 256,
                ..p
            },
        ),
    ] {
        let allocs = allocations_in_500_iterations(params);
        assert_eq!(allocs, 0, "allocations in 500 iterations with {what}");
    }
}

fn allocations_in_500_iterations(p: MppiParams) -> u64 {
    let mut mppi = Mppi::new(p, || Integrators);
    mppi.with_pool(|mppi| {
        common::mark_planner_threads();
        let mut x = vec![1.0, -1.0, 0.5, 0.2];
        for i in 0..20 {
            mppi.iterate(&x, i as f64 * 0.013, &Quadratic);
        }
        common::count_allocations(|| {
            for i in 20..520 {
                mppi.iterate(&x, i as f64 * 0.013, &Quadratic);
                x[0] += 0.013 * mppi.solution()[0];
            }
        })
    })
}
