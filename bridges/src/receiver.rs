//! [`FrameReceiver`]: the receive half shared by every transport.

use core::marker::PhantomData;

use crate::link::Message;
use crate::link::{Poll, Received};
use crate::sequence::SequenceTracker;
use crate::stats::LinkStats;
use crate::wire::{DecodeError, Wire};

/// Default staleness threshold: polls without a fresh message before the
/// peer is reported stale.
pub const DEFAULT_STALE_AFTER_CYCLES: u64 = 3;

/// Receive-side logic of a [`Link`](crate::Link), independent of the
/// transport: decodes frames, rejects invalid ones, classifies sequence
/// numbers, discards duplicates and late messages, tracks silence and keeps
/// the receive counters. A transport only supplies frames.
///
/// # Real-time
///
/// Every method is real-time safe: no allocation, no blocking, work bounded
/// by `max_frames`.
#[derive(Debug, Clone)]
pub struct FrameReceiver<T> {
    tracker: SequenceTracker,
    stale_after: u64,
    silent: u64,
    stats: LinkStats,
    _msg: PhantomData<fn() -> T>,
}

impl<T: Message> FrameReceiver<T> {
    /// A receiver that reports the peer stale after `stale_after_cycles`
    /// consecutive empty polls (at least 1).
    pub fn new(stale_after_cycles: u64) -> Self {
        Self {
            tracker: SequenceTracker::new(),
            stale_after: stale_after_cycles.max(1),
            silent: 0,
            stats: LinkStats::default(),
            _msg: PhantomData,
        }
    }

    /// Staleness threshold in cycles.
    pub const fn stale_after_cycles(&self) -> u64 {
        self.stale_after
    }

    /// Restarts sequence tracking and silence counting (on open); keeps
    /// the counters.
    pub fn reset(&mut self) {
        self.tracker.reset();
        self.silent = 0;
    }

    /// Classifies one message a transport has already decoded (its own
    /// format, e.g. a shared-memory payload). Returns the message when it is
    /// fresh; counts and drops it otherwise (rejected, duplicate, late).
    /// Does not count it as received: the `poll*` methods do.
    pub fn accept_decoded(&mut self, decoded: Result<T, DecodeError>) -> Option<Received<T>> {
        match decoded {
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

    /// One cycle's poll over decoded messages: pulls from `next` (at most
    /// `max_messages`) until one is fresh.
    pub fn poll_decoded_from(
        &mut self,
        max_messages: usize,
        mut next: impl FnMut() -> Option<Result<T, DecodeError>>,
    ) -> Poll<T> {
        for _ in 0..max_messages {
            let Some(decoded) = next() else { break };
            if let Some(r) = self.accept_decoded(decoded) {
                return self.deliver(r);
            }
        }
        self.empty_cycle()
    }

    /// One cycle's poll over decoded messages returning the newest fresh
    /// one: pulls from `next` (at most `max_messages`) until it is
    /// exhausted; the older fresh ones count as superseded.
    pub fn poll_latest_decoded_from(
        &mut self,
        max_messages: usize,
        mut next: impl FnMut() -> Option<Result<T, DecodeError>>,
    ) -> Poll<T> {
        let mut newest: Option<Received<T>> = None;
        for _ in 0..max_messages {
            let Some(decoded) = next() else { break };
            if let Some(r) = self.accept_decoded(decoded) {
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

    /// Counts a delivered message and ends the silence.
    fn deliver(&mut self, r: Received<T>) -> Poll<T> {
        self.stats.received += 1;
        self.silent = 0;
        Poll::Ready(r)
    }

    /// Records a cycle without a fresh message.
    pub fn empty_cycle(&mut self) -> Poll<T> {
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

    /// Receive-side counters (the send-side fields are zero).
    pub fn stats(&self) -> LinkStats {
        let mut s = self.stats;
        s.set_sequence(self.tracker.counters());
        s
    }
}

impl<T: Wire> FrameReceiver<T> {
    /// Decodes and classifies one frame (see [`Self::accept_decoded`]).
    pub fn accept(&mut self, bytes: &[u8]) -> Option<Received<T>> {
        self.accept_decoded(T::decode_frame(bytes))
    }

    /// One cycle's poll: pulls frames from `next` (at most `max_frames`)
    /// until one is fresh.
    pub fn poll_from(
        &mut self,
        max_frames: usize,
        mut next: impl FnMut() -> Option<T::Frame>,
    ) -> Poll<T> {
        self.poll_decoded_from(max_frames, || next().map(|f| T::decode_frame(f.as_ref())))
    }

    /// One cycle's poll returning the newest fresh message: pulls frames
    /// from `next` (at most `max_frames`) until it is exhausted.
    pub fn poll_latest_from(
        &mut self,
        max_frames: usize,
        mut next: impl FnMut() -> Option<T::Frame>,
    ) -> Poll<T> {
        self.poll_latest_decoded_from(max_frames, || next().map(|f| T::decode_frame(f.as_ref())))
    }
}
