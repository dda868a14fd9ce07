//! A preallocated, lock-free histogram: the real-time thread records with relaxed atomic
//! increments, a reporter thread reads percentiles. Never allocates after construction.

use std::sync::atomic::{AtomicU64, Ordering};

/// Histogram of non-negative values with a fixed bucket width and an overflow bucket.
pub struct AtomicHistogram {
    bucket_width: f64,
    buckets: Box<[AtomicU64]>,
    count: AtomicU64,
    max_bits: AtomicU64,
}

impl AtomicHistogram {
    /// `n_buckets` buckets of `bucket_width` each; values beyond go to the last bucket (the
    /// maximum is still tracked exactly).
    pub fn new(bucket_width: f64, n_buckets: usize) -> Self {
        assert!(bucket_width > 0.0 && n_buckets > 1);
        Self {
            bucket_width,
            buckets: (0..n_buckets).map(|_| AtomicU64::new(0)).collect(),
            count: AtomicU64::new(0),
            max_bits: AtomicU64::new(0f64.to_bits()),
        }
    }

    /// Records one value (negative values count as zero). Lock-free, allocation-free.
    pub fn record(&self, value: f64) {
        let v = if value.is_finite() {
            value.max(0.0)
        } else {
            0.0
        };
        let i = ((v / self.bucket_width) as usize).min(self.buckets.len() - 1);
        self.buckets[i].fetch_add(1, Ordering::Relaxed);
        self.count.fetch_add(1, Ordering::Relaxed);
        let mut cur = self.max_bits.load(Ordering::Relaxed);
        while v > f64::from_bits(cur) {
            match self.max_bits.compare_exchange_weak(
                cur,
                v.to_bits(),
                Ordering::Relaxed,
                Ordering::Relaxed,
            ) {
                Ok(_) => break,
                Err(actual) => cur = actual,
            }
        }
    }

    /// Number of recorded values.
    pub fn count(&self) -> u64 {
        self.count.load(Ordering::Relaxed)
    }

    /// Largest recorded value.
    pub fn max(&self) -> f64 {
        f64::from_bits(self.max_bits.load(Ordering::Relaxed))
    }

    /// The value below which a fraction `p` (0..=1) of the records lie (bucket upper edge,
    /// never above the maximum). 0 when empty.
    pub fn percentile(&self, p: f64) -> f64 {
        let n = self.count();
        if n == 0 {
            return 0.0;
        }
        let rank = ((p.clamp(0.0, 1.0) * n as f64).ceil() as u64).max(1);
        let mut seen = 0;
        for (i, b) in self.buckets.iter().enumerate() {
            seen += b.load(Ordering::Relaxed);
            if seen >= rank {
                if i + 1 == self.buckets.len() {
                    return self.max();
                }
                return ((i + 1) as f64 * self.bucket_width).min(self.max());
            }
        }
        self.max()
    }

    /// The non-empty bins of `merge` buckets each, as (low edge, high edge, count) in value
    /// order; the overflow bucket ends at the maximum. Allocates: for reports, not the loop.
    pub fn bins(&self, merge: usize) -> Vec<(f64, f64, u64)> {
        let merge = merge.max(1);
        let last = self.buckets.len() - 1;
        let mut out = Vec::new();
        for (k, chunk) in self.buckets.chunks(merge).enumerate() {
            let n: u64 = chunk.iter().map(|b| b.load(Ordering::Relaxed)).sum();
            if n == 0 {
                continue;
            }
            let lo = (k * merge) as f64 * self.bucket_width;
            let hi = if (k + 1) * merge > last {
                self.max().max(lo + self.bucket_width)
            } else {
                ((k + 1) * merge) as f64 * self.bucket_width
            };
            out.push((lo, hi, n));
        }
        out
    }

    /// p50, p99, p99.9 and max.
    pub fn summary(&self) -> [f64; 4] {
        [
            self.percentile(0.5),
            self.percentile(0.99),
            self.percentile(0.999),
            self.max(),
        ]
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bins_merge_buckets_and_count_every_value() {
        let h = AtomicHistogram::new(1.0, 100);
        for v in [0.5, 3.2, 7.9, 12.0, 12.5, 250.0] {
            h.record(v);
        }
        let bins = h.bins(10);
        assert_eq!(
            bins,
            vec![(0.0, 10.0, 3), (10.0, 20.0, 2), (90.0, 250.0, 1)],
            "the last bin holds the overflow and ends at the maximum"
        );
        assert_eq!(bins.iter().map(|b| b.2).sum::<u64>(), h.count());
    }

    #[test]
    fn percentiles_of_a_uniform_ramp() {
        let h = AtomicHistogram::new(1.0, 2000);
        for i in 0..1000 {
            h.record(i as f64 + 0.5);
        }
        assert_eq!(h.count(), 1000);
        assert!((h.percentile(0.5) - 500.0).abs() <= 1.0);
        assert!((h.percentile(0.99) - 990.0).abs() <= 1.0);
        assert_eq!(h.max(), 999.5);
    }

    #[test]
    fn overflow_is_kept_in_the_max() {
        let h = AtomicHistogram::new(1.0, 10);
        h.record(5.0);
        h.record(1e6);
        assert_eq!(h.max(), 1e6);
        assert_eq!(h.percentile(1.0), 1e6);
        assert_eq!(h.percentile(0.0), 6.0);
    }
}
