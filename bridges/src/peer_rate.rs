//! [`PeerRate`]: how many messages per second the peer sends, from the sequence numbers of the
//! fresh messages taken and our own clock.
//!
//! Two loops that should run at one rate may not: a rig started with another `--rate-hz`, a
//! controller configured for another period. The messages carry no rate, but the peer numbers
//! them, +1 per message, so the sequence numbers advanced over our clock's time give the
//! peer's rate whatever its clock. Lost messages do not lower it (the peer still numbered
//! them); our own overruns do not raise it (time, not cycles, is counted); the peer's
//! overruns lower it by the periods it skipped, as they lower what we receive. A peer that
//! restarts its numbering starts the estimate again.
//!
//! ```
//! use catenary_bridges::PeerRate;
//! let mut rate = PeerRate::new();
//! let period_ns = 500_000; // our loop: 2 kHz
//! for cycle in 0..2000u64 {
//!     if cycle % 2 == 0 {
//!         rate.observe(cycle * period_ns, 7 + cycle / 2); // a peer at 1 kHz
//!     }
//! }
//! let per_s = rate.per_second(100_000_000).expect("long enough");
//! assert!((per_s - 1000.0).abs() < 1.0);
//! assert!(PeerRate::mismatch(per_s, 2000.0, PeerRate::DEFAULT_TOLERANCE));
//! ```
//!
//! # Real-time
//!
//! [`PeerRate::observe`] is O(1) and allocation-free.

/// The peer's message rate on our clock (see the module documentation).
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct PeerRate {
    /// (time, sequence number) of the first fresh message since the numbering (re)started.
    first: Option<(u64, u64)>,
    /// (time, sequence number) of the newest fresh message.
    last: Option<(u64, u64)>,
}

impl PeerRate {
    /// Relative difference from our rate above which the peer counts as running at another
    /// rate: 20 %. Rates that differ are usually a factor apart (1 against 2 kHz); a peer at
    /// our rate on a loaded machine loses some per cent of its periods to overruns.
    pub const DEFAULT_TOLERANCE: f64 = 0.2;

    /// An estimate that has seen nothing.
    pub const fn new() -> Self {
        Self {
            first: None,
            last: None,
        }
    }

    /// A fresh message numbered `seq` was taken at `now_ns` on our clock.
    ///
    /// # Real-time
    /// Real-time safe.
    pub fn observe(&mut self, now_ns: u64, seq: u64) {
        match self.last {
            Some((last_ns, last_seq)) if seq > last_seq && now_ns >= last_ns => {
                self.last = Some((now_ns, seq));
            }
            // The first message, or the peer restarted its numbering: start again.
            _ => {
                self.first = Some((now_ns, seq));
                self.last = Some((now_ns, seq));
            }
        }
    }

    /// Messages per second, once the fresh messages span at least `min_span_ns`.
    pub fn per_second(&self, min_span_ns: u64) -> Option<f64> {
        let ((t0, s0), (t1, s1)) = (self.first?, self.last?);
        let span_ns = t1 - t0;
        (span_ns >= min_span_ns.max(1)).then(|| (s1 - s0) as f64 * 1e9 / span_ns as f64)
    }

    /// `true` when `per_second` differs from `rate_hz` by more than `tolerance` (relative).
    pub fn mismatch(per_second: f64, rate_hz: f64, tolerance: f64) -> bool {
        (per_second / rate_hz - 1.0).abs() > tolerance
    }
}

#[cfg(test)]
mod tests {
    use super::PeerRate;

    const PERIOD_NS: u64 = 1_000_000;

    #[test]
    fn equal_rates_agree_despite_losses_and_our_overruns() {
        // The peer numbers one message per period; each of our cycles takes the newest.
        let mut r = PeerRate::new();
        let mut now = 0;
        for cycle in 0..2000u64 {
            // Every fifth of our cycles overran by two periods (time, not cycles, counts).
            now += if cycle % 5 == 0 { 3 } else { 1 } * PERIOD_NS;
            // Every seventh message lost on the way (the peer still numbered it).
            if cycle % 7 != 0 {
                r.observe(now, 100 + now / PERIOD_NS);
            }
        }
        let p = r.per_second(100 * PERIOD_NS).unwrap();
        assert!((p - 1000.0).abs() < 1.0, "{p}");
        assert!(!PeerRate::mismatch(p, 1000.0, PeerRate::DEFAULT_TOLERANCE));
    }

    #[test]
    fn a_faster_peer_and_a_slower_peer_are_told_apart() {
        let mut fast = PeerRate::new();
        let mut slow = PeerRate::new();
        for cycle in 0..1000u64 {
            let now = cycle * PERIOD_NS;
            fast.observe(now, 2 * cycle + 1); // two per cycle, the older superseded
            if cycle % 4 == 0 {
                slow.observe(now, cycle / 4);
            }
        }
        let (f, s) = (
            fast.per_second(100 * PERIOD_NS).unwrap(),
            slow.per_second(100 * PERIOD_NS).unwrap(),
        );
        assert!((f - 2000.0).abs() < 1.0, "{f}");
        assert!((s - 250.0).abs() < 1.0, "{s}");
        let tol = PeerRate::DEFAULT_TOLERANCE;
        assert!(PeerRate::mismatch(f, 1000.0, tol) && PeerRate::mismatch(s, 1000.0, tol));
        assert!(PeerRate::mismatch(790.0, 1000.0, tol));
        assert!(!PeerRate::mismatch(810.0, 1000.0, tol));
        assert!(!PeerRate::mismatch(1190.0, 1000.0, tol));
    }

    #[test]
    fn too_short_a_span_gives_no_estimate_and_a_restart_starts_again() {
        let mut r = PeerRate::new();
        assert_eq!(r.per_second(1), None);
        r.observe(0, 50);
        r.observe(10 * PERIOD_NS, 60);
        assert_eq!(r.per_second(100 * PERIOD_NS), None);
        assert_eq!(r.per_second(10 * PERIOD_NS), Some(1000.0));
        // The peer restarted (numbering from 0): the estimate starts from there.
        r.observe(20 * PERIOD_NS, 0);
        r.observe(220 * PERIOD_NS, 100);
        assert_eq!(r.per_second(100 * PERIOD_NS), Some(500.0));
    }
}
