//! Errors building a [`SimulatedRig`](super::SimulatedRig).

use super::actuator::ActuatorError;
use crate::pantograph::PantographError;
use crate::spec::ConfigError;

/// Why a simulated rig cannot be built. Set-up time only: stepping never fails.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum RigError {
    /// The rig config is invalid.
    #[error(transparent)]
    Config(#[from] ConfigError),
    /// The actuator cannot be built (e.g. the initial set-point lies outside its limits).
    #[error(transparent)]
    Actuator(#[from] ActuatorError),
    /// The pantograph chain cannot be prepared.
    #[error(transparent)]
    Pantograph(#[from] PantographError),
    /// A set-up argument is out of range.
    #[error("rig set-up `{argument}`: expected {expected}, found {found}")]
    Setup {
        /// The argument (`dt_s`, `speed_mps`, `initial_cw_height_m`, …).
        argument: &'static str,
        /// What it must be.
        expected: &'static str,
        /// The value found.
        found: f64,
    },
}
