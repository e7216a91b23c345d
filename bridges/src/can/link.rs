//! [`CanLink`]: a [`Link`] over a [`CanBackend`].

use super::backend::CanBackend;
use super::codec::{CanMessage, encode_heartbeat};
use super::decoder::{Decoder, Step};
use super::frame::CanFrame;
use super::layout::Profile;
use super::stats::CanStats;
use crate::link::{Link, LinkError, Poll, SendError};
use crate::receiver::FrameReceiver;
use crate::stats::LinkStats;
use crate::status::StatusFlags;

/// Most raw frames one `poll` reads (bounds the work per cycle).
pub const MAX_FRAMES_PER_POLL: usize = 256;

/// One end of a CAN link for one pantograph channel: sends `Tx`, receives
/// `Rx`, over backend `B`. Starts closed.
///
/// Received messages get their `seq` from the unwrapped wire counter, their
/// `timestamp_ns` from the receipt (CLOCK_MONOTONIC, the completing frame of
/// a two-frame message) and their `pantograph` from the channel. After a
/// heartbeat with the E-stop bit, every delivered message carries
/// [`StatusFlags::ESTOP`] until the link is reopened.
///
/// # Real-time
///
/// `send`, `poll`, `poll_latest`, `stats`, `can_stats` and `send_heartbeat`
/// are real-time safe; `open` and `close` are set-up time.
#[derive(Debug)]
pub struct CanLink<Tx: CanMessage, Rx: CanMessage, B: CanBackend> {
    backend: B,
    profile: Profile,
    channel: u32,
    from_emulator: bool,
    open: bool,
    sent: u64,
    back_pressure: u64,
    heartbeat_counter: u8,
    estop_latched: bool,
    decoder: Decoder<Rx>,
    receiver: FrameReceiver<Rx>,
    can: CanStats,
    _tx: core::marker::PhantomData<fn(Tx)>,
}

impl<Tx: CanMessage, Rx: CanMessage, B: CanBackend> CanLink<Tx, Rx, B> {
    /// A closed link on `backend` for `channel`. `from_emulator` selects
    /// the heartbeat identifier this end sends.
    pub fn new(
        backend: B,
        profile: Profile,
        channel: u32,
        from_emulator: bool,
        stale_after_cycles: u64,
    ) -> Self {
        Self {
            backend,
            profile,
            channel,
            from_emulator,
            open: false,
            sent: 0,
            back_pressure: 0,
            heartbeat_counter: 0,
            estop_latched: false,
            decoder: Decoder::new(profile, channel),
            receiver: FrameReceiver::new(stale_after_cycles),
            can: CanStats::default(),
            _tx: core::marker::PhantomData,
        }
    }

    /// Pantograph channel.
    pub const fn channel(&self) -> u32 {
        self.channel
    }

    /// Classic or FD.
    pub const fn profile(&self) -> Profile {
        self.profile
    }

    /// CAN-specific counters.
    pub fn can_stats(&self) -> CanStats {
        let mut s = self.can;
        s.bus = self.backend.counters();
        s
    }

    /// Sends a heartbeat frame, with the E-stop bit when `estop`.
    ///
    /// # Errors
    ///
    /// [`SendError::Closed`], or [`SendError::BackPressure`] when the
    /// transmit queue is full.
    pub fn send_heartbeat(&mut self, estop: bool) -> Result<(), SendError> {
        if !self.open {
            return Err(SendError::Closed);
        }
        let f = encode_heartbeat(
            self.from_emulator,
            self.channel,
            self.heartbeat_counter,
            estop,
        );
        self.backend
            .try_send(&f)
            .map_err(|_| SendError::BackPressure)?;
        self.heartbeat_counter = self.heartbeat_counter.wrapping_add(1);
        self.can.frames_sent += 1;
        Ok(())
    }

