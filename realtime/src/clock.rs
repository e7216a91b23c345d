//! The [`Clock`] trait: a monotonic nanosecond timeline that can sleep and spin.

/// A monotonic time source in nanoseconds that can wait for absolute deadlines.
///
/// The loop is generic over its clock (`FixedRateLoop<C: Clock>`), so calls are
/// statically dispatched. Methods take `&self`: a clock is a cheap handle, and
/// a simulated clock can be shared with a test that injects compute time.
pub trait Clock {
    /// Current time in ns on the clock's monotonic timeline.
    ///
    /// # Real-time
    /// Real-time safe in both provided clocks (vDSO read / atomic load).
    fn now_ns(&self) -> u64;

    /// Block until `now_ns() >= deadline_ns` (or shortly after), sleeping.
    ///
    /// Returns immediately when the deadline has passed. An implementation may
    /// return early only in exceptional cases (e.g. an OS error); callers that
    /// need a hard guarantee follow up with [`Clock::spin_until_ns`].
    ///
    /// # Real-time
    /// Real-time safe: a single absolute sleep, no allocation.
    fn sleep_until_ns(&self, deadline_ns: u64);

    /// Busy-wait until `now_ns() >= deadline_ns`.
    ///
    /// The default polls [`Clock::now_ns`] with a CPU spin hint; a simulated
    /// clock overrides it to jump time forward.
    ///
    /// # Real-time
    /// Real-time safe; burns the CPU for the wait.
    fn spin_until_ns(&self, deadline_ns: u64) {
        while self.now_ns() < deadline_ns {
            core::hint::spin_loop();
        }
    }
}
