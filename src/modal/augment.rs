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
use super::kernels::dot;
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
    /// Lowest pseudo-frequency \[Hz\].
    pub min_frequency_hz: f64,
    /// Highest pseudo-frequency \[Hz\].
    pub max_frequency_hz: f64,
    /// Largest |ΦᵀMψ| of the M-normalised pseudo-modes before the final re-orthogonalisation
    /// (a check that the kept modes are eigenvectors).
    pub max_coupling_to_kept: f64,
}

/// Relative size below which an added direction counts as already spanned (by the kept modes
/// or by the other added vectors): a dropper whose both ends are constrained, or a basis that
/// is already complete.
const SPANNED_TOLERANCE: f64 = 1e-10;

/// `modes` followed by one pseudo-mode per dropper of `structure` (fewer where a dropper's
/// static response is already spanned), M-orthonormal, ascending in ω²: [`augment`] with one
/// vector per dropper.
///
/// # Errors
/// As [`augment`].
pub fn augment_with_droppers(
    structure: &Structure,
    modes: &LineModes,
) -> Result<(LineModes, Augmentation), ModalError> {
    augment(structure, modes, 1)
}

/// `modes` followed by up to `vectors_per_dropper` pseudo-modes per dropper: the residual
/// static response ψ₁ = K⁻¹b − ΦΩ⁻²Φᵀb and its Krylov successors ψⱼ₊₁ = K⁻¹Mψⱼ (the
/// load-dependent Ritz vectors of the truncated part), M-orthogonalised against the kept modes
/// and turned into pseudo-modes by a Rayleigh–Ritz step; directions the others already span
/// are dropped. More vectors per dropper spread the dropped modes' inertia over more
/// frequencies.
///
/// # Errors
/// [`ModalError::Fem`] when K cannot be factorised; [`ModalError::Eigen`] when the Ritz
/// step fails.
pub fn augment(
    structure: &Structure,
    modes: &LineModes,
    vectors_per_dropper: usize,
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
    if nd == 0 || vectors_per_dropper == 0 {
        return Ok(unchanged());
    }
    let chol = BandedCholesky::new(&structure.stiffness)?;
    let phi = MatRef::from_column_major_slice(&modes.shapes, n, m);
    let euclid = |col: &[f64]| dot(col, col).sqrt();
    // First block: static responses K⁻¹b minus the kept modes' static part Φ (Ω⁻² Φᵀ b)
    // (Φᵀb is a difference of two entries).
    let mut block = vec![0.0; n * nd];
    for (j, load) in loads.iter().enumerate() {
        let col = &mut block[j * n..(j + 1) * n];
        for &(dof, w) in load {
            if let Some(i) = dof {
                col[i] += w;
            }
        }
        chol.solve_in_place(col);
    }
    let static_norm: Vec<f64> = (0..nd)
        .map(|j| euclid(&block[j * n..(j + 1) * n]))
        .collect();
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
    {
        let c = MatRef::from_column_major_slice(&coef, m, nd);
        let p = MatMut::from_column_major_slice_mut(&mut block, n, nd);
        matmul(p, Accum::Add, phi, c, -1.0, Par::Seq);
    }
    drop(coef);
    // Keep the columns the kept modes do not already span, M-normalised; each further block
    // is K⁻¹M of the previous one, M-normalised.
    let mut basis: Vec<f64> = Vec::new();
    let mut mx = vec![0.0; n];
    let mut current: Vec<Vec<f64>> = Vec::new();
    for j in 0..nd {
        let col = &block[j * n..(j + 1) * n];
        if euclid(col) > SPANNED_TOLERANCE * static_norm[j] {
            current.push(col.to_vec());
        }
    }
    drop(block);
    for level in 0..vectors_per_dropper {
        if level > 0 {
            for col in current.iter_mut() {
                matvec_into(&structure.mass, col, &mut mx, 0.0, 1.0);
                col.copy_from_slice(&mx);
                chol.solve_in_place(col);
            }
        }
        for col in current.iter_mut() {
            matvec_into(&structure.mass, col, &mut mx, 0.0, 1.0);
            let norm2 = dot(col, &mx);
            if norm2 > 0.0 && norm2.is_finite() {
                let s = 1.0 / norm2.sqrt();
                col.iter_mut().for_each(|v| *v *= s);
                basis.extend_from_slice(col);
            }
        }
    }
    drop(current);
    let nb = basis.len() / n;
    if nb == 0 {
        return Ok(unchanged());
    }
    // Remove what is left of the coupling to the kept modes (rounding, and the kept modes'
    // own eigen-residuals): basis −= Φ (ΦᵀM basis).
    let mut mb = vec![0.0; n * nb];
    for j in 0..nb {
        matvec_into(
            &structure.mass,
            &basis[j * n..(j + 1) * n],
            &mut mb[j * n..(j + 1) * n],
            0.0,
            1.0,
        );
    }
    let mut g = vec![0.0; m * nb];
    {
        let gm = MatMut::from_column_major_slice_mut(&mut g, m, nb);
        let mbr = MatRef::from_column_major_slice(&mb, n, nb);
        matmul(gm, Accum::Replace, phi.transpose(), mbr, 1.0, Par::Seq);
    }
    let max_coupling_to_kept = g[..m * nd.min(nb)]
        .iter()
        .fold(0.0f64, |a, v| a.max(v.abs()));
    {
        let gr = MatRef::from_column_major_slice(&g, m, nb);
        let b = MatMut::from_column_major_slice_mut(&mut basis, n, nb);
        matmul(b, Accum::Add, phi, gr, -1.0, Par::Seq);
    }
    drop(g);
    // Rayleigh–Ritz on the span: K̂ = BᵀKB, M̂ = BᵀMB.
    let mut kb = vec![0.0; n * nb];
    for j in 0..nb {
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
        let mut out = vec![0.0; nb * nb];
        let o = MatMut::from_column_major_slice_mut(&mut out, nb, nb);
        let b = MatRef::from_column_major_slice(&basis, n, nb);
        let x = MatRef::from_column_major_slice(other, n, nb);
        matmul(o, Accum::Replace, b.transpose(), x, 1.0, Par::Seq);
        let d = DMatrix::from_column_slice(nb, nb, &out);
        (&d + d.transpose()) * 0.5
    };
    let khat = gram(&kb);
    let mhat = gram(&mb);
    drop(kb);
    drop(mb);
    // M̂ = U Λ Uᵀ; keep the directions with Λ above the tolerance (the others are spanned
    // already), T = U Λ^(−1/2): TᵀM̂T = I, then the symmetric eigenproblem of TᵀK̂T.
    let me = SymmetricEigen::new(mhat);
    let lmax = me.eigenvalues.iter().fold(0.0f64, |a, v| a.max(*v));
    let kept_dirs: Vec<usize> = (0..nb)
        .filter(|&i| me.eigenvalues[i] > SPANNED_TOLERANCE * lmax)
        .collect();
    let na = kept_dirs.len();
    if na == 0 {
        return Ok(unchanged());
    }
    let mut t = DMatrix::<f64>::zeros(nb, na);
    for (c, &i) in kept_dirs.iter().enumerate() {
        let s = 1.0 / me.eigenvalues[i].sqrt();
        for r in 0..nb {
            t[(r, c)] = me.eigenvectors[(r, i)] * s;
        }
    }
    let a = t.transpose() * khat * &t;
    let a = (&a + a.transpose()) * 0.5;
    let eig = SymmetricEigen::new(a);
    if eig.eigenvalues.iter().any(|v| !v.is_finite() || *v <= 0.0) {
        return Err(ModalError::Eigen(
            "the dropper augmentation gave a non-positive pseudo-frequency".into(),
        ));
    }
    let mut order: Vec<usize> = (0..na).collect();
    order.sort_by(|&i, &j| eig.eigenvalues[i].total_cmp(&eig.eigenvalues[j]));
    let x = t * &eig.eigenvectors;
    let mut xs = vec![0.0; nb * na];
    for (jj, &j) in order.iter().enumerate() {
        for i in 0..nb {
            xs[jj * nb + i] = x[(i, j)];
        }
    }
    let mut shapes = Vec::with_capacity(n * (m + na));
    shapes.extend_from_slice(&modes.shapes);
    shapes.resize(n * (m + na), 0.0);
    {
        let out = MatMut::from_column_major_slice_mut(&mut shapes[n * m..], n, na);
        let b = MatRef::from_column_major_slice(&basis, n, nb);
        let xr = MatRef::from_column_major_slice(&xs, nb, na);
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
