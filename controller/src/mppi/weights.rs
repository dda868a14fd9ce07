//! Rollout weights with adaptive temperature (eq. 33) and the momentum update (eq. 31-32).

/// w_k = exp(-h (J_k - J_min) / (J_max - J_min)), normalised to sum to one (eq. 33). The
/// normalisation makes the weights invariant to scaling and shifting every J, so h alone sets
/// how greedy the update is. All equal (or a single rollout): uniform weights. Non-finite
/// costs get weight zero.
pub fn adaptive_weights(costs: &[f64], h: f64, weights: &mut [f64]) {
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for &j in costs.iter().filter(|j| j.is_finite()) {
        lo = lo.min(j);
        hi = hi.max(j);
    }
    let range = hi - lo;
    let mut sum = 0.0;
    for (w, &j) in weights.iter_mut().zip(costs) {
        *w = if !j.is_finite() {
            0.0
        } else if range > 0.0 {
            (-h * (j - lo) / range).exp()
        } else {
            1.0
        };
        sum += *w;
    }
    if sum > 0.0 {
        for w in weights.iter_mut() {
            *w /= sum;
        }
    }
}

/// z_i = beta z_i' + sum_k w_k eps_i^k (eq. 31); u_i = u_i' + alpha z_i (eq. 32).
/// `samples` holds the K sampled sequences back to back (K x len), so that the noise of
/// sample k is eps^k = v^k - u' (the projected sample minus the sequence it was drawn around).
/// alpha = 1, beta = 0 is the plain path-integral update (eq. 20).
pub fn momentum_update(
    u: &mut [f64],
    z: &mut [f64],
    samples: &[f64],
    weights: &[f64],
    alpha: f64,
    beta: f64,
) {
    let len = u.len();
    for zi in z.iter_mut() {
        *zi *= beta;
    }
    for (k, &w) in weights.iter().enumerate() {
        if w == 0.0 {
            continue;
        }
        let v = &samples[k * len..(k + 1) * len];
        for ((zi, vi), ui) in z.iter_mut().zip(v).zip(u.iter()) {
            *zi += w * (vi - ui);
        }
    }
    for (ui, zi) in u.iter_mut().zip(z.iter()) {
        *ui += alpha * zi;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn weights_are_invariant_to_scaling_and_shifting_the_costs() {
        let j = [3.0, 1.0, 7.5, 2.0, 1.0];
        let mut a = [0.0; 5];
        let mut b = [0.0; 5];
        adaptive_weights(&j, 10.0, &mut a);
        let scaled: Vec<f64> = j.iter().map(|x| 42.0 * x + 1e3).collect();
        adaptive_weights(&scaled, 10.0, &mut b);
        for (x, y) in a.iter().zip(&b) {
            assert!((x - y).abs() < 1e-12);
        }
        assert!((a.iter().sum::<f64>() - 1.0).abs() < 1e-12);
        assert!(
            a[1] > a[3] && a[3] > a[0] && a[0] > a[2],
            "lower cost, higher weight"
        );
        assert_eq!(a[1], a[4]);
    }

    #[test]
    fn the_best_and_worst_rollouts_differ_by_exp_h() {
        let mut w = [0.0; 2];
        adaptive_weights(&[5.0, 9.0], 10.0, &mut w);
        assert!((w[0] / w[1] - 10f64.exp()).abs() < 1e-6 * 10f64.exp());
    }

    #[test]
    fn equal_costs_give_uniform_weights_and_nan_gets_none() {
        let mut w = [0.0; 3];
        adaptive_weights(&[2.0, 2.0, 2.0], 10.0, &mut w);
        assert!(w.iter().all(|x| (x - 1.0 / 3.0).abs() < 1e-12));
        adaptive_weights(&[1.0, f64::NAN, 2.0], 10.0, &mut w);
        assert_eq!(w[1], 0.0);
        assert!((w[0] + w[2] - 1.0).abs() < 1e-12);
    }

    #[test]
    fn alpha_one_beta_zero_is_the_plain_path_integral_update() {
        let eps = [0.5, -1.0, 2.0, 0.0, 1.0, 1.0]; // K = 3, len = 2
        let w = [0.2, 0.5, 0.3];
        let mut u = [1.0, 1.0];
        let samples: Vec<f64> = eps.iter().map(|e| 1.0 + e).collect();
        let mut z = [123.0, -7.0]; // any previous momentum is forgotten with beta = 0
        momentum_update(&mut u, &mut z, &samples, &w, 1.0, 0.0);
        // eq. 20: u_i = u_i' + sum_k w_k eps_i^k
        let expected = [
            1.0 + 0.2 * 0.5 + 0.5 * 2.0 + 0.3 * 1.0,
            1.0 - 0.2 + 0.0 + 0.3,
        ];
        assert!((u[0] - expected[0]).abs() < 1e-12 && (u[1] - expected[1]).abs() < 1e-12);
    }

    #[test]
    fn momentum_accumulates_with_beta() {
        let mut u = [0.0];
        let mut z = [0.0];
        // the same noise (1.0) around each iteration's sequence
        for _ in 0..2 {
            let sample = [u[0] + 1.0];
            momentum_update(&mut u, &mut z, &sample, &[1.0], 0.1, 0.5);
        }
        // z: 1, then 0.5 + 1 = 1.5; u: 0.1 + 0.15
        assert!((z[0] - 1.5).abs() < 1e-12 && (u[0] - 0.25).abs() < 1e-12);
    }
}
