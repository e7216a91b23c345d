//! [`LinkSpec`]: which transport a link uses, parsed from the command line's `--link`.
//!
//! | text | transport |
//! |---|---|
//! | `loopback` | in-process pair (the simulated rig in the same process) |
//! | `iceoryx2` or `iceoryx2:PREFIX` | iceoryx2 shared memory, services under `PREFIX` (default `catenary`) |
//! | `ros2` or `ros2:NAMESPACE[,domain=N][,rmw=cyclonedds\|fastrtps]` | ROS 2 node in `NAMESPACE` (default `/catenary`), DDS domain `N` (0–232; default: the program's choice, e.g. `ROS_DOMAIN_ID`); its services encode the request id as that ROS 2 middleware does (default `cyclonedds`) |
//! | `can:IFACE[,fd][,bitrate=BPS][,dbitrate=BPS]` | SocketCAN interface, classic CAN or CAN FD, with the bus's bit rates for the start-up bus-load check (default 1 Mbit/s, FD data phase 2 Mbit/s) |
//! | `socketcand:HOST:PORT[,fd]` | socketcand protocol over TCP, classic CAN or CAN FD frames |
//!
//! Parsing is set-up time and allocates; it knows nothing of which transports this build
//! contains (the code that opens the link says so).

use core::fmt;
use core::str::FromStr;

/// Default iceoryx2 service prefix.
pub const DEFAULT_ICEORYX2_PREFIX: &str = "catenary";
/// Default ROS 2 namespace.
pub const DEFAULT_ROS2_NAMESPACE: &str = "/catenary";
/// Default nominal CAN bit rate assumed by the bus-load check [bit/s].
pub const DEFAULT_CAN_BITRATE_BPS: u32 = 1_000_000;
/// Default CAN FD data-phase bit rate assumed by the bus-load check [bit/s].
pub const DEFAULT_CAN_DATA_BITRATE_BPS: u32 = 2_000_000;

/// A transport and its address, as given to `--link`.
#[derive(Debug, Clone, PartialEq, Eq, Hash)]
#[non_exhaustive]
pub enum LinkSpec {
    /// In-process loopback pair.
    Loopback,
    /// iceoryx2 shared memory.
    Iceoryx2 {
        /// Service-name prefix (no leading or trailing `/`).
        prefix: String,
    },
    /// ROS 2 (DDS on loopback only).
    Ros2 {
        /// Node namespace, starting with `/`.
        namespace: String,
        /// DDS domain, when given (0–232).
        domain_id: Option<u16>,
        /// Whose encoding of a service call the node's services speak.
        rmw: Ros2Rmw,
    },
    /// SocketCAN.
    Can {
        /// Interface name, e.g. `vcan0`.
        iface: String,
        /// CAN FD frames instead of classic CAN.
        fd: bool,
        /// Nominal bit rate of the bus [bit/s], for the bus-load check.
        bitrate_bps: u32,
        /// CAN FD data-phase bit rate [bit/s], for the bus-load check.
        data_bitrate_bps: u32,
    },
    /// socketcand protocol over TCP.
    Socketcand {
        /// Host name or address.
        host: String,
        /// TCP port.
        port: u16,
        /// CAN FD frames instead of classic CAN (both ends must agree).
        fd: bool,
    },
}

/// The ROS 2 middleware (`RMW_IMPLEMENTATION`) whose conventions for a service call the
/// node's services follow: where the request id travels. Topics are the same for both.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
pub enum Ros2Rmw {
    /// `rmw_cyclonedds_cpp`: the request id in a 16-byte header of the payload.
    #[default]
    CycloneDds,
    /// `rmw_fastrtps_cpp` (Fast DDS): the request id in the RTPS inline QoS (sample identity
    /// and related sample identity), no header.
    FastRtps,
}

