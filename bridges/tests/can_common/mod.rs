//! Shared by the CAN tests: message wrappers whose probe values lie on the
//! CAN quantisation grid, so the conformance suite's exact comparisons can
//! hold over a scaled-integer wire.
//!
//! Why wrappers: the suite compares received messages with `==`. On CAN,
//! values are scaled integers (rounded to the signal resolution), the
//! timestamp is the receipt time and the pantograph index is the channel
//! (see `docs/transports/can.md`). The wrappers' probes therefore make
//! values already on the grid (one encode/decode round trip), with the
//! pantograph of channel 0, and their equality ignores `timestamp_ns`
//! only. Everything else (sequence numbers, status, every value, the
//! non-finite rejections) goes through the real codec and transport.
#![allow(dead_code)]

use catenary_bridges::can::{CanDecodeError, CanFrame, CanMessage, Profile, layout::FrameLayout};
use catenary_bridges::conformance::Probe;
use catenary_bridges::wire::{DecodeError, Wire};
use catenary_bridges::{CommandMode, Message, RigCommand, RigMeasurement, StatusFlags};

/// `M` with on-grid probes for `FD` (CAN FD) or classic frames.
#[derive(Debug, Clone, Copy, Default)]
pub struct Q<M, const FD: bool>(pub M);

pub const fn profile(fd: bool) -> Profile {
    if fd { Profile::Fd } else { Profile::Classic }
}

/// One encode/decode round trip through the CAN codec (channel 0).
pub fn quantise<M: CanMessage>(m: &M, profile: Profile) -> M {
    let mut frames = [CanFrame::EMPTY; 2];
    let (n, _) = m.encode_can(profile, 0, &mut frames);
    let parts: Vec<M> = frames[..n]
        .iter()
        .enumerate()
        .map(|(i, f)| M::decode_part(profile, i, f.data()).expect("valid probe").1)
        .collect();
    let mut out = if n == 2 {
        M::merge(parts[0], parts[1])
    } else {
        parts[0]
    };
    out.set_receipt(m.seq(), m.timestamp_ns(), 0);
    out
}

impl<const FD: bool> PartialEq for Q<RigMeasurement, FD> {
    fn eq(&self, o: &Self) -> bool {
        RigMeasurement {
            timestamp_ns: 0,
            ..self.0
        } == RigMeasurement {
            timestamp_ns: 0,
            ..o.0
        }
    }
}

impl<const FD: bool> PartialEq for Q<RigCommand, FD> {
    fn eq(&self, o: &Self) -> bool {
        RigCommand {
            timestamp_ns: 0,
            ..self.0
        } == RigCommand {
            timestamp_ns: 0,
            ..o.0
        }
    }
}

fn v(seq: u64, k: u64, span: f64) -> f64 {
    (((seq.wrapping_mul(37).wrapping_add(k * 101)) % 2001) as f64 / 1000.0 - 1.0) * span
}

impl<const FD: bool> Probe for Q<RigMeasurement, FD> {
    fn probe(seq: u64) -> Self {
        let m = RigMeasurement {
            seq,
            timestamp_ns: 0,
            status: StatusFlags::VALID,
            pantograph: 0,
            contact_force_n: v(seq, 1, 600.0),
            head_displacement_m: v(seq, 2, 0.3),
            head_velocity_mps: v(seq, 3, 3.0),
            actuator_position_m: v(seq, 4, 0.3),
            actuator_acceleration_mps2: v(seq, 5, 100.0),
        };
        Self(quantise(&m, profile(FD)))
    }

    fn set_float(&mut self, index: usize, value: f64) {
        self.0.set_float(index, value);
    }
}

impl<const FD: bool> Probe for Q<RigCommand, FD> {
    fn probe(seq: u64) -> Self {
        let m = RigCommand {
            seq,
            timestamp_ns: 0,
            status: StatusFlags::VALID,
            pantograph: 0,
            mode: if seq % 2 == 0 {
                CommandMode::CwHeight
            } else {
                CommandMode::ContactForce
            },
            cw_height_m: 5.5 + v(seq, 1, 0.5),
            cw_velocity_mps: v(seq, 2, 2.0),
            contact_force_n: 120.0 + v(seq, 3, 100.0),
        };
        Self(quantise(&m, profile(FD)))
    }

    fn set_float(&mut self, index: usize, value: f64) {
        self.0.set_float(index, value);
    }
}

impl<M: Message, const FD: bool> Message for Q<M, FD> {
    fn seq(&self) -> u64 {
        self.0.seq()
    }
    fn timestamp_ns(&self) -> u64 {
        self.0.timestamp_ns()
    }
}

impl<M: Wire, const FD: bool> Wire for Q<M, FD> {
    const KIND: u8 = M::KIND;
    const WIRE_SIZE: usize = M::WIRE_SIZE;
    type Frame = M::Frame;
    const ZERO_FRAME: Self::Frame = M::ZERO_FRAME;
    const FLOAT_FIELDS: &'static [(&'static str, usize)] = M::FLOAT_FIELDS;
    fn encode_frame(&self, frame: &mut Self::Frame) {
        self.0.encode_frame(frame);
    }
    fn decode_frame(bytes: &[u8]) -> Result<Self, DecodeError> {
        M::decode_frame(bytes).map(Self)
    }
}

impl<M: CanMessage, const FD: bool> CanMessage for Q<M, FD> {
    fn layouts(profile: Profile) -> &'static [FrameLayout] {
        M::layouts(profile)
    }
    fn encode_can(&self, profile: Profile, channel: u32, out: &mut [CanFrame; 2]) -> (usize, bool) {
        self.0.encode_can(profile, channel, out)
    }
    fn decode_part(
        profile: Profile,
        part: usize,
        data: &[u8],
    ) -> Result<(u64, Self), CanDecodeError> {
        M::decode_part(profile, part, data).map(|(c, m)| (c, Self(m)))
    }
    fn merge(first: Self, second: Self) -> Self {
        Self(M::merge(first.0, second.0))
    }
    fn set_receipt(&mut self, seq: u64, timestamp_ns: u64, pantograph: u32) {
        self.0.set_receipt(seq, timestamp_ns, pantograph);
    }
    fn add_status(&mut self, flags: StatusFlags) {
        self.0.add_status(flags);
    }
}
pub mod dbc;
pub mod python;
