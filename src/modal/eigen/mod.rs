//! Sparse generalised symmetric eigensolver `K φ = ω² M φ` for all modes below
//! a frequency cut-off (or the lowest `N`), by shift-invert Lanczos with
//! spectrum slicing.
//!
//! * `K` symmetric positive semi-definite, `M` symmetric positive definite,
//!   both `faer::sparse::SparseColMat<usize, f64>` in full symmetric storage
//!   (both triangles present; checked).
//! * Every slice `[a, b)` of the ω² axis gets its exact eigenvalue count from
//!   the inertia of the LDLᵀ factorisations of `K − aM` and `K − bM`
//!   (Sylvester's law: the number of negative pivots of `D` in
//!   `K − σM = LDLᵀ` is the number of eigenvalues below `σ`), and a
//!   thick-restart shift-invert Lanczos run with M-inner products and full
//!   reorthogonalisation finds exactly that many; missed ones (e.g. multiple
//!   eigenvalues) are found by deflated reruns. The private modules
//!   `slicing` (strategy), `factor` (LDLᵀ, inertia, breakdown checks) and
//!   `lanczos` (the iteration) document the details.
//! * The modes are M-orthonormal (`ΦᵀMΦ = I`), sorted ascending, with a
//!   relative residual per mode and non-fatal diagnostics in
//!   [`EigenReport`].
//! * [`matrix_market`] reads and writes coordinate real symmetric files
//!   (lower triangle) for comparisons with other solvers
//!   (`tools/eigsh_bench.py` runs SciPy's `eigsh` on them).
//!
//! ```ignore
//! # fn demo(k: faer::sparse::SparseColMat<usize, f64>, m: faer::sparse::SparseColMat<usize, f64>)
//! # -> Result<(), Box<dyn std::error::Error>> {
//! use catenary::modal::eigen::{EigenOptions, solve_generalized};
//! let opts = EigenOptions { max_frequency_hz: Some(60.0), ..EigenOptions::default() };
//! let modes = solve_generalized(k.as_ref(), m.as_ref(), &opts)?;
//! println!("{} modes, max residual {:e}", modes.frequency_hz.len(), modes.report.max_residual);
//! # Ok(()) }
//! ```

mod dense;
mod error;
mod factor;
mod lanczos;
pub mod matrix_market;
mod report;
mod rng;
mod slicing;
mod sparse;

#[cfg(test)]
mod testing;
#[cfg(test)]
mod tests;

use faer::sparse::SparseColMatRef;
use faer::{Mat, Par};

pub use error::EigenError;
pub use matrix_market::{
    export_matrix_market, import_matrix_market, read_matrix_market, write_matrix_market,
};
pub use report::{EigenReport, OrthogonalityScope, SliceReport};

use factor::Factorizer;
use sparse::{ShiftPattern, SymCsc};

/// Options of [`solve_generalized`]. At least one of `max_frequency_hz` and
/// `max_modes` must be set; with both, the lowest `max_modes` modes below
/// the cut-off are returned.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct EigenOptions {
    /// Return all modes with frequency below this (Hz), i.e. ω² < (2π f)².
    pub max_frequency_hz: Option<f64>,
    /// Return (at most) the lowest this many modes.
    pub max_modes: Option<usize>,
    /// Lanczos convergence: a Ritz pair of the shift-inverted operator is
    /// accepted when `‖Op x − θx‖_M ≤ tolerance·|θ|` (θ = 1/(ω² − σ)).
    /// The final eigenvalues are Rayleigh quotients, accurate to roughly
    /// the square of this. Default `1e-10`.
    pub tolerance: f64,
    /// Target number of eigenvalues per spectrum slice (two LDLᵀ, for the
    /// boundary count and the shift, and one Lanczos run per slice). Small
    /// slices keep the Lanczos basis short, so the (memory-bound) full
    /// reorthogonalisation is cheap, at the price of more factorisations;
    /// for banded line models 12–24 is best. Raise it when factorising is
    /// expensive (wide bandwidth, 3D models). Default 16.
    pub slice_modes: usize,
    /// Thick restarts allowed per Lanczos run. Default 300.
    pub max_restarts: usize,
    /// Lanczos runs allowed per slice before giving up with
    /// [`EigenError::SliceIncomplete`]. Default 8.
    pub max_slice_attempts: usize,
    /// Parallelism for faer's dense kernels (reorthogonalisation, restarts,
    /// supernodal factorisation). Default `Par::Seq`.
    pub parallelism: Par,
    /// Measure `|ΦᵀMΦ − I|` over all pairs (O(n·m²)) instead of over
    /// [`OrthogonalityScope::NearbySlices`]. Default `false`.
    pub full_orthogonality_check: bool,
    /// Seed of the pseudo-random start vectors (results are deterministic).
    pub seed: u64,
}

impl Default for EigenOptions {
    fn default() -> Self {
        Self {
            max_frequency_hz: None,
            max_modes: None,
            tolerance: 1e-10,
            slice_modes: 16,
            max_restarts: 300,
            max_slice_attempts: 8,
            parallelism: Par::Seq,
            full_orthogonality_check: false,
            seed: 0x00C0_FFEE,
        }
    }
}

