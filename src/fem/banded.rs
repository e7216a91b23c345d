//! Banded Cholesky factorisation for the time stepping.
//!
//! The station-by-station DOF numbering of [`super::mesh`] gives every catenary matrix a half
//! bandwidth of 7, so a dense-band LLᵀ factor has no fill outside the band and its solves are
//! two short sweeps with unit-stride access: several times faster per solve than a general
//! sparse factorisation, and allocation-free.

use super::FemError;
use super::sparse::SymMatrix;

/// Something that solves A x = b in place for a fixed SPD matrix A.
pub trait SpdSolve {
    /// Dimension.
    fn dim(&self) -> usize;
    /// Solves A x = b in place (`x` holds b on entry).
    fn solve_in_place(&self, x: &mut [f64]);
}

impl SpdSolve for super::factor::Cholesky {
    fn dim(&self) -> usize {
        super::factor::Cholesky::dim(self)
    }
    fn solve_in_place(&self, x: &mut [f64]) {
        super::factor::Cholesky::solve_in_place(self, x)
    }
}

/// A symmetric band matrix: row i holds A[i][i−bw..=i] at `a[i*(bw+1) + (bw − (i − j))]`.
#[derive(Debug, Clone)]
pub struct BandMatrix {
    n: usize,
    bw: usize,
    a: Vec<f64>,
}

impl BandMatrix {
    /// Copies the lower band of a sparse symmetric matrix.
    pub fn from_sparse(m: &SymMatrix) -> Self {
        let n = m.nrows();
        let r = m.as_ref();
        let cp = r.symbolic().col_ptr();
        let ri = r.symbolic().row_idx();
        let v = r.val();
        let mut bw = 0;
        for j in 0..n {
            for p in cp[j]..cp[j + 1] {
                if ri[p] >= j {
                    bw = bw.max(ri[p] - j);
                }
            }
        }
        let w = bw + 1;
        let mut a = vec![0.0; n * w];
        for j in 0..n {
            for p in cp[j]..cp[j + 1] {
                let i = ri[p];
                if i >= j {
                    a[i * w + bw - (i - j)] += v[p];
                }
            }
        }
        Self { n, bw, a }
    }

    /// Half bandwidth.
    pub fn bandwidth(&self) -> usize {
        self.bw
    }

    /// y ← y + A x, without allocating.
    pub fn add_matvec(&self, x: &[f64], y: &mut [f64]) {
        let (n, bw, w) = (self.n, self.bw, self.bw + 1);
        for i in 0..n {
            let j0 = i.saturating_sub(bw);
            let row = &self.a[i * w + bw - (i - j0)..i * w + bw];
            let xi = x[i];
            let mut s = self.a[i * w + bw] * xi;
            for ((aij, xj), yj) in row.iter().zip(&x[j0..i]).zip(y[j0..i].iter_mut()) {
                s += aij * xj;
                *yj += aij * xi;
            }
            y[i] += s;
        }
    }
}

/// LLᵀ of a symmetric positive definite band matrix.
#[derive(Debug, Clone)]
pub struct BandedCholesky {
    n: usize,
    bw: usize,
    /// Row i holds L[i][i−bw..=i] at `l[i*(bw+1) + (bw − (i − j))]`.
    l: Vec<f64>,
}

impl BandedCholesky {
    /// Factorises `a` (both triangles stored; the lower one is read).
    pub fn new(a: &SymMatrix) -> Result<Self, FemError> {
        Self::from_band(BandMatrix::from_sparse(a))
    }

    /// Factorises a band matrix (consumed: the factor overwrites it).
    pub fn from_band(a: BandMatrix) -> Result<Self, FemError> {
        let BandMatrix { n, bw, a: mut l } = a;
        let w = bw + 1;
        for i in 0..n {
            let j0 = i.saturating_sub(bw);
            for j in j0..=i {
                let k0 = j0.max(j.saturating_sub(bw));
                let mut s = l[i * w + bw - (i - j)];
                for k in k0..j {
                    s -= l[i * w + bw - (i - k)] * l[j * w + bw - (j - k)];
                }
                if i == j {
                    if s <= 0.0 || !s.is_finite() {
                        return Err(FemError::Factorization(format!(
                            "non-positive pivot {s:e} at row {i}"
                        )));
                    }
                    l[i * w + bw] = s.sqrt();
                } else {
                    l[i * w + bw - (i - j)] = s / l[j * w + bw];
                }
            }
        }
        Ok(Self { n, bw, l })
    }

    /// Half bandwidth.
    pub fn bandwidth(&self) -> usize {
        self.bw
    }
}

