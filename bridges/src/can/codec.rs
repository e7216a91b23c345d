//! [`CanMessage`]: how [`RigMeasurement`] and [`RigCommand`] map to frames.
//!
//! Encoding writes the low bits of `seq` as the frame counter, the low 8
//! status bits, and every value as a scaled integer (see [`layout`](super::layout)).
//! A value beyond a signal's range is clipped and the message flagged
//! [`StatusFlags::SATURATED`]; a non-finite value is sent as the signal's
//! reserved raw value and rejected by the receiver. Decoding yields the
//! wire counter; the [`Decoder`](super::Decoder) unwraps it into `seq`,
//! stamps `timestamp_ns` on receipt and sets `pantograph` to the channel.

use super::frame::CanFrame;
use super::layout::{self, FrameLayout, Profile};
use super::signal::Encoded;
use crate::wire::Wire;
use crate::{CommandMode, RigCommand, RigMeasurement, StatusFlags};

/// Why a frame was rejected. `Copy`, no allocation.
#[derive(Debug, Clone, Copy, PartialEq, Eq, thiserror::Error)]
#[non_exhaustive]
pub enum CanDecodeError {
    /// No frame of this link has this identifier.
    #[error("unknown CAN ID {id:#05x}")]
    UnknownId {
        /// Identifier received.
        id: u32,
    },
    /// The payload length does not match the frame's layout.
    #[error("CAN ID {id:#05x}: DLC gives {actual} bytes, expected {expected}")]
    WrongLength {
        /// Identifier received.
        id: u32,
        /// Layout length, bytes.
        expected: usize,
        /// Received length, bytes.
        actual: usize,
    },
    /// A classic frame where FD was expected, or the reverse.
    #[error("CAN ID {id:#05x}: FD flag is {fd}, expected the other")]
    WrongFrameType {
        /// Identifier received.
        id: u32,
        /// FD flag received.
        fd: bool,
    },
    /// A signal carries its reserved "not a number" value.
    #[error("signal `{signal}` is not a number")]
    NonFinite {
        /// DBC signal name.
        signal: &'static str,
    },
    /// The mode field is neither 1 nor 2.
    #[error("unknown command mode {found}")]
    UnknownMode {
        /// Raw mode value.
        found: u32,
    },
}

/// A message type with a CAN mapping.
pub trait CanMessage: Wire + Copy + Default + Send + 'static {
    /// Frame layouts of one message (one or two) in `profile`.
    fn layouts(profile: Profile) -> &'static [FrameLayout];

    /// Encodes into `out` (one frame per layout) for `channel`; returns the
    /// number of frames written and whether a value was clipped.
    fn encode_can(&self, profile: Profile, channel: u32, out: &mut [CanFrame; 2]) -> (usize, bool);

    /// Decodes the payload of the `part`-th layout into a message with only
    /// that part's fields set; returns it with the wire counter.
    ///
    /// # Errors
    ///
    /// [`CanDecodeError`] for a reserved value or an unknown mode.
    fn decode_part(
        profile: Profile,
        part: usize,
        data: &[u8],
    ) -> Result<(u64, Self), CanDecodeError>;

    /// Combines the parts of a two-frame message (`first` from layout 0).
    fn merge(first: Self, second: Self) -> Self;

    /// Sets what the receiver knows, not the wire: sequence number, receipt
    /// time, channel.
    fn set_receipt(&mut self, seq: u64, timestamp_ns: u64, pantograph: u32);

    /// ORs `flags` into the status.
    fn add_status(&mut self, flags: StatusFlags);
}

/// Encodes one frame of layout `l`; returns it and whether a value was
/// clipped (then the frame's status, if it has one, says SATURATED).
fn encode_frame(
    l: &FrameLayout,
    channel: u32,
    seq: u64,
    status: StatusFlags,
    mode: Option<u32>,
    value_of: impl Fn(&str) -> f64,
) -> (CanFrame, bool) {
    let mut data = [0u8; 64];
    let mut clipped = false;
    for s in l.signals {
        clipped |= s.encode(&mut data, value_of(s.field)) == Encoded::Clipped;
    }
    if let (Some(f), Some(m)) = (l.mode, mode) {
        f.put(&mut data, u64::from(m));
    }
    let status = if clipped {
        status | StatusFlags::SATURATED
    } else {
        status
    };
    l.counter.put(&mut data, seq);
    if let Some(f) = l.status {
        f.put(&mut data, u64::from(status.bits() & 0xFF));
    }
    // IDs and lengths are constants within range (tested).
    let frame = CanFrame::new(l.id_base + channel, false, l.fd, &data[..l.len]);
    (frame.unwrap_or(CanFrame::EMPTY), clipped)
}

fn decode_value(l: &FrameLayout, data: &[u8], field: &str) -> Result<f64, CanDecodeError> {
    match l.signal(field) {
        Some(s) => s
            .decode(data)
            .ok_or(CanDecodeError::NonFinite { signal: s.name }),
        None => Ok(0.0),
    }
}

fn status_of(l: &FrameLayout, data: &[u8]) -> StatusFlags {
    l.status
        .map(|f| StatusFlags::from_bits_retain(f.get(data) as u32))
        .unwrap_or_default()
}

