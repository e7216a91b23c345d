//! [`Ros2Config`]: every tunable of the ROS 2 link, with its default.

use std::time::Duration;

use crate::link::LinkError;
use crate::receiver::DEFAULT_STALE_AFTER_CYCLES;

/// Namespace of the nodes and topics when none is given (`--link ros2`).
pub const DEFAULT_NAMESPACE: &str = "/catenary";

/// Configuration of a [`Ros2Node`](super::Ros2Node) and its links.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Ros2Config {
    /// ROS namespace of the node and its topics, e.g. `/catenary`; topics
    /// are `<namespace>/pantograph_<i>/{measurement,command}`.
    pub namespace: String,
    /// DDS domain (what `ROS_DOMAIN_ID` selects in ROS 2), 0 to 232.
    pub domain_id: u16,
    /// Restrict DDS to the loopback interface (127.0.0.1): only it is used
    /// for multicast and announced in discovery, and SPDP also goes to the
    /// well-known localhost ports. Default `true`: no DDS traffic leaves the
    /// machine unless this is turned off on purpose.
    pub loopback_only: bool,
    /// Capacity of each lock-free hand-over queue between the cycle and the
    /// DDS thread, in messages (at least 4).
    pub queue_capacity: usize,
    /// DDS history depth (keep-last) of the publishers and subscriptions;
    /// 5 as in ROS 2's sensor-data profile.
    pub history_depth: usize,
    /// Empty polls before the peer is reported stale.
    pub stale_after_cycles: u64,
    /// How long `open` waits for the peer's endpoints to be discovered
    /// (it returns `Ok` without them: a missing peer shows as stale).
    pub peer_timeout: Duration,
    /// How long `open` keeps discarding what arrives before it starts
    /// delivering: samples sent while this end was closed may still be in
    /// flight through the DDS threads.
    pub reopen_settle: Duration,
    /// How service requests and replies carry their request id: as ROS 2 over Cyclone DDS
    /// (`rmw_cyclonedds`, the default) or as over Fast DDS (`rmw_fastrtps`, the RPC-over-DDS
    /// "enhanced" mapping); each is tested against its DDS vendor's library
    /// (tests/ros2_emulate.rs).
    pub service_mapping: ServiceMapping,
}

/// Which ROS 2 middleware's encoding of a service call the operator services speak.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum ServiceMapping {
    /// `rmw_cyclonedds`: the request id in a 16-byte header of the payload.
    #[default]
    Cyclone,
    /// `rmw_fastrtps` (and RTI Connext's "extended"): the request id in the RTPS inline QoS.
    Enhanced,
}

impl Default for Ros2Config {
    fn default() -> Self {
        Self {
            namespace: DEFAULT_NAMESPACE.to_owned(),
            domain_id: 0,
            loopback_only: true,
            queue_capacity: 64,
            history_depth: 5,
            stale_after_cycles: DEFAULT_STALE_AFTER_CYCLES,
            peer_timeout: Duration::from_secs(3),
            reopen_settle: Duration::from_millis(20),
            service_mapping: ServiceMapping::default(),
        }
    }
}

impl Ros2Config {
    /// The default configuration in `namespace` (a leading `/` is added
    /// when missing).
    pub fn with_namespace(namespace: &str) -> Self {
        let namespace = if namespace.starts_with('/') {
            namespace.to_owned()
        } else {
            format!("/{namespace}")
        };
        Self {
            namespace,
            ..Self::default()
        }
    }

    /// Checks the ranges; the message names the offending field.
    ///
    /// # Errors
    ///
    /// [`LinkError::InvalidConfig`] for a bad namespace, a domain above 232,
    /// a queue below 4 or a zero history depth.
    pub fn validate(&self) -> Result<(), LinkError> {
        let bad = |m: String| Err(LinkError::InvalidConfig(format!("ros2: {m}")));
        let ns = &self.namespace;
        let ok_token = |t: &str| {
            t.starts_with(|c: char| c.is_ascii_alphabetic() || c == '_')
                && t.chars().all(|c| c.is_ascii_alphanumeric() || c == '_')
                && !t.contains("__")
        };
        if !ns.starts_with('/') || (ns.len() > 1 && !ns[1..].split('/').all(ok_token)) {
            return bad(format!(
                "namespace `{ns}`: expected `/` followed by `/`-separated names of letters, \
                 digits and `_` (e.g. `/catenary`)"
            ));
        }
        if self.domain_id > 232 {
            return bad(format!("domain_id = {} exceeds 232", self.domain_id));
        }
        if self.queue_capacity < 4 {
            return bad(format!(
                "queue_capacity = {} is below 4",
                self.queue_capacity
            ));
        }
        if self.history_depth == 0 {
            return bad("history_depth = 0, expected at least 1".to_owned());
        }
        Ok(())
    }

    /// Fully qualified ROS name of channel `channel`'s topic `base`.
    pub(super) fn topic_name(&self, channel: u32, base: &str) -> String {
        let ns = self.namespace.trim_end_matches('/');
        format!("{ns}/pantograph_{channel}/{base}")
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn namespaces_are_checked() {
        assert!(Ros2Config::default().validate().is_ok());
        assert!(Ros2Config::with_namespace("rig_a/left").validate().is_ok());
        assert!(Ros2Config::with_namespace("/").validate().is_ok());
        for bad in ["/9x", "/a//b", "/a-b", "/a/"] {
            let e = Ros2Config::with_namespace(bad).validate().unwrap_err();
            assert!(e.to_string().contains(bad), "{e}");
        }
        assert_eq!(
            Ros2Config::default().topic_name(1, "command"),
            "/catenary/pantograph_1/command"
        );
        assert_eq!(
            Ros2Config::with_namespace("/").topic_name(0, "measurement"),
            "/pantograph_0/measurement"
        );
    }
}