impl Ros2Rmw {
    /// The name `rmw=` takes (`cyclonedds`, `fastrtps`).
    pub const fn name(self) -> &'static str {
        match self {
            Self::CycloneDds => "cyclonedds",
            Self::FastRtps => "fastrtps",
        }
    }
}

/// Why a `--link` text does not parse; the message names the text and what was expected.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("--link `{text}`: expected {expected}")]
pub struct LinkSpecError {
    /// The text given.
    pub text: String,
    /// What was expected instead (for an unknown option: its name and the accepted ones).
    pub expected: String,
}

impl LinkSpec {
    /// Short transport name (`loopback`, `iceoryx2`, `ros2`, `can`, `socketcand`).
    pub const fn transport(&self) -> &'static str {
        match self {
            Self::Loopback => "loopback",
            Self::Iceoryx2 { .. } => "iceoryx2",
            Self::Ros2 { .. } => "ros2",
            Self::Can { .. } => "can",
            Self::Socketcand { .. } => "socketcand",
        }
    }

    /// Whether the peer lives in this process (only the loopback link).
    pub const fn is_in_process(&self) -> bool {
        matches!(self, Self::Loopback)
    }
}

fn err(text: &str, expected: &str) -> LinkSpecError {
    LinkSpecError {
        text: text.to_string(),
        expected: expected.to_string(),
    }
}

/// An option after the address that the transport does not know (or given twice): named,
/// with the ones `form` accepts.
fn unknown_option(text: &str, option: &str, accepted: &str, form: &str) -> LinkSpecError {
    LinkSpecError {
        text: text.to_string(),
        expected: format!(
            "{form}; the option `{option}` is unknown or given twice (accepted, each once: \
             {accepted})"
        ),
    }
}

/// A name of letters, digits, `_`, `-` and inner `/` separators (no empty segment).
fn valid_name(s: &str) -> bool {
    !s.is_empty()
        && s.split('/').all(|seg| {
            !seg.is_empty()
                && seg
                    .chars()
                    .all(|c| c.is_ascii_alphanumeric() || c == '_' || c == '-')
        })
}

impl FromStr for LinkSpec {
    type Err = LinkSpecError;

