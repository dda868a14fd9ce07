//! Statistics over seeds: mean and standard deviation, and series resampled onto a common
//! time grid so runs of different seeds can be averaged point by point.

/// Mean and (sample) standard deviation of the finite values; (NaN, NaN) when there are none.
pub fn mean_std(values: &[f64]) -> (f64, f64) {
    let v: Vec<f64> = values.iter().copied().filter(|x| x.is_finite()).collect();
    if v.is_empty() {
        return (f64::NAN, f64::NAN);
    }
    let m = v.iter().sum::<f64>() / v.len() as f64;
    if v.len() < 2 {
        return (m, 0.0);
    }
    let var = v.iter().map(|x| (x - m).powi(2)).sum::<f64>() / (v.len() - 1) as f64;
    (m, var.sqrt())
}

/// Median of the finite values (NaN when there are none).
pub fn median(values: &[f64]) -> f64 {
    let mut v: Vec<f64> = values.iter().copied().filter(|x| x.is_finite()).collect();
    if v.is_empty() {
        return f64::NAN;
    }
    v.sort_by(f64::total_cmp);
    let n = v.len();
    if n % 2 == 1 {
        v[n / 2]
    } else {
        0.5 * (v[n / 2 - 1] + v[n / 2])
    }
}

/// How long after its last point a series still counts (s): a run that ended (its task
/// done) leaves the mean instead of holding its last value.
pub const HOLD_S: f64 = 0.5;

/// The value of the step series `points` (time order) at each grid time: the newest point
/// at or before it; NaN before the first and more than [`HOLD_S`] after the last.
pub fn sample_at(points: &[(f64, f64)], grid: &[f64]) -> Vec<f64> {
    let mut out = Vec::with_capacity(grid.len());
    let mut i = 0;
    let end = points
        .last()
        .map(|p| p.0 + HOLD_S)
        .unwrap_or(f64::NEG_INFINITY);
    for &t in grid {
        while i < points.len() && points[i].0 <= t {
            i += 1;
        }
        out.push(if i == 0 || t > end {
            f64::NAN
        } else {
            points[i - 1].1
        });
    }
    out
}

/// A series of (x, y) points.
pub type Line = Vec<(f64, f64)>;
/// A band of (x, low, high).
pub type Band = Vec<(f64, f64, f64)>;

/// Mean line and mean +- one standard deviation band of several runs' series on `grid`.
pub fn mean_band(runs: &[Line], grid: &[f64]) -> (Line, Band) {
    let sampled: Vec<Vec<f64>> = runs.iter().map(|r| sample_at(r, grid)).collect();
    let mut line = Vec::new();
    let mut band = Vec::new();
    for (k, &t) in grid.iter().enumerate() {
        let at: Vec<f64> = sampled.iter().map(|s| s[k]).collect();
        let (m, s) = mean_std(&at);
        if m.is_finite() {
            line.push((t, m));
            band.push((t, m - s, m + s));
        }
    }
    (line, band)
}

/// `n` + 1 evenly spaced times from 0 to `end`.
pub fn grid(end: f64, n: usize) -> Vec<f64> {
    (0..=n).map(|k| end * k as f64 / n as f64).collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn mean_std_and_median_of_known_values() {
        let (m, s) = mean_std(&[1.0, 2.0, 3.0, f64::NAN]);
        assert_eq!(m, 2.0);
        assert!((s - 1.0).abs() < 1e-12);
        assert_eq!(median(&[5.0, 1.0, 3.0]), 3.0);
        assert_eq!(median(&[4.0, 1.0, 3.0, 2.0]), 2.5);
        assert!(mean_std(&[]).0.is_nan());
    }

    #[test]
    fn a_step_series_is_sampled_at_its_newest_point() {
        let p = [(0.5, 1.0), (1.0, 2.0), (2.0, 3.0)];
        let v = sample_at(&p, &[0.0, 0.5, 0.9, 1.5, 2.4, 3.0]);
        assert!(v[0].is_nan());
        assert_eq!(&v[1..5], &[1.0, 1.0, 2.0, 3.0]);
        assert!(v[5].is_nan(), "the run ended at 2 s");
        let (line, band) = mean_band(&[p.to_vec(), vec![(0.0, 3.0), (1.0, 3.0)]], &[0.0, 1.0]);
        assert_eq!(line, vec![(0.0, 3.0), (1.0, 2.5)]);
        assert!(band[1].1 < 2.5 && band[1].2 > 2.5);
    }
}
