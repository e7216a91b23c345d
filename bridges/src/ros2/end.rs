//! [`Ros2End`]: one end of one channel, the cycle's side of the hand-over.

use std::sync::Arc;
use std::sync::atomic::Ordering;

use super::msg::RosMessage;
use super::node::Ros2Node;
use super::worker::{Command, Shared};
use crate::link::{Link, LinkError, Poll, SendError};
use crate::receiver::FrameReceiver;
use crate::stats::LinkStats;

/// DDS-side counters of one end, beyond [`LinkStats`].
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct Ros2Counts {
    /// Samples that did not deserialize as the expected type (also counted
    /// in `LinkStats::rejected.wrong_length`).
    pub undecodable: u64,
    /// Publishes DDS refused after `send` had accepted the message.
    pub publish_failed: u64,
    /// Received samples pushed out of the full incoming queue by newer ones
    /// (the cycle did not poll fast enough; they show as gaps).
    pub overwritten: u64,
}

/// One end of one ROS 2 channel: sends `Tx` by handing it to the DDS thread
/// through a lock-free queue, receives `Rx` from another. Starts closed.
/// Made by [`Ros2Node::emulator_link`] / [`Ros2Node::rig_link`].
///
/// # Real-time
///
/// `send`, `poll`, `poll_latest`, `stats`, `counts` and `is_open` never
/// block and never allocate (a send wakes the DDS thread through an
/// eventfd write); `open` and `close` are set-up time (`open` waits for
/// discovery, up to [`Ros2Config::peer_timeout`](super::Ros2Config)).
pub struct Ros2End<Tx: RosMessage, Rx: RosMessage> {
    node: Ros2Node,
    slot: usize,
    shared: Arc<Shared<Tx, Rx>>,
    out_topic: String,
    in_topic: String,
    open: bool,
    sent: u64,
    back_pressure: u64,
    receiver: FrameReceiver<Rx>,
}

impl<Tx: RosMessage, Rx: RosMessage> std::fmt::Debug for Ros2End<Tx, Rx> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Ros2End")
            .field("node", &self.node.name())
            .field("publishes", &self.out_topic)
            .field("subscribes", &self.in_topic)
            .field("open", &self.open)
            .finish_non_exhaustive()
    }
}

impl<Tx: RosMessage, Rx: RosMessage> Ros2End<Tx, Rx> {
    pub(super) fn new(
        node: Ros2Node,
        slot: usize,
        shared: Arc<Shared<Tx, Rx>>,
        out_topic: String,
        in_topic: String,
    ) -> Self {
        let stale = node.config().stale_after_cycles;
        Self {
            node,
            slot,
            shared,
            out_topic,
            in_topic,
            open: false,
            sent: 0,
            back_pressure: 0,
            receiver: FrameReceiver::new(stale),
        }
    }

    /// ROS name of the topic this end publishes.
    pub fn publishes(&self) -> &str {
        &self.out_topic
    }

    /// ROS name of the topic this end subscribes to.
    pub fn subscribes(&self) -> &str {
        &self.in_topic
    }

    /// Whether the peer's endpoints are discovered; waits at most `timeout`.
    ///
    /// # Real-time
    ///
    /// Set-up time: blocks.
    pub fn wait_for_peer(&self, timeout: std::time::Duration) -> bool {
        self.node
            .wait_for_peer(&self.out_topic, &self.in_topic, timeout)
    }

    /// DDS-side counters.
    ///
    /// # Real-time
    ///
    /// Real-time safe.
    pub fn counts(&self) -> Ros2Counts {
        let s = &*self.shared;
        Ros2Counts {
            undecodable: s.undecodable.load(Ordering::Relaxed),
            publish_failed: s.publish_failed.load(Ordering::Relaxed),
            overwritten: s.overwritten.load(Ordering::Relaxed),
        }
    }

    fn drain_incoming(&self) {
        for _ in 0..self.shared.incoming.capacity() {
            if self.shared.incoming.pop().is_none() {
                break;
            }
        }
    }
}

impl<Tx: RosMessage, Rx: RosMessage> Drop for Ros2End<Tx, Rx> {
    fn drop(&mut self) {
        let _ = self.node.command(Command::Detach(self.slot));
    }
}

impl<Tx: RosMessage, Rx: RosMessage> Link for Ros2End<Tx, Rx> {
    type Tx = Tx;
    type Rx = Rx;

    fn open(&mut self) -> Result<(), LinkError> {
        if self.open {
            return Ok(());
        }
        let cfg = self.node.config();
        // A missing peer is not an error: it shows as stale.
        let _ = self.wait_for_peer(cfg.peer_timeout);
        // What was sent while we were closed may still be on its way
        // through the DDS threads: keep discarding for a moment.
        self.shared.accepting.store(false, Ordering::Release);
        std::thread::sleep(cfg.reopen_settle);
        self.drain_incoming();
        self.shared.accepting.store(true, Ordering::Release);
        self.receiver.reset();
        self.open = true;
        Ok(())
    }

    fn close(&mut self) -> Result<(), LinkError> {
        if self.open {
            self.open = false;
            self.shared.accepting.store(false, Ordering::Release);
            self.drain_incoming();
            while self.shared.outgoing.pop().is_some() {}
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
        if self.shared.outgoing.push(*msg).is_err() {
            self.back_pressure += 1;
            return Err(SendError::BackPressure);
        }
        self.sent += 1;
        // An eventfd write: never blocks (a full counter only means the
        // thread is already due to wake).
        let _ = self.node.waker().wake();
        Ok(())
    }

    fn poll(&mut self) -> Poll<Rx> {
        if !self.open {
            return Poll::Closed;
        }
        let q = &self.shared.incoming;
        self.receiver.poll_from(q.capacity(), || q.pop())
    }

    fn poll_latest(&mut self) -> Poll<Rx> {
        if !self.open {
            return Poll::Closed;
        }
        let q = &self.shared.incoming;
        self.receiver.poll_latest_from(q.capacity(), || q.pop())
    }

    fn stats(&self) -> LinkStats {
        let mut s = self.receiver.stats();
        s.sent = self.sent;
        s.back_pressure = self.back_pressure;
        s.rejected.wrong_length += self.shared.undecodable.load(Ordering::Relaxed);
        s
    }
}
