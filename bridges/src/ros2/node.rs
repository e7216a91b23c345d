//! [`Ros2Node`]: one ROS 2 node (one DDS participant) per process end, with
//! its DDS thread; it hands out a link per pantograph channel.

use std::net::Ipv4Addr;
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::sync::mpsc::{self, Sender};
use std::sync::{Arc, Mutex, Weak};
use std::thread::JoinHandle;
use std::time::{Duration, Instant};

use ros2_client::dds::rustdds::DomainParticipantBuilder;
use ros2_client::dds::rustdds::mio1::{Poll, Waker};
use ros2_client::qos::{Durability, History, WhenFull};
use ros2_client::{
    Context, MessageTypeName, Name, Node, NodeName, NodeOptions, QosProfile, ServiceTypeName,
};

use super::config::{Ros2Config, ServiceMapping};
use super::end::Ros2End;
use super::msg::{PACKAGE, RosMessage};
use super::operator::{OperatorPump, START_SERVICE, STATE_TOPIC, STATE_TYPE, STOP_SERVICE};
use super::worker::{self, Command, EndPump, Shared, WAKE_TOKEN};
use crate::control::OperatorPanel;
use crate::link::LinkError;
use crate::{RigCommand, RigMeasurement};

/// The emulator's end of one channel: publishes `RigCommand`s, subscribes
/// to `RigMeasurement`s.
pub type Ros2EmulatorLink = Ros2End<RigCommand, RigMeasurement>;
/// The rig's end of one channel: publishes `RigMeasurement`s, subscribes to
/// `RigCommand`s.
pub type Ros2RigLink = Ros2End<RigMeasurement, RigCommand>;

/// Base name of the emulator's node.
pub const EMULATOR_NODE: &str = "catenary_emulator";
/// Base name of the rig's node.
pub const RIG_NODE: &str = "catenary_rig";

fn transport(what: &str, e: impl std::fmt::Display) -> LinkError {
    LinkError::Transport {
        transport: "ros2",
        message: format!("{what}: {e}"),
    }
}

/// One ROS 2 node with its DDS participant and DDS thread. Cheap to clone
/// (shared); it lives as long as its last clone or link.
///
/// # Real-time
///
/// Set-up time only: construction and link creation allocate and block.
#[derive(Clone)]
pub struct Ros2Node {
    inner: Arc<NodeInner>,
}

impl std::fmt::Debug for Ros2Node {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Ros2Node")
            .field("name", &self.inner.name)
            .field("config", &self.inner.config)
            .finish_non_exhaustive()
    }
}

pub(super) struct NodeInner {
    pub(super) config: Ros2Config,
    name: String,
    node: Mutex<Node>,
    commands: Mutex<Sender<Command>>,
    pub(super) waker: Arc<Waker>,
    next_slot: AtomicUsize,
    stop: Arc<AtomicBool>,
    worker: Mutex<Option<JoinHandle<()>>>,
    _context: Context,
}

impl Drop for NodeInner {
    fn drop(&mut self) {
        self.stop.store(true, Ordering::Release);
        let _ = self.waker.wake();
        if let Ok(mut w) = self.worker.lock() {
            if let Some(handle) = w.take() {
                let _ = handle.join();
            }
        }
    }
}

impl Ros2Node {
    /// The emulator's node, `<namespace>/catenary_emulator`.
    ///
    /// # Errors
    ///
    /// [`LinkError`] for an invalid configuration or when DDS cannot start.
    pub fn emulator(config: &Ros2Config) -> Result<Self, LinkError> {
        Self::new(config, EMULATOR_NODE)
    }

    /// The rig's node, `<namespace>/catenary_rig`.
    ///
    /// # Errors
    ///
    /// [`LinkError`] for an invalid configuration or when DDS cannot start.
    pub fn rig(config: &Ros2Config) -> Result<Self, LinkError> {
        Self::new(config, RIG_NODE)
    }

    /// The process's node called `name` with `config`: the one already
    /// alive if there is one (so that every channel of a process shares one
    /// node and one DDS participant, as ROS 2 expects node names to be
    /// unique), else a new one.
    ///
    /// # Errors
    ///
    /// As [`Ros2Node::new`].
    pub fn shared(config: &Ros2Config, name: &str) -> Result<Self, LinkError> {
        static NODES: Mutex<Vec<(String, Ros2Config, Weak<NodeInner>)>> = Mutex::new(Vec::new());
        let mut nodes = NODES.lock().map_err(|e| transport("node registry", e))?;
        nodes.retain(|(_, _, w)| w.strong_count() > 0);
        let alive = nodes
            .iter()
            .filter(|(n, c, _)| n == name && c == config)
            .find_map(|(_, _, w)| w.upgrade());
        if let Some(inner) = alive {
            return Ok(Self { inner });
        }
        let node = Self::new(config, name)?;
        nodes.push((name.to_owned(), config.clone(), Arc::downgrade(&node.inner)));
        Ok(node)
    }

