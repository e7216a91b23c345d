//! [`Iceoryx2Link`]: one end of an iceoryx2 publish/subscribe link.

use ::iceoryx2::node::{Node, NodeBuilder};
use ::iceoryx2::port::publisher::Publisher;
use ::iceoryx2::port::subscriber::Subscriber;
use ::iceoryx2::prelude::{
    BackpressureStrategy, NodeName, PortFactory as _, ServiceName, SignalHandlingMode,
};
use ::iceoryx2::service::ipc_threadsafe;
use ::iceoryx2::service::port_factory::publish_subscribe::PortFactory;

use super::config::{Iceoryx2Config, qos};
use super::payload::ShmMessage;
use super::receive::{poll_latest_samples, poll_samples};
use crate::link::{Link, LinkError, Poll, SendError};
use crate::receiver::FrameReceiver;
use crate::stats::LinkStats;

/// The iceoryx2 service flavour: inter-process, with thread-safe ports so
/// that a link end is `Send` (each lock is uncontended: an end is used by
/// one thread at a time).
type Ipc = ipc_threadsafe::Service;

/// The ports of an open end.
struct Ports<Tx: ShmMessage, Rx: ShmMessage> {
    publisher: Publisher<Ipc, Tx::Sample, ()>,
    subscriber: Subscriber<Ipc, Rx::Sample, ()>,
}

/// One end of an iceoryx2 link: publishes `Tx` on one service, subscribes to
/// `Rx` on the other. Made by [`emulator_link`](super::emulator_link) and
/// [`rig_link`](super::rig_link). Starts closed.
///
/// The node and both services are created (or opened) by the constructor;
/// `open` creates the publisher and subscriber ports, `close` drops them,
/// so nothing sent while an end is closed reaches it (history size 0).
///
/// # Real-time
///
/// `send`, `poll`, `poll_latest`, `stats` and the counters never block.
/// `poll`, `poll_latest` and `stats` never allocate. `send` makes one small
/// heap allocation per call inside iceoryx2 0.10.0 (`loan_uninit` boxes a
/// reference-counted per-sample state; no API or QoS setting avoids it),
/// freed when the sample is sent: `bridges/tests/iceoryx2_alloc.rs` pins
/// both numbers. iceoryx2 maps a new peer's shared memory inside the first
/// `send`/`poll` after the peer appears: connecting is set-up work done at
/// cycle time, once per peer.
pub struct Iceoryx2Link<Tx: ShmMessage, Rx: ShmMessage> {
    // Field order is drop order: ports, then services, then node.
    ports: Option<Ports<Tx, Rx>>,
    tx_service: PortFactory<Ipc, Tx::Sample, ()>,
    rx_service: PortFactory<Ipc, Rx::Sample, ()>,
    node: Node<Ipc>,
    tx_name: String,
    rx_name: String,
    buffer_size: usize,
    sent: u64,
    back_pressure: u64,
    unheard: u64,
    transport_errors: u64,
    receiver: FrameReceiver<Rx>,
}

impl<Tx: ShmMessage, Rx: ShmMessage> core::fmt::Debug for Iceoryx2Link<Tx, Rx> {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        f.debug_struct("Iceoryx2Link")
            .field("tx", &self.tx_name)
            .field("rx", &self.rx_name)
            .field("open", &self.ports.is_some())
            .field("stats", &self.stats())
            .finish_non_exhaustive()
    }
}

/// A set-up error of this transport.
fn transport_error(message: String) -> LinkError {
    LinkError::Transport {
        transport: "iceoryx2",
        message,
    }
}

/// Opens or creates the publish/subscribe service `name` with the link's QoS.
fn service<T: ShmMessage>(
    node: &Node<Ipc>,
    name: &str,
    buffer_size: usize,
) -> Result<PortFactory<Ipc, T::Sample, ()>, LinkError> {
    let service_name = ServiceName::new(name)
        .map_err(|e| LinkError::InvalidConfig(format!("iceoryx2 service name `{name}`: {e:?}")))?;
    node.service_builder(&service_name)
        .publish_subscribe::<T::Sample>()
        .enable_safe_overflow(qos::SAFE_OVERFLOW)
        .history_size(qos::HISTORY_SIZE)
        .subscriber_max_buffer_size(buffer_size)
        .subscriber_max_borrowed_samples(qos::SUBSCRIBER_MAX_BORROWED_SAMPLES)
        .max_publishers(qos::MAX_PUBLISHERS)
        .max_subscribers(qos::MAX_SUBSCRIBERS)
        .max_nodes(qos::MAX_NODES)
        .open_or_create()
        .map_err(|e| {
            transport_error(format!(
                "cannot open or create service `{name}` ({e:?}); a peer that created it \
                 must use the payload type and QoS of docs/transports/iceoryx2.md"
            ))
        })
}

impl<Tx: ShmMessage, Rx: ShmMessage> Iceoryx2Link<Tx, Rx> {
    /// Creates the node `node_name` and opens (or creates) the services of
    /// pantograph `pantograph`.
    pub(super) fn new(
        config: &Iceoryx2Config,
        pantograph: u32,
        node_name: &str,
    ) -> Result<Self, LinkError> {
        config.validate()?;
        let node_name = NodeName::new(node_name).map_err(|e| {
            LinkError::InvalidConfig(format!("iceoryx2 node name `{node_name}`: {e:?}"))
        })?;
        let node = NodeBuilder::new()
            .name(&node_name)
            // The emulator handles SIGINT/SIGTERM itself.
            .signal_handling_mode(SignalHandlingMode::Disabled)
            .create::<Ipc>()
            .map_err(|e| transport_error(format!("cannot create node: {e:?}")))?;
        let tx_name = config.service_name(pantograph, Tx::TOPIC);
        let rx_name = config.service_name(pantograph, Rx::TOPIC);
        let tx_service = service::<Tx>(&node, &tx_name, config.buffer_size)?;
        let rx_service = service::<Rx>(&node, &rx_name, config.buffer_size)?;
        Ok(Self {
            ports: None,
            tx_service,
            rx_service,
            node,
            tx_name,
            rx_name,
            buffer_size: config.buffer_size,
            sent: 0,
            back_pressure: 0,
            unheard: 0,
            transport_errors: 0,
            receiver: FrameReceiver::new(config.stale_after_cycles),
        })
    }

