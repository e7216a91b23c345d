//! Internal compressed-sparse-column storage of a symmetric matrix (full
//! storage, sorted rows, no duplicates), its mat-vec product, and the lower
//! triangular union pattern of `K` and `M` on which `K − σM` is assembled.

use faer::sparse::SparseColMatRef;

use super::EigenError;

/// A symmetric matrix in full CSC storage with sorted, unique row indices.
#[derive(Debug, Clone)]
pub(super) struct SymCsc {
    n: usize,
    col_ptr: Vec<usize>,
    row_idx: Vec<usize>,
    val: Vec<f64>,
}

impl SymCsc {
    /// Copies a faer matrix, summing duplicate entries and sorting rows, and
    /// checks that it is square, finite and symmetric.
    pub(super) fn from_faer(
        a: SparseColMatRef<'_, usize, f64>,
        name: &'static str,
    ) -> Result<Self, EigenError> {
        let n = a.nrows();
        if a.ncols() != n {
            return Err(EigenError::DimensionMismatch {
                detail: format!("{name} is {}x{}, not square", n, a.ncols()),
            });
        }
        let sym = a.symbolic();
        let mut col_ptr = Vec::with_capacity(n + 1);
        let mut row_idx = Vec::with_capacity(sym.compute_nnz());
        let mut val = Vec::with_capacity(sym.compute_nnz());
        col_ptr.push(0);
        let mut scratch: Vec<(usize, f64)> = Vec::new();
        for j in 0..n {
            scratch.clear();
            let rows = sym.row_idx_of_col_raw(j);
            let vals = a.val_of_col(j);
            for (&i, &v) in rows.iter().zip(vals) {
                if !v.is_finite() {
                    return Err(EigenError::NonFinite { matrix: name });
                }
                scratch.push((i, v));
            }
            scratch.sort_unstable_by_key(|&(i, _)| i);
            let mut last: Option<usize> = None;
            for &(i, v) in &scratch {
                if last == Some(i) {
                    if let Some(x) = val.last_mut() {
                        *x += v;
                    }
                } else {
                    row_idx.push(i);
                    val.push(v);
                    last = Some(i);
                }
            }
            col_ptr.push(row_idx.len());
        }
        let out = Self {
            n,
            col_ptr,
            row_idx,
            val,
        };
        out.check_symmetric(name)?;
        Ok(out)
    }

    fn check_symmetric(&self, name: &'static str) -> Result<(), EigenError> {
        let max_abs = self.val.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        for j in 0..self.n {
            for p in self.col_ptr[j]..self.col_ptr[j + 1] {
                let i = self.row_idx[p];
                if i <= j {
                    continue;
                }
                let v = self.val[p];
                let mirror = self.get(j, i).unwrap_or(0.0);
                let tol = 1e-12 * (v.abs() + mirror.abs()) + 1e-15 * max_abs;
                if (v - mirror).abs() > tol {
                    return Err(EigenError::NotSymmetric {
                        matrix: name,
                        row: i,
                        col: j,
                    });
                }
            }
        }
        // entries present only in the upper triangle
        for j in 0..self.n {
            for p in self.col_ptr[j]..self.col_ptr[j + 1] {
                let i = self.row_idx[p];
                if i < j && self.get(j, i).is_none() && self.val[p].abs() > 1e-15 * max_abs {
                    return Err(EigenError::NotSymmetric {
                        matrix: name,
                        row: i,
                        col: j,
                    });
                }
            }
        }
        Ok(())
    }

    /// Entry `(i, j)` if stored.
    pub(super) fn get(&self, i: usize, j: usize) -> Option<f64> {
        let rows = &self.row_idx[self.col_ptr[j]..self.col_ptr[j + 1]];
        rows.binary_search(&i)
            .ok()
            .map(|p| self.val[self.col_ptr[j] + p])
    }

    pub(super) fn n(&self) -> usize {
        self.n
    }

    /// `‖A‖₁` (= `‖A‖∞` for a symmetric matrix), an upper bound of `‖A‖₂`.
    pub(super) fn norm1(&self) -> f64 {
        (0..self.n)
            .map(|j| {
                self.val[self.col_ptr[j]..self.col_ptr[j + 1]]
                    .iter()
                    .map(|v| v.abs())
                    .sum::<f64>()
            })
            .fold(0.0, f64::max)
    }

    /// The diagonal (zero where not stored).
    pub(super) fn diag(&self) -> Vec<f64> {
        (0..self.n).map(|j| self.get(j, j).unwrap_or(0.0)).collect()
    }

    /// `y = A x`, computed column by column as `y_j = A_{:,j}ᵀ x` (valid
    /// because `A` is symmetric; a gather instead of a scatter).
    pub(super) fn matvec(&self, x: &[f64], y: &mut [f64]) {
        for (j, yj) in y.iter_mut().enumerate().take(self.n) {
            let range = self.col_ptr[j]..self.col_ptr[j + 1];
            let mut acc = 0.0;
            for (&i, &v) in self.row_idx[range.clone()].iter().zip(&self.val[range]) {
                acc += v * x[i];
            }
            *yj = acc;
        }
    }

    /// Lower triangle (`i ≥ j`) entries of column `j`.
    fn lower_col(&self, j: usize) -> (&[usize], &[f64]) {
        let range = self.col_ptr[j]..self.col_ptr[j + 1];
        let rows = &self.row_idx[range.clone()];
        let start = rows.partition_point(|&i| i < j);
        (&rows[start..], &self.val[range.start + start..range.end])
    }
}