    /// A node called `name` in the configured namespace: a DDS participant
    /// (loopback only unless [`Ros2Config::loopback_only`] is off) and the
    /// DDS thread.
    ///
    /// # Errors
    ///
    /// [`LinkError`] for an invalid configuration or name, or when DDS
    /// cannot start.
    pub fn new(config: &Ros2Config, name: &str) -> Result<Self, LinkError> {
        config.validate()?;
        let node_name = NodeName::new(&config.namespace, name)
            .map_err(|e| LinkError::InvalidConfig(format!("ros2: node name `{name}`: {e:?}")))?;
        let mut builder = DomainParticipantBuilder::new(config.domain_id);
        if config.loopback_only {
            builder = builder
                .with_only_networks([Ipv4Addr::LOCALHOST])
                .same_host_loopback(true);
        }
        let participant = builder
            .build()
            .map_err(|e| transport("creating the DDS participant", e))?;
        let context = Context::from_domain_participant(participant)
            .map_err(|e| transport("creating the ROS 2 context", e))?;
        let options = NodeOptions::new()
            .enable_rosout(false)
            .start_parameter_services(false);
        let node = context
            .new_node(node_name, options)
            .map_err(|e| transport("creating the ROS 2 node", e))?;
        let poll = Poll::new().map_err(|e| transport("creating the DDS thread's poll", e))?;
        let waker = Arc::new(
            Waker::new(poll.registry(), WAKE_TOKEN)
                .map_err(|e| transport("creating the DDS thread's waker", e))?,
        );
        let (commands, receiver) = mpsc::channel();
        let stop = Arc::new(AtomicBool::new(false));
        let stop_worker = Arc::clone(&stop);
        let handle = std::thread::Builder::new()
            .name(format!("ros2 {name}"))
            .spawn(move || worker::run(poll, receiver, stop_worker))
            .map_err(|e| transport("starting the DDS thread", e))?;
        Ok(Self {
            inner: Arc::new(NodeInner {
                config: config.clone(),
                name: format!("{}/{name}", config.namespace.trim_end_matches('/')),
                node: Mutex::new(node),
                commands: Mutex::new(commands),
                waker,
                next_slot: AtomicUsize::new(0),
                stop,
                worker: Mutex::new(Some(handle)),
                _context: context,
            }),
        })
    }

    /// Fully qualified node name, e.g. `/catenary/catenary_emulator`.
    pub fn name(&self) -> &str {
        &self.inner.name
    }

    /// The configuration the node was made with.
    pub fn config(&self) -> &Ros2Config {
        &self.inner.config
    }

    /// The emulator's end of channel `channel` (publishes
    /// `pantograph_<channel>/command`, subscribes to
    /// `pantograph_<channel>/measurement`). Starts closed.
    ///
    /// # Errors
    ///
    /// [`LinkError::Transport`] when DDS refuses the topics or endpoints.
    pub fn emulator_link(&self, channel: u32) -> Result<Ros2EmulatorLink, LinkError> {
        self.end(channel)
    }

    /// The rig's end of channel `channel` (publishes
    /// `pantograph_<channel>/measurement`, subscribes to
    /// `pantograph_<channel>/command`). Starts closed.
    ///
    /// # Errors
    ///
    /// [`LinkError::Transport`] when DDS refuses the topics or endpoints.
    pub fn rig_link(&self, channel: u32) -> Result<Ros2RigLink, LinkError> {
        self.end(channel)
    }

    fn end<Tx: RosMessage, Rx: RosMessage>(
        &self,
        channel: u32,
    ) -> Result<Ros2End<Tx, Rx>, LinkError> {
        let cfg = &self.inner.config;
        let qos = sensor_qos(cfg.history_depth);
        let out_topic = cfg.topic_name(channel, Tx::TOPIC);
        let in_topic = cfg.topic_name(channel, Rx::TOPIC);
        let shared = Arc::new(Shared::<Tx, Rx>::new(cfg.queue_capacity));
        let pump = {
            let mut node = self.lock_node()?;
            let out = create_topic(&node, &out_topic, Tx::TYPE_NAME, &qos)?;
            let inc = create_topic(&node, &in_topic, Rx::TYPE_NAME, &qos)?;
            let publisher = node
                .create_publisher::<Tx::Dds>(&out, Some(qos.clone()))
                .map_err(|e| transport(&format!("publisher on `{out_topic}`"), e))?;
            let subscription = node
                .create_subscription::<Rx::Dds>(&inc, Some(qos.clone()))
                .map_err(|e| transport(&format!("subscription to `{in_topic}`"), e))?;
            EndPump {
                shared: Arc::clone(&shared),
                publisher,
                subscription,
            }
        };
        let slot = self.inner.next_slot.fetch_add(1, Ordering::Relaxed);
        self.command(Command::Attach(slot, Box::new(pump)))?;
        Ok(Ros2End::new(
            self.clone(),
            slot,
            shared,
            out_topic,
            in_topic,
        ))
    }