    /// Name of the service this end publishes on.
    pub fn tx_service_name(&self) -> &str {
        &self.tx_name
    }

    /// Name of the service this end subscribes to.
    pub fn rx_service_name(&self) -> &str {
        &self.rx_name
    }

    /// Messages sent while no subscriber was connected (accepted and
    /// counted in `sent`, but nobody heard them: the peer not started yet,
    /// or gone).
    ///
    /// # Real-time
    ///
    /// Real-time safe.
    pub const fn unheard(&self) -> u64 {
        self.unheard
    }

    /// iceoryx2 errors on `send` (counted as back-pressure as well) or
    /// `receive` (the poll found nothing): a corrupted connection or a
    /// failed peer mapping.
    ///
    /// # Real-time
    ///
    /// Real-time safe.
    pub const fn transport_errors(&self) -> u64 {
        self.transport_errors
    }

    /// Subscribers currently connected to this end's outgoing service (the
    /// peer and any monitors).
    ///
    /// # Real-time
    ///
    /// Real-time safe (reads the service's shared state).
    pub fn subscribers(&self) -> usize {
        self.tx_service.dynamic_config().number_of_subscribers()
    }

    /// The node of this end (for tooling).
    pub fn node_name(&self) -> String {
        self.node.name().to_string()
    }

    fn create_ports(&self) -> Result<Ports<Tx, Rx>, LinkError> {
        let subscriber = self
            .rx_service
            .subscriber_builder()
            .buffer_size(self.buffer_size)
            .create()
            .map_err(|e| transport_error(format!("subscriber on `{}`: {e:?}", self.rx_name)))?;
        let publisher = self
            .tx_service
            .publisher_builder()
            .max_loaned_samples(1)
            .backpressure_strategy(BackpressureStrategy::DiscardData)
            .create()
            .map_err(|e| {
                transport_error(format!(
                    "publisher on `{}`: {e:?} (another process already publishing there?)",
                    self.tx_name
                ))
            })?;
        Ok(Ports {
            publisher,
            subscriber,
        })
    }
}

impl<Tx: ShmMessage, Rx: ShmMessage> Link for Iceoryx2Link<Tx, Rx> {
    type Tx = Tx;
    type Rx = Rx;

    fn open(&mut self) -> Result<(), LinkError> {
        if self.ports.is_none() {
            self.ports = Some(self.create_ports()?);
            self.receiver.reset();
        }
        Ok(())
    }

    fn close(&mut self) -> Result<(), LinkError> {
        self.ports = None;
        Ok(())
    }

    fn is_open(&self) -> bool {
        self.ports.is_some()
    }

    fn send(&mut self, msg: &Tx) -> Result<(), SendError> {
        let Some(ports) = &self.ports else {
            return Err(SendError::Closed);
        };
        let Ok(sample) = ports.publisher.loan_uninit() else {
            // Every sample of the pool is held by subscribers.
            self.back_pressure += 1;
            return Err(SendError::BackPressure);
        };
        match sample.write_payload(msg.to_sample()).send() {
            Ok(0) if self.tx_service.dynamic_config().number_of_subscribers() > 0 => {
                // Every connected subscriber's buffer is full (DiscardData):
                // the sample reached nobody.
                self.back_pressure += 1;
                Err(SendError::BackPressure)
            }
            Ok(recipients) => {
                if recipients == 0 {
                    self.unheard += 1;
                }
                self.sent += 1;
                Ok(())
            }
            Err(_) => {
                self.transport_errors += 1;
                self.back_pressure += 1;
                Err(SendError::BackPressure)
            }
        }
    }

    fn poll(&mut self) -> Poll<Rx> {
        let Some(ports) = &self.ports else {
            return Poll::Closed;
        };
        let errors = &mut self.transport_errors;
        let next = || take::<Rx>(&ports.subscriber, errors);
        poll_samples(&mut self.receiver, self.buffer_size, next)
    }

    fn poll_latest(&mut self) -> Poll<Rx> {
        let Some(ports) = &self.ports else {
            return Poll::Closed;
        };
        let errors = &mut self.transport_errors;
        let next = || take::<Rx>(&ports.subscriber, errors);
        poll_latest_samples(&mut self.receiver, self.buffer_size, next)
    }

    fn stats(&self) -> LinkStats {
        let mut s = self.receiver.stats();
        s.sent = self.sent;
        s.back_pressure = self.back_pressure;
        s
    }
}

/// The next received payload, copied out of shared memory (the sample is
/// released at once, so the subscriber never holds more than one).
fn take<T: ShmMessage>(
    subscriber: &Subscriber<Ipc, T::Sample, ()>,
    errors: &mut u64,
) -> Option<T::Sample> {
    match subscriber.receive() {
        Ok(Some(sample)) => Some(*sample.payload()),
        Ok(None) => None,
        Err(_) => {
            *errors += 1;
            None
        }
    }
}
