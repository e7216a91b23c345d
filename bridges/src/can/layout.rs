//! Frame identifiers and layouts; `configs/can/catenary.dbc` describes the
//! same frames (a test checks both agree, through `cantools`).
//!
//! Identifiers are standard (11-bit): `base + channel`, `channel` in
//! `0..MAX_CHANNELS`. A lower identifier wins arbitration, so the E-stop /
//! heartbeat frames have the lowest, then commands, then measurements.

use super::signal::{Field, Signal};

/// Pantograph channels per bus (the channel is the low 4 bits of the ID).
pub const MAX_CHANNELS: u32 = 16;

/// Heartbeat / E-stop from the emulator: `0x080 + channel`.
pub const ID_HEARTBEAT_EMULATOR: u32 = 0x080;
/// Heartbeat / E-stop from the rig: `0x090 + channel`.
pub const ID_HEARTBEAT_RIG: u32 = 0x090;
/// Classic command (emulator → rig): `0x100 + channel`.
pub const ID_COMMAND: u32 = 0x100;
/// FD command (emulator → rig): `0x110 + channel`.
pub const ID_COMMAND_FD: u32 = 0x110;
/// Classic measurement, first half (rig → emulator): `0x200 + channel`.
pub const ID_MEASUREMENT_A: u32 = 0x200;
/// Classic measurement, second half: `0x210 + channel`.
pub const ID_MEASUREMENT_B: u32 = 0x210;
/// FD measurement (rig → emulator): `0x220 + channel`.
pub const ID_MEASUREMENT_FD: u32 = 0x220;

/// Classic or FD frames.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
pub enum Profile {
    /// Classic CAN: 8-byte frames, 8-bit counters; a measurement takes two
    /// frames, a command one.
    #[default]
    Classic,
    /// CAN FD: one frame per message (24 / 16 bytes), 16-bit counters,
    /// finer resolution.
    Fd,
}

/// One frame layout: identifier base, payload length, counter, signals.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FrameLayout {
    /// DBC message name.
    pub name: &'static str,
    /// Identifier of channel 0.
    pub id_base: u32,
    /// Payload length, bytes.
    pub len: usize,
    /// CAN FD frame.
    pub fd: bool,
    /// Sequence counter.
    pub counter: Field,
    /// Status bits (low 8 bits of [`StatusFlags`](crate::StatusFlags)).
    pub status: Option<Field>,
    /// Command mode (1 = CW height, 2 = contact force).
    pub mode: Option<Field>,
    /// Scaled signals.
    pub signals: &'static [Signal],
}

const fn field(name: &'static str, start: usize, len: usize) -> Field {
    Field { name, start, len }
}

#[allow(clippy::too_many_arguments)]
const fn sig(
    name: &'static str,
    field: &'static str,
    start: usize,
    len: usize,
    signed: bool,
    factor: f64,
    offset: f64,
    unit: &'static str,
) -> Signal {
    Signal {
        name,
        field,
        start,
        len,
        signed,
        factor,
        offset,
        unit,
    }
}

/// Classic measurement, first half: force, head displacement and velocity.
pub const MEASUREMENT_A: FrameLayout = FrameLayout {
    name: "RigMeasurementA",
    id_base: ID_MEASUREMENT_A,
    len: 8,
    fd: false,
    counter: field("Counter", 0, 8),
    status: Some(field("Status", 8, 8)),
    mode: None,
    signals: &[
        sig(
            "ContactForce",
            "contact_force_n",
            16,
            16,
            true,
            0.02,
            0.0,
            "N",
        ),
        sig(
            "HeadDisplacement",
            "head_displacement_m",
            32,
            16,
            true,
            2e-5,
            0.0,
            "m",
        ),
        sig(
            "HeadVelocity",
            "head_velocity_mps",
            48,
            16,
            true,
            2e-4,
            0.0,
            "m/s",
        ),
    ],
};

