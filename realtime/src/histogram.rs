//! [`Histogram`]: a fixed-bin log-linear histogram of nanosecond values
//! (an HdrHistogram-lite).
//!
//! Values below `2^sub_bucket_bits` get one bin each (exact). Above, every
//! power-of-two range `[2^e, 2^(e+1))` is split into `2^sub_bucket_bits`
//! equal bins, so a reported percentile is the upper edge of its bin and
//! over-estimates the true sample by at most `2^-sub_bucket_bits` relative
//! (0.78 % with the default 7 bits). Values above `max_value_ns` are counted
//! in an overflow bin; min, max, count and mean are always exact.

use serde::Serialize;

use crate::error::ConfigError;

/// Smallest accepted [`HistogramConfig::sub_bucket_bits`].
pub const MIN_SUB_BUCKET_BITS: u32 = 1;
/// Largest accepted [`HistogramConfig::sub_bucket_bits`].
pub const MAX_SUB_BUCKET_BITS: u32 = 16;

/// Range and resolution of a [`Histogram`].
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub struct HistogramConfig {
    /// Largest value (ns) resolved into bins; larger ones go to overflow.
    /// Default 1 s.
    pub max_value_ns: u64,
    /// Bins per power of two = `2^sub_bucket_bits`; relative resolution
    /// `2^-sub_bucket_bits`. Default 7 (0.78 %).
    pub sub_bucket_bits: u32,
}

impl Default for HistogramConfig {
    fn default() -> Self {
        Self {
            max_value_ns: 1_000_000_000,
            sub_bucket_bits: 7,
        }
    }
}

impl HistogramConfig {
    /// Relative resolution of reported percentiles (e.g. 0.0078).
    pub fn relative_resolution(&self) -> f64 {
        1.0 / f64::from(1u32 << self.sub_bucket_bits.min(31))
    }
}

/// Fixed-bin histogram; all memory is allocated by [`Histogram::new`].
#[derive(Debug, Clone)]
pub struct Histogram {
    config: HistogramConfig,
    bins: Box<[u64]>,
    overflow: u64,
    count: u64,
    sum: u128,
    min: u64,
    max: u64,
}

impl Histogram {
    /// Allocate the bins for `config`.
    ///
    /// # Real-time
    /// Not real-time safe (allocates); call at configure time.
    pub fn new(config: HistogramConfig) -> Result<Self, ConfigError> {
        let bits = config.sub_bucket_bits;
        if !(MIN_SUB_BUCKET_BITS..=MAX_SUB_BUCKET_BITS).contains(&bits) {
            return Err(ConfigError::SubBucketBits {
                bits,
                min: MIN_SUB_BUCKET_BITS,
                max: MAX_SUB_BUCKET_BITS,
            });
        }
        let min_ns = 1u64 << bits;
        if config.max_value_ns < min_ns {
            return Err(ConfigError::HistogramRange {
                max_value_ns: config.max_value_ns,
                min_ns,
            });
        }
        let n_bins = bin_index(config.max_value_ns, bits) + 1;
        Ok(Self {
            config,
            bins: vec![0; n_bins].into_boxed_slice(),
            overflow: 0,
            count: 0,
            sum: 0,
            min: u64::MAX,
            max: 0,
        })
    }

    /// The configuration this histogram was built with.
    pub fn config(&self) -> &HistogramConfig {
        &self.config
    }

    /// Record one value in ns.
    ///
    /// # Real-time
    /// Real-time safe: O(1), no allocation.
    pub fn record(&mut self, value_ns: u64) {
        self.count += 1;
        self.sum += u128::from(value_ns);
        self.min = self.min.min(value_ns);
        self.max = self.max.max(value_ns);
        if value_ns > self.config.max_value_ns {
            self.overflow += 1;
            return;
        }
        let i = bin_index(value_ns, self.config.sub_bucket_bits);
        if let Some(bin) = self.bins.get_mut(i) {
            *bin += 1;
        }
    }

    /// Forget all samples (keeps the allocation).
    ///
    /// # Real-time
    /// Real-time safe but O(bins); avoid in the cycle.
    pub fn clear(&mut self) {
        self.bins.fill(0);
        self.overflow = 0;
        self.count = 0;
        self.sum = 0;
        self.min = u64::MAX;
        self.max = 0;
    }

    /// Number of recorded samples.
    pub fn count(&self) -> u64 {
        self.count
    }

    /// Samples above `max_value_ns`.
    pub fn overflow_count(&self) -> u64 {
        self.overflow
    }

    /// Exact smallest sample, `None` when empty.
    pub fn min_ns(&self) -> Option<u64> {
        (self.count > 0).then_some(self.min)
    }

    /// Exact largest sample, `None` when empty.
    pub fn max_ns(&self) -> Option<u64> {
        (self.count > 0).then_some(self.max)
    }

