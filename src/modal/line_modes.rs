//! Modes of a catenary [`Structure`] with every dropper taut: `K φ = ω² M φ`, M-orthonormal.

use super::eigen::{EigenOptions, solve_generalized};
use super::error::ModalError;
use crate::fem::Structure;
use nalgebra::{DMatrix, SymmetricEigen};

/// Mode shapes and eigenvalues of a line.
#[derive(Debug, Clone, PartialEq)]
pub struct LineModes {
    /// Eigenvalues ω² [rad²/s²], ascending.
    pub omega2: Vec<f64>,
    /// Mode shapes, column-major `dof_count × mode_count` (mode `j` is
    /// `shapes[j·dof_count .. (j+1)·dof_count]`), M-orthonormal.
    pub shapes: Vec<f64>,
    /// DOFs of the structure.
    pub dof_count: usize,
}

impl LineModes {
    /// Number of modes.
    pub fn mode_count(&self) -> usize {
        self.omega2.len()
    }

    /// Shape of mode `j`.
    pub fn shape(&self, j: usize) -> &[f64] {
        &self.shapes[j * self.dof_count..(j + 1) * self.dof_count]
    }
}

/// All modes of `structure` below `max_frequency_hz`, by the sparse shift-invert Lanczos solver.
///
/// # Errors
/// [`ModalError::Eigen`] when the solver fails, [`ModalError::NoModes`] when no mode lies below
/// the cut-off.
pub fn line_modes(structure: &Structure, max_frequency_hz: f64) -> Result<LineModes, ModalError> {
    let opts = EigenOptions {
        max_frequency_hz: Some(max_frequency_hz),
        ..EigenOptions::default()
    };
    let e = solve_generalized(structure.stiffness.as_ref(), structure.mass.as_ref(), &opts)
        .map_err(|e| ModalError::Eigen(e.to_string()))?;
    let n = structure.dof_count();
    let m = e.omega2.len();
    if m == 0 {
        return Err(ModalError::NoModes { max_frequency_hz });
    }
    let mut shapes = vec![0.0; n * m];
    for j in 0..m {
        for i in 0..n {
            shapes[j * n + i] = e.modes[(i, j)];
        }
    }
    Ok(LineModes {
        omega2: e.omega2,
        shapes,
        dof_count: n,
    })
}

/// Every mode of `structure`, by a dense eigensolver (Cholesky of M, symmetric eigenproblem):
/// for small structures only (tests of the exactness of the modal model), O(n³).
///
/// # Errors
/// [`ModalError::Eigen`] when M is not positive definite.
pub fn line_modes_dense(structure: &Structure) -> Result<LineModes, ModalError> {
    let n = structure.dof_count();
    let dense = |s: &crate::fem::sparse::SymMatrix| {
        let mut d = DMatrix::<f64>::zeros(n, n);
        let r = s.as_ref();
        let cp = r.symbolic().col_ptr();
        let ri = r.symbolic().row_idx();
        let v = r.val();
        for j in 0..n {
            for p in cp[j]..cp[j + 1] {
                d[(ri[p], j)] += v[p];
            }
        }
        d
    };
    let k = dense(&structure.stiffness);
    let m = dense(&structure.mass);
    let chol = m
        .cholesky()
        .ok_or_else(|| ModalError::Eigen("mass matrix not positive definite".into()))?;
    let l = chol.l();
    let linv = l
        .clone()
        .try_inverse()
        .ok_or_else(|| ModalError::Eigen("singular mass factor".into()))?;
    let a = &linv * k * linv.transpose();
    let a = (&a + a.transpose()) * 0.5;
    let eig = SymmetricEigen::new(a);
    let mut order: Vec<usize> = (0..n).collect();
    order.sort_by(|&i, &j| eig.eigenvalues[i].total_cmp(&eig.eigenvalues[j]));
    let phi = linv.transpose() * &eig.eigenvectors;
    let mut shapes = vec![0.0; n * n];
    let mut omega2 = Vec::with_capacity(n);
    for (jj, &j) in order.iter().enumerate() {
        omega2.push(eig.eigenvalues[j]);
        for i in 0..n {
            shapes[jj * n + i] = phi[(i, j)];
        }
    }
    Ok(LineModes {
        omega2,
        shapes,
        dof_count: n,
    })
}
