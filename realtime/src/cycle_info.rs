//! [`CycleInfo`]: what the loop tells the body about the current cycle.

use serde::Serialize;

/// Timing of one executed cycle, handed to the cycle body.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub struct CycleInfo {
    /// Executed-cycle counter since the loop started: 0, 1, 2, …
    pub index: u64,
    /// Grid slot: `deadline_ns = start_ns + period_index · period_ns`.
    /// Equals `index + total_skipped`.
    pub period_index: u64,
    /// Absolute deadline of this cycle.
    pub deadline_ns: u64,
    /// Time the loop woke up (≥ `deadline_ns`).
    pub wake_ns: u64,
    /// `wake_ns − deadline_ns`.
    pub deviation_ns: u64,
    /// Periods skipped right before this cycle (after an overrun).
    pub skipped: u64,
    /// Periods skipped since the loop started.
    pub total_skipped: u64,
}
