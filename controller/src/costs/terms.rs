use crate::kinematic::Frame;
use serde::{Deserialize, Serialize};

/// SE(3) tracking through the log map with separate translation and rotation weights
/// (eq. 25): w_lin |p - p*|^2 + w_ang |log(R*^T R)|^2.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Se3Tracking {
    /// Target frame.
    pub target: Frame,
    /// Translation weight.
    pub w_lin: f64,
    /// Rotation weight.
    pub w_ang: f64,
}

impl Se3Tracking {
    /// Position error (m) and rotation angle error (rad) of `f` to the target.
    #[inline]
    pub fn errors(&self, f: &Frame) -> (f64, f64) {
        let t = &self.target;
        let dp =
            ((f.p[0] - t.p[0]).powi(2) + (f.p[1] - t.p[1]).powi(2) + (f.p[2] - t.p[2]).powi(2))
                .sqrt();
        // trace(R*^T R) is the Frobenius inner product of the two matrices
        let tr: f64 = (0..9).map(|i| t.r[i] * f.r[i]).sum();
        let angle = super::rotation_angle_from_trace(tr);
        (dp, angle)
    }

    /// The cost.
    #[inline]
    pub fn cost(&self, f: &Frame) -> f64 {
        let (dp, angle) = self.errors(f);
        self.w_lin * dp * dp + self.w_ang * angle * angle
    }
}

/// Joint limits (eq. 27): beyond a limit, a constant plus a quadratic in the excess.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct JointLimitCost {
    /// Constant w_j per joint beyond its limit. Reference 1000.
    pub constant: f64,
    /// Quadratic weight w_js. Reference 100.
    pub quadratic: f64,
}

impl Default for JointLimitCost {
    fn default() -> Self {
        Self {
            constant: 1000.0,
            quadratic: 100.0,
        }
    }
}

impl JointLimitCost {
    /// The cost of `q` against `limits` (lower, upper per joint).
    #[inline]
    pub fn cost(&self, q: &[f64], lower: &[f64], upper: &[f64]) -> f64 {
        let mut c = 0.0;
        for i in 0..q.len() {
            if q[i] > upper[i] {
                c += self.constant + self.quadratic * (q[i] - upper[i]).powi(2);
            } else if q[i] < lower[i] {
                c += self.constant + self.quadratic * (lower[i] - q[i]).powi(2);
            }
        }
        c
    }
}

/// Arm reach (eq. 28): beyond r_max from the arm's base, a constant plus a quadratic.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ReachCost {
    /// Largest reach without cost (m). Reference 1.0.
    pub r_max: f64,
    /// Constant. Reference 100.
    pub constant: f64,
    /// Quadratic weight. Reference 10.
    pub quadratic: f64,
}

impl Default for ReachCost {
    fn default() -> Self {
        Self {
            r_max: 1.0,
            constant: 100.0,
            quadratic: 10.0,
        }
    }
}

impl ReachCost {
    /// The cost of the end effector at `ee` with the arm's base at `mount`.
    #[inline]
    pub fn cost(&self, mount: &[f64; 3], ee: &Frame) -> f64 {
        let r2 = (ee.p[0] - mount[0]).powi(2)
            + (ee.p[1] - mount[1]).powi(2)
            + (ee.p[2] - mount[2]).powi(2);
        if r2 > self.r_max * self.r_max {
            self.cost_at(r2.sqrt())
        } else {
            0.0
        }
    }

    /// The cost at a reach `r` (m, the end effector from the arm's base) already known.
    #[inline]
    pub fn cost_at(&self, r: f64) -> f64 {
        if r > self.r_max {
            self.constant + self.quadratic * (r - self.r_max).powi(2)
        } else {
            0.0
        }
    }
}

/// Obstacle / contact indicator (eq. 26): w_gamma when a point is inside any sphere.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, Default)]
#[serde(deny_unknown_fields)]
pub struct ObstacleCost {
    /// Cost while in collision. Reference 10.
    pub weight: f64,
    /// Spheres: centre x, y, z and radius (m).
    pub spheres: Vec<[f64; 4]>,
}

impl ObstacleCost {
    /// gamma(x) w_gamma for a point.
    #[inline]
    pub fn cost(&self, p: &[f64; 3]) -> f64 {
        let hit = self.spheres.iter().any(|s| {
            (p[0] - s[0]).powi(2) + (p[1] - s[1]).powi(2) + (p[2] - s[2]).powi(2) < s[3] * s[3]
        });
        if hit {
            self.weight
        } else {
            0.0
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn rot_z(a: f64) -> Frame {
        Frame::planar(0.0, 0.0, a)
    }

    #[test]
    fn se3_tracking_uses_the_log_map_with_separate_weights() {
        let t = Se3Tracking {
            target: Frame::IDENTITY,
            w_lin: 100.0,
            w_ang: 10.0,
        };
        assert_eq!(t.cost(&Frame::IDENTITY), 0.0);
        let mut f = rot_z(0.3);
        f.p = [0.1, 0.0, 0.0];
        let (dp, angle) = t.errors(&f);
        assert!((dp - 0.1).abs() < 1e-12 && (angle - 0.3).abs() < 1e-9);
        assert!((t.cost(&f) - (100.0 * 0.01 + 10.0 * 0.09)).abs() < 1e-9);
        // a half turn is the largest rotation error
        assert!((t.errors(&rot_z(std::f64::consts::PI)).1 - std::f64::consts::PI).abs() < 1e-6);
    }

    #[test]
    fn joint_limits_cost_a_constant_plus_a_quadratic_beyond_the_limit() {
        let c = JointLimitCost::default();
        let (lo, hi) = ([-1.0, -1.0], [1.0, 1.0]);
        assert_eq!(c.cost(&[0.5, -0.9], &lo, &hi), 0.0);
        assert!((c.cost(&[1.1, 0.0], &lo, &hi) - (1000.0 + 100.0 * 0.01)).abs() < 1e-9);
        assert!((c.cost(&[1.1, -1.2], &lo, &hi) - (2000.0 + 1.0 + 4.0)).abs() < 1e-9);
    }

    #[test]
    fn reach_costs_only_beyond_r_max() {
        let c = ReachCost::default();
        let mut ee = Frame::IDENTITY;
        ee.p = [0.9, 0.0, 0.0];
        assert_eq!(c.cost(&[0.0; 3], &ee), 0.0);
        ee.p = [1.5, 0.0, 0.0];
        assert!((c.cost(&[0.0; 3], &ee) - (100.0 + 10.0 * 0.25)).abs() < 1e-9);
    }

    #[test]
    fn obstacles_cost_their_weight_inside_only() {
        let c = ObstacleCost {
            weight: 10.0,
            spheres: vec![[1.0, 0.0, 0.0, 0.2]],
        };
        assert_eq!(c.cost(&[1.1, 0.0, 0.0]), 10.0);
        assert_eq!(c.cost(&[1.3, 0.0, 0.0]), 0.0);
    }
}
