//! [`LoopConfig`]: period, spin margin, start delay and statistics sizing.

use serde::Serialize;

use crate::error::ConfigError;
use crate::stats::StatsConfig;

/// Configuration of a [`crate::FixedRateLoop`].
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub struct LoopConfig {
    /// Cycle period. Default 1 000 000 ns (1 kHz).
    pub period_ns: u64,
    /// Sleep until `deadline − spin_margin_ns`, then busy-wait the rest.
    /// 0 (default) sleeps all the way and never spins.
    pub spin_margin_ns: u64,
    /// First deadline = time of the first `next_cycle` + this delay.
    /// `None` (default) waits one period.
    pub start_delay_ns: Option<u64>,
    /// Histogram sizing of the loop's [`crate::CycleStats`].
    pub stats: StatsConfig,
}

impl Default for LoopConfig {
    fn default() -> Self {
        Self {
            period_ns: 1_000_000,
            spin_margin_ns: 0,
            start_delay_ns: None,
            stats: StatsConfig::default(),
        }
    }
}

impl LoopConfig {
    /// Default configuration with the given period.
    pub fn with_period_ns(period_ns: u64) -> Self {
        Self {
            period_ns,
            ..Self::default()
        }
    }

    /// Check the ranges (period > 0, spin margin < period).
    pub fn validate(&self) -> Result<(), ConfigError> {
        if self.period_ns == 0 {
            return Err(ConfigError::ZeroPeriod);
        }
        if self.spin_margin_ns >= self.period_ns {
            return Err(ConfigError::SpinMarginTooLarge {
                spin_margin_ns: self.spin_margin_ns,
                period_ns: self.period_ns,
            });
        }
        Ok(())
    }
}
