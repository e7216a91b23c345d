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
    /// Safe state: the rig's data went stale, the link degraded, or the interface created too
    /// much power; the model is frozen and the command ramps to the configured safe value.
    /// Latches until stop.
    Safe,
    /// Fault: non-finite or implausible input, a rig fault flag, or model divergence; as the
    /// safe state. Latches until stop.
    Fault,
    /// Stopped: the run ended (end of the duration or of the line, an operator stop, or no
    /// rig answered); the command holds its last value.
    Stopped,
}

impl State {
    /// Small integer code for telemetry (0–5 in declaration order).
    pub fn code(self) -> u8 {
        self as u8
    }

    /// Names indexed by [`State::code`], as serialised (for an operator panel).
    pub const NAMES: &'static [&'static str] =
        &["configured", "armed", "running", "safe", "fault", "stopped"];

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
    /// The interface created more power than allowed over the supervisor's window: the
    /// coupling is active (delay or lag beyond what it takes).
    ActiveInterface,
    /// The run never started: a rig (one channel or more) sent no measurement within the
    /// session's start timeout, and the session gave up ([`super::Control::GiveUp`]).
    NoRig,
}

impl Reason {
    /// Small integer code for telemetry (0–11 in declaration order).
    pub fn code(self) -> u8 {
        self as u8
    }

    /// Names indexed by [`Reason::code`], as serialised (for an operator panel).
    pub const NAMES: &'static [&'static str] = &[
        "none",
        "stale",
        "late",
        "link_degraded",
        "non_finite_input",
        "implausible_input",
        "rig_fault",
        "model_divergence",
        "end_of_run",
        "operator",
        "active_interface",
        "no_rig",
    ];
}

#[cfg(test)]
mod tests {
    use super::*;

    fn serialised<T: serde::Serialize>(v: T) -> String {
        serde_json::to_value(v)
            .unwrap()
            .as_str()
            .unwrap()
            .to_owned()
    }

    #[test]
    fn names_follow_the_codes_and_the_serialised_form() {
        use State as S;
        let states = [
            S::Configured,
            S::Armed,
            S::Running,
            S::Safe,
            S::Fault,
            S::Stopped,
        ];
        assert_eq!(states.len(), State::NAMES.len());
        for s in states {
            assert_eq!(State::NAMES[usize::from(s.code())], serialised(s));
        }
        use Reason as R;
        let reasons = [
            R::None,
            R::Stale,
            R::Late,
            R::LinkDegraded,
            R::NonFiniteInput,
            R::ImplausibleInput,
            R::RigFault,
            R::ModelDivergence,
            R::EndOfRun,
            R::Operator,
            R::ActiveInterface,
            R::NoRig,
        ];
        assert_eq!(reasons.len(), Reason::NAMES.len());
        for r in reasons {
            assert_eq!(Reason::NAMES[usize::from(r.code())], serialised(r));
        }
    }
}