/// The lower-triangular union pattern of `K` and `M` with both value arrays
/// aligned on it, so that `K − σM` is assembled by one pass.
#[derive(Debug)]
pub(super) struct ShiftPattern {
    pub(super) n: usize,
    pub(super) col_ptr: Vec<usize>,
    pub(super) row_idx: Vec<usize>,
    k_val: Vec<f64>,
    m_val: Vec<f64>,
}

impl ShiftPattern {
    pub(super) fn new(k: &SymCsc, m: &SymCsc) -> Self {
        let n = k.n();
        let mut col_ptr = Vec::with_capacity(n + 1);
        let mut row_idx = Vec::new();
        let mut k_val = Vec::new();
        let mut m_val = Vec::new();
        col_ptr.push(0);
        for j in 0..n {
            let (kr, kv) = k.lower_col(j);
            let (mr, mv) = m.lower_col(j);
            let (mut a, mut b) = (0, 0);
            while a < kr.len() || b < mr.len() {
                let ka = kr.get(a).copied().unwrap_or(usize::MAX);
                let mb = mr.get(b).copied().unwrap_or(usize::MAX);
                if ka == mb {
                    row_idx.push(ka);
                    k_val.push(kv[a]);
                    m_val.push(mv[b]);
                    a += 1;
                    b += 1;
                } else if ka < mb {
                    row_idx.push(ka);
                    k_val.push(kv[a]);
                    m_val.push(0.0);
                    a += 1;
                } else {
                    row_idx.push(mb);
                    k_val.push(0.0);
                    m_val.push(mv[b]);
                    b += 1;
                }
            }
            // make sure the diagonal is structurally present
            let start = col_ptr[j];
            if row_idx.len() == start || row_idx[start] != j {
                row_idx.insert(start, j);
                k_val.insert(start, 0.0);
                m_val.insert(start, 0.0);
            }
            col_ptr.push(row_idx.len());
        }
        Self {
            n,
            col_ptr,
            row_idx,
            k_val,
            m_val,
        }
    }

    /// Values of the lower triangle of `K − σM` on the union pattern.
    pub(super) fn shifted_values(&self, sigma: f64, out: &mut Vec<f64>) {
        out.clear();
        out.extend(
            self.k_val
                .iter()
                .zip(&self.m_val)
                .map(|(&k, &m)| k - sigma * m),
        );
    }

    /// `|K_ii| + |σ| M_ii` for every row: the scale pivots are compared with.
    pub(super) fn pivot_scale(&self, sigma: f64) -> Vec<f64> {
        (0..self.n)
            .map(|j| {
                let p = self.col_ptr[j];
                self.k_val[p].abs() + sigma.abs() * self.m_val[p].abs()
            })
            .collect()
    }
}

/// M-inner product helpers on plain slices.
pub(super) fn dot(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}

#[cfg(test)]
mod tests {
    use super::*;
    use faer::sparse::{SparseColMat, Triplet};

    fn mat(n: usize, t: &[(usize, usize, f64)]) -> SparseColMat<usize, f64> {
        let trip: Vec<_> = t.iter().map(|&(i, j, v)| Triplet::new(i, j, v)).collect();
        match SparseColMat::try_new_from_triplets(n, n, &trip) {
            Ok(m) => m,
            Err(e) => panic!("{e:?}"),
        }
    }

    #[test]
    fn matvec_and_symmetry() {
        let a = mat(
            3,
            &[
                (0, 0, 2.0),
                (1, 0, -1.0),
                (0, 1, -1.0),
                (1, 1, 2.0),
                (2, 2, 1.0),
            ],
        );
        let s = SymCsc::from_faer(a.as_ref(), "K").unwrap();
        let mut y = vec![0.0; 3];
        s.matvec(&[1.0, 2.0, 3.0], &mut y);
        assert_eq!(y, vec![0.0, 3.0, 3.0]);
        assert_eq!(s.diag(), vec![2.0, 2.0, 1.0]);
        let bad = mat(2, &[(0, 0, 1.0), (1, 0, 0.5), (1, 1, 1.0)]);
        assert!(matches!(
            SymCsc::from_faer(bad.as_ref(), "K"),
            Err(EigenError::NotSymmetric { .. })
        ));
        let bad = mat(2, &[(0, 0, 1.0), (0, 1, 0.5), (1, 1, 1.0)]);
        assert!(SymCsc::from_faer(bad.as_ref(), "K").is_err());
    }

    #[test]
    fn union_pattern() {
        let k = mat(
            3,
            &[
                (0, 0, 2.0),
                (1, 0, -1.0),
                (0, 1, -1.0),
                (1, 1, 2.0),
                (2, 2, 1.0),
            ],
        );
        let m = mat(
            3,
            &[
                (0, 0, 1.0),
                (2, 1, 0.1),
                (1, 2, 0.1),
                (1, 1, 1.0),
                (2, 2, 1.0),
            ],
        );
        let k = SymCsc::from_faer(k.as_ref(), "K").unwrap();
        let m = SymCsc::from_faer(m.as_ref(), "M").unwrap();
        let p = ShiftPattern::new(&k, &m);
        assert_eq!(p.col_ptr, vec![0, 2, 4, 5]);
        assert_eq!(p.row_idx, vec![0, 1, 1, 2, 2]);
        let mut v = Vec::new();
        p.shifted_values(2.0, &mut v);
        assert_eq!(v, vec![0.0, -1.0, 0.0, -0.2, -1.0]);
    }
}
