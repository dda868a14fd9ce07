use pathwise_shared::messages::{PlanLimits, PlanRejection};
use pathwise_shared::Plan;

/// Number of retired planner instances remembered.
const RETIRED: usize = 8;

/// Admits plans into the tracker: validation (dimensions, finiteness, magnitude, time base)
/// and sequence checks (no duplicate, no out-of-order plan, nothing from a planner instance
/// that has since been replaced). Holds the plan in use. Never allocates.
pub struct PlanGate {
    limits: PlanLimits,
    current: Plan,
    has_plan: bool,
    last_producer: u64,
    last_seq: u64,
    retired: [u64; RETIRED],
    retired_next: usize,
    rejected: u64,
    last_rejection: Option<PlanRejection>,
}

impl PlanGate {
    /// A gate for plans of `limits.n_dof` joints.
    pub fn new(limits: PlanLimits) -> Self {
        Self {
            limits,
            current: Plan::default(),
            has_plan: false,
            last_producer: 0,
            last_seq: 0,
            retired: [0; RETIRED],
            retired_next: 0,
            rejected: 0,
            last_rejection: None,
        }
    }

    /// Offers a received plan; on success it becomes the plan in use.
    pub fn offer(
        &mut self,
        plan: &Plan,
        velocity_limits: &[f64],
        now_ns: i64,
    ) -> Result<(), PlanRejection> {
        let verdict = self.check(plan, velocity_limits, now_ns);
        match verdict {
            Ok(()) => {
                if plan.header.producer_id != self.last_producer && self.last_producer != 0 {
                    self.retired[self.retired_next] = self.last_producer;
                    self.retired_next = (self.retired_next + 1) % RETIRED;
                }
                self.last_producer = plan.header.producer_id;
                self.last_seq = plan.header.seq;
                self.current = *plan;
                self.has_plan = true;
            }
            Err(e) => {
                self.rejected += 1;
                self.last_rejection = Some(e);
            }
        }
        verdict
    }

    fn check(
        &self,
        plan: &Plan,
        velocity_limits: &[f64],
        now_ns: i64,
    ) -> Result<(), PlanRejection> {
        let producer = plan.header.producer_id;
        if producer == 0 || self.retired.contains(&producer) {
            return Err(PlanRejection::RetiredProducer);
        }
        if producer == self.last_producer && plan.header.seq <= self.last_seq {
            return Err(PlanRejection::OutOfOrder {
                got: plan.header.seq,
                last: self.last_seq,
            });
        }
        plan.validate(&self.limits, velocity_limits, now_ns)
    }

    /// The plan in use, if any was accepted.
    pub fn current(&self) -> Option<&Plan> {
        self.has_plan.then_some(&self.current)
    }

    /// Plans rejected so far.
    pub fn rejected(&self) -> u64 {
        self.rejected
    }

    /// Takes the reason of the latest rejection (for once-per-burst logging).
    pub fn take_last_rejection(&mut self) -> Option<PlanRejection> {
        self.last_rejection.take()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use pathwise_shared::Header;

    const LIMITS: PlanLimits = PlanLimits {
        n_dof: 1,
        time_tolerance_ns: 1_000_000_000,
        velocity_sanity_factor: 4.0,
    };

    fn plan(producer: u64, seq: u64) -> Plan {
        Plan {
            header: Header::new(seq, producer, 0),
            n_dof: 1,
            n_knots: 2,
            dt_ns: 1_000_000,
            ..Plan::default()
        }
    }

    #[test]
    fn duplicates_and_out_of_order_plans_are_rejected() {
        let mut g = PlanGate::new(LIMITS);
        assert!(g.offer(&plan(7, 1), &[1.0], 0).is_ok());
        assert!(g.offer(&plan(7, 2), &[1.0], 0).is_ok());
        assert_eq!(
            g.offer(&plan(7, 2), &[1.0], 0),
            Err(PlanRejection::OutOfOrder { got: 2, last: 2 })
        );
        assert!(g.offer(&plan(7, 1), &[1.0], 0).is_err());
        assert_eq!(g.rejected(), 2);
        assert_eq!(g.current().unwrap().header.seq, 2);
    }

    #[test]
    fn a_new_planner_instance_retires_the_old_one() {
        let mut g = PlanGate::new(LIMITS);
        assert!(g.offer(&plan(7, 50), &[1.0], 0).is_ok());
        // restarted planner starts again at seq 1: accepted, it is a new producer
        assert!(g.offer(&plan(9, 1), &[1.0], 0).is_ok());
        // a late plan of the old instance is refused
        assert_eq!(
            g.offer(&plan(7, 51), &[1.0], 0),
            Err(PlanRejection::RetiredProducer)
        );
        assert_eq!(g.current().unwrap().header.producer_id, 9);
    }

    #[test]
    fn invalid_plans_never_become_current() {
        let mut g = PlanGate::new(LIMITS);
        let mut p = plan(3, 1);
        p.u[1][0] = f64::NAN;
        assert!(g.offer(&p, &[1.0], 0).is_err());
        assert!(g.current().is_none());
    }
}
