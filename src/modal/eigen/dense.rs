//! Small dense helpers: symmetric eigendecomposition of the Lanczos
//! projection through faer with an explicit parallelism setting.

use faer::dyn_stack::{MemBuffer, MemStack};
use faer::linalg::evd::{ComputeEigenvectors, self_adjoint_evd, self_adjoint_evd_scratch};
use faer::diag::Diag;
use faer::{Mat, MatRef, Par, Spec};

use super::EigenError;

/// Eigenvalues (ascending) and orthonormal eigenvectors of the symmetric
/// matrix `a` (only its lower triangle is read).
pub(super) fn sym_eig(a: MatRef<'_, f64>, par: Par) -> Result<(Vec<f64>, Mat<f64>), EigenError> {
    let n = a.nrows();
    let mut u = Mat::<f64>::zeros(n, n);
    let mut s = Diag::<f64>::zeros(n);
    let req = self_adjoint_evd_scratch::<f64>(n, ComputeEigenvectors::Yes, par, Spec::default());
    let mut mem = MemBuffer::try_new(req).map_err(|_| EigenError::Faer {
        detail: "out of memory in dense eigensolver".into(),
    })?;
    self_adjoint_evd(
        a,
        s.as_mut(),
        Some(u.as_mut()),
        par,
        MemStack::new(&mut mem),
        Spec::default(),
    )
    .map_err(|e| EigenError::Faer {
        detail: format!("dense symmetric eigensolver: {e:?}"),
    })?;
    let vals = (0..n).map(|i| s[i]).collect();
    Ok((vals, u))
}

/// Lower Cholesky factor of a small symmetric positive definite matrix
/// (lower triangle read); `None` if a pivot is not positive.
pub(super) fn cholesky(a: &Mat<f64>) -> Option<Mat<f64>> {
    let n = a.nrows();
    let mut l = Mat::<f64>::zeros(n, n);
    for j in 0..n {
        let mut d = a[(j, j)];
        for p in 0..j {
            d -= l[(j, p)] * l[(j, p)];
        }
        if !(d > 0.0 && d.is_finite()) {
            return None;
        }
        let d = d.sqrt();
        l[(j, j)] = d;
        for i in j + 1..n {
            let mut v = a[(i, j)];
            for p in 0..j {
                v -= l[(i, p)] * l[(j, p)];
            }
            l[(i, j)] = v / d;
        }
    }
    Some(l)
}

/// `B ← L⁻¹ B` for lower triangular `L`.
pub(super) fn lower_solve(l: &Mat<f64>, b: &mut Mat<f64>) {
    let n = l.nrows();
    for c in 0..b.ncols() {
        for i in 0..n {
            let mut v = b[(i, c)];
            for p in 0..i {
                v -= l[(i, p)] * b[(p, c)];
            }
            b[(i, c)] = v / l[(i, i)];
        }
    }
}

/// `B ← L⁻ᵀ B` for lower triangular `L`.
pub(super) fn upper_t_solve(l: &Mat<f64>, b: &mut Mat<f64>) {
    let n = l.nrows();
    for c in 0..b.ncols() {
        for i in (0..n).rev() {
            let mut v = b[(i, c)];
            for p in i + 1..n {
                v -= l[(p, i)] * b[(p, c)];
            }
            b[(i, c)] = v / l[(i, i)];
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn cholesky_and_triangular_solves() {
        let a = Mat::from_fn(4, 4, |i, j| if i == j { 4.0 } else { 1.0 / (1.0 + (i + j) as f64) });
        let l = cholesky(&a).unwrap();
        let llt = &l * l.transpose();
        let b = Mat::from_fn(4, 2, |i, j| (i + 3 * j) as f64);
        let mut x = b.clone();
        lower_solve(&l, &mut x);
        upper_t_solve(&l, &mut x);
        let ax = &a * &x;
        for i in 0..4 {
            for j in 0..4 {
                assert!((llt[(i, j)] - a[(i, j)]).abs() < 1e-14);
            }
            for j in 0..2 {
                assert!((ax[(i, j)] - b[(i, j)]).abs() < 1e-12);
            }
        }
        assert!(cholesky(&Mat::from_fn(2, 2, |i, j| if i == j { -1.0 } else { 0.0 })).is_none());
    }

    #[test]
    fn eig_of_small_matrix() {
        let a = Mat::from_fn(3, 3, |i, j| if i == j { 2.0 } else if i.abs_diff(j) == 1 { -1.0 } else { 0.0 });
        let (v, u) = sym_eig(a.as_ref(), Par::Seq).unwrap();
        let s2 = 2f64.sqrt();
        let exact = [2.0 - s2, 2.0, 2.0 + s2];
        for (x, e) in v.iter().zip(exact) {
            assert!((x - e).abs() < 1e-14);
        }
        let au = &a * &u;
        for j in 0..3 {
            for i in 0..3 {
                assert!((au[(i, j)] - v[j] * u[(i, j)]).abs() < 1e-13);
            }
        }
    }
}
