//! [`CanBackend`]: raw frames in and out, never blocking.

use super::frame::CanFrame;

/// The transmit side is full: try again next cycle.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct TxFull;

/// Counters a backend keeps about its bus (shared by every channel on it).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Hash)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct BusCounters {
    /// Lines of the socketcand protocol that could not be parsed.
    pub malformed_lines: u64,
    /// Frames whose identifier belongs to no channel of this end.
    pub unknown_ids: u64,
    /// Frames dropped because the receiving channel's queue was full.
    pub rx_overruns: u64,
    /// Frames dropped because no peer was connected.
    pub tx_unconnected: u64,
    /// Peers connected so far (socketcand).
    pub connections: u64,
    /// Peers that connected but failed the handshake (socketcand server; not counted in
    /// `connections`).
    pub failed_handshakes: u64,
}

/// A source and sink of raw CAN frames for one channel.
///
/// # Real-time
///
/// `try_send`, `try_recv`, `tx_free` and `counters` must be real-time safe:
/// no blocking, no allocation. `set_receiving` is set-up time.
pub trait CanBackend: Send {
    /// Queues a frame for sending.
    ///
    /// # Errors
    ///
    /// [`TxFull`] when it cannot be queued now.
    fn try_send(&mut self, frame: &CanFrame) -> Result<(), TxFull>;

    /// The next received frame with its receipt time (CLOCK_MONOTONIC, ns).
    fn try_recv(&mut self) -> Option<(CanFrame, u64)>;

    /// Frames that can surely be queued now (`None`: unknown).
    fn tx_free(&self) -> Option<usize>;

    /// Starts (`true`, after discarding what is pending and in flight) or
    /// stops receiving (arriving frames are discarded). May block briefly.
    fn set_receiving(&mut self, on: bool);

    /// Counters of the bus.
    fn counters(&self) -> BusCounters;

    /// What the backend saw of a peer it could not serve (e.g. the last failed handshake);
    /// `None` by default. Set-up time: may lock and allocate.
    fn peer_problem(&self) -> Option<String> {
        None
    }
}

/// CLOCK_MONOTONIC in nanoseconds (Python's `time.monotonic_ns()` on Linux).
///
/// # Real-time
///
/// Real-time safe (a vDSO call).
pub fn monotonic_ns() -> u64 {
    let mut ts = libc::timespec {
        tv_sec: 0,
        tv_nsec: 0,
    };
    // SAFETY: `ts` is a valid, writable timespec.
    unsafe { libc::clock_gettime(libc::CLOCK_MONOTONIC, &mut ts) };
    (ts.tv_sec as u64).saturating_mul(1_000_000_000) + ts.tv_nsec as u64
}
