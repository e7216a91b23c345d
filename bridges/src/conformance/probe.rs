//! [`Probe`]: how the conformance suite makes test messages.

use crate::wire::Wire;
use crate::{CommandMode, RigCommand, RigMeasurement, StatusFlags};

/// A message type the conformance suite can synthesise.
pub trait Probe: Wire + PartialEq + core::fmt::Debug {
    /// A valid message with sequence number `seq` and values derived from
    /// it (so a mix-up is visible).
    fn probe(seq: u64) -> Self;

    /// Sets the `index`-th float field (order of
    /// [`Wire::FLOAT_FIELDS`]) to `value`; out-of-range indices do nothing.
    fn set_float(&mut self, index: usize, value: f64);
}

/// A finite value derived from `seq`.
fn value(seq: u64, k: u64) -> f64 {
    ((seq.wrapping_mul(31).wrapping_add(k)) % 100_000) as f64 * 1e-3
}

impl Probe for RigMeasurement {
    fn probe(seq: u64) -> Self {
        Self {
            seq,
            timestamp_ns: seq.wrapping_mul(100_000),
            status: StatusFlags::VALID,
            pantograph: (seq % 2) as u32,
            head_displacement_m: value(seq, 1),
            head_velocity_mps: -value(seq, 2),
            contact_force_n: value(seq, 3) * 100.0,
            actuator_position_m: value(seq, 4),
            actuator_acceleration_mps2: -value(seq, 5),
        }
    }

    fn set_float(&mut self, index: usize, value: f64) {
        let field = match index {
            0 => &mut self.head_displacement_m,
            1 => &mut self.head_velocity_mps,
            2 => &mut self.contact_force_n,
            3 => &mut self.actuator_position_m,
            4 => &mut self.actuator_acceleration_mps2,
            _ => return,
        };
        *field = value;
    }
}

impl Probe for RigCommand {
    fn probe(seq: u64) -> Self {
        Self {
            seq,
            timestamp_ns: seq.wrapping_mul(100_000),
            status: StatusFlags::VALID,
            pantograph: (seq % 2) as u32,
            mode: if seq % 2 == 0 {
                CommandMode::CwHeight
            } else {
                CommandMode::ContactForce
            },
            cw_height_m: 5.0 + value(seq, 1),
            cw_velocity_mps: -value(seq, 2),
            contact_force_n: value(seq, 3) * 100.0,
        }
    }

    fn set_float(&mut self, index: usize, value: f64) {
        let field = match index {
            0 => &mut self.cw_height_m,
            1 => &mut self.cw_velocity_mps,
            2 => &mut self.contact_force_n,
            _ => return,
        };
        *field = value;
    }
}
