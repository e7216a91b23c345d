//! [`Iceoryx2Config`]: service naming and the quality of service.

use crate::link::LinkError;
use crate::receiver::DEFAULT_STALE_AFTER_CYCLES;

/// The service QoS both ends (and any other-language peer) must agree on.
/// iceoryx2 refuses to open a service whose overflow behaviour differs, or
/// whose limits are below those requested.
pub mod qos {
    /// No overwriting of unread samples: a full subscriber buffer refuses
    /// new ones, so a slow reader yields back-pressure on the sender
    /// instead of silently losing its oldest samples.
    pub const SAFE_OVERFLOW: bool = false;
    /// No history: a subscriber that connects (or reopens) late gets
    /// nothing sent before it existed.
    pub const HISTORY_SIZE: usize = 0;
    /// Samples a subscriber may hold at once (the link copies each payload
    /// out and releases the sample immediately).
    pub const SUBSCRIBER_MAX_BORROWED_SAMPLES: usize = 2;
    /// One publisher per service: a second emulator (or rig) on the same
    /// prefix fails at `open` instead of interleaving its messages.
    pub const MAX_PUBLISHERS: usize = 1;
    /// The peer plus up to three monitors.
    pub const MAX_SUBSCRIBERS: usize = 4;
    /// Nodes that may open one service.
    pub const MAX_NODES: usize = 8;
    /// Default subscriber buffer (samples queued per subscriber before
    /// back-pressure): 64 cycles, 32 ms at 2 kHz. A reader descheduled for
    /// longer loses samples (counted as back-pressure at the sender and as
    /// gaps at the receiver). 16 cycles at 1 kHz were shorter than the
    /// 17.7 ms stall measured on a shared 2-core VM.
    pub const DEFAULT_BUFFER_SIZE: usize = 64;
}

/// Where an iceoryx2 link's services live and how deep their queues are.
///
/// Pantograph `i` uses the services `<prefix>/pantograph<i>/measurement`
/// (rig → emulator) and `<prefix>/pantograph<i>/command` (emulator → rig).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Iceoryx2Config {
    /// Service-name prefix, `catenary` by default (the `PREFIX` of
    /// `--link iceoryx2:PREFIX`); may contain `/`.
    pub prefix: String,
    /// Samples each subscriber buffers (and the most a poll examines).
    pub buffer_size: usize,
    /// Empty polls before the peer is reported stale.
    pub stale_after_cycles: u64,
}

impl Default for Iceoryx2Config {
    fn default() -> Self {
        Self::with_prefix(Self::DEFAULT_PREFIX)
    }
}

impl Iceoryx2Config {
    /// The default service-name prefix.
    pub const DEFAULT_PREFIX: &'static str = "catenary";

    /// Default settings with service-name prefix `prefix`.
    pub fn with_prefix(prefix: &str) -> Self {
        Self {
            prefix: prefix.to_owned(),
            buffer_size: qos::DEFAULT_BUFFER_SIZE,
            stale_after_cycles: DEFAULT_STALE_AFTER_CYCLES,
        }
    }

    /// The service name of `topic` (`measurement` or `command`) for
    /// pantograph `pantograph`.
    pub fn service_name(&self, pantograph: u32, topic: &str) -> String {
        format!("{}/pantograph{pantograph}/{topic}", self.prefix)
    }

    /// Checks the prefix and the buffer size.
    ///
    /// # Errors
    ///
    /// [`LinkError::InvalidConfig`] naming the offending value.
    pub fn validate(&self) -> Result<(), LinkError> {
        let p = &self.prefix;
        if p.is_empty() || p.starts_with('/') || p.ends_with('/') || p.contains("//") {
            return Err(LinkError::InvalidConfig(format!(
                "iceoryx2 prefix `{p}`: expected non-empty names separated by single `/`"
            )));
        }
        if !p
            .chars()
            .all(|c| c.is_ascii_alphanumeric() || "/_-.".contains(c))
        {
            return Err(LinkError::InvalidConfig(format!(
                "iceoryx2 prefix `{p}`: expected only ASCII letters, digits and `/_-.`"
            )));
        }
        if self.buffer_size == 0 || self.buffer_size > 1024 {
            return Err(LinkError::InvalidConfig(format!(
                "iceoryx2 buffer_size {}: expected 1..=1024",
                self.buffer_size
            )));
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_and_validation() {
        let c = Iceoryx2Config::default();
        assert_eq!(c.service_name(2, "command"), "catenary/pantograph2/command");
        assert!(c.validate().is_ok());
        for bad in ["", "/a", "a/", "a//b", "a b", "ä"] {
            let e = Iceoryx2Config::with_prefix(bad).validate().unwrap_err();
            assert!(e.to_string().contains("prefix"), "{bad}: {e}");
        }
        let mut c = Iceoryx2Config::with_prefix("lab/rig-1");
        assert!(c.validate().is_ok());
        c.buffer_size = 0;
        assert!(
            c.validate()
                .unwrap_err()
                .to_string()
                .contains("buffer_size")
        );
    }
}
