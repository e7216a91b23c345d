//! [`RigMeasurement`]: rig → emulator, once per cycle.

use crate::link::Message;
use crate::status::StatusFlags;
use crate::wire::{DecodeError, Wire, Writer, open_frame};

/// Pantograph-head measurement sent by the test rig to the emulator every
/// cycle. Plain data: `Copy`, fixed size, `#[repr(C)]`.
///
/// Wire layout (after the 4-byte header, all little-endian): `seq` u64,
/// `timestamp_ns` u64, `status` u32, `pantograph` u32, then the five `f64`
/// fields in declaration order, then the CRC; [`Self::WIRE_SIZE`] bytes.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Default)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct RigMeasurement {
    /// Sender's sequence number, +1 per message.
    pub seq: u64,
    /// Sender's timestamp of the sample, nanoseconds (sender's clock).
    pub timestamp_ns: u64,
    /// Status bits.
    pub status: StatusFlags,
    /// Index of the pantograph on the rig.
    pub pantograph: u32,
    /// Pantograph-head vertical displacement, metres (positive up).
    pub head_displacement_m: f64,
    /// Pantograph-head vertical velocity, metres per second.
    pub head_velocity_mps: f64,
    /// Measured contact force, newtons.
    pub contact_force_n: f64,
    /// Actuator position, metres.
    pub actuator_position_m: f64,
    /// Actuator acceleration, metres per second squared.
    pub actuator_acceleration_mps2: f64,
}

impl RigMeasurement {
    /// Kind byte on the wire.
    pub const KIND: u8 = 1;
    /// Encoded size in bytes (header, payload, CRC).
    pub const WIRE_SIZE: usize = 72;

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
        w.f64(self.head_displacement_m);
        w.f64(self.head_velocity_mps);
        w.f64(self.contact_force_n);
        w.f64(self.actuator_position_m);
        w.f64(self.actuator_acceleration_mps2);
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
    /// [`DecodeError`] for a wrong length, CRC, version or kind, or a
    /// non-finite float.
    ///
    /// # Real-time
    ///
    /// Real-time safe: no allocation.
    pub fn decode(bytes: &[u8]) -> Result<Self, DecodeError> {
        let mut r = open_frame(bytes, Self::KIND, Self::WIRE_SIZE)?;
        Ok(Self {
            seq: r.u64(),
            timestamp_ns: r.u64(),
            status: StatusFlags::from_bits_retain(r.u32()),
            pantograph: r.u32(),
            head_displacement_m: r.finite("head_displacement_m")?,
            head_velocity_mps: r.finite("head_velocity_mps")?,
            contact_force_n: r.finite("contact_force_n")?,
            actuator_position_m: r.finite("actuator_position_m")?,
            actuator_acceleration_mps2: r.finite("actuator_acceleration_mps2")?,
        })
    }
}

impl Message for RigMeasurement {
    fn seq(&self) -> u64 {
        self.seq
    }

    fn timestamp_ns(&self) -> u64 {
        self.timestamp_ns
    }
}

impl Wire for RigMeasurement {
    const KIND: u8 = Self::KIND;
    const WIRE_SIZE: usize = Self::WIRE_SIZE;
    type Frame = [u8; Self::WIRE_SIZE];
    const ZERO_FRAME: Self::Frame = [0; Self::WIRE_SIZE];
    const FLOAT_FIELDS: &'static [(&'static str, usize)] = &[
        ("head_displacement_m", 28),
        ("head_velocity_mps", 36),
        ("contact_force_n", 44),
        ("actuator_position_m", 52),
        ("actuator_acceleration_mps2", 60),
    ];

    fn encode_frame(&self, frame: &mut Self::Frame) {
        self.encode_into(frame);
    }

    fn decode_frame(bytes: &[u8]) -> Result<Self, DecodeError> {
        Self::decode(bytes)
    }
}
