//! Warm start: moving a sequence to a new start time.

/// Shifts `seq` (N knots of `dim` values, spaced `dt`) forward by `elapsed` seconds: knot i of
/// the result is the old sequence at time (i dt + elapsed), linearly interpolated, holding the
/// last knot past the end. In place, no allocation.
pub fn shift_sequence(seq: &mut [f64], dim: usize, dt: f64, elapsed: f64) {
    if elapsed <= 0.0 || seq.is_empty() {
        return;
    }
    let n = seq.len() / dim;
    let s = elapsed / dt;
    let whole = s.round();
    if (s - whole).abs() < 1e-9 {
        // a whole number of steps (the simulated clock's planning period): move knots
        let k = (whole as usize).min(n - 1);
        seq.copy_within(k * dim.., 0);
        let last = (n - 1 - k) * dim;
        for i in (n - k)..n {
            seq.copy_within(last..last + dim, i * dim);
        }
        return;
    }
    for i in 0..n {
        // reads only knots at or after i: safe to write knot i in place, front to back
        let pos = i as f64 + s;
        let a = (pos.floor() as usize).min(n - 1);
        let b = (a + 1).min(n - 1);
        let f = if a == n - 1 { 0.0 } else { pos - a as f64 };
        for d in 0..dim {
            let va = seq[a * dim + d];
            let vb = seq[b * dim + d];
            seq[i * dim + d] = va + f * (vb - va);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_shift_keeps_the_sequence_aligned_with_time() {
        // u(t) = t on knots 0, 0.1, ..., 0.9
        let mut seq: Vec<f64> = (0..10).map(|i| i as f64 * 0.1).collect();
        shift_sequence(&mut seq, 1, 0.1, 0.25);
        for (i, v) in seq.iter().enumerate().take(7) {
            assert!((v - (i as f64 * 0.1 + 0.25)).abs() < 1e-12, "knot {i}: {v}");
        }
        // past the end: hold the last value
        assert!((seq[9] - 0.9).abs() < 1e-12);
    }

    #[test]
    fn integer_shifts_move_whole_knots_of_every_dimension() {
        let mut seq = vec![0.0, 10.0, 1.0, 11.0, 2.0, 12.0];
        shift_sequence(&mut seq, 2, 0.5, 0.5);
        assert_eq!(seq, vec![1.0, 11.0, 2.0, 12.0, 2.0, 12.0]);
    }

    #[test]
    fn no_elapsed_time_changes_nothing() {
        let mut seq = vec![1.0, 2.0, 3.0];
        shift_sequence(&mut seq, 1, 0.1, 0.0);
        assert_eq!(seq, vec![1.0, 2.0, 3.0]);
    }
}
