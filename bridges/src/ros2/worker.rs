//! The DDS thread: moves messages between the cycle's lock-free queues and
//! ros2-client's publishers and subscriptions. The cycle never touches DDS.

use std::sync::Arc;
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::sync::mpsc::{Receiver, TryRecvError};
use std::time::Duration;

use crossbeam_queue::ArrayQueue;
use ros2_client::dds::rustdds::mio1::{Events, Interest, Poll, Registry, Token};
use ros2_client::{Publisher, Subscription};

use super::msg::RosMessage;

/// Token of the worker's waker; channel slots use their own index.
pub(super) const WAKE_TOKEN: Token = Token(usize::MAX);

/// Most samples taken from one subscription per wake-up (bounds the work
/// when a peer floods; the rest is taken on the next pass).
const MAX_TAKES_PER_PASS: usize = 1024;

/// Longest sleep of the worker without an event (a safety net: the waker
/// and the subscriptions' readiness normally wake it).
const IDLE_TIMEOUT: Duration = Duration::from_millis(50);

/// Sleep of the worker while a pump is [busy](Pump::busy).
const BUSY_TIMEOUT: Duration = Duration::from_millis(1);

/// State shared by a link end (cycle side) and its pump (DDS side).
#[derive(Debug)]
pub(super) struct Shared<Tx: RosMessage, Rx: RosMessage> {
    /// Cycle → DDS: messages to publish.
    pub outgoing: ArrayQueue<Tx>,
    /// DDS → cycle: received samples as frames.
    pub incoming: ArrayQueue<Rx::Frame>,
    /// Whether received samples are kept (the end is open).
    pub accepting: AtomicBool,
    /// Samples that did not deserialize as the expected type.
    pub undecodable: AtomicU64,
    /// Publishes DDS refused.
    pub publish_failed: AtomicU64,
    /// Frames pushed out of the full incoming queue by newer ones.
    pub overwritten: AtomicU64,
}

impl<Tx: RosMessage, Rx: RosMessage> Shared<Tx, Rx> {
    pub(super) fn new(capacity: usize) -> Self {
        Self {
            outgoing: ArrayQueue::new(capacity),
            incoming: ArrayQueue::new(capacity),
            accepting: AtomicBool::new(false),
            undecodable: AtomicU64::new(0),
            publish_failed: AtomicU64::new(0),
            overwritten: AtomicU64::new(0),
        }
    }
}

/// What the worker does for one channel end.
pub(super) trait Pump: Send {
    /// Registers the subscription's readiness with the worker's poll.
    fn register(&mut self, registry: &Registry, token: Token) -> std::io::Result<()>;
    /// Publishes everything queued, takes everything received.
    fn pump(&mut self);
    /// Whether the pump waits on something other than DDS readiness (an answer from the
    /// loop): the worker then polls every [`BUSY_TIMEOUT`] instead of [`IDLE_TIMEOUT`].
    fn busy(&self) -> bool {
        false
    }
}

/// The pump of one link end.
pub(super) struct EndPump<Tx: RosMessage, Rx: RosMessage> {
    pub shared: Arc<Shared<Tx, Rx>>,
    pub publisher: Publisher<Tx::Dds>,
    pub subscription: Subscription<Rx::Dds>,
}

impl<Tx: RosMessage, Rx: RosMessage> Pump for EndPump<Tx, Rx>
where
    Publisher<Tx::Dds>: Send,
    Subscription<Rx::Dds>: Send,
{
    fn register(&mut self, registry: &Registry, token: Token) -> std::io::Result<()> {
        registry.register(&mut self.subscription, token, Interest::READABLE)
    }

    fn pump(&mut self) {
        let s = &*self.shared;
        while let Some(msg) = s.outgoing.pop() {
            if self.publisher.publish(msg.to_dds()).is_err() {
                s.publish_failed.fetch_add(1, Ordering::Relaxed);
            }
        }
        for _ in 0..MAX_TAKES_PER_PASS {
            match self.subscription.take() {
                Ok(Some((sample, _info))) => {
                    if s.accepting.load(Ordering::Acquire)
                        && s.incoming.force_push(Rx::dds_to_frame(&sample)).is_some()
                    {
                        s.overwritten.fetch_add(1, Ordering::Relaxed);
                    }
                }
                Ok(None) => break,
                Err(_) => {
                    s.undecodable.fetch_add(1, Ordering::Relaxed);
                }
            }
        }
    }
}

/// Requests to the worker.
pub(super) enum Command {
    /// Start serving a channel end in `slot`.
    Attach(usize, Box<dyn Pump>),
    /// Stop serving (and drop) the channel end in `slot`.
    Detach(usize),
}

/// The worker loop: runs until `stop` is set (and the waker is woken).
pub(super) fn run(mut poll: Poll, commands: Receiver<Command>, stop: Arc<AtomicBool>) {
    let mut events = Events::with_capacity(64);
    let mut pumps: Vec<Option<Box<dyn Pump>>> = Vec::new();
    while !stop.load(Ordering::Acquire) {
        let busy = pumps.iter().flatten().any(|p| p.busy());
        let timeout = if busy { BUSY_TIMEOUT } else { IDLE_TIMEOUT };
        if poll.poll(&mut events, Some(timeout)).is_err() {
            // EINTR and the like: go round again.
        }
        loop {
            match commands.try_recv() {
                Ok(Command::Attach(slot, mut pump)) => {
                    if slot >= pumps.len() {
                        pumps.resize_with(slot + 1, || None);
                    }
                    // A failed registration still leaves the idle timeout
                    // polling the subscription.
                    let _ = pump.register(poll.registry(), Token(slot));
                    pumps[slot] = Some(pump);
                }
                Ok(Command::Detach(slot)) => {
                    if let Some(p) = pumps.get_mut(slot) {
                        *p = None;
                    }
                }
                Err(TryRecvError::Empty) => break,
                Err(TryRecvError::Disconnected) => return,
            }
        }
        for pump in pumps.iter_mut().flatten() {
            pump.pump();
        }
    }
    // A last pass: what the loop answered or published just before the node went is still
    // handed to DDS (e.g. the response to the stop call that ended the run).
    for pump in pumps.iter_mut().flatten() {
        pump.pump();
    }
}
