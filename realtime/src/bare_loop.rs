//! [`bare_sleep_loop`] and [`bare_loop`]: a reference loop with no work, to compare the
//! [`crate::FixedRateLoop`] against the bare OS sleep jitter in the same run.

use crate::clock::Clock;
use crate::error::ConfigError;
use crate::loop_config::LoopConfig;
use crate::stats::CycleStats;

/// Sleep on an absolute `period_ns` grid for `cycles` cycles and nothing else,
/// recording the same statistics as the loop (compute ≈ the cost of a clock
/// read). Starts one period after the call; overruns skip like the loop.
///
/// # Real-time
/// Allocates its statistics before the first cycle; the cycles themselves
/// are real-time safe.
pub fn bare_sleep_loop<C: Clock>(
    clock: &C,
    period_ns: u64,
    cycles: u64,
) -> Result<CycleStats, ConfigError> {
    bare_loop(clock, &LoopConfig::with_period_ns(period_ns), cycles)
}

/// [`bare_sleep_loop`] waiting as a [`crate::FixedRateLoop`] with `config` waits: sleep
/// until `deadline − spin_margin_ns`, then spin to the deadline (so that a spinning loop is
/// compared with a bare loop that spins the same). The statistics are sized by
/// `config.stats`; the start delay is one period.
///
/// # Errors
/// [`ConfigError`] for an invalid `config` ([`LoopConfig::validate`]).
///
/// # Real-time
/// As [`bare_sleep_loop`].
pub fn bare_loop<C: Clock>(
    clock: &C,
    config: &LoopConfig,
    cycles: u64,
) -> Result<CycleStats, ConfigError> {
    config.validate()?;
    let period_ns = config.period_ns;
    let margin = config.spin_margin_ns;
    let mut stats = CycleStats::new(period_ns, &config.stats)?;
    let start = clock.now_ns().saturating_add(period_ns);
    let mut slot = 0u64;
    for _ in 0..cycles {
        let deadline = start.saturating_add(slot.saturating_mul(period_ns));
        clock.sleep_until_ns(deadline.saturating_sub(margin));
        let mut wake = clock.now_ns();
        if wake < deadline {
            // Spin margin, or a sleep that returned early.
            clock.spin_until_ns(deadline);
            wake = clock.now_ns();
        }
        stats.record_deviation_ns(wake.saturating_sub(deadline));
        let end = clock.now_ns();
        stats.record_compute_ns(end.saturating_sub(wake));
        let next = slot + 1;
        if end > start.saturating_add(next.saturating_mul(period_ns)) {
            let first_future = (end - start).div_ceil(period_ns);
            stats.record_overrun(first_future - next);
            slot = first_future;
        } else {
            slot = next;
        }
    }
    Ok(stats)
}
