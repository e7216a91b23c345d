//! [`TimingReport`]: serialisable summary of [`crate::CycleStats`] with a
//! readable table as its `Display`.

use std::fmt;

use serde::Serialize;

use crate::histogram::Histogram;

/// Summary of one distribution in ns (`None` fields when no sample).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct DistributionSummary {
    /// Number of samples.
    pub count: u64,
    /// Exact minimum.
    pub min_ns: Option<u64>,
    /// Exact mean.
    pub mean_ns: Option<f64>,
    /// Median (histogram resolution).
    pub p50_ns: Option<u64>,
    /// 99th percentile (histogram resolution).
    pub p99_ns: Option<u64>,
    /// 99.9th percentile (histogram resolution).
    pub p999_ns: Option<u64>,
    /// Exact maximum.
    pub max_ns: Option<u64>,
    /// Samples above the histogram range (still in min/max/mean).
    pub overflow: u64,
}

impl DistributionSummary {
    /// Summarise a histogram.
    ///
    /// # Real-time
    /// O(bins), no allocation.
    pub fn from_histogram(h: &Histogram) -> Self {
        Self {
            count: h.count(),
            min_ns: h.min_ns(),
            mean_ns: h.mean_ns(),
            p50_ns: h.value_at_quantile(0.5),
            p99_ns: h.value_at_quantile(0.99),
            p999_ns: h.value_at_quantile(0.999),
            max_ns: h.max_ns(),
            overflow: h.overflow_count(),
        }
    }
}

/// Timing summary of a loop run.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct TimingReport {
    /// Loop period.
    pub period_ns: u64,
    /// Cycles executed.
    pub cycles: u64,
    /// Cycles that ended after the next deadline.
    pub overruns: u64,
    /// Grid periods skipped because of overruns.
    pub skipped_periods: u64,
    /// Wake-up deviation (wake − deadline).
    pub deviation: DistributionSummary,
    /// Compute time (end − wake).
    pub compute: DistributionSummary,
    /// Percentile resolution: reported p50/p99/p99.9 over-estimate by at most
    /// this percentage.
    pub resolution_pct: f64,
}

fn cell_us(v: Option<u64>) -> String {
    v.map_or_else(|| "-".to_owned(), |ns| format!("{:.1}", ns as f64 / 1e3))
}

fn row(f: &mut fmt::Formatter<'_>, name: &str, d: &DistributionSummary) -> fmt::Result {
    writeln!(
        f,
        "{name:<10} {:>10} {:>10} {:>10} {:>10} {:>10} {:>10}",
        cell_us(d.min_ns),
        d.mean_ns
            .map_or_else(|| "-".to_owned(), |m| format!("{:.1}", m / 1e3)),
        cell_us(d.p50_ns),
        cell_us(d.p99_ns),
        cell_us(d.p999_ns),
        cell_us(d.max_ns),
    )
}

impl fmt::Display for TimingReport {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let hz = 1e9 / self.period_ns.max(1) as f64;
        writeln!(
            f,
            "{} cycles, period {} ns ({hz:.1} Hz), overruns {}, skipped periods {}",
            self.cycles, self.period_ns, self.overruns, self.skipped_periods
        )?;
        writeln!(
            f,
            "{:<10} {:>10} {:>10} {:>10} {:>10} {:>10} {:>10}",
            "[µs]", "min", "mean", "p50", "p99", "p99.9", "max"
        )?;
        row(f, "deviation", &self.deviation)?;
        row(f, "compute", &self.compute)?;
        write!(f, "(percentiles within +{:.2} %)", self.resolution_pct)
    }
}
