//! Exploration noise. Every rollout's noise comes from its own generator, seeded from
//! (seed, iteration, rollout), so the result does not depend on which thread draws it.

use rand::rngs::SmallRng;
use rand::SeedableRng;
use rand_distr::{Distribution, StandardNormal};

/// The noise source of one rollout in one iteration.
pub struct RolloutNoise {
    rng: SmallRng,
}

impl RolloutNoise {
    /// The generator of rollout `k` in iteration `iteration`.
    pub fn new(seed: u64, iteration: u64, k: u64) -> Self {
        // splitmix-style mixing of the three indices
        let mut x = seed
            ^ iteration.wrapping_mul(0x9E37_79B9_7F4A_7C15)
            ^ k.wrapping_mul(0xC2B2_AE3D_27D4_EB4F);
        x = (x ^ (x >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        x = (x ^ (x >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        Self {
            rng: SmallRng::seed_from_u64(x ^ (x >> 31)),
        }
    }

    /// One standard-normal sample.
    #[inline]
    pub fn normal(&mut self) -> f64 {
        StandardNormal.sample(&mut self.rng)
    }
}
