//! CAN transport (feature `can`): the messages as scaled-integer CAN
//! frames described by `configs/can/catenary.dbc`, over SocketCAN
//! (`can:IFACE[,fd]`) or the socketcand TCP protocol
//! (`socketcand:HOST:PORT`).
//!
//! Layers, bottom up:
//!
//! * [`CanFrame`], [`CanBackend`]: raw classic or FD frames in and out,
//!   never blocking. Backends: [`SocketCanBackend`] (a non-blocking raw
//!   socket) and [`SocketcandPort`] (one channel of a [`SocketcandBus`],
//!   whose I/O runs in a set-up-time thread behind lock-free queues).
//! * [`layout`], [`CanMessage`]: the frame layouts and the mapping of
//!   [`RigMeasurement`]/[`RigCommand`] to frames; [`Decoder`] checks
//!   identifiers and lengths, reassembles two-frame messages only when both
//!   halves carry the same counter, unwraps the narrow counter into `seq`
//!   and stamps the receipt time (CLOCK_MONOTONIC ns).
//! * [`CanLink`]: the [`Link`](crate::Link) of one pantograph channel,
//!   with the crate's [`FrameReceiver`](crate::FrameReceiver) for sequence
//!   tracking and staleness.
//! * [`busload`]: the start-up bus-load check.
//!
//! # Real-time
//!
//! `send`, `poll`, `poll_latest` and `stats` are real-time safe (no
//! allocation, no blocking; the socketcand I/O happens in its own thread).
//! Constructors, `open` and `close` are set-up time (`open` waits
//! [`socketcand::SETTLE`] on socketcand to discard frames in flight).

mod backend;
mod bits;
pub mod busload;
mod codec;
mod decoder;
mod frame;
pub mod layout;
mod link;
mod signal;
mod socketcan_backend;
pub mod socketcand;
mod stats;
mod unwrap;

pub use backend::{BusCounters, CanBackend, TxFull, monotonic_ns};
pub use codec::{CanDecodeError, CanMessage, decode_heartbeat, encode_heartbeat};
pub use decoder::{Decoder, Step};
pub use frame::{CLASSIC_MAX_LEN, CanFrame, FD_LENGTHS, FD_MAX_LEN, valid_len};
pub use layout::Profile;
pub use link::{CanLink, MAX_FRAMES_PER_POLL};
pub use signal::{Encoded, Field, Signal};
pub use socketcan_backend::SocketCanBackend;
pub use socketcand::{End, SocketcandBus, SocketcandPort};
pub use stats::CanStats;
pub use unwrap::CounterUnwrapper;

use crate::link::LinkError;
use crate::receiver::DEFAULT_STALE_AFTER_CYCLES;
use crate::{RigCommand, RigMeasurement};

/// The emulator's end over backend `B`: sends commands, receives measurements.
pub type CanEmulatorEnd<B> = CanLink<RigCommand, RigMeasurement, B>;
/// The rig's end over backend `B`: sends measurements, receives commands.
pub type CanRigEnd<B> = CanLink<RigMeasurement, RigCommand, B>;

/// Identifiers one end receives on `channel`.
fn incoming_ids(emulator: bool, channel: u32) -> Vec<u32> {
    let bases: &[u32] = if emulator {
        &[
            layout::ID_MEASUREMENT_A,
            layout::ID_MEASUREMENT_B,
            layout::ID_MEASUREMENT_FD,
            layout::ID_HEARTBEAT_RIG,
        ]
    } else {
        &[
            layout::ID_COMMAND,
            layout::ID_COMMAND_FD,
            layout::ID_HEARTBEAT_EMULATOR,
        ]
    };
    bases.iter().map(|b| b + channel).collect()
}

fn check_channel(channel: u32) -> Result<(), LinkError> {
    if channel < layout::MAX_CHANNELS {
        Ok(())
    } else {
        Err(LinkError::InvalidConfig(format!(
            "CAN channel {channel} out of range 0..{}",
            layout::MAX_CHANNELS
        )))
    }
}

/// The emulator end of pantograph `channel` on socketcand bus `bus`
/// (made with [`SocketcandBus::listen`]).
///
/// # Errors
///
/// `channel` is not on the bus.
pub fn socketcand_emulator_end(
    bus: &SocketcandBus,
    channel: u32,
    profile: Profile,
) -> Result<CanEmulatorEnd<SocketcandPort>, LinkError> {
    check_channel(channel)?;
    Ok(CanLink::new(
        bus.port(channel)?,
        profile,
        channel,
        true,
        DEFAULT_STALE_AFTER_CYCLES,
    ))
}

