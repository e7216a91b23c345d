//! Small dense helpers: symmetric eigendecomposition of the Lanczos
//! projection through faer with an explicit parallelism setting.

use faer::diag::Diag;
use faer::dyn_stack::{MemBuffer, MemStack};
use faer::linalg::evd::{ComputeEigenvectors, self_adjoint_evd, self_adjoint_evd_scratch};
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn eig_of_small_matrix() {
        let a = Mat::from_fn(3, 3, |i, j| {
            if i == j {
                2.0
            } else if i.abs_diff(j) == 1 {
                -1.0
            } else {
                0.0
            }
        });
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
