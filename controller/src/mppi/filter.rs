//! Savitzky-Golay smoothing of the optimal sequence (paper section IV-B.2), with the history of
//! the inputs actually applied in front of it, so the filtered sequence neither jumps nor lags
//! at its start.

use nalgebra::DMatrix;

/// A Savitzky-Golay filter for sequences of a fixed length: a least-squares polynomial of
/// `order` over a window of `window` samples around each knot, evaluated at the knot. Before
/// the first knot the window reaches into the applied-input history; near the end it is
/// truncated (an asymmetric fit). Coefficients are computed once, filtering never allocates.
#[derive(Debug, Clone)]
pub struct SavitzkyGolay {
    window: usize,
    order: usize,
    before: usize,
    len: usize,
    /// For knot i: (first sample offset relative to knot 0, coefficients).
    coeffs: Vec<(isize, Vec<f64>)>,
}

impl SavitzkyGolay {
    /// A filter for sequences of `len` knots. `window >= order + 1`.
    pub fn new(window: usize, order: usize, len: usize) -> Self {
        assert!(window > order && len > 0, "window must exceed the order");
        let before = window / 2;
        let after = window - 1 - before;
        let coeffs = (0..len)
            .map(|i| {
                let first = i as isize - before as isize;
                let last = (i + after).min(len - 1) as isize;
                let offsets: Vec<f64> = (first..=last).map(|j| (j - i as isize) as f64).collect();
                (first, Self::fit_at_zero(&offsets, order))
            })
            .collect();
        Self {
            window,
            order,
            before,
            len,
            coeffs,
        }
    }

    /// Weights c_j such that sum_j c_j y_j is the least-squares polynomial fit through
    /// (x_j, y_j) evaluated at x = 0: the first row of (X^T X)^-1 X^T.
    fn fit_at_zero(x: &[f64], order: usize) -> Vec<f64> {
        let p = order.min(x.len() - 1) + 1;
        let vander = DMatrix::from_fn(x.len(), p, |r, c| x[r].powi(c as i32));
        let normal = vander.transpose() * &vander;
        let inv = normal
            .try_inverse()
            .expect("distinct sample offsets give an invertible normal matrix");
        let proj = inv * vander.transpose();
        proj.row(0).iter().copied().collect()
    }

    /// History samples the filter reads before knot 0.
    pub fn history_len(&self) -> usize {
        self.before
    }

    /// Window length.
    pub fn window(&self) -> usize {
        self.window
    }

    /// Polynomial order.
    pub fn order(&self) -> usize {
        self.order
    }

    /// Filters one input dimension. `seq(i)` gives knot i (0..len), `history(m)` the applied
    /// input m steps before knot 0 (m = 1..=history_len). Writes `out[i]` for every knot.
    pub fn apply(
        &self,
        seq: impl Fn(usize) -> f64,
        history: impl Fn(usize) -> f64,
        out: &mut impl FnMut(usize, f64),
    ) {
        for i in 0..self.len {
            let (first, c) = &self.coeffs[i];
            let first = *first;
            // the window's taps before knot 0 (in the history), then those on the sequence:
            // two plain loops instead of a branch per tap, summed in the same order
            let in_history = ((-first).max(0) as usize).min(c.len());
            let mut acc = 0.0;
            for (k, w) in c[..in_history].iter().enumerate() {
                acc += w * history((-(first + k as isize)) as usize);
            }
            let start = (first + in_history as isize) as usize;
            for (k, w) in c[in_history..].iter().enumerate() {
                acc += w * seq(start + k);
            }
            out(i, acc);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn check_polynomial(window: usize, order: usize, coeffs: &[f64]) {
        let len = 67;
        let f = SavitzkyGolay::new(window, order, len);
        let p = |t: f64| {
            coeffs
                .iter()
                .enumerate()
                .map(|(k, c)| c * t.powi(k as i32))
                .sum::<f64>()
        };
        let dt = 0.015;
        let mut out = vec![0.0; len];
        f.apply(
            |i| p(i as f64 * dt),
            |m| p(-(m as f64) * dt),
            &mut |i, v| out[i] = v,
        );
        for (i, v) in out.iter().enumerate() {
            let want = p(i as f64 * dt);
            assert!(
                (v - want).abs() < 1e-9,
                "w{window} o{order} knot {i}: {v} vs {want}"
            );
        }
    }

    #[test]
    fn reproduces_polynomials_up_to_its_order_exactly() {
        check_polynomial(10, 1, &[0.3, -2.0]);
        check_polynomial(50, 3, &[0.1, 0.5, -3.0, 4.0]);
        check_polynomial(50, 3, &[1.0]);
        check_polynomial(7, 2, &[0.0, 1.0, 5.0]);
    }

    #[test]
    fn smooths_noise() {
        let len = 60;
        let f = SavitzkyGolay::new(10, 1, len);
        let noisy = |i: usize| if i.is_multiple_of(2) { 1.0 } else { -1.0 };
        let mut out = vec![0.0; len];
        f.apply(noisy, |m| noisy(1000 - m), &mut |i, v| out[i] = v);
        assert!(out[5..50].iter().all(|v| v.abs() < 0.25), "{out:?}");
    }

    #[test]
    fn uses_the_history_so_the_start_does_not_jump() {
        // applied inputs were 1.0; the new sequence starts at 1.0 too: no step at knot 0
        let f = SavitzkyGolay::new(10, 1, 30);
        let mut first = 0.0;
        f.apply(|_| 1.0, |_| 1.0, &mut |i, v| {
            if i == 0 {
                first = v
            }
        });
        assert!((first - 1.0).abs() < 1e-12);
    }
}