/// The rig end of pantograph `channel` on socketcand bus `bus` (made with
/// [`SocketcandBus::connect`]).
///
/// # Errors
///
/// `channel` is not on the bus.
pub fn socketcand_rig_end(
    bus: &SocketcandBus,
    channel: u32,
    profile: Profile,
) -> Result<CanRigEnd<SocketcandPort>, LinkError> {
    check_channel(channel)?;
    Ok(CanLink::new(
        bus.port(channel)?,
        profile,
        channel,
        false,
        DEFAULT_STALE_AFTER_CYCLES,
    ))
}

/// The emulator end of pantograph `channel` on SocketCAN interface `iface`
/// (CAN FD frames when `fd`).
///
/// # Errors
///
/// The interface cannot be opened, or `channel` is out of range.
pub fn socketcan_emulator_end(
    iface: &str,
    fd: bool,
    channel: u32,
) -> Result<CanEmulatorEnd<SocketCanBackend>, LinkError> {
    check_channel(channel)?;
    let b = SocketCanBackend::open(iface, fd, &incoming_ids(true, channel))?;
    let profile = if fd { Profile::Fd } else { Profile::Classic };
    Ok(CanLink::new(
        b,
        profile,
        channel,
        true,
        DEFAULT_STALE_AFTER_CYCLES,
    ))
}

/// The rig end of pantograph `channel` on SocketCAN interface `iface`.
///
/// # Errors
///
/// The interface cannot be opened, or `channel` is out of range.
pub fn socketcan_rig_end(
    iface: &str,
    fd: bool,
    channel: u32,
) -> Result<CanRigEnd<SocketCanBackend>, LinkError> {
    check_channel(channel)?;
    let b = SocketCanBackend::open(iface, fd, &incoming_ids(false, channel))?;
    let profile = if fd { Profile::Fd } else { Profile::Classic };
    Ok(CanLink::new(
        b,
        profile,
        channel,
        false,
        DEFAULT_STALE_AFTER_CYCLES,
    ))
}

/// The emulator ends of pantographs `0..channels` on one socketcand server
/// listening on `addr` (`HOST:PORT`): what `--link socketcand:HOST:PORT`
/// gives the emulator. The links keep the server alive; frames sent before
/// a peer connects are dropped (counted in [`BusCounters::tx_unconnected`]).
///
/// # Errors
///
/// `addr` cannot be bound, or `channels` is out of range.
pub fn socketcand_emulator_links(
    addr: &str,
    channels: u32,
    profile: Profile,
) -> Result<Vec<CanEmulatorEnd<SocketcandPort>>, LinkError> {
    let bus = SocketcandBus::listen(addr, channels)?;
    (0..channels)
        .map(|i| socketcand_emulator_end(&bus, i, profile))
        .collect()
}

/// The rig ends of pantographs `0..channels`, connected to the socketcand
/// server at `addr` (retrying for up to `timeout`).
///
/// # Errors
///
/// No server answered in time, the handshake failed, or `channels` is out
/// of range.
pub fn socketcand_rig_links(
    addr: &str,
    channels: u32,
    profile: Profile,
    timeout: std::time::Duration,
) -> Result<Vec<CanRigEnd<SocketcandPort>>, LinkError> {
    let bus = SocketcandBus::connect(addr, channels, timeout)?;
    (0..channels)
        .map(|i| socketcand_rig_end(&bus, i, profile))
        .collect()
}

/// The emulator end of pantograph `channel` on the socketcand server at
/// `addr`, shared by every channel of this process
/// ([`SocketcandBus::shared`]): the per-channel constructor for
/// `--link socketcand:HOST:PORT`.
///
/// # Errors
///
/// `addr` cannot be bound, or `channel` is out of range.
pub fn socketcand_emulator_end_at(
    addr: &str,
    channel: u32,
    profile: Profile,
) -> Result<CanEmulatorEnd<SocketcandPort>, LinkError> {
    check_channel(channel)?;
    let bus = SocketcandBus::shared(addr, End::Emulator, std::time::Duration::ZERO)?;
    socketcand_emulator_end(&bus, channel, profile)
}

/// The rig end of pantograph `channel`, connected (within `timeout`, once
/// per process and address) to the socketcand server at `addr`.
///
/// # Errors
///
/// No server answered in time, the handshake failed, or `channel` is out
/// of range.
pub fn socketcand_rig_end_at(
    addr: &str,
    channel: u32,
    profile: Profile,
    timeout: std::time::Duration,
) -> Result<CanRigEnd<SocketcandPort>, LinkError> {
    check_channel(channel)?;
    let bus = SocketcandBus::shared(addr, End::Rig, timeout)?;
    socketcand_rig_end(&bus, channel, profile)
}
