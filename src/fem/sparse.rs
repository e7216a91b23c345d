//! Sparse symmetric matrices: triplet assembly into faer's compressed-column format and an
//! allocation-free matrix–vector product.

use super::FemError;
use super::element::Mat4;
use faer::sparse::{SparseColMat, Triplet};

/// A symmetric sparse matrix stored with both triangles (faer CSC).
pub type SymMatrix = SparseColMat<usize, f64>;

/// Collects (row, column, value) entries; duplicates are summed.
#[derive(Debug, Clone)]
pub struct Triplets {
    n: usize,
    entries: Vec<(usize, usize, f64)>,
}

impl Triplets {
    /// An empty n×n matrix.
    pub fn new(n: usize) -> Self {
        Self {
            n,
            entries: Vec::new(),
        }
    }

    /// Dimension.
    pub fn dim(&self) -> usize {
        self.n
    }

    /// Adds `v` at (i, j).
    pub fn add(&mut self, i: usize, j: usize, v: f64) {
        if v != 0.0 {
            self.entries.push((i, j, v));
        }
    }

    /// Adds a 4×4 element matrix on `dofs`, skipping constrained (`None`) DOFs.
    pub fn add_element(&mut self, dofs: &[Option<usize>; 4], m: &Mat4) {
        for (a, da) in dofs.iter().enumerate() {
            let Some(i) = *da else { continue };
            for (b, db) in dofs.iter().enumerate() {
                let Some(j) = *db else { continue };
                self.add(i, j, m[a][b]);
            }
        }
    }

    /// Adds k·(e_i − e_j)(e_i − e_j)ᵀ: a spring of stiffness `k` between two DOFs (either may be
    /// constrained).
    pub fn add_spring(&mut self, i: Option<usize>, j: Option<usize>, k: f64) {
        if let Some(i) = i {
            self.add(i, i, k);
        }
        if let Some(j) = j {
            self.add(j, j, k);
        }
        if let (Some(i), Some(j)) = (i, j) {
            self.add(i, j, -k);
            self.add(j, i, -k);
        }
    }

    /// Builds the compressed-column matrix.
    pub fn to_matrix(&self) -> Result<SymMatrix, FemError> {
        let mut e = self.entries.clone();
        e.sort_by_key(|a| (a.1, a.0));
        let mut merged: Vec<Triplet<usize, usize, f64>> = Vec::with_capacity(e.len());
        for (i, j, v) in e {
            match merged.last_mut() {
                Some(t) if t.row == i && t.col == j => t.val += v,
                _ => merged.push(Triplet::new(i, j, v)),
            }
        }
        SparseColMat::try_new_from_triplets(self.n, self.n, &merged)
            .map_err(|e| FemError::Assembly(format!("{e:?}")))
    }
}

/// y ← a·y + b·(A x), without allocating.
pub fn matvec_into(a_mat: &SymMatrix, x: &[f64], y: &mut [f64], a: f64, b: f64) {
    let m = a_mat.as_ref();
    let col_ptr = m.symbolic().col_ptr();
    let row_idx = m.symbolic().row_idx();
    let val = m.val();
    if a == 0.0 {
        y.iter_mut().for_each(|v| *v = 0.0);
    } else if a != 1.0 {
        y.iter_mut().for_each(|v| *v *= a);
    }
    for j in 0..m.ncols() {
        let xj = b * x[j];
        if xj == 0.0 {
            continue;
        }
        for p in col_ptr[j]..col_ptr[j + 1] {
            y[row_idx[p]] += val[p] * xj;
        }
    }
}

/// Linear combination `a·A + b·B` of two matrices (patterns may differ).
pub fn combine(a: f64, am: &SymMatrix, b: f64, bm: &SymMatrix) -> Result<SymMatrix, FemError> {
    let n = am.nrows();
    let mut t = Triplets::new(n);
    for (s, m) in [(a, am), (b, bm)] {
        if s == 0.0 {
            continue;
        }
        let r = m.as_ref();
        let cp = r.symbolic().col_ptr();
        let ri = r.symbolic().row_idx();
        let v = r.val();
        for j in 0..n {
            for p in cp[j]..cp[j + 1] {
                t.add(ri[p], j, s * v[p]);
            }
        }
    }
    t.to_matrix()
}

/// Diagonal of a matrix.
pub fn diagonal(m: &SymMatrix) -> Vec<f64> {
    let r = m.as_ref();
    let cp = r.symbolic().col_ptr();
    let ri = r.symbolic().row_idx();
    let v = r.val();
    let mut d = vec![0.0; m.ncols()];
    for (j, dj) in d.iter_mut().enumerate() {
        for p in cp[j]..cp[j + 1] {
            if ri[p] == j {
                *dj += v[p];
            }
        }
    }
    d
}
