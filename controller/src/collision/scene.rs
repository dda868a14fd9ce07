//! The obstacles as the planner sees them: the newest published poses, each predicted over
//! the horizon at its published velocity (constant velocity).

use crate::manipulation::geometry::{add, dot, norm, scale, sub, V3};
use crate::manipulation::OrientedBox;
use pathwise_shared::config::{ObstacleShapeKind, MAX_OBSTACLES};
use pathwise_shared::ObstacleStates;

/// One obstacle at the time its pose was published.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PlannedObstacle {
    /// Its shape.
    pub shape: ObstacleShapeKind,
    /// Half extents ([`pathwise_shared::ObstacleState::half_extents`]).
    pub half: V3,
    /// Centre when published (m).
    pub centre: V3,
    /// Velocity of the centre (m/s).
    pub velocity: V3,
    /// A box's axes (columns of a row-major rotation about z).
    pub axes: [f64; 9],
}

impl PlannedObstacle {
    /// The centre `t` seconds after its pose was published.
    #[inline]
    pub fn centre_at(&self, t: f64) -> V3 {
        add(self.centre, scale(self.velocity, t))
    }

    /// The centre at the time in `[t, t + sweep_s]` when it is nearest point `p`: the
    /// obstacle taken as everywhere its velocity carries it over the next `sweep_s` seconds
    /// (what it sweeps is a capsule along its velocity), seen from `p`.
    #[inline]
    pub fn centre_nearest(&self, t: f64, p: V3, sweep_s: f64) -> V3 {
        let c = self.centre_at(t);
        let vv = dot(self.velocity, self.velocity);
        if sweep_s <= 0.0 || vv < 1e-12 {
            return c;
        }
        let s = (dot(sub(p, c), self.velocity) / vv).clamp(0.0, sweep_s);
        add(c, scale(self.velocity, s))
    }

    /// The radius of a sphere about its centre that holds it.
    #[inline]
    pub fn bounding_radius(&self) -> f64 {
        match self.shape {
            ObstacleShapeKind::Box => norm(self.half),
            ObstacleShapeKind::Sphere => self.half[0],
            ObstacleShapeKind::Capsule => self.half[2],
        }
    }

    /// The radius of an upright cylinder about its centre that holds it.
    #[inline]
    pub fn horizontal_radius(&self) -> f64 {
        match self.shape {
            ObstacleShapeKind::Box => self.half[0].hypot(self.half[1]),
            ObstacleShapeKind::Sphere | ObstacleShapeKind::Capsule => self.half[0],
        }
    }

    /// A box obstacle as an oriented box centred at `centre`.
    #[inline]
    pub fn oriented_box(&self, centre: V3) -> OrientedBox {
        OrientedBox {
            centre,
            axes: self.axes,
            half: self.half,
        }
    }
}

/// The planner's scene: at most [`MAX_OBSTACLES`] obstacles, copied in place (no
/// allocation) from the newest [`ObstacleStates`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PlannedScene {
    obstacles: [PlannedObstacle; MAX_OBSTACLES],
    n: usize,
    /// Seconds from the obstacles' time stamp to the start of the plan.
    pub lead_s: f64,
    /// Margin added to every obstacle while its state is stale (m): how far it could have
    /// come since it was last seen ([`PlannedScene::age_past`]).
    pub unknown_margin_m: f64,
}

impl Default for PlannedScene {
    fn default() -> Self {
        Self {
            obstacles: [PlannedObstacle {
                shape: ObstacleShapeKind::Sphere,
                half: [0.0; 3],
                centre: [0.0; 3],
                velocity: [0.0; 3],
                axes: [1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0],
            }; MAX_OBSTACLES],
            n: 0,
            lead_s: 0.0,
            unknown_margin_m: 0.0,
        }
    }
}

impl PlannedScene {
    /// Takes the obstacles of `m` (already [`ObstacleStates::check`]ed) for a plan that
    /// starts at `t_plan` (s on the stack's clock).
    pub fn update(&mut self, m: &ObstacleStates, t_plan: f64) {
        self.n = 0;
        for o in m.valid() {
            let Some(shape) = ObstacleShapeKind::from_code(o.shape) else {
                continue;
            };
            let (s, c) = o.yaw.sin_cos();
            self.obstacles[self.n] = PlannedObstacle {
                shape,
                half: o.half_extents,
                centre: o.position,
                velocity: o.velocity,
                axes: [c, -s, 0.0, s, c, 0.0, 0.0, 0.0, 1.0],
            };
            self.n += 1;
        }
        self.lead_s = (t_plan - m.header.stamp_ns as f64 * 1e-9).max(0.0);
        self.unknown_margin_m = 0.0;
    }

    /// Marks the state stale once it is older than `max_age_s`: every obstacle's margin grows
    /// by `growth_mps` per second past that age, while its prediction carries on from the last
    /// state. Returns whether it is stale.
    pub fn age_past(&mut self, max_age_s: f64, growth_mps: f64) -> bool {
        let past = self.lead_s - max_age_s;
        self.unknown_margin_m = growth_mps * past.max(0.0);
        past > 0.0
    }

    /// No obstacles.
    pub fn clear(&mut self) {
        self.n = 0;
        self.unknown_margin_m = 0.0;
    }

    /// The obstacles.
    pub fn obstacles(&self) -> &[PlannedObstacle] {
        &self.obstacles[..self.n]
    }
}
