//! The receive path of an [`Iceoryx2Link`](super::Iceoryx2Link) end, without
//! shared memory: payloads copied out of their samples are validated
//! ([`ShmMessage::from_sample`]) and classified by a [`FrameReceiver`].
//!
//! The link's `poll` and `poll_latest` are these functions over the
//! subscriber's samples; the fuzz test (`bridges/tests/iceoryx2_fuzz.rs`)
//! runs them over arbitrary bit patterns.

use super::payload::ShmMessage;
use crate::link::Poll;
use crate::receiver::FrameReceiver;

/// One cycle's `poll`: pulls payloads from `next` (at most `max_samples`)
/// until one is valid and fresh. Invalid payloads are counted in
/// `receiver`'s `rejected` by cause, duplicate and late ones in its
/// sequence counters.
///
/// # Real-time
///
/// Real-time safe: no allocation, no blocking, at most `max_samples`
/// calls of `next`.
pub fn poll_samples<Rx: ShmMessage>(
    receiver: &mut FrameReceiver<Rx>,
    max_samples: usize,
    mut next: impl FnMut() -> Option<Rx::Sample>,
) -> Poll<Rx> {
    receiver.poll_decoded_from(max_samples, || next().map(|s| Rx::from_sample(&s)))
}

/// One cycle's `poll_latest`: pulls payloads from `next` (at most
/// `max_samples`) until it is exhausted and returns the newest valid and
/// fresh one; older fresh ones count as superseded, invalid ones as in
/// [`poll_samples`].
///
/// # Real-time
///
/// As [`poll_samples`].
pub fn poll_latest_samples<Rx: ShmMessage>(
    receiver: &mut FrameReceiver<Rx>,
    max_samples: usize,
    mut next: impl FnMut() -> Option<Rx::Sample>,
) -> Poll<Rx> {
    receiver.poll_latest_decoded_from(max_samples, || next().map(|s| Rx::from_sample(&s)))
}
