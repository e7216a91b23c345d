//! The ROS 2 message types of the link (package `catenary_msgs`) and their
//! mapping to the link's messages.
//!
//! ```text
//! # catenary_msgs/msg/RigMeasurement  (DDS: catenary_msgs::msg::dds_::RigMeasurement_)
//! uint64  seq                         # +1 per message
//! uint64  timestamp_ns                # sender's clock (CLOCK_MONOTONIC), ns
//! uint32  status                      # StatusFlags bits (1 = VALID, 2 = ESTOP, ...)
//! uint32  pantograph
//! float64 head_displacement_m
//! float64 head_velocity_mps
//! float64 contact_force_n
//! float64 actuator_position_m
//! float64 actuator_acceleration_mps2
//!
//! # catenary_msgs/msg/RigCommand      (DDS: catenary_msgs::msg::dds_::RigCommand_)
//! uint32 CW_HEIGHT = 1
//! uint32 CONTACT_FORCE = 2
//! uint64  seq
//! uint64  timestamp_ns
//! uint32  status
//! uint32  pantograph
//! uint32  mode                        # CW_HEIGHT or CONTACT_FORCE
//! float64 cw_height_m
//! float64 cw_velocity_mps
//! float64 contact_force_n
//! ```
//!
//! Field for field the link's messages: a ROS user sees the same names and
//! SI units as the rest of catenary. The stamp is a plain `uint64` of
//! nanoseconds, not a `builtin_interfaces/Time`, because it is the sender's
//! monotonic clock, not ROS (epoch) time.
//!
//! A received sample is turned into the link's fixed-size frame (with its
//! CRC) on the DDS thread and validated by the cycle's
//! [`FrameReceiver`](crate::FrameReceiver), so a non-finite value or an
//! unknown mode is rejected and counted exactly as on every other link.

use serde::{Deserialize, Serialize};

use crate::wire::{Wire, reseal};
use crate::{CommandMode, RigCommand, RigMeasurement, StatusFlags};

/// `catenary_msgs/msg/RigMeasurement` as it travels over DDS (CDR).
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct RigMeasurementMsg {
    /// Sender's sequence number.
    pub seq: u64,
    /// Sender's timestamp, nanoseconds.
    pub timestamp_ns: u64,
    /// Status bits.
    pub status: u32,
    /// Pantograph index.
    pub pantograph: u32,
    /// Head displacement, metres.
    pub head_displacement_m: f64,
    /// Head velocity, metres per second.
    pub head_velocity_mps: f64,
    /// Contact force, newtons.
    pub contact_force_n: f64,
    /// Actuator position, metres.
    pub actuator_position_m: f64,
    /// Actuator acceleration, metres per second squared.
    pub actuator_acceleration_mps2: f64,
}

/// `catenary_msgs/msg/RigCommand` as it travels over DDS (CDR).
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct RigCommandMsg {
    /// Sender's sequence number.
    pub seq: u64,
    /// Sender's timestamp, nanoseconds.
    pub timestamp_ns: u64,
    /// Status bits.
    pub status: u32,
    /// Pantograph index.
    pub pantograph: u32,
    /// 1 = track `cw_height_m`, 2 = track `contact_force_n`.
    pub mode: u32,
    /// Contact-wire height set-point, metres.
    pub cw_height_m: f64,
    /// Contact-wire velocity feed-forward, metres per second.
    pub cw_velocity_mps: f64,
    /// Contact-force set-point, newtons.
    pub contact_force_n: f64,
}

/// A link message with a ROS 2 counterpart.
pub trait RosMessage: Wire {
    /// The DDS sample type.
    type Dds: Serialize + for<'de> Deserialize<'de> + Send + 'static;
    /// ROS 2 type name (`catenary_msgs/msg/<TYPE_NAME>`).
    const TYPE_NAME: &'static str;
    /// Topic base name under `pantograph_<i>/`.
    const TOPIC: &'static str;

    /// The sample to publish.
    fn to_dds(&self) -> Self::Dds;

