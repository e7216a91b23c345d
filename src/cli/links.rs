//! Opens the links of `--link SPEC`: one per pantograph channel, emulator end or rig end, as
//! boxed trait objects so the transport is chosen at run time. Set-up time only.

use anyhow::{Result, bail};
use catenary_bridges::{Link, LinkSpec, RigCommand, RigMeasurement, ros2};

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

/// The process's ROS 2 node `name` in `namespace` (one for all channels).
fn ros2_node(spec: &LinkSpec, namespace: &str, name: &str) -> Result<ros2::Ros2Node> {
    ros2::Ros2Node::shared(&ros2::Ros2Config::with_namespace(namespace), name)
        .map_err(|e| anyhow::anyhow!("--link {spec}: {e}"))
}

/// The emulator's end of channel `channel` of `spec`, not yet opened.
fn emulator_end(spec: &LinkSpec, channel: u32) -> Result<DynEmulatorLink> {
    match spec {
        LinkSpec::Loopback => {
            bail!("--link loopback: the loopback link is made with its in-process rig")
        }
        LinkSpec::Ros2 { namespace } => {
            let node = ros2_node(spec, namespace, ros2::EMULATOR_NODE)?;
            let link = node
                .emulator_link(channel)
                .map_err(|e| anyhow::anyhow!("--link {spec}: channel {channel}: {e}"))?;
            Ok(Box::new(link))
        }
        _ => Err(not_built(spec)),
    }
}

/// The rig's end of channel `channel` of `spec`, not yet opened.
fn rig_end(spec: &LinkSpec, channel: u32) -> Result<DynRigLink> {
    match spec {
        LinkSpec::Ros2 { namespace } => {
            let node = ros2_node(spec, namespace, ros2::RIG_NODE)?;
            let link = node
                .rig_link(channel)
                .map_err(|e| anyhow::anyhow!("--link {spec}: channel {channel}: {e}"))?;
            Ok(Box::new(link))
        }
        LinkSpec::Loopback => bail!(
            "--link loopback: a rig process cannot reach the emulator over loopback (the \
             emulator runs its own simulated rig then); choose a transport between processes"
        ),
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
pub fn rig_links(spec: &LinkSpec, n: usize) -> Result<Vec<DynRigLink>> {
    open_all(spec, n, rig_end)
}
