//! [`CycleStats`]: wake-up deviation and compute-time statistics of a loop.

use serde::Serialize;

use crate::error::ConfigError;
use crate::histogram::{Histogram, HistogramConfig};
use crate::report::{DistributionSummary, TimingReport};

/// Sizing of the two histograms kept by [`CycleStats`].
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize)]
pub struct StatsConfig {
    /// Histogram of the wake-up deviation (wake − deadline).
    pub deviation: HistogramConfig,
    /// Histogram of the compute time (end − wake).
    pub compute: HistogramConfig,
}

/// Timing statistics of a fixed-rate loop, pre-allocated at configure time.
///
/// * deviation: `wake_ns − deadline_ns` of each cycle;
/// * compute: `end_ns − wake_ns` of each cycle;
/// * overruns: cycles that ended after the next deadline;
/// * skipped periods: grid slots skipped because of overruns.
#[derive(Debug, Clone)]
pub struct CycleStats {
    period_ns: u64,
    deviation: Histogram,
    compute: Histogram,
    overruns: u64,
    skipped_periods: u64,
}

impl CycleStats {
    /// Allocate statistics for a loop of period `period_ns`.
    ///
    /// # Real-time
    /// Not real-time safe (allocates the histograms); call at configure time.
    pub fn new(period_ns: u64, config: &StatsConfig) -> Result<Self, ConfigError> {
        if period_ns == 0 {
            return Err(ConfigError::ZeroPeriod);
        }
        Ok(Self {
            period_ns,
            deviation: Histogram::new(config.deviation)?,
            compute: Histogram::new(config.compute)?,
            overruns: 0,
            skipped_periods: 0,
        })
    }

    /// Record the wake-up deviation of one cycle.
    ///
    /// # Real-time
    /// Real-time safe: O(1), no allocation.
    pub fn record_deviation_ns(&mut self, deviation_ns: u64) {
        self.deviation.record(deviation_ns);
    }

    /// Record the compute time of one cycle.
    ///
    /// # Real-time
    /// Real-time safe: O(1), no allocation.
    pub fn record_compute_ns(&mut self, compute_ns: u64) {
        self.compute.record(compute_ns);
    }

    /// Record one overrun that made the loop skip `skipped_periods` slots.
    ///
    /// # Real-time
    /// Real-time safe.
    pub fn record_overrun(&mut self, skipped_periods: u64) {
        self.overruns += 1;
        self.skipped_periods += skipped_periods;
    }

    /// Forget all samples (keeps the allocation).
    ///
    /// # Real-time
    /// O(bins), no allocation; avoid in the cycle.
    pub fn clear(&mut self) {
        self.deviation.clear();
        self.compute.clear();
        self.overruns = 0;
        self.skipped_periods = 0;
    }

    /// Loop period these statistics refer to.
    pub fn period_ns(&self) -> u64 {
        self.period_ns
    }

    /// Deviation histogram.
    pub fn deviation(&self) -> &Histogram {
        &self.deviation
    }

    /// Compute-time histogram.
    pub fn compute(&self) -> &Histogram {
        &self.compute
    }

    /// Cycles whose compute ended after the next deadline.
    pub fn overruns(&self) -> u64 {
        self.overruns
    }

    /// Total grid periods skipped because of overruns.
    pub fn skipped_periods(&self) -> u64 {
        self.skipped_periods
    }

    /// Cycles executed (deviation samples).
    pub fn cycles(&self) -> u64 {
        self.deviation.count()
    }

    /// Summarise into a serialisable [`TimingReport`].
    ///
    /// # Real-time
    /// O(bins), no allocation, but meant for after the run.
    pub fn report(&self) -> TimingReport {
        TimingReport {
            period_ns: self.period_ns,
            cycles: self.cycles(),
            overruns: self.overruns,
            skipped_periods: self.skipped_periods,
            deviation: DistributionSummary::from_histogram(&self.deviation),
            compute: DistributionSummary::from_histogram(&self.compute),
            resolution_pct: 100.0 * self.deviation.config().relative_resolution(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn known_distribution_and_counters() {
        let mut s = CycleStats::new(1_000_000, &StatsConfig::default()).expect("valid");
        // deviation: 1..=1000 µs step 1 µs; compute: constant 250 µs
        for k in 1..=1000u64 {
            s.record_deviation_ns(k * 1_000);
            s.record_compute_ns(250_000);
        }
        s.record_overrun(3);
        s.record_overrun(1);
        let r = s.report();
        assert_eq!(r.cycles, 1000);
        assert_eq!((r.overruns, r.skipped_periods), (2, 4));
        let tol = 1.0 + r.resolution_pct / 100.0;
        let p50 = r.deviation.p50_ns.expect("non-empty") as f64;
        assert!((500_000.0..=500_000.0 * tol).contains(&p50), "{p50}");
        let p99 = r.deviation.p99_ns.expect("non-empty") as f64;
        assert!((990_000.0..=990_000.0 * tol).contains(&p99), "{p99}");
        let p999 = r.deviation.p999_ns.expect("non-empty") as f64;
        assert!((999_000.0..=999_000.0 * tol).contains(&p999), "{p999}");
        assert_eq!(r.deviation.max_ns, Some(1_000_000));
        assert_eq!(r.deviation.mean_ns, Some(500_500.0));
        assert_eq!(r.compute.p50_ns, Some(250_000));
        assert_eq!(r.compute.max_ns, Some(250_000));
        s.clear();
        assert_eq!(s.cycles(), 0);
    }

    #[test]
    fn zero_period_rejected() {
        assert!(CycleStats::new(0, &StatsConfig::default()).is_err());
    }
}
