//! Band storage and banded Cholesky factorisation.
//!
//! The station-by-station DOF numbering of [`super::mesh`] gives every catenary matrix a half
//! bandwidth of 5, so a dense-band LLᵀ factor has no fill outside the band and its solves are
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

/// A symmetric band matrix: row i holds `A[i][i−bw..=i]` at `a[i*(bw+1) + (bw − (i − j))]`.
#[derive(Debug, Clone, Default)]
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

    /// Dimension.
    pub fn dim(&self) -> usize {
        self.n
    }

    /// The entry `A[i][j]` (either triangle; zero outside the band).
    ///
    /// # Panics
    /// If `i` or `j` is not below the dimension.
    pub fn get(&self, i: usize, j: usize) -> f64 {
        assert!(i < self.n && j < self.n, "entry ({i}, {j}) of {}", self.n);
        let (i, j) = if i >= j { (i, j) } else { (j, i) };
        if i - j > self.bw {
            0.0
        } else {
            self.a[i * (self.bw + 1) + self.bw - (i - j)]
        }
    }

    /// The principal submatrix of rows and columns `lo..hi`, into `out` (storage reused).
    pub fn window_into(&self, lo: usize, hi: usize, out: &mut BandMatrix) {
        assert!(lo <= hi && hi <= self.n, "window {lo}..{hi} of {}", self.n);
        let w = self.bw + 1;
        out.n = hi - lo;
        out.bw = self.bw;
        out.a.clear();
        out.a.extend_from_slice(&self.a[lo * w..hi * w]);
        // Entries left of column `lo` belong to the rows' couplings outside the window.
        for r in 0..self.bw.min(out.n) {
            for c in 0..self.bw - r {
                out.a[r * w + c] = 0.0;
            }
        }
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

/// LLᵀ of a symmetric positive definite band matrix, stored for fast substitutions.
///
/// Triangular solves with a narrow band are latency-bound: row i needs row i − 1 finished.
/// The factor is therefore kept pre-scaled so that the chain from one row to the next is one
/// multiply and one subtract, without a division: with d = diag(L),
///
/// * forward, L y = b:  yᵢ = bᵢ/dᵢ − Σₖ (Lᵢₖ/dᵢ)·yₖ        (`fwd` holds Lᵢₖ/dᵢ);
/// * backward, Lᵀ x = y: xₖ = yₖ/dₖ − Σᵢ (Lᵢₖ/dₖ)·xᵢ       (`bwd` holds Lᵢₖ/dₖ).
#[derive(Debug, Clone)]
pub struct BandedCholesky {
    n: usize,
    bw: usize,
    /// 1/dᵢ.
    inv_d: Vec<f64>,
    /// Row i holds Lᵢₖ/dᵢ for k = i−bw … i−1 at `fwd[i*bw + (bw − (i − k))]` (zero-padded).
    fwd: Vec<f64>,
    /// Same layout, Lᵢₖ/dₖ.
    bwd: Vec<f64>,
}

impl BandedCholesky {
    /// Factorises `a` (both triangles stored; the lower one is read).
    pub fn new(a: &SymMatrix) -> Result<Self, FemError> {
        Self::from_band(BandMatrix::from_sparse(a))
    }

    /// Factorises a band matrix (consumed: the factor overwrites it).
    pub fn from_band(a: BandMatrix) -> Result<Self, FemError> {
        let (n, bw, l) = lower_factor(a)?;
        let w = bw + 1;
        let inv_d: Vec<f64> = (0..n).map(|i| 1.0 / l[i * w + bw]).collect();
        let mut fwd = vec![0.0; n * bw];
        let mut bwd = vec![0.0; n * bw];
        for i in 0..n {
            for k in i.saturating_sub(bw)..i {
                let lik = l[i * w + bw - (i - k)];
                fwd[i * bw + bw - (i - k)] = lik * inv_d[i];
                bwd[i * bw + bw - (i - k)] = lik * inv_d[k];
            }
        }
        Ok(Self {
            n,
            bw,
            inv_d,
            fwd,
            bwd,
        })
    }

    /// Half bandwidth.
    pub fn bandwidth(&self) -> usize {
        self.bw
    }
}

/// The lower Cholesky factor L of a band matrix in the matrix's own storage: row i holds
/// L[i][i−bw..=i] at `l[i*(bw+1) + (bw − (i − j))]`, the pivot dᵢ = Lᵢᵢ last. Returns
/// (n, bw, l).
pub(super) fn lower_factor(a: BandMatrix) -> Result<(usize, usize, Vec<f64>), FemError> {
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
    Ok((n, bw, l))
}

impl SpdSolve for BandedCholesky {
    fn dim(&self) -> usize {
        self.n
    }

    fn solve_in_place(&self, x: &mut [f64]) {
        assert_eq!(x.len(), self.n, "right-hand side length");
        // The catenary numbering (4 DOFs per station, elements between neighbouring stations)
        // gives half bandwidth 5: fixed-width kernels let the compiler unroll the products.
        match self.bw {
            5 => self.solve_fixed::<5>(x),
            7 => self.solve_fixed::<7>(x),
            3 => self.solve_fixed::<3>(x),
            _ => self.solve_any(x),
        }
    }
}

impl BandedCholesky {
    /// Both substitutions for any bandwidth.
    fn solve_any(&self, x: &mut [f64]) {
        let bw = self.bw;
        for i in 0..self.n {
            let k0 = i.saturating_sub(bw);
            let row = &self.fwd[i * bw + bw - (i - k0)..(i + 1) * bw];
            let s: f64 = row.iter().zip(&x[k0..i]).map(|(a, b)| a * b).sum();
            x[i] = x[i] * self.inv_d[i] - s;
        }
        x.iter_mut().zip(&self.inv_d).for_each(|(v, d)| *v *= d);
        for i in (0..self.n).rev() {
            let xi = x[i];
            let k0 = i.saturating_sub(bw);
            let row = &self.bwd[i * bw + bw - (i - k0)..(i + 1) * bw];
            for (xk, g) in x[k0..i].iter_mut().zip(row) {
                *xk -= g * xi;
            }
        }
    }

    fn solve_fixed<const B: usize>(&self, x: &mut [f64]) {
        let n = x.len();
        if n <= B {
            self.solve_any(x);
            return;
        }
        let (fwd, bwd, inv_d) = (&self.fwd, &self.bwd, &self.inv_d);
        for i in 0..B {
            let row = &fwd[i * B + B - i..(i + 1) * B];
            let s: f64 = row.iter().zip(&x[..i]).map(|(a, b)| a * b).sum();
            x[i] = x[i] * inv_d[i] - s;
        }
        for i in B..n {
            let row: &[f64; B] = fwd[i * B..(i + 1) * B].try_into().expect("row");
            let xs: &[f64; B] = x[i - B..i].try_into().expect("window");
            // Everything but the previous row first, so that the dependency on x[i−1] is one
            // multiply and one subtract.
            let mut t = x[i] * inv_d[i];
            for k in 0..B - 1 {
                t -= row[k] * xs[k];
            }
            x[i] = t - row[B - 1] * xs[B - 1];
        }
        x.iter_mut().zip(inv_d).for_each(|(v, d)| *v *= d);
        for i in (B..n).rev() {
            let xi = x[i];
            let row: &[f64; B] = bwd[i * B..(i + 1) * B].try_into().expect("row");
            let xs: &mut [f64; B] = (&mut x[i - B..i]).try_into().expect("window");
            for k in 0..B {
                xs[k] -= row[k] * xi;
            }
        }
        for i in (0..B).rev() {
            let xi = x[i];
            let row = &bwd[i * B + B - i..(i + 1) * B];
            for (xk, g) in x[..i].iter_mut().zip(row) {
                *xk -= g * xi;
            }
        }
    }
}

/// A symmetric band test matrix of half bandwidth `bw`: diagonal `diag` + (i mod `cycle`),
/// off-diagonals −1/(d + i mod 3); positive definite when `diag` exceeds 2·Σ 1/d.
#[cfg(test)]
pub(crate) fn test_band(n: usize, bw: usize, diag: f64, cycle: usize) -> SymMatrix {
    let mut t = super::sparse::Triplets::new(n);
    for i in 0..n {
        t.add(i, i, diag + (i % cycle) as f64);
        for d in 1..=bw {
            if i + d < n {
                let v = -1.0 / (d as f64 + (i % 3) as f64);
                t.add(i, i + d, v);
                t.add(i + d, i, v);
            }
        }
    }
    t.to_matrix().unwrap()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::fem::sparse::{Triplets, matvec_into};

    /// A symmetric diagonally dominant matrix of half bandwidth `bw`.
    fn band_test_matrix(n: usize, bw: usize) -> SymMatrix {
        test_band(n, bw, 3.0 * bw as f64 + 1.0, 7)
    }

    #[test]
    fn banded_solve_matches_sparse_cholesky() {
        // The fixed-width kernels (3, 7), the general one (1, 5), and systems no larger than
        // the bandwidth.
        for (n, bw) in [
            (200, 7),
            (200, 3),
            (200, 5),
            (200, 1),
            (6, 7),
            (8, 7),
            (3, 3),
        ] {
            let a = band_test_matrix(n, bw);
            let b: Vec<f64> = (0..n).map(|i| ((i * 37) % 11) as f64 - 5.0).collect();
            let band = BandedCholesky::new(&a).unwrap();
            assert_eq!(band.bandwidth(), bw.min(n - 1), "n {n} bw {bw}");
            let mut x = b.clone();
            band.solve_in_place(&mut x);
            let mut ax = vec![0.0; n];
            matvec_into(&a, &x, &mut ax, 0.0, 1.0);
            for (p, q) in ax.iter().zip(&b) {
                assert!((p - q).abs() < 1e-10, "n {n} bw {bw}: {p} vs {q}");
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
                assert!((p - q).abs() < 1e-12, "n {n} bw {bw}: {p} vs {q}");
            }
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
