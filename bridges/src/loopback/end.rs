//! [`LoopbackEnd`]: one end of a loopback pair.

use std::sync::Arc;

use crossbeam_queue::ArrayQueue;

use super::fault::{FaultCounts, FaultSpec, Injector};
use crate::link::{Link, LinkError, Poll, SendError};
use crate::receiver::FrameReceiver;
use crate::stats::LinkStats;
use crate::wire::Wire;

/// One end of a loopback pair (see [`pair`](super::pair)): sends `Tx`,
/// receives `Rx`. Starts closed.
///
/// # Real-time
///
/// `send`, `poll`, `poll_latest`, `stats`, `injected` and `pending` are
/// real-time safe; `open`, `close` and `set_faults` are set-up time.
#[derive(Debug)]
pub struct LoopbackEnd<Tx: Wire, Rx: Wire> {
    tx: Arc<ArrayQueue<Tx::Frame>>,
    rx: Arc<ArrayQueue<Rx::Frame>>,
    open: bool,
    sent: u64,
    back_pressure: u64,
    injector: Injector<Tx>,
    receiver: FrameReceiver<Rx>,
}

impl<Tx: Wire, Rx: Wire> LoopbackEnd<Tx, Rx> {
    pub(super) fn new(
        tx: Arc<ArrayQueue<Tx::Frame>>,
        rx: Arc<ArrayQueue<Rx::Frame>>,
        faults: FaultSpec,
        seed: u64,
        stale_after_cycles: u64,
    ) -> Self {
        Self {
            tx,
            rx,
            open: false,
            sent: 0,
            back_pressure: 0,
            injector: Injector::new(faults, seed),
            receiver: FrameReceiver::new(stale_after_cycles),
        }
    }

    /// Faults injected so far on this end's outgoing direction.
    ///
    /// # Real-time
    ///
    /// Real-time safe.
    pub const fn injected(&self) -> FaultCounts {
        self.injector.counts()
    }

    /// Replaces the faults of this end's outgoing direction (the generator
    /// state and frames in flight are kept).
    ///
    /// # Errors
    ///
    /// [`LinkError::InvalidConfig`] when `spec` is out of range.
    pub fn set_faults(&mut self, spec: FaultSpec) -> Result<(), LinkError> {
        spec.validate().map_err(LinkError::InvalidConfig)?;
        self.injector.set_spec(spec);
        Ok(())
    }

    /// Frames waiting in this end's incoming queue.
    ///
    /// # Real-time
    ///
    /// Real-time safe.
    pub fn pending(&self) -> usize {
        self.rx.len()
    }

    /// Frames each direction's queue holds.
    pub fn capacity(&self) -> usize {
        self.rx.capacity()
    }

    fn drain_incoming(&mut self) {
        for _ in 0..self.rx.capacity() {
            if self.rx.pop().is_none() {
                break;
            }
        }
    }
}

impl<Tx: Wire, Rx: Wire> Link for LoopbackEnd<Tx, Rx> {
    type Tx = Tx;
    type Rx = Rx;

    fn open(&mut self) -> Result<(), LinkError> {
        if !self.open {
            self.drain_incoming();
            self.receiver.reset();
            self.open = true;
        }
        Ok(())
    }

    fn close(&mut self) -> Result<(), LinkError> {
        if self.open {
            self.open = false;
            self.drain_incoming();
            self.injector.clear();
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
        // Single producer: a free slot now stays free until we push.
        if self.tx.is_full() {
            self.back_pressure += 1;
            return Err(SendError::BackPressure);
        }
        let mut frame = Tx::ZERO_FRAME;
        msg.encode_frame(&mut frame);
        let queue = &self.tx;
        self.injector.process(frame, |f| queue.push(f).is_ok());
        self.sent += 1;
        Ok(())
    }

    fn poll(&mut self) -> Poll<Rx> {
        if !self.open {
            return Poll::Closed;
        }
        let queue = &self.rx;
        self.receiver.poll_from(queue.capacity(), || queue.pop())
    }

    fn poll_latest(&mut self) -> Poll<Rx> {
        if !self.open {
            return Poll::Closed;
        }
        let queue = &self.rx;
        self.receiver
            .poll_latest_from(queue.capacity(), || queue.pop())
    }

    fn stats(&self) -> LinkStats {
        let mut s = self.receiver.stats();
        s.sent = self.sent;
        s.back_pressure = self.back_pressure;
        s
    }
}
