//! Opens the links of `--link SPEC`: one per pantograph channel, emulator end or rig end, as
//! boxed trait objects so the transport is chosen at run time. Set-up time only.

use std::time::Duration;

use anyhow::{Result, bail};
use catenary::emulator::{Reason, State};
use catenary_bridges::can::{self, Profile};
use catenary_bridges::iceoryx2::{self, Iceoryx2Config};
use catenary_bridges::{Link, LinkSpec, OperatorPanel, RigCommand, RigMeasurement, Ros2Rmw, ros2};

/// The emulator's end of a link, whatever the transport.
pub type DynEmulatorLink = Box<dyn Link<Tx = RigCommand, Rx = RigMeasurement> + Send>;
/// The rig's end of a link, whatever the transport.
pub type DynRigLink = Box<dyn Link<Tx = RigMeasurement, Rx = RigCommand> + Send>;

/// Parses `--link`.
pub fn parse(text: &str) -> Result<LinkSpec> {
    Ok(text.parse::<LinkSpec>()?)
}

fn not_built(spec: &LinkSpec) -> anyhow::Error {
    anyhow::anyhow!(
        "--link {spec}: the {} transport is not built into this program",
        spec.transport()
    )
}

/// `HOST:PORT` for a socket address (`[HOST]:PORT` for an IPv6 address).
fn host_port(host: &str, port: u16) -> String {
    if host.contains(':') {
        format!("[{host}]:{port}")
    } else {
        format!("{host}:{port}")
    }
}

fn link_error(spec: &LinkSpec, channel: u32, e: catenary_bridges::LinkError) -> anyhow::Error {
    anyhow::anyhow!("--link {spec}: channel {channel}: {e}")
}

/// The DDS domain of a ROS 2 link: the one given in `--link`, else `ROS_DOMAIN_ID` (as ROS 2
/// tools do), else 0.
pub fn ros2_domain(given: Option<u16>) -> Result<u16> {
    if let Some(d) = given {
        return Ok(d);
    }
    match std::env::var("ROS_DOMAIN_ID") {
        Ok(v) if !v.trim().is_empty() => match v.trim().parse::<u16>() {
            Ok(d) if d <= 232 => Ok(d),
            _ => bail!("ROS_DOMAIN_ID = `{v}`: expected a DDS domain 0 to 232"),
        },
        _ => Ok(0),
    }
}

/// The process's ROS 2 node `name` (one for all channels).
fn ros2_node(spec: &LinkSpec, name: &str) -> Result<ros2::Ros2Node> {
    let LinkSpec::Ros2 {
        namespace,
        domain_id,
        rmw,
    } = spec
    else {
        bail!("--link {spec}: not a ROS 2 link");
    };
    let config = ros2::Ros2Config {
        domain_id: ros2_domain(*domain_id)?,
        service_mapping: match rmw {
            Ros2Rmw::CycloneDds => ros2::ServiceMapping::Cyclone,
            Ros2Rmw::FastRtps => ros2::ServiceMapping::Enhanced,
        },
        ..ros2::Ros2Config::with_namespace(namespace)
    };
    ros2::Ros2Node::shared(&config, name).map_err(|e| anyhow::anyhow!("--link {spec}: {e}"))
}

/// The operator panel of `spec`'s transport, where it has one (ROS 2: the services
/// `<ns>/start`, `<ns>/stop` and the topic `<ns>/state` on the emulator's node).
pub fn operator_panel(spec: &LinkSpec) -> Result<Option<OperatorPanel>> {
    match spec {
        LinkSpec::Ros2 { .. } => {
            let node = ros2_node(spec, ros2::EMULATOR_NODE)?;
            let panel = node
                .operator_panel(State::NAMES, Reason::NAMES)
                .map_err(|e| anyhow::anyhow!("--link {spec}: operator services: {e}"))?;
            Ok(Some(panel))
        }
        _ => Ok(None),
    }
}

/// Whether `spec`'s transport offers operator control ([`operator_panel`]).
pub fn has_operator_panel(spec: &LinkSpec) -> bool {
    matches!(spec, LinkSpec::Ros2 { .. })
}

/// The CAN frame layout of an `fd` flag.
fn profile(fd: bool) -> Profile {
    if fd { Profile::Fd } else { Profile::Classic }
}

