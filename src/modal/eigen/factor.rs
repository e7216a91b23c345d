//! Sparse LDLᵀ of `K − σM` through faer, with its inertia (Sylvester's law:
//! the number of negative pivots of `D` is the number of eigenvalues of the
//! pencil below `σ`) and breakdown detection.
//!
//! The symbolic analysis (AMD ordering, elimination tree, supernodes) is done
//! once on the union pattern of `K` and `M` and shared by every shift. The
//! numeric factorisation is faer's LDLᵀ without pivoting and without dynamic
//! regularisation, so the signs of `D` are exactly those of the computed
//! factorisation. `D` is read from the factor storage: for the simplicial
//! factor it is the first stored entry of every column of `L`, for the
//! supernodal factor the diagonal of every supernode's dense diagonal block.
//!
//! Every numeric factorisation is checked: exact zero pivots (faer's
//! `ZeroPivot`), non-finite values, tiny pivots relative to `|K_ii|+|σ|M_ii`,
//! and the backward error of one solve with a pseudo-random right-hand side
//! (this catches element growth of the unpivoted indefinite factorisation).

use std::sync::Arc;

use faer::dyn_stack::{MemBuffer, MemStack};
use faer::linalg::cholesky::ldlt::factor::{LdltParams, LdltRegularization};
use faer::sparse::linalg::cholesky::supernodal::SupernodalLdltRef;
use faer::sparse::linalg::cholesky::{
    CholeskySymbolicParams, LdltRef, SymbolicCholesky, SymbolicCholeskyRaw, SymmetricOrdering,
    factorize_symbolic_cholesky,
};
use faer::sparse::{SparseColMatRef, SymbolicSparseColMatRef};
use faer::{Conj, MatMut, Par, Side, Spec};

use super::EigenError;
use super::rng::SplitMix64;
use super::sparse::ShiftPattern;

/// A pivot `d_k` with `|d_k| < TINY_PIVOT · (|K_kk| + |σ| M_kk)` is "tiny".
pub(super) const TINY_PIVOT: f64 = 1e-13;
/// Largest acceptable backward error of the self-check solve.
pub(super) const MAX_BACKWARD_ERROR: f64 = 1e-9;

/// Quality summary of one numeric factorisation.
#[derive(Debug, Clone, Copy)]
pub(super) struct FactorQuality {
    /// Number of negative pivots (= eigenvalues below σ).
    pub(super) negative: usize,
    /// `min_k |d_k| / (|K_kk| + |σ| M_kk)`.
    pub(super) min_relative_pivot: f64,
    /// Number of tiny pivots.
    pub(super) tiny_pivots: usize,
    /// Backward error of the self-check solve.
    pub(super) backward_error: f64,
}

impl FactorQuality {
    /// Whether the factorisation is good enough for counting and solving.
    pub(super) fn acceptable(&self) -> bool {
        self.tiny_pivots == 0 && self.backward_error <= MAX_BACKWARD_ERROR
    }
}

/// Holds the shared symbolic factorisation of the `K`/`M` union pattern.
pub(super) struct Factorizer {
    pattern: ShiftPattern,
    symbolic: Arc<SymbolicCholesky<usize>>,
    par: Par,
    a_values: Vec<f64>,
    numeric_scratch: MemBuffer,
    /// Number of numeric factorisations performed.
    pub(super) count: usize,
}

/// One numeric factorisation `K − σM = P L D Lᵀ Pᵀ`.
pub(super) struct ShiftFactor {
    pub(super) sigma: f64,
    symbolic: Arc<SymbolicCholesky<usize>>,
    values: Vec<f64>,
    par: Par,
    solve_scratch: MemBuffer,
    pub(super) quality: FactorQuality,
}

impl Factorizer {
    pub(super) fn new(pattern: ShiftPattern, par: Par) -> Result<Self, EigenError> {
        let n = pattern.n;
        let symbolic = {
            let sym = SymbolicSparseColMatRef::new_checked(
                n,
                n,
                &pattern.col_ptr,
                None,
                &pattern.row_idx,
            );
            factorize_symbolic_cholesky(
                sym,
                Side::Lower,
                SymmetricOrdering::Amd,
                CholeskySymbolicParams::default(),
            )?
        };
        let req =
            symbolic.factorize_numeric_ldlt_scratch::<f64>(par, Spec::<LdltParams, f64>::default());
        let numeric_scratch = MemBuffer::try_new(req).map_err(|_| EigenError::Faer {
            detail: "out of memory allocating LDL^T workspace".into(),
        })?;
        Ok(Self {
            pattern,
            symbolic: Arc::new(symbolic),
            par,
            a_values: Vec::new(),
            numeric_scratch,
            count: 0,
        })
    }

