//! Modal truncation augmentation (MTA) for the dropper forces: one extra, M- and
//! K-orthogonal vector per dropper that carries the inertia of the truncated modes.
//!
//! The truncated basis keeps the dropped modes' *static* response to the interface forces
//! through the residual flexibility ([`super::residual`]), but not their inertia. Where a
//! dropper goes slack, its correction force excites exactly those modes, and the deepest dips
//! of the contact force (F_min) come out too shallow (docs/validation.md). The classical remedy
//! (Dickens, Nakagawa & Wittbrodt 1997, "A critique of mode acceleration and modal truncation
//! augmentation methods") adds, per load vector b, the part of the static response K⁻¹b that
//! the kept modes miss,
//!
//! ψ = K⁻¹ b − Φ Ω⁻² Φᵀ b,
//!
//! and turns the added vectors into pseudo-modes by a Rayleigh–Ritz step on their span. Because
//! the kept modes are exact eigenvectors, ΦᵀMψ = ΦᵀKψ = 0: the pseudo-modes are orthogonal to
//! them in M and K, so they join the basis as ordinary modes (Rayleigh damping stays diagonal),
//! and every pseudo-frequency lies above the highest kept mode's. The augmented basis spans
//! K⁻¹b exactly, so the residual flexibility of the dropper forces becomes zero (up to
//! rounding) and only the contact point's remains.

use super::error::ModalError;
use super::line_modes::LineModes;
use crate::fem::Structure;
use crate::fem::banded::{BandedCholesky, SpdSolve};
use crate::fem::sparse::matvec_into;
use faer::linalg::matmul::matmul;
use faer::{Accum, MatMut, MatRef, Par};
use nalgebra::{DMatrix, SymmetricEigen};

/// What the augmentation added, for reports.
#[derive(Debug, Clone, PartialEq)]
pub struct Augmentation {
    /// Pseudo-modes appended.
    pub added: usize,
    /// Lowest pseudo-frequency [Hz].
    pub min_frequency_hz: f64,
    /// Highest pseudo-frequency [Hz].
    pub max_frequency_hz: f64,
    /// Largest |ΦᵀMψ| of the M-normalised pseudo-modes before the final re-orthogonalisation
    /// (a check that the kept modes are eigenvectors).
    pub max_coupling_to_kept: f64,
}

/// Relative M-norm below which an added vector counts as already spanned by the kept modes
/// (a dropper whose both ends are constrained, or a basis that is already complete).
const SPANNED_TOLERANCE: f64 = 1e-10;