/// The computed modes.
#[derive(Debug, Clone)]
pub struct Eigenpairs {
    /// Eigenvalues ω² (rad²/s²), ascending.
    pub omega2: Vec<f64>,
    /// Frequencies √max(ω², 0) / 2π (Hz).
    pub frequency_hz: Vec<f64>,
    /// `n × m` matrix of M-orthonormal mode shapes, column `j` for
    /// `omega2[j]`.
    pub modes: Mat<f64>,
    /// Relative residual `‖Kφ − ω²Mφ‖ / (‖Kφ‖ + ω²‖Mφ‖)` of every mode.
    /// Its rounding floor is about `ε·‖K‖/ω²`, so it is large for rigid-body
    /// modes (ω² ≈ 0, where `Kφ` is rounding noise) and for the lowest modes
    /// of very stiff discretisations; see `backward_errors` for a measure
    /// without that floor.
    pub residuals: Vec<f64>,
    /// Normwise backward error `‖Kφ − ω²Mφ‖ / ((‖K‖₁ + ω²‖M‖₁)‖φ‖)` of
    /// every mode (~machine precision for an exact eigenpair).
    pub backward_errors: Vec<f64>,
    /// Diagnostics.
    pub report: EigenReport,
}

fn prepare(
    k: SparseColMatRef<'_, usize, f64>,
    m: SparseColMatRef<'_, usize, f64>,
) -> Result<(SymCsc, SymCsc), EigenError> {
    let ks = SymCsc::from_faer(k, "K")?;
    let ms = SymCsc::from_faer(m, "M")?;
    if ks.n() != ms.n() {
        return Err(EigenError::DimensionMismatch {
            detail: format!("K is {0}x{0} but M is {1}x{1}", ks.n(), ms.n()),
        });
    }
    if ms.diag().iter().any(|&d| d <= 0.0) {
        return Err(EigenError::MassNotPositiveDefinite);
    }
    Ok((ks, ms))
}

/// Solves `K φ = ω² M φ` for all modes with frequency below
/// `opts.max_frequency_hz` and/or the lowest `opts.max_modes`.
///
/// Both matrices must be square, of equal size, symmetric in full storage;
/// `K` positive semi-definite (eigenvalues below a tiny negative bound give
/// [`EigenError::NegativeEigenvalues`]), `M` positive definite.
pub fn solve_generalized(
    k: SparseColMatRef<'_, usize, f64>,
    m: SparseColMatRef<'_, usize, f64>,
    opts: &EigenOptions,
) -> Result<Eigenpairs, EigenError> {
    if opts.max_frequency_hz.is_none() && opts.max_modes.is_none() {
        return Err(EigenError::InvalidOptions {
            detail: "set max_frequency_hz and/or max_modes".into(),
        });
    }
    if let Some(f) = opts.max_frequency_hz {
        if !(f.is_finite() && f >= 0.0) {
            return Err(EigenError::InvalidOptions {
                detail: format!("max_frequency_hz = {f} must be finite and >= 0"),
            });
        }
    }
    if !(opts.tolerance > 0.0 && opts.tolerance < 1e-2) {
        return Err(EigenError::InvalidOptions {
            detail: format!("tolerance = {} must be in (0, 1e-2)", opts.tolerance),
        });
    }
    if opts.slice_modes == 0 {
        return Err(EigenError::InvalidOptions {
            detail: "slice_modes must be >= 1".into(),
        });
    }
    let (ks, ms) = prepare(k, m)?;
    if ks.n() == 0 {
        return Err(EigenError::DimensionMismatch {
            detail: "empty matrices".into(),
        });
    }
    slicing::solve(&ks, &ms, opts)
}

/// Inertia of `K − σM` from its LDLᵀ factorisation.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Inertia {
    /// The shift σ (ω²).
    pub shift: f64,
    /// Negative pivots = eigenvalues of the pencil below σ.
    pub negative: usize,
    /// `min |d_k| / (|K_kk| + |σ| M_kk)`; tiny when σ is (nearly) an
    /// eigenvalue or the unpivoted factorisation is unstable.
    pub min_relative_pivot: f64,
    /// Backward error of a self-check solve with the factorisation.
    pub backward_error: f64,
}

/// Inertia of `K − ω²M` (see [`Inertia`]). Fails when the factorisation
/// breaks down (zero pivot) or is numerically unstable.
pub fn inertia(
    k: SparseColMatRef<'_, usize, f64>,
    m: SparseColMatRef<'_, usize, f64>,
    omega2: f64,
) -> Result<Inertia, EigenError> {
    let (ks, ms) = prepare(k, m)?;
    let mut fz = Factorizer::new(ShiftPattern::new(&ks, &ms), Par::Seq)?;
    match fz.factorize(omega2)? {
        Ok(f) => {
            if f.quality.backward_error > factor::MAX_BACKWARD_ERROR {
                return Err(EigenError::FactorizationFailed {
                    shift: omega2,
                    detail: format!(
                        "unstable factorisation, backward error {:e}",
                        f.quality.backward_error
                    ),
                });
            }
            Ok(Inertia {
                shift: omega2,
                negative: f.quality.negative,
                min_relative_pivot: f.quality.min_relative_pivot,
                backward_error: f.quality.backward_error,
            })
        }
        Err(detail) => Err(EigenError::FactorizationFailed {
            shift: omega2,
            detail,
        }),
    }
}

/// Number of eigenvalues ω² of `K φ = ω² M φ` strictly below `omega2`
/// (Sylvester's law of inertia on the LDLᵀ of `K − ω²M`).
pub fn count_below(
    k: SparseColMatRef<'_, usize, f64>,
    m: SparseColMatRef<'_, usize, f64>,
    omega2: f64,
) -> Result<usize, EigenError> {
    inertia(k, m, omega2).map(|i| i.negative)
}
