//! The [`Link`] trait every transport implements, and its cycle-time types.

use crate::sequence::SeqClass;
use crate::stats::LinkStats;
use crate::{RigCommand, RigMeasurement};

/// A message that can travel over a [`Link`]: plain `Copy` data with a
/// sequence number and a timestamp.
pub trait Message: Copy + Send + core::fmt::Debug + 'static {
    /// Sender's sequence number (+1 per message).
    fn seq(&self) -> u64;
    /// Sender's timestamp, nanoseconds.
    fn timestamp_ns(&self) -> u64;
}

/// Why a [`Link::send`] did not hand the message over. Cycle-time error:
/// `Copy`, no allocation.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, thiserror::Error)]
#[non_exhaustive]
pub enum SendError {
    /// The outgoing queue is full (the peer is not reading fast enough);
    /// the message was not sent. Retry next cycle or drop it.
    #[error("outgoing queue full (back-pressure)")]
    BackPressure,
    /// The link is not open (never opened, or closed).
    #[error("link is closed")]
    Closed,
}

/// Set-up-time error of [`Link::open`] / [`Link::close`] and of link
/// constructors. May allocate.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum LinkError {
    /// The configuration is invalid.
    #[error("invalid link configuration: {0}")]
    InvalidConfig(String),
    /// An operating-system call failed.
    #[error("I/O error: {0}")]
    Io(#[from] std::io::Error),
    /// The transport failed in a way of its own.
    #[error("{transport} transport: {message}")]
    Transport {
        /// Transport name, e.g. `"iceoryx2"`.
        transport: &'static str,
        /// What went wrong.
        message: String,
    },
}

/// A message delivered by [`Link::poll`], with its sequence classification
/// (always fresh: `First`, `InOrder` or `Gap`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Received<T> {
    /// The message.
    pub msg: T,
    /// How its sequence number relates to the previous delivered one.
    pub class: SeqClass,
}

/// Outcome of one [`Link::poll`]. Never blocks.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Poll<T> {
    /// A new message.
    Ready(Received<T>),
    /// Nothing new this cycle.
    Empty {
        /// Consecutive polls without a new message, this one included.
        silent_cycles: u64,
        /// `silent_cycles` reached the link's staleness threshold: the peer
        /// is silent (or everything it sent was rejected).
        stale: bool,
    },
    /// The link is not open.
    Closed,
}

impl<T> Poll<T> {
    /// The message, if any.
    pub fn message(self) -> Option<T> {
        match self {
            Self::Ready(r) => Some(r.msg),
            _ => None,
        }
    }

    /// The message with its classification, if any.
    pub fn received(self) -> Option<Received<T>> {
        match self {
            Self::Ready(r) => Some(r),
            _ => None,
        }
    }

    /// `true` when nothing new arrived (open link).
    pub const fn is_empty(&self) -> bool {
        matches!(self, Self::Empty { .. })
    }

    /// `true` when nothing new arrived and the peer is stale.
    pub const fn is_stale(&self) -> bool {
        matches!(self, Self::Empty { stale: true, .. })
    }

    /// `true` when the link is not open.
    pub const fn is_closed(&self) -> bool {
        matches!(self, Self::Closed)
    }
}

/// One end of a bidirectional, message-oriented link: sends `Tx`, receives
/// `Rx`. Implemented by every transport (loopback today; iceoryx2, ROS 2,
/// CAN later) and checked by [`conformance`](crate::conformance).
///
/// Contract, for the receiver: frames that fail decoding are counted as
/// rejected and skipped; duplicates and late (out-of-order) messages are
/// counted and skipped; only fresh messages are delivered, in sequence
/// order. A peer that sends nothing is reported as stale, never waited for.
///
/// # Real-time
///
/// `open`/`close` are set-up-time: they may allocate and block. `send`,
/// `poll`, `poll_latest`, `stats` and `is_open` are cycle-time: they never
/// block and never allocate.
pub trait Link {
    /// Messages sent by this end.
    type Tx: Message;
    /// Messages received by this end.
    type Rx: Message;

