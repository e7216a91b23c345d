//! The `#[repr(C)]` shared-memory payloads and their conversion to and from
//! the link's messages.
//!
//! The payloads are dedicated types rather than [`RigMeasurement`] and
//! [`RigCommand`] themselves: a peer in another language can write any bit
//! pattern into shared memory, and [`RigCommand::mode`] is a Rust enum, for
//! which an unknown value would be undefined behaviour. Here every field is
//! a plain integer or float; [`ShmMessage::from_sample`] validates them
//! (finite floats, known mode) before anything reaches the emulator. The
//! other fields are passed on as received: status bits (unknown ones
//! kept), sequence number and timestamp (classified by the receiver), the
//! pantograph index (the service name is the channel; nothing reads the
//! field on receipt); `reserved` is ignored.

use ::iceoryx2::prelude::ZeroCopySend;

use crate::link::Message;
use crate::wire::DecodeError;
use crate::{CommandMode, RigCommand, RigMeasurement, StatusFlags};

/// A link message with a shared-memory payload type.
///
/// Implemented for [`RigMeasurement`] and [`RigCommand`].
pub trait ShmMessage: Message {
    /// The `#[repr(C)]` payload in shared memory.
    type Sample: ZeroCopySend + Copy + core::fmt::Debug + Default + Send + 'static;
    /// Last element of the service name (`measurement` or `command`).
    const TOPIC: &'static str;

    /// The payload for `self`. Does not validate (a non-finite value is
    /// sent as is and rejected by the receiver).
    ///
    /// # Real-time
    ///
    /// Real-time safe.
    fn to_sample(&self) -> Self::Sample;

    /// Validates a received payload.
    ///
    /// # Errors
    ///
    /// [`DecodeError::NonFinite`] for a NaN or infinite float,
    /// [`DecodeError::UnknownMode`] for an unknown command mode.
    ///
    /// # Real-time
    ///
    /// Real-time safe.
    fn from_sample(sample: &Self::Sample) -> Result<Self, DecodeError>;
}

/// [`RigMeasurement`] in shared memory: 64 bytes, alignment 8, no padding.
///
/// iceoryx2 type name `catenary::MeasurementSample` (the Python client's
/// `ctypes.Structure` returns the same name from `type_name()`; iceoryx2
/// refuses to connect ports whose type name, size or alignment differ).
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Default, ZeroCopySend)]
#[type_name("catenary::MeasurementSample")]
pub struct MeasurementSample {
    /// [`RigMeasurement::seq`].
    pub seq: u64,
    /// [`RigMeasurement::timestamp_ns`].
    pub timestamp_ns: u64,
    /// [`RigMeasurement::status`] bits.
    pub status: u32,
    /// [`RigMeasurement::pantograph`].
    pub pantograph: u32,
    /// [`RigMeasurement::head_displacement_m`].
    pub head_displacement_m: f64,
    /// [`RigMeasurement::head_velocity_mps`].
    pub head_velocity_mps: f64,
    /// [`RigMeasurement::contact_force_n`].
    pub contact_force_n: f64,
    /// [`RigMeasurement::actuator_position_m`].
    pub actuator_position_m: f64,
    /// [`RigMeasurement::actuator_acceleration_mps2`].
    pub actuator_acceleration_mps2: f64,
}

/// [`RigCommand`] in shared memory: 56 bytes, alignment 8, no implicit
/// padding (`reserved` is explicit and written as zero).
///
/// iceoryx2 type name `catenary::CommandSample`.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Default, ZeroCopySend)]
#[type_name("catenary::CommandSample")]
pub struct CommandSample {
    /// [`RigCommand::seq`].
    pub seq: u64,
    /// [`RigCommand::timestamp_ns`].
    pub timestamp_ns: u64,
    /// [`RigCommand::status`] bits.
    pub status: u32,
    /// [`RigCommand::pantograph`].
    pub pantograph: u32,
    /// [`RigCommand::mode`] as its raw value (1 contact-wire height,
    /// 2 contact force).
    pub mode: u32,
    /// Written as zero, ignored on receipt.
    pub reserved: u32,
    /// [`RigCommand::cw_height_m`].
    pub cw_height_m: f64,
    /// [`RigCommand::cw_velocity_mps`].
    pub cw_velocity_mps: f64,
    /// [`RigCommand::contact_force_n`].
    pub contact_force_n: f64,
}