/// The emulator's end of channel `channel` of `spec`, not yet opened.
fn emulator_end(spec: &LinkSpec, channel: u32) -> Result<DynEmulatorLink> {
    let err = |e| link_error(spec, channel, e);
    match spec {
        LinkSpec::Loopback => {
            bail!("--link loopback: the loopback link is made with its in-process rig")
        }
        // The emulator listens; every channel shares the one connection.
        LinkSpec::Socketcand { host, port, fd } => Ok(Box::new(
            can::socketcand_emulator_end_at(&host_port(host, *port), channel, profile(*fd))
                .map_err(err)?,
        )),
        LinkSpec::Can { iface, fd, .. } => Ok(Box::new(
            can::socketcan_emulator_end(iface, *fd, channel).map_err(err)?,
        )),
        LinkSpec::Iceoryx2 { prefix } => {
            let config = Iceoryx2Config::with_prefix(prefix);
            let link = iceoryx2::emulator_link(&config, channel).map_err(err)?;
            Ok(Box::new(link))
        }
        LinkSpec::Ros2 { .. } => {
            let node = ros2_node(spec, ros2::EMULATOR_NODE)?;
            Ok(Box::new(node.emulator_link(channel).map_err(err)?))
        }
        _ => Err(not_built(spec)),
    }
}

/// The rig's end of channel `channel` of `spec`, not yet opened; a socketcand rig retries
/// connecting to the emulator's server for `connect_timeout`.
fn rig_end(spec: &LinkSpec, channel: u32, connect_timeout: Duration) -> Result<DynRigLink> {
    let err = |e| link_error(spec, channel, e);
    match spec {
        // The rig connects to the emulator's server.
        LinkSpec::Socketcand { host, port, fd } => Ok(Box::new(
            can::socketcand_rig_end_at(
                &host_port(host, *port),
                channel,
                profile(*fd),
                connect_timeout,
            )
            .map_err(err)?,
        )),
        LinkSpec::Can { iface, fd, .. } => Ok(Box::new(
            can::socketcan_rig_end(iface, *fd, channel).map_err(err)?,
        )),
        LinkSpec::Loopback => bail!(
            "--link loopback: a rig process cannot reach the emulator over loopback (the \
             emulator runs its own simulated rig then); choose a transport between processes"
        ),
        LinkSpec::Iceoryx2 { prefix } => {
            let config = Iceoryx2Config::with_prefix(prefix);
            let link = iceoryx2::rig_link(&config, channel).map_err(err)?;
            Ok(Box::new(link))
        }
        LinkSpec::Ros2 { .. } => {
            let node = ros2_node(spec, ros2::RIG_NODE)?;
            Ok(Box::new(node.rig_link(channel).map_err(err)?))
        }
        _ => Err(not_built(spec)),
    }
}

fn open_all<L: Link + ?Sized>(
    spec: &LinkSpec,
    n: usize,
    make: impl Fn(&LinkSpec, u32) -> Result<Box<L>>,
) -> Result<Vec<Box<L>>> {
    let mut links = Vec::with_capacity(n);
    for i in 0..n {
        let mut link = make(spec, i as u32)?;
        link.open()
            .map_err(|e| anyhow::anyhow!("--link {spec}: opening channel {i}: {e}"))?;
        links.push(link);
    }
    Ok(links)
}

/// Opens the emulator's end of `spec` for channels `0..n` (remote transports only: the
/// loopback pair is made with its in-process rig).
///
/// # Errors
/// The transport's set-up error, naming the link and the channel.
pub fn emulator_links(spec: &LinkSpec, n: usize) -> Result<Vec<DynEmulatorLink>> {
    open_all(spec, n, emulator_end)
}

/// Opens the rig's end of `spec` for channels `0..n`.
///
/// # Errors
/// The transport's set-up error, naming the link and the channel.
pub fn rig_links(spec: &LinkSpec, n: usize, connect_timeout: Duration) -> Result<Vec<DynRigLink>> {
    open_all(spec, n, |spec, channel| {
        rig_end(spec, channel, connect_timeout)
    })
}

/// The start-up bus-load check of a CAN link: `Ok(Some(warning))` when the load of `channels`
/// pantographs at `rate_hz` leaves little margin, an error naming the rate and the bit rate
/// when it does not fit; `Ok(None)` for the other transports.
///
/// # Errors
/// The load is at or above the refusal limit.
pub fn check_budget(spec: &LinkSpec, channels: usize, rate_hz: f64) -> Result<Option<String>> {
    match spec {
        LinkSpec::Can {
            fd,
            bitrate_bps,
            data_bitrate_bps,
            ..
        } => {
            let cfg = can::busload::BusConfig {
                profile: profile(*fd),
                bitrate_bps: f64::from(*bitrate_bps),
                data_bitrate_bps: f64::from(*data_bitrate_bps),
            };
            can::busload::check_bus_load(&cfg, channels as u32, rate_hz)
                .map(|w| w.map(|w| format!("--link {spec}: {w}")))
                .map_err(|e| anyhow::anyhow!("--link {spec}: {e}"))
        }
        _ => Ok(None),
    }
}

/// The channels of `links` that received nothing, as `0, 2` (for a "no answer on channel(s)"
/// error).
pub fn silent_channels(links: &[catenary_bridges::LinkStats]) -> String {
    links
        .iter()
        .enumerate()
        .filter(|(_, l)| l.received == 0)
        .map(|(i, _)| i.to_string())
        .collect::<Vec<_>>()
        .join(", ")
}
