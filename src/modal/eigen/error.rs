//! Error type of the sparse generalised eigensolver.

use std::fmt;

/// Fatal failures of [`super::solve_generalized`], [`super::count_below`] and
/// the Matrix Market reader/writer.
///
/// Non-fatal diagnostics (tiny pivots, moved shifts, extra Lanczos attempts)
/// are returned as data in [`super::EigenReport`] instead.
#[derive(Debug)]
pub enum EigenError {
    /// The matrices are not square, not of equal size, or empty.
    DimensionMismatch {
        /// What was wrong.
        detail: String,
    },
    /// A matrix is not symmetric (full symmetric storage is required).
    NotSymmetric {
        /// `"K"` or `"M"`.
        matrix: &'static str,
        /// Row of the first offending entry.
        row: usize,
        /// Column of the first offending entry.
        col: usize,
    },
    /// A matrix contains NaN or an infinite value.
    NonFinite {
        /// `"K"` or `"M"`.
        matrix: &'static str,
    },
    /// The options are inconsistent (e.g. neither a cut-off nor a mode count).
    InvalidOptions {
        /// What was wrong.
        detail: String,
    },
    /// `M` is not positive definite (a non-positive pivot was met while
    /// factorising it, or its diagonal has a non-positive entry).
    MassNotPositiveDefinite,
    /// The pencil has eigenvalues below the small negative lower bound of the
    /// search, i.e. `K` is not positive semi-definite.
    NegativeEigenvalues {
        /// Number of eigenvalues below `lower_bound`.
        count: usize,
        /// The bound used (ω², slightly negative).
        lower_bound: f64,
    },
    /// The LDLᵀ factorisation of `K − σM` failed (zero pivot, or an unstable
    /// factorisation) for every perturbation of `σ` that was tried.
    FactorizationFailed {
        /// The last shift tried.
        shift: f64,
        /// What went wrong.
        detail: String,
    },
    /// A spectrum slice could not be completed: Lanczos found fewer (or more)
    /// eigenvalues than Sylvester's inertia count says the interval holds.
    SliceIncomplete {
        /// Lower end of the slice (ω²).
        lower: f64,
        /// Upper end of the slice (ω²).
        upper: f64,
        /// Count from the inertia of the two boundary factorisations.
        expected: usize,
        /// Eigenpairs actually found.
        found: usize,
    },
    /// An error from faer (allocation failure etc.).
    Faer {
        /// faer's message.
        detail: String,
    },
    /// Reading or writing a file failed.
    Io(std::io::Error),
    /// A Matrix Market file could not be parsed.
    Parse {
        /// Line number (1-based), 0 when unknown.
        line: usize,
        /// What was wrong.
        detail: String,
    },
}

impl fmt::Display for EigenError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::DimensionMismatch { detail } => write!(f, "dimension mismatch: {detail}"),
            Self::NotSymmetric { matrix, row, col } => write!(
                f,
                "matrix {matrix} is not symmetric (entry ({row}, {col}) has no equal mirror)"
            ),
            Self::NonFinite { matrix } => write!(f, "matrix {matrix} has a non-finite entry"),
            Self::InvalidOptions { detail } => write!(f, "invalid eigensolver options: {detail}"),
            Self::MassNotPositiveDefinite => write!(f, "mass matrix is not positive definite"),
            Self::NegativeEigenvalues { count, lower_bound } => write!(
                f,
                "{count} eigenvalue(s) below omega^2 = {lower_bound:e}: stiffness is not positive semi-definite"
            ),
            Self::FactorizationFailed { shift, detail } => write!(
                f,
                "LDL^T factorisation of K - sigma M failed at sigma = {shift:e}: {detail}"
            ),
            Self::SliceIncomplete {
                lower,
                upper,
                expected,
                found,
            } => write!(
                f,
                "spectrum slice [{lower:e}, {upper:e}) holds {expected} eigenvalue(s) by inertia but {found} were found"
            ),
            Self::Faer { detail } => write!(f, "faer error: {detail}"),
            Self::Io(e) => write!(f, "i/o error: {e}"),
            Self::Parse { line, detail } => {
                write!(f, "Matrix Market parse error at line {line}: {detail}")
            }
        }
    }
}

impl std::error::Error for EigenError {
    fn source(&self) -> Option<&(dyn std::error::Error + 'static)> {
        match self {
            Self::Io(e) => Some(e),
            _ => None,
        }
    }
}

impl From<std::io::Error> for EigenError {
    fn from(e: std::io::Error) -> Self {
        Self::Io(e)
    }
}

impl From<faer::sparse::FaerError> for EigenError {
    fn from(e: faer::sparse::FaerError) -> Self {
        Self::Faer {
            detail: format!("{e:?}"),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn display_is_informative() {
        let e = EigenError::SliceIncomplete {
            lower: 1.0,
            upper: 2.0,
            expected: 3,
            found: 2,
        };
        let s = e.to_string();
        assert!(s.contains("3") && s.contains("2 were found"), "{s}");
        let io = EigenError::from(std::io::Error::other("boom"));
        assert!(std::error::Error::source(&io).is_some());
    }
}