impl SpdSolve for BandedCholesky {
    fn dim(&self) -> usize {
        self.n
    }

    fn solve_in_place(&self, x: &mut [f64]) {
        // The catenary numbering gives bandwidth 7: a fixed-width kernel lets the compiler
        // unroll and vectorise the inner products.
        match self.bw {
            7 => solve_fixed::<7>(&self.l, x),
            3 => solve_fixed::<3>(&self.l, x),
            _ => solve_general(self.n, self.bw, &self.l, x),
        }
    }
}

fn solve_general(n: usize, bw: usize, l: &[f64], x: &mut [f64]) {
    let w = bw + 1;
    // L y = b, row by row (contiguous rows).
    for i in 0..n {
        let k0 = i.saturating_sub(bw);
        let row = &l[i * w + bw - (i - k0)..i * w + bw];
        let s: f64 = row.iter().zip(&x[k0..i]).map(|(a, b)| a * b).sum();
        x[i] = (x[i] - s) / l[i * w + bw];
    }
    // Lᵀ x = y, column-oriented so that row i of L is read contiguously.
    for i in (0..n).rev() {
        let xi = x[i] / l[i * w + bw];
        x[i] = xi;
        let k0 = i.saturating_sub(bw);
        let row = &l[i * w + bw - (i - k0)..i * w + bw];
        for (xk, a) in x[k0..i].iter_mut().zip(row) {
            *xk -= a * xi;
        }
    }
}

fn solve_fixed<const B: usize>(l: &[f64], x: &mut [f64]) {
    let n = x.len();
    let w = B + 1;
    if n <= B {
        solve_general(n, B, l, x);
        return;
    }
    for i in 0..B {
        let row = &l[i * w + B - i..i * w + B];
        let s: f64 = row.iter().zip(&x[..i]).map(|(a, b)| a * b).sum();
        x[i] = (x[i] - s) / l[i * w + B];
    }
    for i in B..n {
        let base = i * w;
        let row: &[f64] = &l[base..base + B];
        let xs: &[f64] = &x[i - B..i];
        let mut s = 0.0;
        for k in 0..B {
            s += row[k] * xs[k];
        }
        x[i] = (x[i] - s) / l[base + B];
    }
    for i in (B..n).rev() {
        let base = i * w;
        let xi = x[i] / l[base + B];
        x[i] = xi;
        let row: &[f64] = &l[base..base + B];
        let xs: &mut [f64] = &mut x[i - B..i];
        for k in 0..B {
            xs[k] -= row[k] * xi;
        }
    }
    for i in (0..B).rev() {
        let xi = x[i] / l[i * w + B];
        x[i] = xi;
        let row = &l[i * w + B - i..i * w + B];
        for (xk, a) in x[..i].iter_mut().zip(row) {
            *xk -= a * xi;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::fem::sparse::{Triplets, matvec_into};

    #[test]
    fn banded_solve_matches_sparse_cholesky() {
        let n = 200;
        let mut t = Triplets::new(n);
        for i in 0..n {
            t.add(i, i, 10.0 + (i % 7) as f64);
            for d in 1..=5 {
                if i + d < n {
                    let v = -1.0 / (d as f64 + (i % 3) as f64);
                    t.add(i, i + d, v);
                    t.add(i + d, i, v);
                }
            }
        }
        let a = t.to_matrix().unwrap();
        let b: Vec<f64> = (0..n).map(|i| ((i * 37) % 11) as f64 - 5.0).collect();
        let band = BandedCholesky::new(&a).unwrap();
        assert_eq!(band.bandwidth(), 5);
        let mut x = b.clone();
        band.solve_in_place(&mut x);
        let mut ax = vec![0.0; n];
        matvec_into(&a, &x, &mut ax, 0.0, 1.0);
        for (p, q) in ax.iter().zip(&b) {
            assert!((p - q).abs() < 1e-10);
        }
        let band_a = BandMatrix::from_sparse(&a);
        let mut y2 = vec![0.0; n];
        band_a.add_matvec(&x, &mut y2);
        for (p, q) in y2.iter().zip(&b) {
            assert!((p - q).abs() < 1e-10);
        }
        let sparse = crate::fem::factor::Cholesky::new(&a).unwrap();
        let mut y = b.clone();
        sparse.solve_in_place(&mut y);
        for (p, q) in x.iter().zip(&y) {
            assert!((p - q).abs() < 1e-12);
        }
    }

    #[test]
    fn indefinite_matrix_is_refused() {
        let mut t = Triplets::new(2);
        t.add(0, 0, 1.0);
        t.add(1, 1, -1.0);
        assert!(BandedCholesky::new(&t.to_matrix().unwrap()).is_err());
    }
}
