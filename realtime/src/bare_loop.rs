//! [`bare_sleep_loop`]: a reference loop with no work, to compare the
//! [`crate::FixedRateLoop`] against the bare OS sleep jitter in the same run.

use crate::clock::Clock;
use crate::error::ConfigError;
use crate::stats::{CycleStats, StatsConfig};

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
    let mut stats = CycleStats::new(period_ns, &StatsConfig::default())?;
    let start = clock.now_ns().saturating_add(period_ns);
    let mut slot = 0u64;
    for _ in 0..cycles {
        let deadline = start.saturating_add(slot.saturating_mul(period_ns));
        clock.sleep_until_ns(deadline);
        let wake = clock.now_ns();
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
