//! Diagnostics returned with the eigenpairs: per-slice records, the report
//! structure, residuals and M-orthogonality checks.

use faer::linalg::matmul::matmul;
use faer::{Accum, Mat, MatMut, MatRef, Par};

use super::sparse::{SymCsc, dot};

/// One spectrum slice `[lower, upper)` as processed.
#[derive(Debug, Clone, PartialEq)]
pub struct SliceReport {
    /// Lower end (ω², inclusive).
    pub lower: f64,
    /// Upper end (ω², exclusive).
    pub upper: f64,
    /// Lanczos shift used (ω²).
    pub shift: f64,
    /// Eigenvalue count in the slice from the inertia of the boundaries.
    pub expected: usize,
    /// Eigenpairs accepted (equals `expected` on success).
    pub found: usize,
    /// Lanczos runs needed (more than one when a deflated rerun had to find
    /// missed eigenvalues, e.g. of multiplicity > 1).
    pub attempts: usize,
    /// Converged modes of this slice found by the previous slice's run
    /// (handed over, locked and counted here).
    pub carried: usize,
    /// Operator applications spent in this slice.
    pub lanczos_steps: usize,
}

/// Which pairs of modes the orthogonality error was measured on.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum OrthogonalityScope {
    /// All pairs (`ΦᵀMΦ − I` in full; O(n·m²) work).
    Full,
    /// Pairs within a slice, and of each slice with the earlier modes it was
    /// explicitly M-orthogonalised against (the previous slice, and all
    /// modes within two slice widths below it). Modes further apart are
    /// separated by a wide gap, so their M-orthogonality follows from the
    /// residuals.
    NearbySlices,
}

/// Non-fatal diagnostics of [`super::solve_generalized`].
#[derive(Debug, Clone, PartialEq)]
pub struct EigenReport {
    /// Problem size.
    pub n: usize,
    /// Stored entries of the LDLᵀ factor `L` (fill-in measure).
    pub factor_nnz: usize,
    /// Lanczos shifts σ (ω²), one per slice (after any perturbation).
    pub shifts: Vec<f64>,
    /// Numeric LDLᵀ factorisations (boundaries, shifts and retries).
    pub factorizations: usize,
    /// Operator applications `(K − σM)⁻¹ M v` over all runs.
    pub lanczos_steps: usize,
    /// Thick restarts over all runs.
    pub lanczos_restarts: usize,
    /// Largest relative residual `‖Kφ − λMφ‖ / (‖Kφ‖ + |λ|‖Mφ‖)` (see
    /// [`super::Eigenpairs::residuals`]).
    pub max_residual: f64,
    /// Largest normwise backward error (see
    /// [`super::Eigenpairs::backward_errors`]).
    pub max_backward_error: f64,
    /// Largest `|ΦᵀMΦ − I|` entry over [`Self::orthogonality_scope`].
    pub max_orthogonality_error: f64,
    /// Pairs covered by `max_orthogonality_error`.
    pub orthogonality_scope: OrthogonalityScope,
    /// Every factorisation as `(σ, number of negative pivots)`.
    pub inertia_checks: Vec<(f64, usize)>,
    /// Eigenvalue count in the searched range from inertia (before
    /// truncation to `max_modes`).
    pub expected_modes: usize,
    /// Modes returned.
    pub found_modes: usize,
    /// Lower end of the search (slightly negative ω²).
    pub lower_bound: f64,
    /// The processed slices, ascending.
    pub slices: Vec<SliceReport>,
    /// Human-readable notes: tiny pivots, perturbed shifts, reruns.
    pub warnings: Vec<String>,
}

/// Rayleigh quotient and accuracy measures of one mode.
#[derive(Debug, Clone, Copy)]
pub(super) struct ModeQuality {
    pub(super) lambda: f64,
    /// `‖Kx − λMx‖ / (‖Kx‖ + |λ|‖Mx‖)`.
    pub(super) residual: f64,
    /// `‖Kx − λMx‖ / ((‖K‖₁ + |λ|‖M‖₁)‖x‖)`.
    pub(super) backward_error: f64,
}

/// Rayleigh quotient, M-normalisation and residuals of one vector; `x` is
/// scaled to unit M-norm. `norms = (‖K‖₁, ‖M‖₁)`.
pub(super) fn rayleigh(
    k: &SymCsc,
    m: &SymCsc,
    norms: (f64, f64),
    x: &mut [f64],
    kx: &mut [f64],
    mx: &mut [f64],
) -> ModeQuality {
    k.matvec(x, kx);
    m.matvec(x, mx);
    let xmx = dot(x, mx);
    let s = if xmx > 0.0 { 1.0 / xmx.sqrt() } else { 1.0 };
    x.iter_mut().for_each(|v| *v *= s);
    kx.iter_mut().for_each(|v| *v *= s);
    mx.iter_mut().for_each(|v| *v *= s);
    let lam = dot(x, kx);
    let mut r2 = 0.0;
    let mut k2 = 0.0;
    let mut m2 = 0.0;
    for (a, b) in kx.iter().zip(mx.iter()) {
        r2 += (a - lam * b) * (a - lam * b);
        k2 += a * a;
        m2 += b * b;
    }
    let r = r2.sqrt();
    let denom = k2.sqrt() + lam.abs() * m2.sqrt();
    let xn = dot(x, x).sqrt();
    let bdenom = (norms.0 + lam.abs() * norms.1) * xn;
    ModeQuality {
        lambda: lam,
        residual: if denom > 0.0 { r / denom } else { r },
        backward_error: if bdenom > 0.0 { r / bdenom } else { r },
    }
}

/// `M X` for the `cols` columns of the column-major `x`.
pub(super) fn m_times(m: &SymCsc, x: &[f64], cols: usize) -> Vec<f64> {
    let n = m.n();
    let mut out = vec![0.0; n * cols];
    for c in 0..cols {
        m.matvec(&x[c * n..(c + 1) * n], &mut out[c * n..(c + 1) * n]);
    }
    out
}

/// `max |Aᵀ (M B) − δ|` where `mb = M B`; `diag` says whether the blocks are
/// the same (so that the identity is subtracted).
pub(super) fn gram_error(
    a: &[f64],
    a_cols: usize,
    mb: &[f64],
    b_cols: usize,
    n: usize,
    diag: bool,
    par: Par,
) -> f64 {
    if a_cols == 0 || b_cols == 0 {
        return 0.0;
    }
    let mut g = Mat::<f64>::zeros(a_cols, b_cols);
    matmul(
        g.as_mut(),
        Accum::Replace,
        MatRef::from_column_major_slice(&a[..n * a_cols], n, a_cols).transpose(),
        MatRef::from_column_major_slice(&mb[..n * b_cols], n, b_cols),
        1.0,
        par,
    );
    let mut e = 0.0f64;
    for j in 0..b_cols {
        for i in 0..a_cols {
            let d = if diag && i == j { 1.0 } else { 0.0 };
            e = e.max((g[(i, j)] - d).abs());
        }
    }
    e
}

/// Copies column-major data into a faer matrix.
pub(super) fn to_mat(x: &[f64], n: usize, cols: usize) -> Mat<f64> {
    let mut out = Mat::<f64>::zeros(n, cols);
    if cols > 0 {
        let src = MatRef::from_column_major_slice(&x[..n * cols], n, cols);
        let dst: MatMut<'_, f64> = out.as_mut();
        let mut dst = dst;
        dst.copy_from(src);
    }
    out
}
