use pathwise_shared::model::JointLimits;

/// Clamps a velocity reference to the velocity limit and, near a position limit, to the
/// speed from which the joint can still stop before the limit at deceleration `accel`
/// (v_max = sqrt(2 a d), d the distance left). At or beyond a limit, motion further out is
/// refused; motion back inside is allowed.
pub fn clamp_velocity_to_position_limits(v: f64, q: f64, limits: &JointLimits, accel: f64) -> f64 {
    let mut hi = limits.velocity;
    let mut lo = -limits.velocity;
    if limits.upper.is_finite() {
        hi = hi.min((2.0 * accel * (limits.upper - q).max(0.0)).sqrt());
    }
    if limits.lower.is_finite() {
        lo = lo.max(-(2.0 * accel * (q - limits.lower).max(0.0)).sqrt());
    }
    v.clamp(lo, hi)
}

/// Moves `from` towards `to` by at most `max_step`.
pub fn slew(from: f64, to: f64, max_step: f64) -> f64 {
    from + (to - from).clamp(-max_step, max_step)
}

#[cfg(test)]
mod tests {
    use super::*;

    const L: JointLimits = JointLimits {
        lower: -1.0,
        upper: 1.0,
        velocity: 2.0,
        effort: 10.0,
    };

    #[test]
    fn velocity_limit_applies_in_the_middle() {
        assert_eq!(clamp_velocity_to_position_limits(5.0, 0.0, &L, 10.0), 2.0);
        assert_eq!(clamp_velocity_to_position_limits(-5.0, 0.0, &L, 10.0), -2.0);
        assert_eq!(clamp_velocity_to_position_limits(0.3, 0.0, &L, 10.0), 0.3);
    }

    #[test]
    fn slows_down_before_a_position_limit() {
        // 0.05 from the upper limit at 10 rad/s^2: sqrt(2*10*0.05) = 1.0
        let v = clamp_velocity_to_position_limits(2.0, 0.95, &L, 10.0);
        assert!((v - 1.0).abs() < 1e-12);
        // moving away from the limit is not restricted by it
        assert_eq!(
            clamp_velocity_to_position_limits(-2.0, 0.95, &L, 10.0),
            -2.0
        );
    }

    #[test]
    fn refuses_to_go_further_past_a_limit() {
        assert_eq!(clamp_velocity_to_position_limits(1.0, 1.2, &L, 10.0), 0.0);
        assert_eq!(clamp_velocity_to_position_limits(-1.0, -1.2, &L, 10.0), 0.0);
        assert_eq!(clamp_velocity_to_position_limits(-1.0, 1.2, &L, 10.0), -1.0);
    }

    #[test]
    fn slew_limits_the_step() {
        assert_eq!(slew(0.0, 5.0, 1.0), 1.0);
        assert_eq!(slew(0.0, -5.0, 1.0), -1.0);
        assert_eq!(slew(0.0, 0.5, 1.0), 0.5);
    }
}