    /// Number of stored entries of the factor `L`.
    pub(super) fn factor_nnz(&self) -> usize {
        self.symbolic.len_val()
    }

    /// Factorises `K − σM`. The outer `Err` is for allocation failures only;
    /// a numerical breakdown is returned as `Ok(Err(reason))`.
    pub(super) fn factorize(
        &mut self,
        sigma: f64,
    ) -> Result<Result<ShiftFactor, String>, EigenError> {
        self.count += 1;
        let n = self.pattern.n;
        self.pattern.shifted_values(sigma, &mut self.a_values);
        if self.a_values.iter().any(|v| !v.is_finite()) {
            return Ok(Err("non-finite entries in K - sigma M".into()));
        }
        let mut values = vec![0.0f64; self.symbolic.len_val()];
        let a = SparseColMatRef::new(
            SymbolicSparseColMatRef::new_checked(
                n,
                n,
                &self.pattern.col_ptr,
                None,
                &self.pattern.row_idx,
            ),
            &self.a_values,
        );
        let res = self.symbolic.factorize_numeric_ldlt(
            &mut values,
            a,
            Side::Lower,
            LdltRegularization::default(),
            self.par,
            MemStack::new(&mut self.numeric_scratch),
            Spec::<LdltParams, f64>::default(),
        );
        if let Err(e) = res {
            return Ok(Err(format!("{e:?}")));
        }
        if values.iter().any(|v| !v.is_finite()) {
            return Ok(Err("non-finite values in the LDL^T factor".into()));
        }
        let d = extract_d(&self.symbolic, &values);
        let scale = self.pattern.pivot_scale(sigma);
        let fwd: Option<Vec<usize>> = self.symbolic.perm().map(|p| p.arrays().0.to_vec());
        let mut negative = 0usize;
        let mut tiny = 0usize;
        let mut min_rel = f64::INFINITY;
        for (k, &dk) in d.iter().enumerate() {
            if dk < 0.0 {
                negative += 1;
            }
            let orig = fwd.as_ref().map_or(k, |f| f[k]);
            let s = scale[orig].max(f64::MIN_POSITIVE);
            let rel = dk.abs() / s;
            min_rel = min_rel.min(rel);
            if rel < TINY_PIVOT {
                tiny += 1;
            }
        }
        let req = self.symbolic.solve_in_place_scratch::<f64>(1, self.par);
        let solve_scratch = MemBuffer::try_new(req).map_err(|_| EigenError::Faer {
            detail: "out of memory allocating solve workspace".into(),
        })?;
        let mut f = ShiftFactor {
            sigma,
            symbolic: Arc::clone(&self.symbolic),
            values,
            par: self.par,
            solve_scratch,
            quality: FactorQuality {
                negative,
                min_relative_pivot: min_rel,
                tiny_pivots: tiny,
                backward_error: 0.0,
            },
        };
        f.quality.backward_error = self.self_check(&mut f, sigma);
        if !f.quality.backward_error.is_finite() {
            return Ok(Err("non-finite solution in the self-check solve".into()));
        }
        Ok(Ok(f))
    }

    /// Backward error `‖A x − b‖∞ / (‖A‖∞ ‖x‖∞ + ‖b‖∞)` of one solve.
    fn self_check(&self, f: &mut ShiftFactor, sigma: f64) -> f64 {
        let n = self.pattern.n;
        let mut rng = SplitMix64::new(0x5eed ^ sigma.to_bits());
        let mut b = vec![0.0; n];
        rng.fill(&mut b);
        let mut x = b.clone();
        f.solve_in_place(&mut x);
        // r = A x - b with A stored as its lower triangle
        let mut r: Vec<f64> = b.iter().map(|v| -v).collect();
        let mut row_abs = vec![0.0f64; n];
        let cp = &self.pattern.col_ptr;
        let ri = &self.pattern.row_idx;
        for j in 0..n {
            for (&i, &a) in ri[cp[j]..cp[j + 1]]
                .iter()
                .zip(&self.a_values[cp[j]..cp[j + 1]])
            {
                r[i] += a * x[j];
                row_abs[i] += a.abs();
                if i != j {
                    r[j] += a * x[i];
                    row_abs[j] += a.abs();
                }
            }
        }
        let norm_inf = |v: &[f64]| v.iter().fold(0.0f64, |m, x| m.max(x.abs()));
        let a_norm = norm_inf(&row_abs);
        norm_inf(&r) / (a_norm * norm_inf(&x) + norm_inf(&b))
    }
}

impl ShiftFactor {
    /// `x ← (K − σM)⁻¹ x`.
    pub(super) fn solve_in_place(&mut self, x: &mut [f64]) {
        let n = x.len();
        let ldlt = LdltRef::new(&self.symbolic, &self.values);
        ldlt.solve_in_place_with_conj(
            Conj::No,
            MatMut::from_column_major_slice_mut(x, n, 1),
            self.par,
            MemStack::new(&mut self.solve_scratch),
        );
    }
}

