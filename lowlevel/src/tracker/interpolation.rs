use pathwise_shared::Plan;

/// Where a query time falls in a plan.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Interpolated {
    /// Before the first knot: the first knot is held.
    BeforeStart,
    /// Within the knots: linear interpolation.
    Within,
    /// Past the last knot: the plan is exhausted (the output holds the last knot).
    PastEnd,
}

/// Writes u(t) into `out[..n_dof]`: hold the first knot before the plan starts, interpolate
/// linearly between knots (paper section III-B), hold the last knot past the end (and say
/// so, so the caller can ramp down). Never allocates.
pub fn interpolate(plan: &Plan, t_ns: i64, out: &mut [f64]) -> Interpolated {
    let n = plan.n_dof as usize;
    let last = plan.n_knots as usize - 1;
    if t_ns <= plan.t0_ns {
        out[..n].copy_from_slice(plan.knot(0));
        return Interpolated::BeforeStart;
    }
    let rel = (t_ns - plan.t0_ns) as f64 / plan.dt_ns as f64;
    let i = rel.floor() as usize;
    if i >= last {
        out[..n].copy_from_slice(plan.knot(last));
        return if i == last && rel == last as f64 {
            Interpolated::Within
        } else {
            Interpolated::PastEnd
        };
    }
    let s = rel - i as f64;
    let (a, b) = (plan.knot(i), plan.knot(i + 1));
    for j in 0..n {
        out[j] = a[j] + s * (b[j] - a[j]);
    }
    Interpolated::Within
}

#[cfg(test)]
mod tests {
    use super::*;

    fn plan() -> Plan {
        let mut p = Plan {
            n_dof: 2,
            n_knots: 3,
            t0_ns: 1_000,
            dt_ns: 100,
            ..Plan::default()
        };
        p.u[0][..2].copy_from_slice(&[0.0, 1.0]);
        p.u[1][..2].copy_from_slice(&[1.0, 1.0]);
        p.u[2][..2].copy_from_slice(&[3.0, -1.0]);
        p
    }

    #[test]
    fn before_the_first_knot_holds_it() {
        let mut out = [9.0; 2];
        assert_eq!(interpolate(&plan(), 0, &mut out), Interpolated::BeforeStart);
        assert_eq!(out, [0.0, 1.0]);
    }

    #[test]
    fn between_knots_is_linear() {
        let mut out = [0.0; 2];
        assert_eq!(interpolate(&plan(), 1_050, &mut out), Interpolated::Within);
        assert_eq!(out, [0.5, 1.0]);
        assert_eq!(interpolate(&plan(), 1_175, &mut out), Interpolated::Within);
        assert!((out[0] - 2.5).abs() < 1e-12 && (out[1] + 0.5).abs() < 1e-12);
        assert_eq!(interpolate(&plan(), 1_100, &mut out), Interpolated::Within);
        assert_eq!(out, [1.0, 1.0]);
    }

    #[test]
    fn at_the_last_knot_is_within_and_past_it_is_exhausted() {
        let mut out = [0.0; 2];
        assert_eq!(interpolate(&plan(), 1_200, &mut out), Interpolated::Within);
        assert_eq!(out, [3.0, -1.0]);
        assert_eq!(interpolate(&plan(), 1_201, &mut out), Interpolated::PastEnd);
        assert_eq!(out, [3.0, -1.0]);
    }

    #[test]
    fn a_single_knot_plan_holds_then_ends() {
        let mut p = plan();
        p.n_knots = 1;
        let mut out = [0.0; 2];
        assert_eq!(interpolate(&p, 1_000, &mut out), Interpolated::BeforeStart);
        assert_eq!(interpolate(&p, 1_001, &mut out), Interpolated::PastEnd);
    }
}
