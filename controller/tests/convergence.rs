//! The solver where the answer is known: a linear system with quadratic cost approaches the
//! LQR solution; a double integrator reaches its goal in closed loop; the plan does not depend
//! on the thread count.

use pathwise_controller::model::{Cost, Dynamics};
use pathwise_controller::mppi::{Mppi, MppiParams};

/// x' = x + dt u, per dimension (a bank of integrators); state [x; dim].
#[derive(Clone)]
struct Integrators(usize);
impl Dynamics for Integrators {
    type State = Vec<f64>;
    fn input_dim(&self) -> usize {
        self.0
    }
    fn step(&mut self, x: &mut Vec<f64>, u: &[f64], dt: f64) {
        for (x, u) in x.iter_mut().zip(u) {
            *x += dt * u;
        }
    }
}

/// Sum of q x^2 + r u^2 per step.
struct Quadratic {
    q: f64,
    r: f64,
}
impl Cost<Vec<f64>> for Quadratic {
    fn stage(&self, x: &Vec<f64>, u: &[f64], _i: usize) -> f64 {
        x.iter().map(|x| self.q * x * x).sum::<f64>()
            + u.iter().map(|u| self.r * u * u).sum::<f64>()
    }
}

fn params(nu: usize, rollouts: usize, steps: usize, threads: usize) -> MppiParams {
    MppiParams {
        rollouts,
        dt: 0.05,
        horizon_s: 0.05 * steps as f64,
        h: 10.0,
        cached_fraction: 0.3,
        alpha: 1.0,
        beta: 0.0,
        input_cost_weight: 0.0,
        sigma: vec![0.25; nu],
        input_min: vec![-10.0; nu],
        input_max: vec![10.0; nu],
        filter_window: vec![0; nu],
        filter_order: vec![0; nu],
        threads,
        pin_threads: false,
        seed: 7,
        iteration_budget_ms: 0.0,
        max_rollouts: rollouts,
    }
}

/// Finite-horizon discrete LQR for x' = x + dt u with stage cost q x'^2 + r u^2 (the state
/// after the step is penalised): the optimal open-loop inputs from x0.
fn lqr_inputs(x0: f64, q: f64, r: f64, dt: f64, n: usize) -> Vec<f64> {
    // value V_i(x) = p_i x^2, p_N = 0; u_i = -k_i x_i
    let mut p = 0.0;
    let mut k = vec![0.0; n];
    for i in (0..n).rev() {
        // min_u (q + p) (x + dt u)^2 + r u^2
        let s = q + p;
        k[i] = s * dt / (r + s * dt * dt);
        p = s * (1.0 - k[i] * dt).powi(2) + r * k[i] * k[i];
    }
    let mut x = x0;
    k.iter()
        .map(|ki| {
            let u = -ki * x;
            x += dt * u;
            u
        })
        .collect()
}

#[test]
fn the_mean_input_approaches_the_lqr_solution() {
    let (q, r, n) = (1.0, 0.1, 20);
    let cost = Quadratic { q, r };
    let mut mppi = Mppi::new(params(1, 400, n, 2), || Integrators(1));
    let x0 = vec![1.0];
    for _ in 0..300 {
        mppi.iterate(&x0, 0.0, &cost);
    }
    let lqr = lqr_inputs(1.0, q, r, 0.05, n);
    let sol = mppi.solution();
    let err: f64 = sol
        .iter()
        .zip(&lqr)
        .map(|(a, b)| (a - b).powi(2))
        .sum::<f64>()
        .sqrt();
    let norm: f64 = lqr.iter().map(|b| b * b).sum::<f64>().sqrt();
    assert!(
        err / norm < 0.05,
        "relative error {}: {sol:?} vs {lqr:?}",
        err / norm
    );
    assert!(
        (sol[0] - lqr[0]).abs() < 0.05 * lqr[0].abs(),
        "{} vs {}",
        sol[0],
        lqr[0]
    );
}

/// Double integrator: state (p, v); input acceleration.
#[derive(Clone)]
struct DoubleIntegrator;
impl Dynamics for DoubleIntegrator {
    type State = [f64; 2];
    fn input_dim(&self) -> usize {
        1
    }
    fn step(&mut self, x: &mut [f64; 2], u: &[f64], dt: f64) {
        x[1] += dt * u[0];
        x[0] += dt * x[1];
    }
}

struct Goal(f64);
impl Cost<[f64; 2]> for Goal {
    fn stage(&self, x: &[f64; 2], u: &[f64], _i: usize) -> f64 {
        10.0 * (x[0] - self.0).powi(2) + x[1] * x[1] + 0.01 * u[0] * u[0]
    }
}

#[test]
fn a_double_integrator_reaches_its_goal_in_closed_loop() {
    let mut p = params(1, 100, 30, 2);
    p.alpha = 0.5;
    p.beta = 0.5;
    p.filter_window = vec![10];
    p.filter_order = vec![2];
    p.input_min = vec![-2.0];
    p.input_max = vec![2.0];
    let mut mppi = Mppi::new(p, || DoubleIntegrator);
    let mut x = [0.0, 0.0];
    let mut plant = DoubleIntegrator;
    let dt = 0.05;
    for step in 0..200 {
        let t = step as f64 * dt;
        mppi.iterate(&x, t, &Goal(1.0));
        let u = mppi.solution()[0];
        plant.step(&mut x, &[u], dt);
    }
    assert!((x[0] - 1.0).abs() < 0.02, "position {}", x[0]);
    assert!(x[1].abs() < 0.05, "velocity {}", x[1]);
}

#[test]
fn the_same_seed_gives_the_same_plan_whatever_the_thread_count() {
    let cost = Quadratic { q: 1.0, r: 0.1 };
    let run = |threads: usize| {
        let mut mppi = Mppi::new(params(3, 37, 15, threads), || Integrators(3));
        let mut x = vec![1.0, -0.5, 0.2];
        for i in 0..20 {
            mppi.iterate(&x, i as f64 * 0.05, &cost);
            x[0] += 0.05 * mppi.solution()[0];
        }
        mppi.solution().to_vec()
    };
    let one = run(1);
    assert_eq!(one, run(2));
    assert_eq!(one, run(3));
}
