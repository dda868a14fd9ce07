//! Criterion benchmarks of the planner's kernels, next to the `pathwise bench` commands (which
//! time whole iterations and the tracker loop): forward kinematics, one rollout of each
//! rollout model (per step as throughput), and the weights, update and filter stages at the
//! shapes the planner runs them. The problems are the ones `pathwise bench rollouts` times.
//!
//!     cargo bench -p pathwise --bench kernels            # all
//!     cargo bench -p pathwise --bench kernels -- rollout # one group
// criterion_group! generates an undocumented public function
#![allow(missing_docs)]

use criterion::{criterion_group, criterion_main, BatchSize, Criterion, Throughput};
use pathwise::bench::{manipulation_problem, reach_problem};
use pathwise_controller::manipulation::RapierManipulation;
use pathwise_controller::model::Dynamics;
use pathwise_controller::mppi::{adaptive_weights, momentum_update, SavitzkyGolay};
use pathwise_shared::config::{HandShapeKind, PathwiseConfig};
use std::hint::black_box;

fn forward_kinematics(c: &mut Criterion) {
    let cfg = PathwiseConfig::default();
    let desc = cfg.robot_description().expect("the shipped robot");
    let chain = cfg.robot_chain(&desc).expect("the shipped chain");
    let q = cfg.robot.start_q.clone();
    let mut g = c.benchmark_group("fk");
    g.bench_function("urdf_chain_10dof_pose", |b| {
        b.iter(|| chain.forward_kinematics(black_box(&q)))
    });
    g.bench_function("urdf_chain_10dof_jacobian", |b| {
        b.iter(|| chain.jacobian(black_box(&q)))
    });
    g.finish();
}

/// One rollout of `model` from `x0` under a constant input: `steps` model steps.
fn rollout<D: Dynamics>(model: &mut D, x0: &D::State, u: &[f64], dt: f64, steps: usize) -> D::State
where
    D::State: Clone,
{
    let mut s = x0.clone();
    for _ in 0..steps {
        model.step(&mut s, u, dt);
    }
    s
}

fn rollouts(c: &mut Criterion) {
    let mut g = c.benchmark_group("rollout");
    let reach = reach_problem().expect("the reach problem");
    let dt = reach.cfg.planner.dt;
    let steps = (reach.cfg.planner.horizon_s / dt).round() as usize;
    let mut u = vec![0.0; reach.model.input_dim()];
    u[0] = 0.2;
    u[3] = 0.3;
    g.throughput(Throughput::Elements(steps as u64));
    let mut model = reach.model.clone();
    g.bench_function(format!("kinematic_{steps}_steps"), |b| {
        b.iter(|| rollout(&mut model, black_box(&reach.x0), &u, dt, steps))
    });

    let p = manipulation_problem("door").expect("the door problem");
    let dt = p.cfg.planner.dt;
    let steps = (p.cfg.planner.horizon_s / dt).round() as usize;
    let mut u = vec![0.0; p.reduced.input_dim()];
    u[0] = 0.05;
    g.throughput(Throughput::Elements(steps as u64));
    let mut reduced = p.reduced.clone();
    g.bench_function(format!("reduced_door_{steps}_steps"), |b| {
        b.iter(|| rollout(&mut reduced, black_box(&p.x0), &u, dt, steps))
    });
    for shape in [HandShapeKind::Boxes, HandShapeKind::Mesh] {
        let mut cfg = p.cfg.clone();
        cfg.manipulation.hand_shape = shape;
        let mut rapier = RapierManipulation::new(&p.reduced, &cfg).expect("the rapier model");
        g.bench_function(
            format!("rapier_{}_door_{steps}_steps", shape.as_str()),
            |b| b.iter(|| rollout(&mut rapier, black_box(&p.x0), &u, dt, steps)),
        );
    }
    g.finish();
}

fn stages(c: &mut Criterion) {
    // the door task's iteration: 20 rollouts of 67 knots of 10 inputs
    let p = manipulation_problem("door").expect("the door problem");
    let params = &p.cfg.planner;
    let (k, dim) = (params.rollouts, p.reduced.input_dim());
    let steps = (params.horizon_s / params.dt).round() as usize;
    let len = steps * dim;
    let costs: Vec<f64> = (0..k).map(|i| 100.0 + (i as f64 * 7.3) % 40.0).collect();
    let mut weights = vec![0.0; k];
    let eps: Vec<f64> = (0..k * len)
        .map(|i| ((i * 37) % 101) as f64 * 1e-3 - 0.05)
        .collect();
    let (mut seq, mut z) = (vec![0.0; len], vec![0.0; len]);
    let mut g = c.benchmark_group("stages");
    g.bench_function(format!("weights_{k}_rollouts"), |b| {
        b.iter(|| adaptive_weights(black_box(&costs), params.h, &mut weights))
    });
    adaptive_weights(&costs, params.h, &mut weights);
    g.bench_function(format!("momentum_update_{k}x{steps}x{dim}"), |b| {
        b.iter(|| {
            momentum_update(
                &mut seq,
                &mut z,
                black_box(&eps),
                &weights,
                params.alpha,
                params.beta,
            )
        })
    });
    let filters: Vec<SavitzkyGolay> = (0..dim)
        .map(|d| SavitzkyGolay::new(params.filter_window[d], params.filter_order[d], steps))
        .collect();
    let mut out = vec![0.0; len];
    g.bench_function(format!("savitzky_golay_{steps}x{dim}"), |b| {
        b.iter_batched_ref(
            || seq.clone(),
            |seq| {
                for (d, f) in filters.iter().enumerate() {
                    f.apply(|i| seq[i * dim + d], |_| 0.0, &mut |i, v| {
                        out[i * dim + d] = v
                    });
                }
            },
            BatchSize::SmallInput,
        )
    });
    g.finish();
}

criterion_group!(kernels, forward_kinematics, rollouts, stages);
criterion_main!(kernels);
