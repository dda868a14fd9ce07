//! The rotation angle of the SE(3) log map (eq. 25), without a libm call: `acos` was 15% of a
//! kinematic rollout step's time (about 24 ns of 160), called once per stage cost.

/// asin(s) = s + s^3 P(s^2) for s in [0, 0.5]: P is the degree-10 Chebyshev interpolant of
/// (asin(sqrt t) - sqrt t) / t^1.5 on t in [0, 0.25] (fitted in 40-digit arithmetic; error in
/// asin below 5e-16, checked against `f64::acos` by the tests below).
const ASIN_P: [f64; 11] = [
    0.16666666666666974,
    0.07499999999710386,
    0.04464285759988956,
    0.03038191639283177,
    0.022373038681320654,
    0.017336762329145494,
    0.014144877745126044,
    0.010267363197227894,
    0.015521307901302626,
    -0.006966201528383429,
    0.0279872026306644,
];

/// asin(s) for s in [0, 0.5]. P by Estrin's scheme (four multiply-add levels instead of
/// Horner's ten: the chain's latency, not its arithmetic, is what a rollout step waits for),
/// in plain multiply-adds: `mul_add` is a libm call on the baseline x86-64 target the binaries
/// are built for.
#[inline]
fn asin_small(s: f64) -> f64 {
    let c = &ASIN_P;
    let t = s * s;
    let (t2, t4) = (t * t, t * t * t * t);
    let t8 = t4 * t4;
    let b0 = (c[0] + c[1] * t) + (c[2] + c[3] * t) * t2;
    let b1 = (c[4] + c[5] * t) + (c[6] + c[7] * t) * t2;
    let b2 = (c[8] + c[9] * t) + c[10] * t2;
    let p = (b0 + b1 * t4) + b2 * t8;
    s + s * t * p
}

/// acos(x), x clamped to [-1, 1]: pi/2 - asin(x) near zero, 2 asin(sqrt((1 - |x|)/2)) (exact
/// argument, Sterbenz) towards +-1.
#[inline]
pub fn acos_fast(x: f64) -> f64 {
    let x = x.clamp(-1.0, 1.0);
    let a = x.abs();
    if a <= 0.5 {
        let r = asin_small(a);
        std::f64::consts::FRAC_PI_2 - if x < 0.0 { -r } else { r }
    } else {
        let r = 2.0 * asin_small(((1.0 - a) * 0.5).sqrt());
        if x < 0.0 {
            std::f64::consts::PI - r
        } else {
            r
        }
    }
}

/// The angle (rad, in [0, pi]) of a rotation whose matrix has trace `tr`: |log R| =
/// acos((tr - 1) / 2).
#[inline]
pub fn rotation_angle_from_trace(tr: f64) -> f64 {
    acos_fast((tr - 1.0) * 0.5)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn acos_fast_equals_libm_acos_to_a_few_ulp_over_the_whole_range() {
        let n = 2_000_001;
        let mut worst = 0.0f64;
        for i in 0..n {
            let x = -1.0 + 2.0 * i as f64 / (n - 1) as f64;
            worst = worst.max((acos_fast(x) - x.acos()).abs());
        }
        // near +-1 as well, where the angle is small and the cost most sensitive
        for e in 1..=300 {
            let d = 10f64.powf(-(e as f64) / 20.0);
            for x in [1.0 - d, -1.0 + d] {
                worst = worst.max((acos_fast(x) - x.acos()).abs());
            }
        }
        assert!(worst < 2e-15, "worst error {worst:e}");
    }

    #[test]
    fn acos_fast_clamps_and_hits_the_end_points() {
        assert_eq!(acos_fast(1.0), 0.0);
        assert_eq!(acos_fast(1.0 + 1e-12), 0.0);
        assert!((acos_fast(-1.0) - std::f64::consts::PI).abs() < 1e-15);
        assert!((acos_fast(0.0) - std::f64::consts::FRAC_PI_2).abs() < 1e-16);
        assert!((rotation_angle_from_trace(3.0)).abs() < 1e-16);
        assert!((rotation_angle_from_trace(-1.0) - std::f64::consts::PI).abs() < 1e-15);
    }
}
