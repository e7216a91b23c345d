//! iceoryx2 shared-memory transport (feature `iceoryx2`): zero-copy
//! publish/subscribe between processes on one machine.
//!
//! Per pantograph channel `i`, two services (see [`Iceoryx2Config`]):
//!
//! | service                                | payload               | publisher |
//! |----------------------------------------|-----------------------|-----------|
//! | `<prefix>/pantograph<i>/command`       | [`CommandSample`]     | emulator  |
//! | `<prefix>/pantograph<i>/measurement`   | [`MeasurementSample`] | rig       |
//!
//! The payloads are `#[repr(C)]` with iceoryx2 type names
//! (`catenary::CommandSample`, `catenary::MeasurementSample`) that a
//! Python `ctypes.Structure` can match (`examples/iceoryx2_client.py`).
//! Received payloads are validated (finite floats, known mode) and
//! classified by sequence number like every other transport's frames
//! ([`poll_samples`], [`poll_latest_samples`]: the receive path without
//! shared memory, fuzzed with every bit pattern by
//! `bridges/tests/iceoryx2_fuzz.rs`).
//!
//! QoS ([`qos`]): no safe overflow, history 0, the publisher discards for
//! a full subscriber instead of retrying. A reader that falls behind makes
//! `send` return [`SendError::BackPressure`](crate::SendError) once its
//! buffer is full; nothing ever blocks.
//!
//! Real-time caveat: the receive side allocates nothing, but each `send`
//! makes one small heap allocation inside iceoryx2 0.10.0 (see
//! [`Iceoryx2Link`]). `docs/transports/iceoryx2.md` has the details.
//!
//! ```no_run
//! use catenary_bridges::iceoryx2::{self, Iceoryx2Config};
//! use catenary_bridges::{Link, RigCommand};
//!
//! let config = Iceoryx2Config::with_prefix("lab");
//! let mut emulator = iceoryx2::emulator_link(&config, 0)?;
//! emulator.open()?;
//! emulator.send(&RigCommand { seq: 1, cw_height_m: 5.3, ..RigCommand::default() }).ok();
//! let _ = emulator.poll(); // a measurement, or Empty
//! # Ok::<(), catenary_bridges::LinkError>(())
//! ```

mod config;
mod end;
mod payload;
mod receive;

pub use config::{Iceoryx2Config, qos};
pub use end::Iceoryx2Link;
pub use payload::{CommandSample, MeasurementSample, ShmMessage};
pub use receive::{poll_latest_samples, poll_samples};

use crate::link::LinkError;
use crate::{RigCommand, RigMeasurement};

/// The emulator's end: sends [`RigCommand`], receives [`RigMeasurement`].
pub type EmulatorEnd = Iceoryx2Link<RigCommand, RigMeasurement>;
/// The rig's end: sends [`RigMeasurement`], receives [`RigCommand`].
pub type RigEnd = Iceoryx2Link<RigMeasurement, RigCommand>;

/// The emulator's end for pantograph `pantograph`, closed.
///
/// # Errors
///
/// [`LinkError::InvalidConfig`] for a bad prefix or buffer size,
/// [`LinkError::Transport`] when iceoryx2 cannot create the node or open
/// the services (e.g. a peer created them with another payload or QoS).
pub fn emulator_link(config: &Iceoryx2Config, pantograph: u32) -> Result<EmulatorEnd, LinkError> {
    Iceoryx2Link::new(
        config,
        pantograph,
        &format!("catenary-emulator-{pantograph}"),
    )
}

/// The rig's end for pantograph `pantograph`, closed.
///
/// # Errors
///
/// As [`emulator_link`].
pub fn rig_link(config: &Iceoryx2Config, pantograph: u32) -> Result<RigEnd, LinkError> {
    Iceoryx2Link::new(config, pantograph, &format!("catenary-rig-{pantograph}"))
}
