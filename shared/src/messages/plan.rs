use super::{Header, MAX_DOF, MAX_KNOTS};
use iceoryx2::prelude::ZeroCopySend;

/// An optimal input sequence: joint velocity references at evenly spaced knots.
///
/// Knot `i` is meant for clock time `t0_ns + i * dt_ns`. The tracker interpolates linearly
/// between knots (paper, section III-B).
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, ZeroCopySend)]
#[type_name("pathwise::Plan::v2")]
pub struct Plan {
    /// Producer, sequence number and the time the plan was published.
    pub header: Header,
    /// Sequence number of the state the plan was computed from (0 for scripted plans).
    pub state_seq: u64,
    /// Clock time of the first knot (ns).
    pub t0_ns: i64,
    /// Time between knots (ns), positive.
    pub dt_ns: i64,
    /// Number of valid knots, 1..=MAX_KNOTS.
    pub n_knots: u32,
    /// Number of joints per knot.
    pub n_dof: u32,
    /// Clock time (ns) by which the producer says its next plan will be out; 0 when it does
    /// not say (scripted plans, the realtime clock). On the simulated clock the bridge holds
    /// the clock at this time until the next plan comes, so a slow planner is slow in
    /// simulated time too.
    pub next_plan_ns: i64,
    /// Velocity reference per knot and joint.
    pub u: [[f64; MAX_DOF]; MAX_KNOTS],
}

impl Default for Plan {
    fn default() -> Self {
        Self {
            header: Header::default(),
            state_seq: 0,
            t0_ns: 0,
            dt_ns: 0,
            n_knots: 0,
            n_dof: 0,
            next_plan_ns: 0,
            u: [[0.0; MAX_DOF]; MAX_KNOTS],
        }
    }
}

/// What a receiver accepts of a plan.
#[derive(Debug, Clone, Copy)]
pub struct PlanLimits {
    /// Joints the receiver drives; `n_dof` must equal it.
    pub n_dof: usize,
    /// Largest accepted distance between the plan's time base and now, either way (ns).
    pub time_tolerance_ns: i64,
    /// Largest |u| accepted before clamping, as a multiple of the joint's velocity limit;
    /// anything beyond is treated as corrupt, not as a request to clamp.
    pub velocity_sanity_factor: f64,
}

/// Why a plan was rejected. Small and Copy so the real-time loop can count it.
#[derive(Debug, Clone, Copy, PartialEq, Eq, thiserror::Error)]
pub enum PlanRejection {
    /// `n_dof` differs from the receiver's joint count.
    #[error("plan has {got} joints, the robot has {expected}")]
    WrongDimension {
        /// Joints in the plan.
        got: u32,
        /// Joints of the receiving robot.
        expected: u32,
    },
    /// `n_knots` is zero or above [`MAX_KNOTS`].
    #[error("plan has {0} knots, allowed 1..={MAX_KNOTS}")]
    BadKnotCount(u32),
    /// `dt_ns` is not positive or longer than one second.
    #[error("plan knot spacing {0} ns is outside (0, 1e9]")]
    BadTimeStep(i64),
    /// A value is NaN or infinite.
    #[error("plan value at knot {knot}, joint {joint} is not finite")]
    NonFinite {
        /// Knot index.
        knot: u32,
        /// Joint index.
        joint: u32,
    },
    /// A value is absurdly large compared to the joint's velocity limit.
    #[error("plan value at knot {knot}, joint {joint} exceeds the sanity bound")]
    Absurd {
        /// Knot index.
        knot: u32,
        /// Joint index.
        joint: u32,
    },
    /// The time base is further from now than the tolerance.
    #[error("plan time base is {offset_ns} ns from now, beyond the tolerance")]
    TimeBase {
        /// t0 minus now (ns); positive is in the future.
        offset_ns: i64,
    },
    /// Same producer, sequence number not newer than the last accepted one.
    #[error("plan sequence {got} is not newer than {last}")]
    OutOfOrder {
        /// Received sequence number.
        got: u64,
        /// Last accepted sequence number.
        last: u64,
    },
    /// The plan comes from a planner instance that has since been replaced.
    #[error("plan is from a retired planner instance")]
    RetiredProducer,
}

