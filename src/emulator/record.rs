//! [`CycleRecord`]: what the emulator records of every cycle and channel: its inputs (enough to
//! re-run the cycle bit-exactly, see [`super::replay`]), its outputs, a state summary and the
//! timing. Plain `Copy` data, so it goes through the lock-free telemetry queue.

use catenary_bridges::{LinkStats, Poll, Received, RigCommand, RigMeasurement, SeqClass};

/// What the link's poll returned this cycle.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum PollKind {
    /// The link was closed.
    #[default]
    Closed,
    /// Nothing new.
    Empty,
    /// A fresh message.
    Ready,
}

/// Inputs of one channel for one cycle.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ChannelInput {
    /// The link's poll result.
    pub poll: Poll<RigMeasurement>,
    /// The link's counters after the poll.
    pub link: LinkStats,
}

/// One channel's record of one cycle.
#[derive(Debug, Clone, Copy, PartialEq, Default, serde::Serialize, serde::Deserialize)]
pub struct CycleRecord {
    /// Cycle index since the emulator was built.
    pub cycle: u64,
    /// Time of the cycle on the loop's clock \[ns\] (its deadline).
    pub now_ns: u64,
    /// Channel (pantograph) index.
    pub pantograph: u32,
    /// Input: the lifecycle request applied at the start of the cycle.
    pub control: super::Control,
    /// Lifecycle state after the cycle ([`super::State`]).
    pub state: super::State,
    /// Why the emulator left `Running`, if it did.
    pub reason: super::Reason,
    /// Input: what the poll returned.
    pub poll: PollKind,
    /// Input: consecutive silent polls (for `Empty`).
    pub silent_cycles: u64,
    /// Input: the link called the peer stale (for `Empty`).
    pub stale: bool,
    /// Input: sequence class of a `Ready` message: 0 first, 1 in order, 2 gap.
    pub seq_class: u8,
    /// Input: lost messages before a `Gap` message.
    pub seq_lost: u64,
    /// Input: the measurement (for `Ready`; default otherwise).
    pub measurement: RigMeasurement,
    /// Input: the link's counters after the poll.
    pub link: LinkStats,
    /// Model input applied this cycle: the force \[N\] or head displacement \[m\].
    pub applied_input: f64,
    /// The rig data were held from an earlier cycle.
    pub held: bool,
    /// Contact-point position along the line \[m\].
    pub x_m: f64,
    /// Train speed [m/s].
    pub speed_mps: f64,
    /// Model output before compensation and limits: the CW height \[m\] (force in) or the
    /// contact force \[N\] (displacement in).
    pub model_output: f64,
    /// Its rate: the CW velocity [m/s] or the force rate [N/s].
    pub model_output_rate: f64,
    /// The command sent.
    pub command: RigCommand,
    /// Limits hit by the command: bit 0 range, bit 1 rate, bit 2 acceleration.
    pub clipped: u8,
    /// Interface energy, model side \[J\].
    pub model_energy_j: f64,
    /// Interface energy, rig side \[J\].
    pub rig_energy_j: f64,
    /// Active-set iterations of the model step (0 when not stepped).
    pub iterations: u32,
    /// Timing: wake-up deviation of this cycle from its deadline \[ns\].
    pub deviation_ns: u64,
    /// Timing: compute time of the previous cycle \[ns\].
    pub compute_ns: u64,
}

impl CycleRecord {
    /// The recorded inputs, as the emulator saw them.
    pub fn input(&self) -> ChannelInput {
        let poll = match self.poll {
            PollKind::Closed => Poll::Closed,
            PollKind::Empty => Poll::Empty {
                silent_cycles: self.silent_cycles,
                stale: self.stale,
            },
            PollKind::Ready => Poll::Ready(Received {
                msg: self.measurement,
                class: match self.seq_class {
                    0 => SeqClass::First,
                    1 => SeqClass::InOrder,
                    _ => SeqClass::Gap {
                        lost: self.seq_lost,
                    },
                },
            }),
        };
        ChannelInput {
            poll,
            link: self.link,
        }
    }

