//! Error types shared by the loop, statistics and telemetry modules.

use thiserror::Error;

/// A configuration value is out of its accepted range.
///
/// Returned at configure time (never from inside the cycle).
#[derive(Debug, Clone, PartialEq, Eq, Error)]
pub enum ConfigError {
    /// The loop period must be at least 1 ns.
    #[error("period_ns must be > 0")]
    ZeroPeriod,
    /// The spin margin must be shorter than the period.
    #[error("spin_margin_ns ({spin_margin_ns}) must be < period_ns ({period_ns})")]
    SpinMarginTooLarge {
        /// Configured spin margin.
        spin_margin_ns: u64,
        /// Configured period.
        period_ns: u64,
    },
    /// Histogram sub-bucket bits out of range.
    #[error("sub_bucket_bits ({bits}) must be within {min}..={max}")]
    SubBucketBits {
        /// Configured value.
        bits: u32,
        /// Smallest accepted value.
        min: u32,
        /// Largest accepted value.
        max: u32,
    },
    /// Histogram range too small for its resolution.
    #[error("max_value_ns ({max_value_ns}) must be >= 2^sub_bucket_bits ({min_ns})")]
    HistogramRange {
        /// Configured upper bound.
        max_value_ns: u64,
        /// Smallest accepted upper bound.
        min_ns: u64,
    },
    /// A telemetry queue needs room for at least one sample.
    #[error("telemetry capacity must be > 0")]
    ZeroCapacity,
}

/// Failure of the telemetry recorder thread.
#[derive(Debug, Error)]
pub enum TelemetryError {
    /// The OS refused to create the recorder thread.
    #[error("cannot spawn the recorder thread: {0}")]
    Spawn(#[source] std::io::Error),
    /// The user sink panicked inside the recorder thread.
    #[error("the recorder thread panicked")]
    RecorderPanicked,
}