/// `modes` followed by one pseudo-mode per dropper of `structure` (fewer where a dropper's
/// static response is already spanned), M-orthonormal, ascending in ω².
///
/// # Errors
/// [`ModalError::Fem`] when K cannot be factorised; [`ModalError::Eigen`] when the added
/// vectors are linearly dependent beyond repair.
pub fn augment_with_droppers(
    structure: &Structure,
    modes: &LineModes,
) -> Result<(LineModes, Augmentation), ModalError> {
    let n = structure.dof_count();
    let m = modes.mode_count();
    let loads: Vec<[(Option<usize>, f64); 2]> = structure
        .droppers
        .iter()
        .map(|d| [(d.cw_dof, 1.0), (d.mw_dof, -1.0)])
        .filter(|l| l.iter().any(|(dof, _)| dof.is_some()))
        .collect();
    let nd = loads.len();
    let unchanged = || {
        (
            modes.clone(),
            Augmentation {
                added: 0,
                min_frequency_hz: f64::NAN,
                max_frequency_hz: f64::NAN,
                max_coupling_to_kept: 0.0,
            },
        )
    };
    if nd == 0 {
        return Ok(unchanged());
    }
    // Static responses K⁻¹b, column-major n × nd.
    let chol = BandedCholesky::new(&structure.stiffness)?;
    let mut psi = vec![0.0; n * nd];
    for (j, load) in loads.iter().enumerate() {
        let col = &mut psi[j * n..(j + 1) * n];
        for &(dof, w) in load {
            if let Some(i) = dof {
                col[i] += w;
            }
        }
        chol.solve_in_place(col);
    }
    // Minus the kept modes' static part: Φ (Ω⁻² Φᵀ B); Φᵀb is a difference of two entries.
    let mut coef = vec![0.0; m * nd];
    for (j, load) in loads.iter().enumerate() {
        for k in 0..m {
            let sh = modes.shape(k);
            let phib: f64 = load
                .iter()
                .map(|&(dof, w)| dof.map_or(0.0, |i| w * sh[i]))
                .sum();
            coef[j * m + k] = phib / modes.omega2[k];
        }
    }
    let euclid = |col: &[f64]| col.iter().map(|v| v * v).sum::<f64>().sqrt();
    let static_norm: Vec<f64> = (0..nd).map(|j| euclid(&psi[j * n..(j + 1) * n])).collect();
    let phi = MatRef::from_column_major_slice(&modes.shapes, n, m);
    {
        let c = MatRef::from_column_major_slice(&coef, m, nd);
        let p = MatMut::from_column_major_slice_mut(&mut psi, n, nd);
        matmul(p, Accum::Add, phi, c, -1.0, Par::Seq);
    }
    // M-normalise, drop what is already spanned, and measure (then remove) what is left of the
    // coupling to the kept modes.
    let mut mpsi = vec![0.0; n * nd];
    for j in 0..nd {
        matvec_into(
            &structure.mass,
            &psi[j * n..(j + 1) * n],
            &mut mpsi[j * n..(j + 1) * n],
            0.0,
            1.0,
        );
    }
    let mut keep = Vec::with_capacity(nd);
    for j in 0..nd {
        let col = &psi[j * n..(j + 1) * n];
        let mcol = &mpsi[j * n..(j + 1) * n];
        let norm2: f64 = col.iter().zip(mcol).map(|(a, b)| a * b).sum();
        if norm2 > 0.0 && norm2.is_finite() && euclid(col) > SPANNED_TOLERANCE * static_norm[j] {
            keep.push(j);
        }
    }
    let mut basis = Vec::with_capacity(n * keep.len());
    for &j in &keep {
        let col = &psi[j * n..(j + 1) * n];
        let mcol = &mpsi[j * n..(j + 1) * n];
        let s = 1.0 / col.iter().zip(mcol).map(|(a, b)| a * b).sum::<f64>().sqrt();
        basis.extend(col.iter().map(|v| v * s));
    }
    drop(psi);
    let na = keep.len();
    if na == 0 {
        return Ok(unchanged());
    }
    let mut mb = vec![0.0; n * na];
    for j in 0..na {
        matvec_into(
            &structure.mass,
            &basis[j * n..(j + 1) * n],
            &mut mb[j * n..(j + 1) * n],
            0.0,
            1.0,
        );
    }
    let mut g = vec![0.0; m * na];
    {
        let gm = MatMut::from_column_major_slice_mut(&mut g, m, na);
        let mbr = MatRef::from_column_major_slice(&mb, n, na);
        matmul(gm, Accum::Replace, phi.transpose(), mbr, 1.0, Par::Seq);
    }
    let max_coupling_to_kept = g.iter().fold(0.0f64, |a, v| a.max(v.abs()));
    {
        let gr = MatRef::from_column_major_slice(&g, m, na);
        let b = MatMut::from_column_major_slice_mut(&mut basis, n, na);
        matmul(b, Accum::Add, phi, gr, -1.0, Par::Seq);
    }
    // Rayleigh–Ritz on the span: K̂ = ΨᵀKΨ, M̂ = ΨᵀMΨ.
    let mut kb = vec![0.0; n * na];
    for j in 0..na {
        let col = &basis[j * n..(j + 1) * n];
        matvec_into(
            &structure.stiffness,
            col,
            &mut kb[j * n..(j + 1) * n],
            0.0,
            1.0,
        );
        matvec_into(&structure.mass, col, &mut mb[j * n..(j + 1) * n], 0.0, 1.0);
    }
    let gram = |other: &[f64]| {
        let mut out = vec![0.0; na * na];
        let o = MatMut::from_column_major_slice_mut(&mut out, na, na);
        let b = MatRef::from_column_major_slice(&basis, n, na);
        let x = MatRef::from_column_major_slice(other, n, na);
        matmul(o, Accum::Replace, b.transpose(), x, 1.0, Par::Seq);
        let mut d = DMatrix::from_column_slice(na, na, &out);
        d = (&d + d.transpose()) * 0.5;
        d
    };
    let khat = gram(&kb);
    let mhat = gram(&mb);
    drop(kb);
    drop(mb);
    let mhat_eig = SymmetricEigen::new(mhat.clone());
    let mmax = mhat_eig.eigenvalues.iter().fold(0.0f64, |a, v| a.max(*v));
    let mmin = mhat_eig
        .eigenvalues
        .iter()
        .fold(f64::INFINITY, |a, v| a.min(*v));
    if mmin.is_nan() || mmin <= SPANNED_TOLERANCE * mmax {
        return Err(ModalError::Eigen(format!(
            "the dropper augmentation vectors are linearly dependent (Gram eigenvalues {mmin:.3e} … {mmax:.3e})"
        )));
    }
    let chol_m = mhat.cholesky().ok_or_else(|| {
        ModalError::Eigen("augmentation Gram matrix not positive definite".into())
    })?;
    let linv = chol_m
        .l()
        .try_inverse()
        .ok_or_else(|| ModalError::Eigen("singular augmentation Gram factor".into()))?;
    let a = &linv * khat * linv.transpose();
    let a = (&a + a.transpose()) * 0.5;
    let eig = SymmetricEigen::new(a);
    let mut order: Vec<usize> = (0..na).collect();
    order.sort_by(|&i, &j| eig.eigenvalues[i].total_cmp(&eig.eigenvalues[j]));
    let x = linv.transpose() * &eig.eigenvectors;
    let mut xs = vec![0.0; na * na];
    for (jj, &j) in order.iter().enumerate() {
        for i in 0..na {
            xs[jj * na + i] = x[(i, j)];
        }
    }
    let mut shapes = Vec::with_capacity(n * (m + na));
    shapes.extend_from_slice(&modes.shapes);
    shapes.resize(n * (m + na), 0.0);
    {
        let out = MatMut::from_column_major_slice_mut(&mut shapes[n * m..], n, na);
        let b = MatRef::from_column_major_slice(&basis, n, na);
        let xr = MatRef::from_column_major_slice(&xs, na, na);
        matmul(out, Accum::Replace, b, xr, 1.0, Par::Seq);
    }
    let mut omega2 = modes.omega2.clone();
    omega2.extend(order.iter().map(|&j| eig.eigenvalues[j]));
    let hz = |w2: f64| w2.max(0.0).sqrt() / (2.0 * std::f64::consts::PI);
    let info = Augmentation {
        added: na,
        min_frequency_hz: hz(omega2[m]),
        max_frequency_hz: hz(omega2[m + na - 1]),
        max_coupling_to_kept,
    };
    Ok((
        LineModes {
            omega2,
            shapes,
            dof_count: n,
        },
        info,
    ))
}