    fn from_str(text: &str) -> Result<Self, Self::Err> {
        let (kind, rest) = match text.split_once(':') {
            Some((k, r)) => (k, Some(r)),
            None => (text, None),
        };
        match (kind, rest) {
            ("loopback", None) => Ok(Self::Loopback),
            ("loopback", Some(_)) => Err(err(text, "`loopback` without an address")),
            ("iceoryx2", None) => Ok(Self::Iceoryx2 {
                prefix: DEFAULT_ICEORYX2_PREFIX.to_string(),
            }),
            ("iceoryx2", Some(p)) if valid_name(p) => Ok(Self::Iceoryx2 {
                prefix: p.to_string(),
            }),
            ("iceoryx2", Some(_)) => Err(err(
                text,
                "iceoryx2:PREFIX with a prefix of letters, digits, `_`, `-` and inner `/`",
            )),
            ("ros2", None) => Ok(Self::Ros2 {
                namespace: DEFAULT_ROS2_NAMESPACE.to_string(),
                domain_id: None,
                rmw: Ros2Rmw::default(),
            }),
            ("ros2", Some(r)) => {
                const FORM: &str = "ros2:NAMESPACE[,domain=N][,rmw=cyclonedds|fastrtps] with a \
                                    namespace of letters, digits, `_` and inner `/` and a \
                                    domain 0 to 232";
                let mut parts = r.split(',');
                let ns = parts.next().unwrap_or("");
                let bare = ns.strip_prefix('/').unwrap_or(ns);
                if !valid_name(bare) || bare.contains('-') {
                    return Err(err(text, FORM));
                }
                let (mut domain_id, mut rmw) = (None, None);
                for opt in parts {
                    match opt.split_once('=') {
                        Some(("domain", v)) if domain_id.is_none() => {
                            let d = v.parse::<u16>().ok().filter(|&d| d <= 232);
                            domain_id = Some(d.ok_or_else(|| err(text, FORM))?);
                        }
                        Some(("rmw", v)) if rmw.is_none() => {
                            rmw = Some(match v {
                                "cyclonedds" => Ros2Rmw::CycloneDds,
                                "fastrtps" => Ros2Rmw::FastRtps,
                                _ => return Err(err(text, FORM)),
                            });
                        }
                        _ => {
                            return Err(unknown_option(
                                text,
                                opt,
                                "domain=N, rmw=cyclonedds|fastrtps",
                                FORM,
                            ));
                        }
                    }
                }
                Ok(Self::Ros2 {
                    namespace: format!("/{bare}"),
                    domain_id,
                    rmw: rmw.unwrap_or_default(),
                })
            }
            ("can", Some(r)) => {
                const FORM: &str = "can:IFACE[,fd][,bitrate=BPS][,dbitrate=BPS] (e.g. can:vcan0,fd,bitrate=1000000)";
                let mut parts = r.split(',');
                let iface = parts.next().unwrap_or("");
                let (mut fd, mut bitrate_bps, mut data_bitrate_bps) =
                    (false, DEFAULT_CAN_BITRATE_BPS, DEFAULT_CAN_DATA_BITRATE_BPS);
                for opt in parts {
                    let rate = |v: &str| {
                        v.parse::<u32>()
                            .ok()
                            .filter(|&b| (10_000..=20_000_000).contains(&b))
                    };
                    match opt.split_once('=') {
                        None if opt == "fd" => fd = true,
                        Some(("bitrate", v)) => {
                            bitrate_bps = rate(v).ok_or_else(|| {
                                err(text, "bitrate=BPS between 10000 and 20000000")
                            })?
                        }
                        Some(("dbitrate", v)) => {
                            data_bitrate_bps = rate(v).ok_or_else(|| {
                                err(text, "dbitrate=BPS between 10000 and 20000000")
                            })?
                        }
                        _ => {
                            return Err(unknown_option(
                                text,
                                opt,
                                "fd, bitrate=BPS, dbitrate=BPS",
                                FORM,
                            ));
                        }
                    }
                }
                // Linux interface names: at most 15 bytes, no '/', ':' or whitespace.
                if iface.is_empty()
                    || iface.len() > 15
                    || iface
                        .chars()
                        .any(|c| c == '/' || c == ':' || c.is_whitespace())
                {
                    return Err(err(text, "can:IFACE with an interface name of 1-15 bytes"));
                }
                Ok(Self::Can {
                    iface: iface.to_string(),
                    fd,
                    bitrate_bps,
                    data_bitrate_bps,
                })
            }
            ("can", None) => Err(err(text, "can:IFACE (e.g. can:vcan0)")),
            ("socketcand", Some(r)) => {
                const FORM: &str = "socketcand:HOST:PORT[,fd] (e.g. socketcand:127.0.0.1:29536)";
                // HOST:PORT, then options (a host holds no `,`, not even in `[IPv6]`).
                let mut parts = r.split(',');
                let r = parts.next().unwrap_or("");
                let mut fd = false;
                for opt in parts {
                    match opt {
                        "fd" if !fd => fd = true,
                        _ => return Err(unknown_option(text, opt, "fd", FORM)),
                    }
                }
                let (host, port) = r.rsplit_once(':').ok_or_else(|| {
                    err(
                        text,
                        "socketcand:HOST:PORT (e.g. socketcand:127.0.0.1:29536)",
                    )
                })?;
                let host = host
                    .strip_prefix('[')
                    .and_then(|h| h.strip_suffix(']'))
                    .unwrap_or(host);
                let port: u16 = port
                    .parse()
                    .map_err(|_| err(text, "socketcand:HOST:PORT[,fd] with a port 1-65535"))?;
                if host.is_empty() || port == 0 {
                    return Err(err(
                        text,
                        "socketcand:HOST:PORT with a host and a port 1-65535",
                    ));
                }
                Ok(Self::Socketcand {
                    host: host.to_string(),
                    port,
                    fd,
                })
            }
            ("socketcand", None) => Err(err(text, "socketcand:HOST:PORT")),
            _ => Err(err(
                text,
                "one of loopback, iceoryx2[:PREFIX], ros2[:NAMESPACE], can:IFACE[,fd], socketcand:HOST:PORT[,fd]",
            )),
        }
    }
}

