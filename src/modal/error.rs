//! Errors of the reduced modal model (building it, reading its file).

use crate::fem::FemError;
use crate::pantograph::PantographError;

/// Failures while building or preparing the reduced modal model.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ModalError {
    /// Assembly or static preparation of the full structure failed.
    #[error(transparent)]
    Fem(#[from] FemError),
    /// The eigensolver failed.
    #[error("eigensolver: {0}")]
    Eigen(String),
    /// The cut-off is below the first mode.
    #[error("no mode of the line below {max_frequency_hz} Hz")]
    NoModes {
        /// Requested cut-off \[Hz\].
        max_frequency_hz: f64,
    },
    /// A pantograph could not be prepared.
    #[error(transparent)]
    Pantograph(#[from] PantographError),
    /// The static start did not settle.
    #[error("static start: dropper active set did not settle in {iterations} iterations")]
    StaticStart {
        /// Iterations made.
        iterations: usize,
    },
    /// Settings that cannot work (non-positive time step, …).
    #[error("invalid modal settings: {0}")]
    Invalid(String),
}
