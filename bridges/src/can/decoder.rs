//! [`Decoder`]: frames of one channel → messages, with reassembly.

use core::marker::PhantomData;

use super::codec::{CanDecodeError, CanMessage, decode_heartbeat};
use super::frame::CanFrame;
use super::layout::{ID_HEARTBEAT_EMULATOR, ID_HEARTBEAT_RIG, Profile};
use super::unwrap::CounterUnwrapper;

/// What one frame amounted to.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Step<T> {
    /// A complete message (sequence number unwrapped, receipt stamped).
    Message(T),
    /// The first half of a two-frame message, held for its partner.
    Pending,
    /// A heartbeat, with the sender's E-stop bit.
    Heartbeat {
        /// E-stop requested.
        estop: bool,
    },
    /// A half whose partner never came (a different counter arrived); it
    /// is dropped, the new half is held.
    Orphaned,
    /// Rejected.
    Rejected(CanDecodeError),
}

/// Decodes the frames of one channel into `T`s: checks identifier, frame
/// type and length, reassembles two-frame messages only when both halves
/// carry the same counter, unwraps the counter into `seq`, stamps the
/// receipt time and the channel.
///
/// # Real-time
///
/// Real-time safe: fixed-size state, no allocation.
#[derive(Debug, Clone)]
pub struct Decoder<T> {
    profile: Profile,
    channel: u32,
    unwrapper: CounterUnwrapper,
    pending: Option<(usize, u64, T)>,
    _msg: PhantomData<fn() -> T>,
}

impl<T: CanMessage> Decoder<T> {
    /// A decoder for `channel` in `profile`.
    pub fn new(profile: Profile, channel: u32) -> Self {
        let bits = T::layouts(profile)
            .first()
            .map_or(8, |l| l.counter.len as u32);
        Self {
            profile,
            channel,
            unwrapper: CounterUnwrapper::new(bits),
            pending: None,
            _msg: PhantomData,
        }
    }

    /// Forgets held halves and the counter history.
    pub fn reset(&mut self) {
        self.unwrapper.reset();
        self.pending = None;
    }

    /// Decodes one frame received at `now_ns`.
    pub fn push(&mut self, frame: &CanFrame, now_ns: u64) -> Step<T> {
        let id = frame.id;
        if !frame.extended
            && (id == ID_HEARTBEAT_EMULATOR + self.channel || id == ID_HEARTBEAT_RIG + self.channel)
        {
            return match decode_heartbeat(frame.data()) {
                Some((_, estop)) => Step::Heartbeat { estop },
                None => Step::Rejected(CanDecodeError::WrongLength {
                    id,
                    expected: super::layout::HEARTBEAT_LEN,
                    actual: frame.len(),
                }),
            };
        }
        let layouts = T::layouts(self.profile);
        let Some(part) = layouts
            .iter()
            .position(|l| !frame.extended && l.id_base + self.channel == id)
        else {
            return Step::Rejected(CanDecodeError::UnknownId { id });
        };
        let l = &layouts[part];
        if frame.fd != l.fd {
            return Step::Rejected(CanDecodeError::WrongFrameType { id, fd: frame.fd });
        }
        if frame.len() != l.len {
            return Step::Rejected(CanDecodeError::WrongLength {
                id,
                expected: l.len,
                actual: frame.len(),
            });
        }
        let (counter, msg) = match T::decode_part(self.profile, part, frame.data()) {
            Ok(x) => x,
            Err(e) => return Step::Rejected(e),
        };
        if layouts.len() == 1 {
            return Step::Message(self.complete(counter, msg, now_ns));
        }
        match self.pending.take() {
            Some((p, c, held)) if p != part && c == counter => {
                let (first, second) = if p == 0 { (held, msg) } else { (msg, held) };
                Step::Message(self.complete(counter, T::merge(first, second), now_ns))
            }
            Some(_) => {
                self.pending = Some((part, counter, msg));
                Step::Orphaned
            }
            None => {
                self.pending = Some((part, counter, msg));
                Step::Pending
            }
        }
    }

    fn complete(&mut self, counter: u64, mut msg: T, now_ns: u64) -> T {
        let seq = self.unwrapper.unwrap(counter);
        msg.set_receipt(seq, now_ns, self.channel);
        msg
    }
}