    /// Opens the link (idempotent: opening an open link is `Ok`). Discards
    /// anything received while closed and restarts sequence tracking.
    ///
    /// # Errors
    ///
    /// [`LinkError`] when the transport cannot be set up.
    ///
    /// # Real-time
    ///
    /// Set-up time: may allocate and block.
    fn open(&mut self) -> Result<(), LinkError>;

    /// Closes the link (idempotent). Pending messages are discarded.
    ///
    /// # Errors
    ///
    /// [`LinkError`] when the transport cannot be torn down cleanly.
    ///
    /// # Real-time
    ///
    /// Set-up time: may allocate and block.
    fn close(&mut self) -> Result<(), LinkError>;

    /// Whether the link is open.
    ///
    /// # Real-time
    ///
    /// Real-time safe.
    fn is_open(&self) -> bool;

    /// Hands `msg` to the transport.
    ///
    /// # Errors
    ///
    /// [`SendError::BackPressure`] when the outgoing queue is full,
    /// [`SendError::Closed`] when the link is not open.
    ///
    /// # Real-time
    ///
    /// Real-time safe: never blocks, never allocates.
    fn send(&mut self, msg: &Self::Tx) -> Result<(), SendError>;

    /// Returns the next fresh message, or `Empty` when there is none.
    /// Call it once per cycle: each `Empty` counts one silent cycle.
    ///
    /// # Real-time
    ///
    /// Real-time safe: never blocks, never allocates; examines at most a
    /// bounded number of frames (the queue capacity).
    fn poll(&mut self) -> Poll<Self::Rx>;

    /// Like [`poll`](Self::poll), but drains everything pending and returns
    /// only the newest fresh message (the others count as superseded).
    ///
    /// # Real-time
    ///
    /// Real-time safe: never blocks, never allocates; bounded by the queue
    /// capacity.
    fn poll_latest(&mut self) -> Poll<Self::Rx>;

    /// Counters since the link was created.
    ///
    /// # Real-time
    ///
    /// Real-time safe.
    fn stats(&self) -> LinkStats;

    /// What the transport saw of a peer it could not hear from, when it knows (e.g. a client
    /// that connected but failed the socketcand handshake), for the message of a run that
    /// never started; `None` when it saw nothing or cannot tell (the default).
    ///
    /// # Real-time
    ///
    /// Set-up time: may lock and allocate.
    fn peer_problem(&self) -> Option<String> {
        None
    }
}

/// The emulator's end: sends [`RigCommand`], receives [`RigMeasurement`].
/// Blanket-implemented for every such [`Link`].
pub trait EmulatorLink: Link<Tx = RigCommand, Rx = RigMeasurement> {}
impl<L: Link<Tx = RigCommand, Rx = RigMeasurement>> EmulatorLink for L {}

/// The rig's end: sends [`RigMeasurement`], receives [`RigCommand`].
/// Blanket-implemented for every such [`Link`].
pub trait RigLink: Link<Tx = RigMeasurement, Rx = RigCommand> {}
impl<L: Link<Tx = RigMeasurement, Rx = RigCommand>> RigLink for L {}

/// A boxed link is a link (so a program can choose the transport at run time, e.g.
/// `Box<dyn Link<Tx = RigCommand, Rx = RigMeasurement> + Send>`).
impl<L: Link + ?Sized> Link for Box<L> {
    type Tx = L::Tx;
    type Rx = L::Rx;

    fn open(&mut self) -> Result<(), LinkError> {
        (**self).open()
    }

    fn close(&mut self) -> Result<(), LinkError> {
        (**self).close()
    }

    fn is_open(&self) -> bool {
        (**self).is_open()
    }

    fn send(&mut self, msg: &Self::Tx) -> Result<(), SendError> {
        (**self).send(msg)
    }

    fn poll(&mut self) -> Poll<Self::Rx> {
        (**self).poll()
    }

    fn poll_latest(&mut self) -> Poll<Self::Rx> {
        (**self).poll_latest()
    }

    fn stats(&self) -> LinkStats {
        (**self).stats()
    }

    fn peer_problem(&self) -> Option<String> {
        (**self).peer_problem()
    }
}