impl fmt::Display for LinkSpec {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::Loopback => f.write_str("loopback"),
            Self::Iceoryx2 { prefix } => write!(f, "iceoryx2:{prefix}"),
            Self::Ros2 {
                namespace,
                domain_id,
                rmw,
            } => {
                write!(f, "ros2:{namespace}")?;
                if let Some(d) = domain_id {
                    write!(f, ",domain={d}")?;
                }
                if *rmw != Ros2Rmw::default() {
                    write!(f, ",rmw={}", rmw.name())?;
                }
                Ok(())
            }
            Self::Can {
                iface,
                fd,
                bitrate_bps,
                data_bitrate_bps,
            } => {
                write!(f, "can:{iface}")?;
                if *fd {
                    f.write_str(",fd")?;
                }
                if *bitrate_bps != DEFAULT_CAN_BITRATE_BPS {
                    write!(f, ",bitrate={bitrate_bps}")?;
                }
                if *data_bitrate_bps != DEFAULT_CAN_DATA_BITRATE_BPS {
                    write!(f, ",dbitrate={data_bitrate_bps}")?;
                }
                Ok(())
            }
            Self::Socketcand { host, port, fd } => {
                if host.contains(':') {
                    write!(f, "socketcand:[{host}]:{port}")?;
                } else {
                    write!(f, "socketcand:{host}:{port}")?;
                }
                if *fd {
                    f.write_str(",fd")?;
                }
                Ok(())
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parses_every_form_and_prints_it_back() {
        for (text, spec) in [
            ("loopback", LinkSpec::Loopback),
            (
                "iceoryx2",
                LinkSpec::Iceoryx2 {
                    prefix: "catenary".into(),
                },
            ),
            (
                "iceoryx2:bench/a-1",
                LinkSpec::Iceoryx2 {
                    prefix: "bench/a-1".into(),
                },
            ),
            (
                "ros2",
                LinkSpec::Ros2 {
                    namespace: "/catenary".into(),
                    domain_id: None,
                    rmw: Ros2Rmw::CycloneDds,
                },
            ),
            (
                "ros2:/rig_1",
                LinkSpec::Ros2 {
                    namespace: "/rig_1".into(),
                    domain_id: None,
                    rmw: Ros2Rmw::CycloneDds,
                },
            ),
            (
                "ros2:/lab,domain=42",
                LinkSpec::Ros2 {
                    namespace: "/lab".into(),
                    domain_id: Some(42),
                    rmw: Ros2Rmw::CycloneDds,
                },
            ),
            (
                "ros2:/lab,domain=42,rmw=fastrtps",
                LinkSpec::Ros2 {
                    namespace: "/lab".into(),
                    domain_id: Some(42),
                    rmw: Ros2Rmw::FastRtps,
                },
            ),
            (
                "ros2:/lab,rmw=fastrtps",
                LinkSpec::Ros2 {
                    namespace: "/lab".into(),
                    domain_id: None,
                    rmw: Ros2Rmw::FastRtps,
                },
            ),
            (
                "can:vcan0",
                LinkSpec::Can {
                    iface: "vcan0".into(),
                    fd: false,
                    bitrate_bps: 1_000_000,
                    data_bitrate_bps: 2_000_000,
                },
            ),
            (
                "can:can1,fd",
                LinkSpec::Can {
                    iface: "can1".into(),
                    fd: true,
                    bitrate_bps: 1_000_000,
                    data_bitrate_bps: 2_000_000,
                },
            ),
            (
                "can:can0,bitrate=500000",
                LinkSpec::Can {
                    iface: "can0".into(),
                    fd: false,
                    bitrate_bps: 500_000,
                    data_bitrate_bps: 2_000_000,
                },
            ),
            (
                "can:can0,fd,bitrate=500000,dbitrate=5000000",
                LinkSpec::Can {
                    iface: "can0".into(),
                    fd: true,
                    bitrate_bps: 500_000,
                    data_bitrate_bps: 5_000_000,
                },
            ),
            (
                "socketcand:127.0.0.1:29536",
                LinkSpec::Socketcand {
                    host: "127.0.0.1".into(),
                    port: 29536,
                    fd: false,
                },
            ),
            (
                "socketcand:[::1]:29536",
                LinkSpec::Socketcand {
                    host: "::1".into(),
                    port: 29536,
                    fd: false,
                },
            ),
            (
                "socketcand:127.0.0.1:29536,fd",
                LinkSpec::Socketcand {
                    host: "127.0.0.1".into(),
                    port: 29536,
                    fd: true,
                },
            ),
        ] {
            let parsed: LinkSpec = text.parse().unwrap();
            assert_eq!(parsed, spec, "{text}");
            let again: LinkSpec = parsed.to_string().parse().unwrap();
            assert_eq!(again, spec, "round trip of {text}");
        }
        assert_eq!(
            "ros2:rig".parse::<LinkSpec>().unwrap().to_string(),
            "ros2:/rig"
        );
    }

    #[test]
    fn bad_texts_are_refused_with_the_text_and_what_was_expected() {
        for text in [
            "",
            "udp",
            "loopback:x",
            "iceoryx2:",
            "iceoryx2:a//b",
            "iceoryx2:a b",
            "ros2:/a-b",
            "ros2:/a,domain=233",
            "ros2:/a,domain=x",
            "ros2:/a,domain=1,domain=2",
            "ros2:/a,qos=1",
            "ros2:/a,rmw=connext",
            "ros2:/a,rmw=fastrtps,rmw=cyclonedds",
            "can",
            "can:",
            "can:vcan0,xl",
            "can:vcan0,bitrate=fast",
            "can:vcan0,bitrate=0",
            "can:vcan0,dbitrate=99999999",
            "can:,fd",
            "can:averyveryverylongname",
            "socketcand",
            "socketcand:localhost",
            "socketcand:localhost:0",
            "socketcand:localhost:99999",
            "socketcand::29536",
            "socketcand:localhost:29536,xl",
            "socketcand:localhost:29536,fd,fd",
        ] {
            let e = text.parse::<LinkSpec>().unwrap_err();
            let msg = e.to_string();
            assert!(msg.contains(&format!("`{text}`")), "{msg}");
            assert!(!e.expected.is_empty());
        }
    }

    #[test]
    fn an_unknown_option_is_named_with_the_accepted_ones() {
        for (text, option, accepted) in [
            (
                "socketcand:127.0.0.1:29536,bogus",
                "bogus",
                "(accepted, each once: fd)",
            ),
            (
                "socketcand:[::1]:29536,fd,fd",
                "fd",
                "(accepted, each once: fd)",
            ),
            ("can:vcan0,xl", "xl", "fd, bitrate=BPS, dbitrate=BPS"),
            (
                "ros2:/a,qos=1",
                "qos=1",
                "domain=N, rmw=cyclonedds|fastrtps",
            ),
        ] {
            let msg = text.parse::<LinkSpec>().unwrap_err().to_string();
            assert!(
                msg.contains(&format!("the option `{option}` is unknown"))
                    && msg.contains(accepted),
                "{msg}"
            );
        }
        // The port is still checked on its own.
        let msg = "socketcand:localhost:99999,fd"
            .parse::<LinkSpec>()
            .unwrap_err()
            .to_string();
        assert!(msg.contains("port 1-65535"), "{msg}");
    }
}