    /// Pulls raw frames until one completes a message; returns it as a
    /// native wire frame for the [`FrameReceiver`].
    fn next_message(
        backend: &mut B,
        decoder: &mut Decoder<Rx>,
        can: &mut CanStats,
        estop: &mut bool,
    ) -> Option<Rx::Frame> {
        for _ in 0..MAX_FRAMES_PER_POLL {
            let (frame, t) = backend.try_recv()?;
            can.frames_received += 1;
            match decoder.push(&frame, t) {
                Step::Message(mut msg) => {
                    if *estop {
                        msg.add_status(StatusFlags::ESTOP);
                    }
                    let mut out = Rx::ZERO_FRAME;
                    msg.encode_frame(&mut out);
                    return Some(out);
                }
                Step::Pending => {}
                Step::Orphaned => can.orphan_halves += 1,
                Step::Heartbeat { estop: e } => {
                    can.heartbeats += 1;
                    if e {
                        can.estops += 1;
                        *estop = true;
                    }
                }
                Step::Rejected(err) => can.count(err),
            }
        }
        None
    }
}

impl<Tx: CanMessage, Rx: CanMessage, B: CanBackend> Link for CanLink<Tx, Rx, B> {
    type Tx = Tx;
    type Rx = Rx;

    fn open(&mut self) -> Result<(), LinkError> {
        if !self.open {
            self.backend.set_receiving(true);
            self.decoder.reset();
            self.receiver.reset();
            self.estop_latched = false;
            self.open = true;
        }
        Ok(())
    }

    fn close(&mut self) -> Result<(), LinkError> {
        if self.open {
            self.backend.set_receiving(false);
            self.open = false;
        }
        Ok(())
    }

    fn is_open(&self) -> bool {
        self.open
    }

    fn send(&mut self, msg: &Tx) -> Result<(), SendError> {
        if !self.open {
            return Err(SendError::Closed);
        }
        let mut frames = [CanFrame::EMPTY; 2];
        let (n, clipped) = msg.encode_can(self.profile, self.channel, &mut frames);
        if self.backend.tx_free().is_some_and(|free| free < n) {
            self.back_pressure += 1;
            return Err(SendError::BackPressure);
        }
        for (i, f) in frames.iter().take(n).enumerate() {
            if self.backend.try_send(f).is_err() {
                if i == 0 {
                    self.back_pressure += 1;
                    return Err(SendError::BackPressure);
                }
                self.can.partial_sends += 1;
                break;
            }
            self.can.frames_sent += 1;
        }
        if clipped {
            self.can.clipped += 1;
        }
        self.sent += 1;
        Ok(())
    }

    fn poll(&mut self) -> Poll<Rx> {
        if !self.open {
            return Poll::Closed;
        }
        let (b, d, c, e) = (
            &mut self.backend,
            &mut self.decoder,
            &mut self.can,
            &mut self.estop_latched,
        );
        self.receiver
            .poll_from(MAX_FRAMES_PER_POLL, || Self::next_message(b, d, c, e))
    }

    fn poll_latest(&mut self) -> Poll<Rx> {
        if !self.open {
            return Poll::Closed;
        }
        let (b, d, c, e) = (
            &mut self.backend,
            &mut self.decoder,
            &mut self.can,
            &mut self.estop_latched,
        );
        self.receiver
            .poll_latest_from(MAX_FRAMES_PER_POLL, || Self::next_message(b, d, c, e))
    }

    fn stats(&self) -> LinkStats {
        let mut s = self.receiver.stats();
        s.sent = self.sent;
        s.back_pressure = self.back_pressure;
        let c = &self.can;
        s.rejected.wrong_kind += c.unknown_id + c.wrong_frame_type;
        s.rejected.wrong_length += c.wrong_length;
        s.rejected.non_finite += c.non_finite;
        s.rejected.unknown_mode += c.unknown_mode;
        s
    }

    fn peer_problem(&self) -> Option<String> {
        self.backend.peer_problem()
    }
}
