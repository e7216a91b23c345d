//! Modal analysis of a line and the reduced modal model.
//!
//! * [`eigen`]: the sparse generalised eigensolver.
//! * [`line_modes`]: the modes of a [`crate::fem::Structure`] with every dropper taut.
//! * [`reduced`]: the reduced model data (modal frequencies and damping, mode-shape rows).
//! * [`residual`]: the residual (static) flexibility of the truncated modes at the interface.
//! * [`discretise`]: exact (first-order hold) or Newmark discretisation of one mode.
//! * [`step`]: the allocation-free time step with pantographs, contact and slack droppers.
//! * [`simulate`]: a complete run producing the full model's histories and statistics.
//! * [`file`]: the versioned binary model file.
//! * [`kernels`]: the dot products the step is bound by (bit-identical on every machine).
//! * [`synthetic`]: a synthetic model of a given size for timing.
//!
//! ```no_run
//! use catenary::modal::{ReducedModel, line_modes::line_modes};
//! let line = catenary::reference::en50318::line().unwrap();
//! let prepared = catenary::statics::prepare(&line).unwrap();
//! let modes = line_modes(&prepared.structure, 40.0).unwrap();
//! let model = ReducedModel::new(&line, &prepared.structure, &modes, 40.0).unwrap();
//! println!("{} modes", model.mode_count());
//! ```

pub mod discretise;
pub mod eigen;
pub mod error;
pub mod file;
pub mod kernels;
pub mod line_modes;
pub mod reduced;
pub mod residual;
pub mod simulate;
pub mod step;
pub mod synthetic;

pub use error::ModalError;

/// Default cut-off of the modal model [Hz] (about 4× the 20 Hz band of the statistics).
pub const DEFAULT_MAX_FREQUENCY_HZ: f64 = 80.0;
pub use reduced::ReducedModel;

/// Builds the reduced model of `line` with every mode below `max_frequency_hz`.
///
/// # Errors
/// [`ModalError`] when the line cannot be prepared or the eigensolver fails.
pub fn reduce(
    line: &crate::model::Line,
    max_frequency_hz: f64,
) -> Result<ReducedModel, ModalError> {
    let prepared = crate::statics::prepare(line)?;
    let modes = line_modes::line_modes(&prepared.structure, max_frequency_hz)?;
    ReducedModel::new(line, &prepared.structure, &modes, max_frequency_hz)
}