    /// The frame a received sample stands for (not validated: the
    /// receiver's decoder does that).
    fn dds_to_frame(sample: &Self::Dds) -> Self::Frame;
}

/// ROS 2 package of the message types.
pub const PACKAGE: &str = "catenary_msgs";

impl RosMessage for RigMeasurement {
    type Dds = RigMeasurementMsg;
    const TYPE_NAME: &'static str = "RigMeasurement";
    const TOPIC: &'static str = "measurement";

    fn to_dds(&self) -> RigMeasurementMsg {
        RigMeasurementMsg {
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

    fn dds_to_frame(s: &RigMeasurementMsg) -> Self::Frame {
        RigMeasurement {
            seq: s.seq,
            timestamp_ns: s.timestamp_ns,
            status: StatusFlags::from_bits_retain(s.status),
            pantograph: s.pantograph,
            head_displacement_m: s.head_displacement_m,
            head_velocity_mps: s.head_velocity_mps,
            contact_force_n: s.contact_force_n,
            actuator_position_m: s.actuator_position_m,
            actuator_acceleration_mps2: s.actuator_acceleration_mps2,
        }
        .encode()
    }
}

/// Byte offset of `mode` in a [`RigCommand`] frame (header, seq,
/// timestamp, status, pantograph).
const COMMAND_MODE_OFFSET: usize = 4 + 8 + 8 + 4 + 4;

impl RosMessage for RigCommand {
    type Dds = RigCommandMsg;
    const TYPE_NAME: &'static str = "RigCommand";
    const TOPIC: &'static str = "command";

    fn to_dds(&self) -> RigCommandMsg {
        RigCommandMsg {
            seq: self.seq,
            timestamp_ns: self.timestamp_ns,
            status: self.status.bits(),
            pantograph: self.pantograph,
            mode: self.mode.to_raw(),
            cw_height_m: self.cw_height_m,
            cw_velocity_mps: self.cw_velocity_mps,
            contact_force_n: self.contact_force_n,
        }
    }

    fn dds_to_frame(s: &RigCommandMsg) -> Self::Frame {
        let mut frame = RigCommand {
            seq: s.seq,
            timestamp_ns: s.timestamp_ns,
            status: StatusFlags::from_bits_retain(s.status),
            pantograph: s.pantograph,
            mode: CommandMode::CwHeight,
            cw_height_m: s.cw_height_m,
            cw_velocity_mps: s.cw_velocity_mps,
            contact_force_n: s.contact_force_n,
        }
        .encode();
        // The raw mode goes into the frame as received, so that the decoder
        // rejects an unknown one (UnknownMode) like on every other link.
        frame[COMMAND_MODE_OFFSET..COMMAND_MODE_OFFSET + 4].copy_from_slice(&s.mode.to_le_bytes());
        reseal(&mut frame);
        frame
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::conformance::Probe;
    use crate::wire::DecodeError;

    #[test]
    fn samples_round_trip_through_frames() {
        for seq in [1, 2, 77] {
            let m = RigMeasurement::probe(seq);
            let frame = RigMeasurement::dds_to_frame(&m.to_dds());
            assert_eq!(RigMeasurement::decode(&frame), Ok(m));
            let c = RigCommand::probe(seq);
            let frame = RigCommand::dds_to_frame(&c.to_dds());
            assert_eq!(RigCommand::decode(&frame), Ok(c));
        }
    }

    #[test]
    fn unknown_mode_and_nan_are_rejected_by_the_decoder() {
        let mut c = RigCommand::probe(3).to_dds();
        c.mode = 7;
        let frame = RigCommand::dds_to_frame(&c);
        assert_eq!(
            RigCommand::decode(&frame),
            Err(DecodeError::UnknownMode { found: 7 })
        );
        let mut m = RigMeasurement::probe(3).to_dds();
        m.contact_force_n = f64::NAN;
        let frame = RigMeasurement::dds_to_frame(&m);
        assert_eq!(
            RigMeasurement::decode(&frame),
            Err(DecodeError::NonFinite {
                field: "contact_force_n"
            })
        );
    }
}