    /// Exact mean, `None` when empty.
    pub fn mean_ns(&self) -> Option<f64> {
        (self.count > 0).then(|| self.sum as f64 / self.count as f64)
    }

    /// Value at quantile `q` in `[0, 1]` (0.99 = p99): the upper edge of the
    /// bin holding the `ceil(q·count)`-th smallest sample, clamped to the
    /// exact min/max. `None` when empty.
    ///
    /// # Real-time
    /// O(bins), no allocation; meant for reports, not the cycle.
    pub fn value_at_quantile(&self, q: f64) -> Option<u64> {
        if self.count == 0 {
            return None;
        }
        let q = if q.is_nan() { 1.0 } else { q.clamp(0.0, 1.0) };
        let rank = ((q * self.count as f64).ceil() as u64).clamp(1, self.count);
        let mut cumulative = 0u64;
        for (i, &n) in self.bins.iter().enumerate() {
            cumulative += n;
            if cumulative >= rank {
                let upper = bin_upper_edge(i, self.config.sub_bucket_bits);
                return Some(upper.clamp(self.min, self.max));
            }
        }
        Some(self.max) // rank falls in the overflow bin
    }
}

/// Bin of `value` for `bits` sub-bucket bits (continuous log-linear index).
fn bin_index(value: u64, bits: u32) -> usize {
    let linear = 1u64 << bits;
    if value < linear {
        return value as usize;
    }
    let exponent = 63 - value.leading_zeros();
    let shift = exponent - bits;
    ((u64::from(shift) << bits) + (value >> shift)) as usize
}

/// Largest value mapping to bin `index`.
fn bin_upper_edge(index: usize, bits: u32) -> u64 {
    let index = index as u64;
    let linear = 1u64 << bits;
    if index < linear {
        return index;
    }
    let shift = (index >> bits) - 1;
    let sub = index - (shift << bits);
    ((sub + 1) << shift) - 1
}

#[cfg(test)]
mod tests {
    use super::*;

    fn hist() -> Histogram {
        Histogram::new(HistogramConfig::default()).expect("valid config")
    }

    #[test]
    fn index_is_continuous_and_edges_invert() {
        let bits = 7;
        let mut prev = 0;
        for v in 0..100_000u64 {
            let i = bin_index(v, bits);
            assert!(i == prev || i == prev + 1, "jump at {v}");
            assert!(bin_upper_edge(i, bits) >= v);
            assert!(v as f64 >= bin_upper_edge(i, bits) as f64 * (1.0 - 1.0 / 128.0) - 1.0);
            prev = i;
        }
    }

    #[test]
    fn small_values_are_exact() {
        let mut h = hist();
        for v in 0..100 {
            h.record(v);
        }
        assert_eq!(h.value_at_quantile(0.5), Some(49));
        assert_eq!(h.value_at_quantile(0.99), Some(98));
        assert_eq!(h.value_at_quantile(1.0), Some(99));
        assert_eq!(h.min_ns(), Some(0));
        assert_eq!(h.mean_ns(), Some(49.5));
    }

    #[test]
    fn uniform_percentiles_within_resolution() {
        let mut h = hist();
        for v in 1..=100_000u64 {
            h.record(v * 10); // 10 ns .. 1 ms uniform
        }
        let res = h.config().relative_resolution();
        for (q, exact) in [(0.5, 500_000.0), (0.99, 990_000.0), (0.999, 999_000.0)] {
            let got = h.value_at_quantile(q).expect("non-empty") as f64;
            assert!(
                got >= exact && got <= exact * (1.0 + res),
                "q={q} got {got}"
            );
        }
        assert_eq!(h.max_ns(), Some(1_000_000));
        assert_eq!(h.value_at_quantile(1.0), Some(1_000_000));
    }

    #[test]
    fn bimodal_tail_and_overflow() {
        let mut h = hist();
        for _ in 0..990 {
            h.record(1_000);
        }
        for _ in 0..10 {
            h.record(5_000_000_000); // 5 s, above the range
        }
        assert_eq!(h.overflow_count(), 10);
        assert!(h.value_at_quantile(0.99).expect("non-empty") <= 1_008);
        assert_eq!(h.value_at_quantile(0.999), Some(5_000_000_000));
        h.clear();
        assert_eq!(h.count(), 0);
        assert_eq!(h.value_at_quantile(0.5), None);
    }

    #[test]
    fn rejects_bad_config() {
        let bad_bits = HistogramConfig {
            sub_bucket_bits: 0,
            ..HistogramConfig::default()
        };
        assert!(Histogram::new(bad_bits).is_err());
        let bad_range = HistogramConfig {
            max_value_ns: 10,
            sub_bucket_bits: 7,
        };
        assert!(Histogram::new(bad_range).is_err());
    }
}
