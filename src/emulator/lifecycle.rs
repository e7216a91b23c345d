//! The emulator's lifecycle: configure → arm → run → stop, with the safe state and the fault
//! state that the supervisor enters (both latch until stop).

/// Lifecycle state, recorded every cycle (its code is [`State::code`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum State {
    /// Built: model at its static equilibrium, links not yet trusted; commands hold the
    /// static CW height (or the static force).
    #[default]
    Configured,
    /// Armed: the rig's data are watched; commands still hold the static value; the train
    /// does not move.
    Armed,
    /// Running: the model is stepped every cycle with the rig's data.
    Running,
    /// Safe state: the rig's data went stale, or the link degraded; the model is frozen and the
    /// command ramps to the configured safe value. Latches until stop.
    Safe,
    /// Fault: non-finite or implausible input, a rig fault flag, or model divergence; as the
    /// safe state. Latches until stop.
    Fault,
    /// Stopped: the run ended (end of the duration or of the line, or an operator stop); the
    /// command holds its last value.
    Stopped,
}

impl State {
    /// Small integer code for telemetry (0–5 in declaration order).
    pub fn code(self) -> u8 {
        self as u8
    }

    /// Whether the command is ramping to (or holding) the safe value.
    pub fn is_safe_or_fault(self) -> bool {
        matches!(self, Self::Safe | Self::Fault)
    }
}

/// Why the supervisor left `Running` (recorded with the state).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Reason {
    /// No reason (normal states).
    #[default]
    None,
    /// No fresh rig data for the configured number of cycles (or the link closed).
    Stale,
    /// The freshest rig data are older than allowed (a delayed link).
    Late,
    /// Too many duplicated, reordered or lost messages within the window.
    LinkDegraded,
    /// Frames with non-finite values arrived (rejected by the decoder).
    NonFiniteInput,
    /// A measured value outside its plausible range.
    ImplausibleInput,
    /// The rig reports an emergency stop, an actuator or a sensor fault.
    RigFault,
    /// The model diverged (non-finite state, displacement beyond the limit, or the active set
    /// did not settle).
    ModelDivergence,
    /// The train reached the end of the line or the run's duration.
    EndOfRun,
    /// Stopped by the operator.
    Operator,
}

impl Reason {
    /// Small integer code for telemetry (0–9 in declaration order).
    pub fn code(self) -> u8 {
        self as u8
    }
}
