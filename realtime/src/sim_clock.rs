//! [`SimClock`]: a deterministic simulated clock for tests and replays.

use std::sync::Arc;
use std::sync::atomic::{AtomicU64, Ordering};

use crate::clock::Clock;

#[derive(Debug, Default)]
struct SimState {
    now_ns: AtomicU64,
    wake_latency_ns: AtomicU64,
    sleeps: AtomicU64,
    spins: AtomicU64,
}

/// A simulated monotonic clock: time only moves when the loop sleeps or spins,
/// or when a test calls [`SimClock::advance_ns`] to inject compute time.
///
/// Clones share one timeline, so a test can hand one clone to a
/// `FixedRateLoop` and keep another to advance time inside the cycle body.
///
/// Sleeping to a deadline sets the time to `max(now, deadline) +
/// wake_latency_ns` (latency 0 by default), so deadlines are met exactly
/// unless a latency is injected; spinning sets the time to `max(now, deadline)`.
#[derive(Debug, Clone, Default)]
pub struct SimClock {
    state: Arc<SimState>,
}

impl SimClock {
    /// A clock at time 0 with no wake latency.
    ///
    /// # Real-time
    /// Not real-time safe (allocates the shared state); call at set-up.
    pub fn new() -> Self {
        Self::default()
    }

    /// A clock starting at `start_ns`.
    ///
    /// # Real-time
    /// Not real-time safe (allocates); call at set-up.
    pub fn starting_at_ns(start_ns: u64) -> Self {
        let clock = Self::new();
        clock.set_ns(start_ns);
        clock
    }

    /// Move simulated time forward by `delta_ns` (e.g. an injected compute).
    ///
    /// # Real-time
    /// Real-time safe (one atomic add).
    pub fn advance_ns(&self, delta_ns: u64) {
        self.state.now_ns.fetch_add(delta_ns, Ordering::AcqRel);
    }

    /// Set the simulated time; it never goes backwards (max with the current).
    ///
    /// # Real-time
    /// Real-time safe.
    pub fn set_ns(&self, t_ns: u64) {
        self.state.now_ns.fetch_max(t_ns, Ordering::AcqRel);
    }

    /// Simulate a late wake-up: every later sleep ends `latency_ns` after its
    /// deadline (spins stay exact).
    ///
    /// # Real-time
    /// Real-time safe.
    pub fn set_wake_latency_ns(&self, latency_ns: u64) {
        self.state
            .wake_latency_ns
            .store(latency_ns, Ordering::Release);
    }

    /// Number of `sleep_until_ns` calls so far.
    ///
    /// # Real-time
    /// Real-time safe.
    pub fn sleep_count(&self) -> u64 {
        self.state.sleeps.load(Ordering::Acquire)
    }

    /// Number of `spin_until_ns` calls so far.
    ///
    /// # Real-time
    /// Real-time safe.
    pub fn spin_count(&self) -> u64 {
        self.state.spins.load(Ordering::Acquire)
    }
}

impl Clock for SimClock {
    /// # Real-time
    /// Real-time safe (atomic load).
    fn now_ns(&self) -> u64 {
        self.state.now_ns.load(Ordering::Acquire)
    }

    /// # Real-time
    /// Real-time safe (atomics only).
    fn sleep_until_ns(&self, deadline_ns: u64) {
        self.state.sleeps.fetch_add(1, Ordering::AcqRel);
        let now = self.now_ns();
        if now < deadline_ns {
            let latency = self.state.wake_latency_ns.load(Ordering::Acquire);
            self.set_ns(deadline_ns.saturating_add(latency));
        }
    }

    /// # Real-time
    /// Real-time safe (atomics only).
    fn spin_until_ns(&self, deadline_ns: u64) {
        self.state.spins.fetch_add(1, Ordering::AcqRel);
        self.set_ns(deadline_ns);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sleeping_advances_time_and_clones_share_it() {
        let clock = SimClock::starting_at_ns(100);
        let other = clock.clone();
        clock.sleep_until_ns(1_000);
        assert_eq!(other.now_ns(), 1_000);
        other.advance_ns(50);
        assert_eq!(clock.now_ns(), 1_050);
        clock.sleep_until_ns(10); // past deadline: no change
        assert_eq!(clock.now_ns(), 1_050);
        clock.set_wake_latency_ns(7);
        clock.sleep_until_ns(2_000);
        assert_eq!(clock.now_ns(), 2_007);
        clock.spin_until_ns(3_000);
        assert_eq!(clock.now_ns(), 3_000);
        assert_eq!((clock.sleep_count(), clock.spin_count()), (3, 1));
    }
}
