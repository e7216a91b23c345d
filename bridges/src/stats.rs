//! [`LinkStats`]: counters every link reports.

use crate::sequence::SeqCounters;
use crate::wire::DecodeError;

/// Frames rejected by the decoder, by reason.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Hash)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct RejectCounts {
    /// [`DecodeError::WrongLength`].
    pub wrong_length: u64,
    /// [`DecodeError::BadCrc`].
    pub bad_crc: u64,
    /// [`DecodeError::BadVersion`].
    pub bad_version: u64,
    /// [`DecodeError::WrongKind`].
    pub wrong_kind: u64,
    /// [`DecodeError::NonFinite`].
    pub non_finite: u64,
    /// [`DecodeError::UnknownMode`].
    pub unknown_mode: u64,
}

impl RejectCounts {
    /// Counts one rejection.
    ///
    /// # Real-time
    ///
    /// Real-time safe.
    pub fn count(&mut self, err: DecodeError) {
        let slot = match err {
            DecodeError::WrongLength { .. } => &mut self.wrong_length,
            DecodeError::BadCrc { .. } => &mut self.bad_crc,
            DecodeError::BadVersion { .. } => &mut self.bad_version,
            DecodeError::WrongKind { .. } => &mut self.wrong_kind,
            DecodeError::NonFinite { .. } => &mut self.non_finite,
            DecodeError::UnknownMode { .. } => &mut self.unknown_mode,
        };
        *slot += 1;
    }

    /// All rejections.
    pub const fn total(&self) -> u64 {
        self.wrong_length
            + self.bad_crc
            + self.bad_version
            + self.wrong_kind
            + self.non_finite
            + self.unknown_mode
    }
}

/// Counters of one link end since it was created. Sender-side counters
/// describe what this end sent; receiver-side counters what it received.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Hash)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct LinkStats {
    /// Messages accepted by [`Link::send`](crate::Link::send).
    pub sent: u64,
    /// Sends refused with [`SendError::BackPressure`](crate::SendError).
    pub back_pressure: u64,
    /// Fresh messages delivered by `poll` / `poll_latest`.
    pub received: u64,
    /// Fresh messages skipped by `poll_latest` because a newer one was
    /// pending.
    pub superseded: u64,
    /// Frames rejected by the decoder, by reason.
    pub rejected: RejectCounts,
    /// Duplicate messages received and discarded.
    pub duplicates: u64,
    /// Late (reordered) messages received and discarded.
    pub out_of_order: u64,
    /// Sequence gaps seen (events).
    pub gaps: u64,
    /// Messages the peer sent that never arrived, inferred from sequence
    /// gaps net of late arrivals (rejected frames are included).
    pub dropped: u64,
    /// Polls that found nothing new.
    pub silent_cycles: u64,
    /// Polls that found nothing new while the peer was stale.
    pub stale_cycles: u64,
}

impl LinkStats {
    /// Copies the sequence-tracker counters into these stats.
    pub fn set_sequence(&mut self, c: SeqCounters) {
        self.duplicates = c.duplicates;
        self.out_of_order = c.out_of_order;
        self.gaps = c.gaps;
        self.dropped = c.lost;
    }
}