    /// Stores the inputs.
    ///
    /// # Real-time
    /// Real-time safe.
    pub fn set_input(&mut self, input: &ChannelInput) {
        self.link = input.link;
        self.measurement = RigMeasurement::default();
        self.silent_cycles = 0;
        self.stale = false;
        self.seq_class = 0;
        self.seq_lost = 0;
        match input.poll {
            Poll::Closed => self.poll = PollKind::Closed,
            Poll::Empty {
                silent_cycles,
                stale,
            } => {
                self.poll = PollKind::Empty;
                self.silent_cycles = silent_cycles;
                self.stale = stale;
            }
            Poll::Ready(r) => {
                self.poll = PollKind::Ready;
                self.measurement = r.msg;
                (self.seq_class, self.seq_lost) = match r.class {
                    SeqClass::First => (0, 0),
                    SeqClass::InOrder => (1, 0),
                    SeqClass::Gap { lost } => (2, lost),
                    // Not delivered by a conforming link; recorded as in order.
                    SeqClass::Duplicate | SeqClass::OutOfOrder => (1, 0),
                };
            }
        }
    }

    /// Whether the outputs of two records (model output, command, state) are bit-identical.
    pub fn same_outputs(&self, other: &Self) -> bool {
        self.state == other.state
            && self.reason == other.reason
            && self.model_output.to_bits() == other.model_output.to_bits()
            && self.model_output_rate.to_bits() == other.model_output_rate.to_bits()
            && self.applied_input.to_bits() == other.applied_input.to_bits()
            && self.x_m.to_bits() == other.x_m.to_bits()
            && self.command.seq == other.command.seq
            && self.command.status == other.command.status
            && self.command.mode == other.command.mode
            && self.command.cw_height_m.to_bits() == other.command.cw_height_m.to_bits()
            && self.command.cw_velocity_mps.to_bits() == other.command.cw_velocity_mps.to_bits()
            && self.command.contact_force_n.to_bits() == other.command.contact_force_n.to_bits()
            && self.model_energy_j.to_bits() == other.model_energy_j.to_bits()
            && self.rig_energy_j.to_bits() == other.rig_energy_j.to_bits()
    }
}

/// JSON Schema (draft 2020-12) of a [`CycleRecord`] as recorded (message encoding `json`),
/// for Foxglove and other readers.
pub const CYCLE_RECORD_SCHEMA: &str = r#"{
  "$schema": "https://json-schema.org/draft/2020-12/schema",
  "title": "catenary.emulator.CycleRecord",
  "description": "One emulator cycle of one rig channel: inputs, outputs, state, timing. SI units.",
  "type": "object",
  "properties": {
    "cycle": {"type": "integer"},
    "now_ns": {"type": "integer"},
    "pantograph": {"type": "integer"},
    "control": {"type": "string", "enum": ["none", "arm", "start", "stop", "give_up"]},
    "state": {"type": "string", "enum": ["configured", "armed", "running", "safe", "fault", "stopped"]},
    "reason": {"type": "string"},
    "poll": {"type": "string", "enum": ["closed", "empty", "ready"]},
    "silent_cycles": {"type": "integer"},
    "stale": {"type": "boolean"},
    "seq_class": {"type": "integer"},
    "seq_lost": {"type": "integer"},
    "measurement": {"type": "object", "description": "RigMeasurement: seq, timestamp_ns, status, pantograph, head_displacement_m, head_velocity_mps, contact_force_n, actuator_position_m, actuator_acceleration_mps2"},
    "link": {"type": "object", "description": "LinkStats counters after the poll"},
    "applied_input": {"type": "number"},
    "held": {"type": "boolean"},
    "x_m": {"type": "number"},
    "speed_mps": {"type": "number"},
    "model_output": {"type": "number"},
    "model_output_rate": {"type": "number"},
    "command": {"type": "object", "description": "RigCommand: seq, timestamp_ns, status, pantograph, mode, cw_height_m, cw_velocity_mps, contact_force_n"},
    "clipped": {"type": "integer"},
    "model_energy_j": {"type": "number"},
    "rig_energy_j": {"type": "number"},
    "iterations": {"type": "integer"},
    "deviation_ns": {"type": "integer"},
    "compute_ns": {"type": "integer"}
  },
  "required": ["cycle", "now_ns", "pantograph", "state", "command"]
}"#;