const _: () = assert!(core::mem::size_of::<MeasurementSample>() == 64);
const _: () = assert!(core::mem::align_of::<MeasurementSample>() == 8);
const _: () = assert!(core::mem::size_of::<CommandSample>() == 56);
const _: () = assert!(core::mem::align_of::<CommandSample>() == 8);

/// `value` when finite, else the rejection naming `field`.
fn finite(value: f64, field: &'static str) -> Result<f64, DecodeError> {
    if value.is_finite() {
        Ok(value)
    } else {
        Err(DecodeError::NonFinite { field })
    }
}

impl ShmMessage for RigMeasurement {
    type Sample = MeasurementSample;
    const TOPIC: &'static str = "measurement";

    fn to_sample(&self) -> MeasurementSample {
        MeasurementSample {
            seq: self.seq,
            timestamp_ns: self.timestamp_ns,
            status: self.status.bits(),
            pantograph: self.pantograph,
            head_displacement_m: self.head_displacement_m,
            head_velocity_mps: self.head_velocity_mps,
            contact_force_n: self.contact_force_n,
            actuator_position_m: self.actuator_position_m,
            actuator_acceleration_mps2: self.actuator_acceleration_mps2,
        }
    }

    fn from_sample(s: &MeasurementSample) -> Result<Self, DecodeError> {
        Ok(Self {
            seq: s.seq,
            timestamp_ns: s.timestamp_ns,
            status: StatusFlags::from_bits_retain(s.status),
            pantograph: s.pantograph,
            head_displacement_m: finite(s.head_displacement_m, "head_displacement_m")?,
            head_velocity_mps: finite(s.head_velocity_mps, "head_velocity_mps")?,
            contact_force_n: finite(s.contact_force_n, "contact_force_n")?,
            actuator_position_m: finite(s.actuator_position_m, "actuator_position_m")?,
            actuator_acceleration_mps2: finite(
                s.actuator_acceleration_mps2,
                "actuator_acceleration_mps2",
            )?,
        })
    }
}

impl ShmMessage for RigCommand {
    type Sample = CommandSample;
    const TOPIC: &'static str = "command";

    fn to_sample(&self) -> CommandSample {
        CommandSample {
            seq: self.seq,
            timestamp_ns: self.timestamp_ns,
            status: self.status.bits(),
            pantograph: self.pantograph,
            mode: self.mode.to_raw(),
            reserved: 0,
            cw_height_m: self.cw_height_m,
            cw_velocity_mps: self.cw_velocity_mps,
            contact_force_n: self.contact_force_n,
        }
    }

    fn from_sample(s: &CommandSample) -> Result<Self, DecodeError> {
        Ok(Self {
            seq: s.seq,
            timestamp_ns: s.timestamp_ns,
            status: StatusFlags::from_bits_retain(s.status),
            pantograph: s.pantograph,
            mode: CommandMode::from_raw(s.mode)?,
            cw_height_m: finite(s.cw_height_m, "cw_height_m")?,
            cw_velocity_mps: finite(s.cw_velocity_mps, "cw_velocity_mps")?,
            contact_force_n: finite(s.contact_force_n, "contact_force_n")?,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::conformance::Probe;

    #[test]
    fn round_trip_and_type_names() {
        for seq in 1..50 {
            let m = RigMeasurement::probe(seq);
            assert_eq!(RigMeasurement::from_sample(&m.to_sample()), Ok(m));
            let c = RigCommand::probe(seq);
            assert_eq!(RigCommand::from_sample(&c.to_sample()), Ok(c));
        }
        // SAFETY: `type_name` has no precondition beyond the derive's own.
        let names = unsafe { (MeasurementSample::type_name(), CommandSample::type_name()) };
        assert_eq!(
            names,
            ("catenary::MeasurementSample", "catenary::CommandSample")
        );
    }

    #[test]
    fn invalid_samples_are_rejected() {
        let mut c = RigCommand::probe(3).to_sample();
        c.mode = 7;
        assert_eq!(
            RigCommand::from_sample(&c),
            Err(DecodeError::UnknownMode { found: 7 })
        );
        let mut m = RigMeasurement::probe(3).to_sample();
        m.actuator_acceleration_mps2 = f64::NEG_INFINITY;
        assert_eq!(
            RigMeasurement::from_sample(&m),
            Err(DecodeError::NonFinite {
                field: "actuator_acceleration_mps2"
            })
        );
    }
}
