//! [`SampleReceiver`]: validation, sequence classification and silence
//! tracking of received payloads, the shared-memory counterpart of
//! [`FrameReceiver`](crate::FrameReceiver) (which works on byte frames).

use crate::link::{Poll, Received};
use crate::sequence::SequenceTracker;
use crate::stats::LinkStats;

use super::payload::ShmMessage;

/// Receive-side state of an iceoryx2 link end.
///
/// # Real-time
///
/// Every method is real-time safe: no allocation, no blocking, work
/// bounded by `max_samples`.
#[derive(Debug, Clone)]
pub(super) struct SampleReceiver<T> {
    tracker: SequenceTracker,
    stale_after: u64,
    silent: u64,
    stats: LinkStats,
    _msg: core::marker::PhantomData<fn() -> T>,
}

impl<T: ShmMessage> SampleReceiver<T> {
    /// Reports the peer stale after `stale_after_cycles` empty polls (at
    /// least 1).
    pub(super) fn new(stale_after_cycles: u64) -> Self {
        Self {
            tracker: SequenceTracker::new(),
            stale_after: stale_after_cycles.max(1),
            silent: 0,
            stats: LinkStats::default(),
            _msg: core::marker::PhantomData,
        }
    }

    /// Restarts sequence tracking and silence counting; keeps counters.
    pub(super) fn reset(&mut self) {
        self.tracker.reset();
        self.silent = 0;
    }

    /// Validates and classifies one payload; the message when fresh.
    fn accept(&mut self, sample: &T::Sample) -> Option<Received<T>> {
        match T::from_sample(sample) {
            Err(e) => {
                self.stats.rejected.count(e);
                None
            }
            Ok(msg) => {
                let class = self.tracker.observe(msg.seq());
                class.is_fresh().then_some(Received { msg, class })
            }
        }
    }

    /// Pulls payloads from `next` (at most `max_samples`) until one is fresh.
    pub(super) fn poll_from(
        &mut self,
        max_samples: usize,
        mut next: impl FnMut() -> Option<T::Sample>,
    ) -> Poll<T> {
        for _ in 0..max_samples {
            let Some(sample) = next() else { break };
            if let Some(r) = self.accept(&sample) {
                return self.deliver(r);
            }
        }
        self.empty_cycle()
    }

    /// Pulls every pending payload (at most `max_samples`); the newest fresh
    /// one is delivered, the others count as superseded.
    pub(super) fn poll_latest_from(
        &mut self,
        max_samples: usize,
        mut next: impl FnMut() -> Option<T::Sample>,
    ) -> Poll<T> {
        let mut newest = None;
        for _ in 0..max_samples {
            let Some(sample) = next() else { break };
            if let Some(r) = self.accept(&sample) {
                if newest.is_some() {
                    self.stats.superseded += 1;
                }
                newest = Some(r);
            }
        }
        match newest {
            Some(r) => self.deliver(r),
            None => self.empty_cycle(),
        }
    }

    fn deliver(&mut self, r: Received<T>) -> Poll<T> {
        self.stats.received += 1;
        self.silent = 0;
        Poll::Ready(r)
    }

    fn empty_cycle(&mut self) -> Poll<T> {
        self.silent = self.silent.saturating_add(1);
        self.stats.silent_cycles += 1;
        let stale = self.silent >= self.stale_after;
        if stale {
            self.stats.stale_cycles += 1;
        }
        Poll::Empty {
            silent_cycles: self.silent,
            stale,
        }
    }

    /// Receive-side counters (send-side fields zero).
    pub(super) fn stats(&self) -> LinkStats {
        let mut s = self.stats;
        s.set_sequence(self.tracker.counters());
        s
    }
}