    /// Serves operator control on this node: the services `<ns>/start` and `<ns>/stop`
    /// (`std_srvs/srv/Trigger`) and the latched topic `<ns>/state`
    /// (`catenary_msgs/msg/EmulatorState`, reliable, transient local, keep last 1), on a new
    /// [`OperatorPanel`] whose codes are named by `states` and `reasons`. The loop takes the
    /// requests from, and reports to, the returned panel.
    ///
    /// # Errors
    ///
    /// [`LinkError::Transport`] when DDS refuses the services or the topic.
    pub fn operator_panel(
        &self,
        states: &'static [&'static str],
        reasons: &'static [&'static str],
    ) -> Result<OperatorPanel, LinkError> {
        let cfg = &self.inner.config;
        let ns = cfg.namespace.trim_end_matches('/');
        let mapping = match cfg.service_mapping {
            ServiceMapping::Cyclone => ros2_client::ServiceMapping::Cyclone,
            ServiceMapping::Enhanced => ros2_client::ServiceMapping::Enhanced,
        };
        // ROS 2's services default: reliable, volatile, keep last 10.
        let service_qos = QosProfile::subscription_default()
            .reliability_reliable(WhenFull::DEFAULT)
            .history(History::KeepLast { depth: 10 });
        let latched = QosProfile::subscription_default()
            .reliability_reliable(WhenFull::DEFAULT)
            .durability(Durability::TransientLocal)
            .history(History::KeepLast { depth: 1 });
        let panel = OperatorPanel::new(states, reasons);
        let pump = {
            let mut node = self.lock_node()?;
            let trigger = ServiceTypeName::new("std_srvs", "Trigger");
            let mut server = |base: &str| {
                let full = format!("{ns}/{base}");
                let name = Name::parse(&full)
                    .map_err(|e| transport(&format!("service `{full}`"), format!("{e:?}")))?;
                node.create_server(
                    mapping,
                    &name,
                    &trigger,
                    service_qos.clone(),
                    service_qos.clone(),
                )
                .map_err(|e| transport(&format!("creating service `{full}`"), e))
            };
            let servers = [server(START_SERVICE)?, server(STOP_SERVICE)?];
            let full = format!("{ns}/{STATE_TOPIC}");
            let topic = create_topic(&node, &full, STATE_TYPE, &latched)?;
            let publisher = node
                .create_publisher(&topic, Some(latched.clone()))
                .map_err(|e| transport(&format!("publisher on `{full}`"), e))?;
            OperatorPump::new(panel.clone(), servers, publisher)
        };
        let slot = self.inner.next_slot.fetch_add(1, Ordering::Relaxed);
        self.command(Command::Attach(slot, Box::new(pump)))?;
        Ok(panel)
    }

    fn lock_node(&self) -> Result<std::sync::MutexGuard<'_, Node>, LinkError> {
        self.inner
            .node
            .lock()
            .map_err(|e| transport("node lock", e))
    }

    pub(super) fn command(&self, c: Command) -> Result<(), LinkError> {
        self.inner
            .commands
            .lock()
            .map_err(|e| transport("command lock", e))?
            .send(c)
            .map_err(|_| transport("DDS thread", "it has stopped"))?;
        self.inner
            .waker
            .wake()
            .map_err(|e| transport("waking the DDS thread", e))
    }

    pub(super) fn waker(&self) -> &Waker {
        &self.inner.waker
    }

    /// Waits (at most `timeout`) until a remote subscription to `out_topic`
    /// and a remote publisher of `in_topic` are discovered. Returns whether
    /// both were.
    pub(super) fn wait_for_peer(&self, out_topic: &str, in_topic: &str, timeout: Duration) -> bool {
        let start = Instant::now();
        loop {
            let found = self.inner.node.lock().is_ok_and(|n| {
                n.subscription_count(out_topic) > 0 && n.publisher_count(in_topic) > 0
            });
            if found {
                return true;
            }
            if start.elapsed() >= timeout {
                return false;
            }
            std::thread::sleep(Duration::from_millis(5));
        }
    }
}

/// The topic `full` (a ROS name) of type `catenary_msgs/msg/<ty>`.
fn create_topic(
    node: &Node,
    full: &str,
    ty: &str,
    qos: &QosProfile,
) -> Result<ros2_client::dds::rustdds::Topic, LinkError> {
    let name =
        Name::parse(full).map_err(|e| transport(&format!("topic `{full}`"), format!("{e:?}")))?;
    node.create_topic(&name, MessageTypeName::new(PACKAGE, ty), qos)
        .map_err(|e| transport(&format!("creating topic `{full}`"), e))
}

/// ROS 2's sensor-data profile: best effort, volatile, keep last `depth`.
fn sensor_qos(depth: usize) -> QosProfile {
    QosProfile::subscription_default()
        .reliability_best_effort()
        .history(History::KeepLast { depth })
}
