//! Sparse Cholesky factorisation (faer) of a symmetric positive definite matrix, with the
//! symbolic analysis kept for refactorisations of the same pattern.

use super::FemError;
use super::sparse::SymMatrix;
use faer::linalg::solvers::Solve;
use faer::sparse::linalg::solvers::{Llt, SymbolicLlt};
use faer::{MatMut, Side};

/// An LLᵀ factorisation of a sparse SPD matrix.
#[derive(Debug, Clone)]
pub struct Cholesky {
    symbolic: SymbolicLlt<usize>,
    llt: Llt<usize, f64>,
    n: usize,
}

impl Cholesky {
    /// Analyses and factorises `a` (lower triangle read).
    pub fn new(a: &SymMatrix) -> Result<Self, FemError> {
        let symbolic = SymbolicLlt::try_new(a.symbolic(), Side::Lower)
            .map_err(|e| FemError::Factorization(format!("symbolic: {e:?}")))?;
        let llt = Llt::try_new_with_symbolic(symbolic.clone(), a.as_ref(), Side::Lower)
            .map_err(|e| FemError::Factorization(format!("{e:?}")))?;
        Ok(Self {
            symbolic,
            llt,
            n: a.nrows(),
        })
    }

    /// Refactorises a matrix with the same sparsity pattern as the one this was built from.
    pub fn refactor(&mut self, a: &SymMatrix) -> Result<(), FemError> {
        self.llt = Llt::try_new_with_symbolic(self.symbolic.clone(), a.as_ref(), Side::Lower)
            .map_err(|e| FemError::Factorization(format!("{e:?}")))?;
        Ok(())
    }

    /// Dimension.
    pub fn dim(&self) -> usize {
        self.n
    }

    /// Solves A x = b in place (`x` holds b on entry).
    pub fn solve_in_place(&self, x: &mut [f64]) {
        let n = x.len();
        let m = MatMut::from_column_major_slice_mut(x, n, 1);
        self.llt.solve_in_place(m);
    }
}