/// The diagonal `D` of the LDLᵀ factor, in the permuted (factor) ordering.
fn extract_d(symbolic: &SymbolicCholesky<usize>, values: &[f64]) -> Vec<f64> {
    let n = symbolic.nrows();
    let mut d = vec![0.0; n];
    match symbolic.raw() {
        SymbolicCholeskyRaw::Simplicial(s) => {
            let cp = s.col_ptr();
            let ri = s.row_idx();
            for (k, dk) in d.iter_mut().enumerate() {
                let start = cp[k];
                // the diagonal is stored first in each column; search as a
                // fallback in case the layout ever changes
                if ri.get(start) == Some(&k) {
                    *dk = values[start];
                } else if let Some(p) = (start..cp[k + 1]).find(|&p| ri[p] == k) {
                    *dk = values[p];
                }
            }
        }
        SymbolicCholeskyRaw::Supernodal(s) => {
            let l = SupernodalLdltRef::new(s, values);
            for sn in 0..s.n_supernodes() {
                let node = l.supernode(sn);
                let start = node.start();
                let v = node.val();
                for c in 0..v.ncols() {
                    d[start + c] = v[(c, c)];
                }
            }
        }
    }
    d
}

#[cfg(test)]
mod tests {
    use super::super::sparse::SymCsc;
    use super::*;
    use faer::sparse::{SparseColMat, Triplet};

    /// 1D Laplacian (K) and identity (M): eigenvalues 2 - 2cos(kπ/(n+1)).
    fn laplace(n: usize) -> (SymCsc, SymCsc) {
        let mut tk = Vec::new();
        let mut tm = Vec::new();
        for i in 0..n {
            tk.push(Triplet::new(i, i, 2.0));
            tm.push(Triplet::new(i, i, 1.0));
            if i + 1 < n {
                tk.push(Triplet::new(i, i + 1, -1.0));
                tk.push(Triplet::new(i + 1, i, -1.0));
            }
        }
        let k = SparseColMat::try_new_from_triplets(n, n, &tk).unwrap();
        let m = SparseColMat::try_new_from_triplets(n, n, &tm).unwrap();
        (
            SymCsc::from_faer(k.as_ref(), "K").unwrap(),
            SymCsc::from_faer(m.as_ref(), "M").unwrap(),
        )
    }

    fn exact(n: usize) -> Vec<f64> {
        (1..=n)
            .map(|k| 2.0 - 2.0 * (k as f64 * std::f64::consts::PI / (n as f64 + 1.0)).cos())
            .collect()
    }

    #[test]
    fn inertia_counts_match_exact_spectrum() {
        for &par in &[Par::Seq, Par::rayon(2)] {
            let n = 300;
            let (k, m) = laplace(n);
            let mut fz = Factorizer::new(ShiftPattern::new(&k, &m), par).unwrap();
            let ev = exact(n);
            // (σ = 1 would give an exact zero pivot of the unpivoted LDLᵀ)
            for &sigma in &[-0.5, 0.001, 0.3, 1.07, 2.5, 3.99, 5.0] {
                let f = fz.factorize(sigma).unwrap().unwrap();
                let expected = ev.iter().filter(|&&l| l < sigma).count();
                assert_eq!(f.quality.negative, expected, "sigma {sigma}");
                assert!(f.quality.backward_error < 1e-12, "{:?}", f.quality);
                assert!(f.quality.acceptable());
            }
        }
    }

    #[test]
    fn solve_is_accurate_and_singular_shift_is_flagged() {
        let n = 50;
        let (k, m) = laplace(n);
        let mut fz = Factorizer::new(ShiftPattern::new(&k, &m), Par::Seq).unwrap();
        let mut f = fz.factorize(0.7).unwrap().unwrap();
        let b: Vec<f64> = (0..n).map(|i| (i as f64).sin()).collect();
        let mut x = b.clone();
        f.solve_in_place(&mut x);
        let mut kx = vec![0.0; n];
        let mut mx = vec![0.0; n];
        k.matvec(&x, &mut kx);
        m.matvec(&x, &mut mx);
        for i in 0..n {
            assert!((kx[i] - 0.7 * mx[i] - b[i]).abs() < 1e-10);
        }
        // exactly at an eigenvalue (n odd => 2 is an eigenvalue) the
        // factorisation must break down or be flagged
        let (k, m) = laplace(51);
        let mut fz = Factorizer::new(ShiftPattern::new(&k, &m), Par::Seq).unwrap();
        match fz.factorize(2.0).unwrap() {
            Err(_) => {}
            Ok(f) => assert!(!f.quality.acceptable(), "{:?}", f.quality),
        }
    }
}