impl Plan {
    /// Knot `i` as a slice of the valid joints.
    pub fn knot(&self, i: usize) -> &[f64] {
        &self.u[i][..self.n_dof as usize]
    }

    /// Clock time just past the last knot.
    pub fn end_ns(&self) -> i64 {
        self.t0_ns + (self.n_knots as i64 - 1).max(0) * self.dt_ns
    }

    /// Checks dimensions, finiteness, magnitude and time base; does not look at sequence
    /// numbers (see the tracker's plan gate for those). `velocity_limits` has one entry per
    /// joint. Never allocates.
    pub fn validate(
        &self,
        limits: &PlanLimits,
        velocity_limits: &[f64],
        now_ns: i64,
    ) -> Result<(), PlanRejection> {
        if self.n_dof as usize != limits.n_dof || self.n_dof as usize > MAX_DOF {
            return Err(PlanRejection::WrongDimension {
                got: self.n_dof,
                expected: limits.n_dof as u32,
            });
        }
        if self.n_knots == 0 || self.n_knots as usize > MAX_KNOTS {
            return Err(PlanRejection::BadKnotCount(self.n_knots));
        }
        if self.dt_ns <= 0 || self.dt_ns > 1_000_000_000 {
            return Err(PlanRejection::BadTimeStep(self.dt_ns));
        }
        for k in 0..self.n_knots as usize {
            for (j, (&v, &vmax)) in self.knot(k).iter().zip(velocity_limits).enumerate() {
                if !v.is_finite() {
                    return Err(PlanRejection::NonFinite {
                        knot: k as u32,
                        joint: j as u32,
                    });
                }
                if v.abs() > vmax * limits.velocity_sanity_factor {
                    return Err(PlanRejection::Absurd {
                        knot: k as u32,
                        joint: j as u32,
                    });
                }
            }
        }
        let offset_ns = self.t0_ns - now_ns;
        if offset_ns.abs() > limits.time_tolerance_ns {
            return Err(PlanRejection::TimeBase { offset_ns });
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn plan() -> Plan {
        let mut p = Plan {
            n_dof: 2,
            n_knots: 3,
            dt_ns: 10_000_000,
            t0_ns: 1_000_000_000,
            ..Plan::default()
        };
        p.u[1][0] = 0.5;
        p
    }

    const LIMITS: PlanLimits = PlanLimits {
        n_dof: 2,
        time_tolerance_ns: 500_000_000,
        velocity_sanity_factor: 4.0,
    };

    #[test]
    fn accepts_a_good_plan() {
        assert_eq!(plan().validate(&LIMITS, &[1.0, 1.0], 1_000_000_000), Ok(()));
    }

    #[test]
    fn rejects_nan_inf_dimension_time_and_absurd_values() {
        let mut p = plan();
        p.u[2][1] = f64::NAN;
        assert_eq!(
            p.validate(&LIMITS, &[1.0, 1.0], 1_000_000_000),
            Err(PlanRejection::NonFinite { knot: 2, joint: 1 })
        );
        let mut p = plan();
        p.u[0][0] = f64::INFINITY;
        assert!(matches!(
            p.validate(&LIMITS, &[1.0, 1.0], 1_000_000_000),
            Err(PlanRejection::NonFinite { .. })
        ));
        let mut p = plan();
        p.n_dof = 3;
        assert!(matches!(
            p.validate(&LIMITS, &[1.0, 1.0], 1_000_000_000),
            Err(PlanRejection::WrongDimension { got: 3, .. })
        ));
        let mut p = plan();
        p.n_knots = 0;
        assert!(p.validate(&LIMITS, &[1.0, 1.0], 0).is_err());
        let p = plan();
        assert!(matches!(
            p.validate(&LIMITS, &[1.0, 1.0], 10_000_000_000),
            Err(PlanRejection::TimeBase { .. })
        ));
        let mut p = plan();
        p.u[0][1] = 100.0;
        assert!(matches!(
            p.validate(&LIMITS, &[1.0, 1.0], 1_000_000_000),
            Err(PlanRejection::Absurd { .. })
        ));
        let mut p = plan();
        p.dt_ns = 0;
        assert!(matches!(
            p.validate(&LIMITS, &[1.0, 1.0], 1_000_000_000),
            Err(PlanRejection::BadTimeStep(0))
        ));
    }
}
