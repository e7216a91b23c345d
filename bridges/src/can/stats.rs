//! [`CanStats`]: CAN-specific counters of one link end.

use super::backend::BusCounters;
use super::codec::CanDecodeError;

/// CAN-specific counters of one link end (the generic ones are in
/// [`LinkStats`](crate::LinkStats), where the rejections are also counted:
/// unknown ID and wrong frame type as `wrong_kind`, wrong DLC as
/// `wrong_length`, reserved values as `non_finite`, bad modes as
/// `unknown_mode`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Hash)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct CanStats {
    /// Frames received on this channel's identifiers.
    pub frames_received: u64,
    /// Frames sent.
    pub frames_sent: u64,
    /// Frames with an identifier that is not this channel's.
    pub unknown_id: u64,
    /// Frames of the wrong type (classic where FD expected or the reverse).
    pub wrong_frame_type: u64,
    /// Frames whose DLC does not match the layout.
    pub wrong_length: u64,
    /// Frames with a signal at its reserved "not a number" value.
    pub non_finite: u64,
    /// Command frames with an unknown mode.
    pub unknown_mode: u64,
    /// Halves of two-frame messages whose partner (same counter) never came.
    pub orphan_halves: u64,
    /// Messages sent with a value clipped to its signal's range.
    pub clipped: u64,
    /// Sends of which only the first frame was queued (the second was lost
    /// to a full transmit queue).
    pub partial_sends: u64,
    /// Heartbeats received.
    pub heartbeats: u64,
    /// Heartbeats received with the E-stop bit set.
    pub estops: u64,
    /// Counters of the bus this channel is on (shared by all channels).
    pub bus: BusCounters,
}

impl CanStats {
    /// Counts one rejection.
    pub fn count(&mut self, err: CanDecodeError) {
        let slot = match err {
            CanDecodeError::UnknownId { .. } => &mut self.unknown_id,
            CanDecodeError::WrongFrameType { .. } => &mut self.wrong_frame_type,
            CanDecodeError::WrongLength { .. } => &mut self.wrong_length,
            CanDecodeError::NonFinite { .. } => &mut self.non_finite,
            CanDecodeError::UnknownMode { .. } => &mut self.unknown_mode,
        };
        *slot += 1;
    }
}
