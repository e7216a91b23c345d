//! Modal analysis of a line and the reduced modal model.
//!
//! * [`eigen`]: the sparse generalised eigensolver.
//! * [`line_modes`]: the modes of a [`crate::fem::Structure`] with every dropper taut.
//! * [`reduced`]: the reduced model data (modal frequencies and damping, mode-shape rows).
//! * [`residual`]: the residual (static) flexibility of the truncated modes at the interface.
//! * [`augment`]: modal truncation augmentation (one pseudo-mode per dropper).
//! * [`discretise`]: exact (first-order hold) or Newmark discretisation of one mode.
//! * [`step`]: the allocation-free time step with pantographs, contact and slack droppers.
//! * [`simulate`]: a complete run producing the full model's histories and statistics.
//! * [`mod@file`]: the versioned binary model file.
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

pub mod augment;
pub mod check;
pub mod discretise;
pub mod eigen;
pub mod error;
pub mod file;
pub mod kernels;
pub mod line_modes;
pub mod record;
pub mod reduced;
pub mod residual;
pub mod short_case;
pub mod simulate;
pub mod step;
pub mod synthetic;

pub use error::ModalError;

/// Default cut-off of the modal model \[Hz\] (about 4× the 20 Hz band of the statistics).
pub const DEFAULT_MAX_FREQUENCY_HZ: f64 = 80.0;
pub use reduced::ReducedModel;

/// Upper edge of the band the EN 50318 statistics are computed in (0–20 Hz) \[Hz\]: a modal
/// model cut off below it leaves out modes the statistics see ([`cut_off_warning`]).
pub const STATISTICS_BAND_HZ: f64 = 20.0;

/// The warning for a modal model cut off at `max_frequency_hz` below [`STATISTICS_BAND_HZ`],
/// or `None`. Not an error: a low cut-off is a legitimate quick look.
pub fn cut_off_warning(max_frequency_hz: f64) -> Option<String> {
    (max_frequency_hz < STATISTICS_BAND_HZ).then(|| {
        format!(
            "a modal cut-off of {} Hz is below {STATISTICS_BAND_HZ} Hz: the model leaves out \
             modes of the 0–{STATISTICS_BAND_HZ} Hz band the EN 50318 statistics are computed \
             in, so it cannot represent them",
            crate::spec::plausible::readable(max_frequency_hz)
        )
    })
}

/// Builds the reduced model of `line` with every mode below `max_frequency_hz` and one
/// dropper pseudo-mode per dropper ([`augment`]): the default model.
///
/// # Errors
/// [`ModalError`] when the line cannot be prepared or the eigensolver fails.
pub fn reduce(
    line: &crate::model::Line,
    max_frequency_hz: f64,
) -> Result<ReducedModel, ModalError> {
    reduce_with(line, max_frequency_hz, true)
}

/// As [`reduce`]; `augment_droppers = false` keeps the eigenmodes only (the model before
/// the augmentation, for comparisons: docs/validation.md).
///
/// # Errors
/// [`ModalError`] when the line cannot be prepared or the eigensolver fails.
pub fn reduce_with(
    line: &crate::model::Line,
    max_frequency_hz: f64,
    augment_droppers: bool,
) -> Result<ReducedModel, ModalError> {
    let prepared = crate::statics::prepare(line)?;
    let modes = line_modes::line_modes(&prepared.structure, max_frequency_hz)?;
    if !augment_droppers {
        return ReducedModel::new(line, &prepared.structure, &modes, max_frequency_hz);
    }
    let (modes, info) = augment::augment_with_droppers(&prepared.structure, &modes)?;
    let mut model = ReducedModel::new(line, &prepared.structure, &modes, max_frequency_hz)?;
    model.pseudo_mode_count = info.added;
    Ok(model)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_cut_off_warning_is_for_cut_offs_below_the_statistics_band() {
        let w = cut_off_warning(19.9).expect("below 20 Hz");
        assert!(
            w.starts_with("a modal cut-off of 19.9 Hz is below 20 Hz"),
            "{w}"
        );
        assert_eq!(cut_off_warning(STATISTICS_BAND_HZ), None);
        assert_eq!(cut_off_warning(DEFAULT_MAX_FREQUENCY_HZ), None);
    }
}