/// Classic measurement, second half: actuator position and acceleration.
pub const MEASUREMENT_B: FrameLayout = FrameLayout {
    name: "RigMeasurementB",
    id_base: ID_MEASUREMENT_B,
    len: 8,
    fd: false,
    counter: field("Counter", 0, 8),
    status: None,
    mode: None,
    signals: &[
        sig(
            "ActuatorPosition",
            "actuator_position_m",
            16,
            24,
            true,
            1e-6,
            0.0,
            "m",
        ),
        sig(
            "ActuatorAcceleration",
            "actuator_acceleration_mps2",
            40,
            16,
            true,
            5e-3,
            0.0,
            "m/s^2",
        ),
    ],
};

/// FD measurement: every field in one frame.
pub const MEASUREMENT_FD: FrameLayout = FrameLayout {
    name: "RigMeasurementFd",
    id_base: ID_MEASUREMENT_FD,
    len: 24,
    fd: true,
    counter: field("Counter", 0, 16),
    status: Some(field("Status", 16, 8)),
    mode: None,
    signals: &[
        sig(
            "ContactForce",
            "contact_force_n",
            32,
            32,
            true,
            1e-4,
            0.0,
            "N",
        ),
        sig(
            "HeadDisplacement",
            "head_displacement_m",
            64,
            32,
            true,
            1e-6,
            0.0,
            "m",
        ),
        sig(
            "HeadVelocity",
            "head_velocity_mps",
            96,
            32,
            true,
            1e-6,
            0.0,
            "m/s",
        ),
        sig(
            "ActuatorPosition",
            "actuator_position_m",
            128,
            32,
            true,
            1e-6,
            0.0,
            "m",
        ),
        sig(
            "ActuatorAcceleration",
            "actuator_acceleration_mps2",
            160,
            32,
            true,
            1e-4,
            0.0,
            "m/s^2",
        ),
    ],
};

/// Classic command: mode, CW velocity feed-forward, CW height, force.
pub const COMMAND: FrameLayout = FrameLayout {
    name: "RigCommand",
    id_base: ID_COMMAND,
    len: 8,
    fd: false,
    counter: field("Counter", 0, 8),
    status: Some(field("Status", 8, 8)),
    mode: Some(field("Mode", 16, 2)),
    signals: &[
        sig(
            "CwVelocity",
            "cw_velocity_mps",
            18,
            12,
            true,
            2e-3,
            0.0,
            "m/s",
        ),
        sig("CwHeight", "cw_height_m", 30, 20, false, 1e-5, 0.0, "m"),
        sig(
            "ContactForceSetpoint",
            "contact_force_n",
            50,
            14,
            true,
            0.05,
            0.0,
            "N",
        ),
    ],
};

/// FD command.
pub const COMMAND_FD: FrameLayout = FrameLayout {
    name: "RigCommandFd",
    id_base: ID_COMMAND_FD,
    len: 16,
    fd: true,
    counter: field("Counter", 0, 16),
    status: Some(field("Status", 16, 8)),
    mode: Some(field("Mode", 24, 8)),
    signals: &[
        sig("CwHeight", "cw_height_m", 32, 32, true, 1e-6, 0.0, "m"),
        sig(
            "CwVelocity",
            "cw_velocity_mps",
            64,
            32,
            true,
            1e-6,
            0.0,
            "m/s",
        ),
        sig(
            "ContactForceSetpoint",
            "contact_force_n",
            96,
            32,
            true,
            1e-4,
            0.0,
            "N",
        ),
    ],
};

/// Heartbeat / E-stop (both directions; classic and FD buses alike).
pub const HEARTBEAT_LEN: usize = 2;
/// Heartbeat counter field.
pub const HEARTBEAT_COUNTER: Field = field("Counter", 0, 8);
/// Heartbeat E-stop bit.
pub const HEARTBEAT_ESTOP: Field = field("EStop", 8, 1);

impl FrameLayout {
    /// Signal carrying `field`, if any.
    pub fn signal(&self, field: &str) -> Option<&'static Signal> {
        self.signals.iter().find(|s| s.field == field)
    }
}
