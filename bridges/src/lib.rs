//! Link layer between the catenary emulator and the hardware-in-the-loop
//! test rig. Knows nothing of catenaries: it moves two fixed-size messages
//! every cycle (1–10 kHz) and reports what went wrong.
//!
//! - Messages: [`RigMeasurement`] (rig → emulator) and [`RigCommand`]
//!   (emulator → rig), `#[repr(C)]`, `Copy`, with a fixed-size
//!   little-endian encoding sealed by a CRC-32C ([`wire`]).
//! - [`Link`]: the trait every transport implements (`open`/`close` at
//!   set-up, non-blocking `send`/`poll` per cycle, [`LinkStats`]), with
//!   [`EmulatorLink`]/[`RigLink`] for the two ends.
//! - [`SequenceTracker`]: classifies received sequence numbers (in order,
//!   duplicate, out of order, gap).
//! - [`FrameReceiver`]: the transport-independent receive half (decode,
//!   reject, classify, staleness) for transports to reuse.
//! - [`PeerRate`]: the peer's message rate relative to our cycles (a rig at another rate).
//! - [`loopback`]: an in-process pair with deterministic fault injection.
//! - [`conformance`]: the suite every transport runs in its tests.
//! - [`LinkSpec`]: which transport, parsed from a `--link` text.
//! - [`OperatorPanel`]: an operator's start/stop requests to the loop, and its state back
//!   (served over ROS 2 by `ros2::Ros2Node::operator_panel` when that feature is on).
//!
//! ```
//! use catenary_bridges::loopback::{self, FaultConfig};
//! use catenary_bridges::{Link, Poll, RigCommand, RigMeasurement, SeqClass, StatusFlags};
//!
//! let (mut emulator, mut rig) = loopback::pair(8, FaultConfig::NONE)?;
//! emulator.open()?;
//! rig.open()?;
//!
//! // One cycle on the rig side: publish a measurement.
//! let m = RigMeasurement {
//!     seq: 1,
//!     status: StatusFlags::VALID,
//!     contact_force_n: 120.0,
//!     ..RigMeasurement::default()
//! };
//! rig.send(&m).expect("queue has room");
//!
//! // One cycle on the emulator side: read it, answer with a command.
//! match emulator.poll() {
//!     Poll::Ready(r) => {
//!         assert_eq!(r.msg.contact_force_n, 120.0);
//!         assert_eq!(r.class, SeqClass::First);
//!     }
//!     other => panic!("expected a measurement, got {other:?}"),
//! }
//! emulator.send(&RigCommand { seq: 1, cw_height_m: 5.3, ..RigCommand::default() })
//!     .expect("queue has room");
//! assert_eq!(rig.poll().message().map(|c| c.cw_height_m), Some(5.3));
//!
//! // Nothing more: polls return at once, and a silent peer turns stale.
//! assert!(emulator.poll().is_empty());
//! assert_eq!(emulator.stats().received, 1);
//! # Ok::<(), catenary_bridges::LinkError>(())
//! ```
//!
//! # Real-time
//!
//! Set-up-time calls (`loopback::pair`, `Link::open`, `Link::close`,
//! constructors) may allocate and block and return [`LinkError`].
//! Cycle-time calls (`Link::send`, `Link::poll`, `Link::poll_latest`,
//! `Link::stats`, encoding, decoding, [`SequenceTracker`],
//! [`FrameReceiver`]) never block and never allocate; their errors
//! ([`SendError`], [`DecodeError`]) are `Copy` enums. A silent peer is
//! reported as stale ([`Poll::Empty`]), a full queue as
//! [`SendError::BackPressure`].
//!
//! # Features
//!
//! `serde` (default): `Serialize`/`Deserialize` on messages, flags and
//! counters (for logs and configs; the wire format does not use serde).

#![warn(missing_docs)]

#[cfg(feature = "can")]
pub mod can;
mod command;
pub mod conformance;
pub mod control;
mod crc;
#[cfg(feature = "iceoryx2")]
pub mod iceoryx2;
mod link;
pub mod loopback;
mod measurement;
mod peer_rate;
mod receiver;
#[cfg(feature = "ros2")]
pub mod ros2;
mod sequence;
pub mod spec;
mod stats;
mod status;
pub mod wire;

pub use command::{CommandMode, RigCommand};
pub use control::{OperatorPanel, OperatorRequest, PanelStatus};
pub use crc::crc32c;
pub use link::{EmulatorLink, Link, LinkError, Message, Poll, Received, RigLink, SendError};
pub use measurement::RigMeasurement;
pub use peer_rate::PeerRate;
pub use receiver::{DEFAULT_STALE_AFTER_CYCLES, FrameReceiver};
pub use sequence::{SEQ_WINDOW, SeqClass, SeqCounters, SequenceTracker};
pub use spec::{LinkSpec, LinkSpecError, Ros2Rmw};
pub use stats::{LinkStats, RejectCounts};
pub use status::StatusFlags;
pub use wire::{DecodeError, Wire};