impl CanMessage for RigMeasurement {
    fn layouts(profile: Profile) -> &'static [FrameLayout] {
        match profile {
            Profile::Classic => &[layout::MEASUREMENT_A, layout::MEASUREMENT_B],
            Profile::Fd => &[layout::MEASUREMENT_FD],
        }
    }

    fn encode_can(&self, profile: Profile, channel: u32, out: &mut [CanFrame; 2]) -> (usize, bool) {
        let value_of = |f: &str| match f {
            "contact_force_n" => self.contact_force_n,
            "head_displacement_m" => self.head_displacement_m,
            "head_velocity_mps" => self.head_velocity_mps,
            "actuator_position_m" => self.actuator_position_m,
            "actuator_acceleration_mps2" => self.actuator_acceleration_mps2,
            _ => 0.0,
        };
        let layouts = Self::layouts(profile);
        // The status travels in the first frame: a value clipped in the
        // second half must flag it there, so encode the second half first.
        let mut clipped = false;
        if let Some(l) = layouts.get(1) {
            let (f, c) = encode_frame(l, channel, self.seq, self.status, None, value_of);
            out[1] = f;
            clipped = c;
        }
        let status = if clipped {
            self.status | StatusFlags::SATURATED
        } else {
            self.status
        };
        let (f, c) = encode_frame(&layouts[0], channel, self.seq, status, None, value_of);
        out[0] = f;
        (layouts.len(), clipped || c)
    }

    fn decode_part(
        profile: Profile,
        part: usize,
        data: &[u8],
    ) -> Result<(u64, Self), CanDecodeError> {
        let layouts = Self::layouts(profile);
        let l = &layouts[part.min(layouts.len() - 1)];
        let v = |f| decode_value(l, data, f);
        let msg = Self {
            status: status_of(l, data),
            contact_force_n: v("contact_force_n")?,
            head_displacement_m: v("head_displacement_m")?,
            head_velocity_mps: v("head_velocity_mps")?,
            actuator_position_m: v("actuator_position_m")?,
            actuator_acceleration_mps2: v("actuator_acceleration_mps2")?,
            ..Self::default()
        };
        Ok((l.counter.get(data), msg))
    }

    fn merge(first: Self, second: Self) -> Self {
        Self {
            actuator_position_m: second.actuator_position_m,
            actuator_acceleration_mps2: second.actuator_acceleration_mps2,
            ..first
        }
    }

    fn set_receipt(&mut self, seq: u64, timestamp_ns: u64, pantograph: u32) {
        self.seq = seq;
        self.timestamp_ns = timestamp_ns;
        self.pantograph = pantograph;
    }

    fn add_status(&mut self, flags: StatusFlags) {
        self.status |= flags;
    }
}

impl CanMessage for RigCommand {
    fn layouts(profile: Profile) -> &'static [FrameLayout] {
        match profile {
            Profile::Classic => &[layout::COMMAND],
            Profile::Fd => &[layout::COMMAND_FD],
        }
    }

    fn encode_can(&self, profile: Profile, channel: u32, out: &mut [CanFrame; 2]) -> (usize, bool) {
        let value_of = |f: &str| match f {
            "cw_height_m" => self.cw_height_m,
            "cw_velocity_mps" => self.cw_velocity_mps,
            "contact_force_n" => self.contact_force_n,
            _ => 0.0,
        };
        let l = &Self::layouts(profile)[0];
        let mode = Some(self.mode.to_raw());
        let (f, clipped) = encode_frame(l, channel, self.seq, self.status, mode, value_of);
        out[0] = f;
        (1, clipped)
    }

    fn decode_part(
        profile: Profile,
        _part: usize,
        data: &[u8],
    ) -> Result<(u64, Self), CanDecodeError> {
        let l = &Self::layouts(profile)[0];
        let raw_mode = l.mode.map_or(0, |f| f.get(data)) as u32;
        let mode = CommandMode::from_raw(raw_mode)
            .map_err(|_| CanDecodeError::UnknownMode { found: raw_mode })?;
        let v = |f| decode_value(l, data, f);
        let msg = Self {
            status: status_of(l, data),
            mode,
            cw_height_m: v("cw_height_m")?,
            cw_velocity_mps: v("cw_velocity_mps")?,
            contact_force_n: v("contact_force_n")?,
            ..Self::default()
        };
        Ok((l.counter.get(data), msg))
    }

    fn merge(first: Self, _second: Self) -> Self {
        first
    }

    fn set_receipt(&mut self, seq: u64, timestamp_ns: u64, pantograph: u32) {
        self.seq = seq;
        self.timestamp_ns = timestamp_ns;
        self.pantograph = pantograph;
    }

    fn add_status(&mut self, flags: StatusFlags) {
        self.status |= flags;
    }
}

/// Encodes a heartbeat / E-stop frame. `from_emulator` selects the ID base.
pub fn encode_heartbeat(from_emulator: bool, channel: u32, counter: u8, estop: bool) -> CanFrame {
    let base = if from_emulator {
        layout::ID_HEARTBEAT_EMULATOR
    } else {
        layout::ID_HEARTBEAT_RIG
    };
    let mut data = [0u8; layout::HEARTBEAT_LEN];
    layout::HEARTBEAT_COUNTER.put(&mut data, u64::from(counter));
    layout::HEARTBEAT_ESTOP.put(&mut data, u64::from(estop));
    CanFrame::new(base + channel, false, false, &data).unwrap_or(CanFrame::EMPTY)
}

/// Decodes a heartbeat payload: (counter, E-stop); `None` for a wrong length.
pub fn decode_heartbeat(data: &[u8]) -> Option<(u8, bool)> {
    (data.len() == layout::HEARTBEAT_LEN).then(|| {
        (
            layout::HEARTBEAT_COUNTER.get(data) as u8,
            layout::HEARTBEAT_ESTOP.get(data) == 1,
        )
    })
}
