//! [`RigCommand`] and [`CommandMode`]: emulator → rig, once per cycle.

use crate::link::Message;
use crate::status::StatusFlags;
use crate::wire::{DecodeError, Wire, Writer, open_frame};

/// What the rig's actuator should track.
#[repr(u32)]
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub enum CommandMode {
    /// Track the contact-wire height and velocity (`cw_height_m`,
    /// `cw_velocity_mps`).
    #[default]
    CwHeight = 1,
    /// Track the contact force (`contact_force_n`).
    ContactForce = 2,
}

impl CommandMode {
    /// Raw value on the wire.
    pub const fn to_raw(self) -> u32 {
        self as u32
    }

    /// Parses a raw wire value.
    ///
    /// # Errors
    ///
    /// [`DecodeError::UnknownMode`] for any value other than 1 or 2.
    pub const fn from_raw(raw: u32) -> Result<Self, DecodeError> {
        match raw {
            1 => Ok(Self::CwHeight),
            2 => Ok(Self::ContactForce),
            found => Err(DecodeError::UnknownMode { found }),
        }
    }
}

/// Actuator command sent by the emulator to the test rig every cycle. Plain
/// data: `Copy`, fixed size, `#[repr(C)]`.
///
/// Wire layout (after the 4-byte header, all little-endian): `seq` u64,
/// `timestamp_ns` u64, `status` u32, `pantograph` u32, `mode` u32, 4
/// reserved bytes, then the three `f64` fields in declaration order, then
/// the CRC; [`Self::WIRE_SIZE`] bytes.
///
/// The default command has empty status (not [`StatusFlags::VALID`]).
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Default)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct RigCommand {
    /// Sender's sequence number, +1 per message.
    pub seq: u64,
    /// Sender's timestamp of the command, nanoseconds (sender's clock).
    pub timestamp_ns: u64,
    /// Status bits.
    pub status: StatusFlags,
    /// Index of the pantograph on the rig.
    pub pantograph: u32,
    /// Which set-point the actuator tracks.
    pub mode: CommandMode,
    /// Contact-wire height set-point, metres (used in
    /// [`CommandMode::CwHeight`]).
    pub cw_height_m: f64,
    /// Contact-wire vertical velocity feed-forward, metres per second.
    pub cw_velocity_mps: f64,
    /// Contact-force set-point, newtons (used in
    /// [`CommandMode::ContactForce`]).
    pub contact_force_n: f64,
}

impl RigCommand {
    /// Kind byte on the wire.
    pub const KIND: u8 = 2;
    /// Encoded size in bytes (header, payload, CRC).
    pub const WIRE_SIZE: usize = 64;

    /// Encodes into a fixed-size buffer.
    ///
    /// # Real-time
    ///
    /// Real-time safe: no allocation.
    pub fn encode_into(&self, buf: &mut [u8; Self::WIRE_SIZE]) {
        let mut w = Writer::new(buf, Self::KIND);
        w.u64(self.seq);
        w.u64(self.timestamp_ns);
        w.u32(self.status.bits());
        w.u32(self.pantograph);
        w.u32(self.mode.to_raw());
        w.u32(0);
        w.f64(self.cw_height_m);
        w.f64(self.cw_velocity_mps);
        w.f64(self.contact_force_n);
        w.finish();
    }

    /// Encodes into a new array.
    ///
    /// # Real-time
    ///
    /// Real-time safe: the array is on the stack.
    pub fn encode(&self) -> [u8; Self::WIRE_SIZE] {
        let mut buf = [0u8; Self::WIRE_SIZE];
        self.encode_into(&mut buf);
        buf
    }

    /// Decodes and validates a frame. Never panics on any input.
    ///
    /// # Errors
    ///
    /// [`DecodeError`] for a wrong length, CRC, version or kind, an
    /// unknown mode or a non-finite float.
    ///
    /// # Real-time
    ///
    /// Real-time safe: no allocation.
    pub fn decode(bytes: &[u8]) -> Result<Self, DecodeError> {
        let mut r = open_frame(bytes, Self::KIND, Self::WIRE_SIZE)?;
        let seq = r.u64();
        let timestamp_ns = r.u64();
        let status = StatusFlags::from_bits_retain(r.u32());
        let pantograph = r.u32();
        let mode = CommandMode::from_raw(r.u32())?;
        let _reserved = r.u32();
        Ok(Self {
            seq,
            timestamp_ns,
            status,
            pantograph,
            mode,
            cw_height_m: r.finite("cw_height_m")?,
            cw_velocity_mps: r.finite("cw_velocity_mps")?,
            contact_force_n: r.finite("contact_force_n")?,
        })
    }
}

impl Message for RigCommand {
    fn seq(&self) -> u64 {
        self.seq
    }

    fn timestamp_ns(&self) -> u64 {
        self.timestamp_ns
    }
}

impl Wire for RigCommand {
    const KIND: u8 = Self::KIND;
    const WIRE_SIZE: usize = Self::WIRE_SIZE;
    type Frame = [u8; Self::WIRE_SIZE];
    const ZERO_FRAME: Self::Frame = [0; Self::WIRE_SIZE];
    const FLOAT_FIELDS: &'static [(&'static str, usize)] = &[
        ("cw_height_m", 36),
        ("cw_velocity_mps", 44),
        ("contact_force_n", 52),
    ];

    fn encode_frame(&self, frame: &mut Self::Frame) {
        self.encode_into(frame);
    }

    fn decode_frame(bytes: &[u8]) -> Result<Self, DecodeError> {
        Self::decode(bytes)
    }
}
