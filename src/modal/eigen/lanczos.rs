//! Shift-invert Lanczos with M-inner products, full reorthogonalisation and
//! thick restart, deflated against a set of locked (already known)
//! eigenvectors.
//!
//! The operator is `Op = (K − σM)⁻¹ M`, self-adjoint in the M-inner product;
//! its eigenvalues are `θ = 1/(λ − σ)`, so the eigenvalues `λ` nearest `σ`
//! are the largest `|θ|`. The basis `V` is kept M-orthonormal and M-orthogonal
//! to the locked vectors `Y`; the Krylov relation `Op V_m = V_m H_m + β v_{m+1}
//! e_mᵀ` is maintained with the full Gram–Schmidt coefficients in `H`, which
//! after a thick restart holds the kept Ritz values on its diagonal and the
//! residual couplings on the row of the continuation vector (Wu & Simon's
//! thick-restart Lanczos).
//!
//! Reorthogonalisation: after the three-term step, one classical Gram–Schmidt
//! pass against `Y` and `V`, and a second pass when the M-norm dropped by more
//! than `1/√2` (DGKS criterion); the first step after a restart always takes
//! two full passes.

use faer::linalg::matmul::matmul;
use faer::{Accum, Mat, MatMut, MatRef, Par};

use super::EigenError;
use super::dense::sym_eig;
use super::factor::ShiftFactor;
use super::rng::SplitMix64;
use super::sparse::{SymCsc, dot};

/// Parameters of one Lanczos run.
#[derive(Debug, Clone, Copy)]
pub(super) struct LanczosParams {
    /// Ritz pair accepted when `‖Op x − θ x‖_M ≤ tol · |θ|`.
    pub(super) tol: f64,
    /// Maximum number of thick restarts.
    pub(super) max_restarts: usize,
    pub(super) par: Par,
    pub(super) seed: u64,
}

/// Why a run stopped.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(super) enum StopReason {
    /// `want` converged Ritz values inside the interval.
    Converged,
    /// The `want` Ritz values nearest σ converged, but not all are inside
    /// the interval (something is missing from this Krylov space).
    Stagnated,
    /// Restart limit reached.
    MaxRestarts,
    /// The whole (deflated) space was spanned.
    Exhausted,
}

/// Result of one Lanczos run.
#[derive(Debug)]
pub(super) struct LanczosOutcome {
    /// `σ + 1/θ` of the converged Ritz pairs in `[lower, return_upper)`,
    /// ascending.
    pub(super) values: Vec<f64>,
    /// Their Ritz vectors, `n × values.len()`, column-major, M-orthonormal.
    pub(super) vectors: Vec<f64>,
    /// `(λ, converged)` of the other Ritz values of the last projection.
    pub(super) others: Vec<(f64, bool)>,
    /// Operator applications (solves).
    pub(super) steps: usize,
    pub(super) restarts: usize,
    pub(super) stop: StopReason,
}

/// Workspace shared by the helpers.
struct Work<'a> {
    n: usize,
    m: &'a SymCsc,
    locked: &'a [f64],
    n_locked: usize,
    par: Par,
    coef: Vec<f64>,
    coef_l: Vec<f64>,
}

impl Work<'_> {
    /// One classical Gram–Schmidt pass of `w` against the locked vectors and
    /// the first `k` basis vectors, given `z = M w`. Adds the basis
    /// coefficients to `h_col` (when given) and recomputes `z`; returns the
    /// new M-norm of `w`.
    fn cgs_pass(
        &mut self,
        basis: &[f64],
        k: usize,
        w: &mut [f64],
        z: &mut [f64],
        h_col: Option<&mut [f64]>,
    ) -> f64 {
        let n = self.n;
        let nl = self.n_locked;
        if nl > 0 {
            let y = MatRef::from_column_major_slice(&self.locked[..n * nl], n, nl);
            let zr = MatRef::from_column_major_slice(&*z, n, 1);
            let c = MatMut::from_column_major_slice_mut(&mut self.coef_l[..nl], nl, 1);
            matmul(c, Accum::Replace, y.transpose(), zr, 1.0, self.par);
        }
        if k > 0 {
            let v = MatRef::from_column_major_slice(&basis[..n * k], n, k);
            let zr = MatRef::from_column_major_slice(&*z, n, 1);
            let c = MatMut::from_column_major_slice_mut(&mut self.coef[..k], k, 1);
            matmul(c, Accum::Replace, v.transpose(), zr, 1.0, self.par);
        }
        let wm = MatMut::from_column_major_slice_mut(&mut *w, n, 1);
        if nl > 0 {
            let y = MatRef::from_column_major_slice(&self.locked[..n * nl], n, nl);
            let c = MatRef::from_column_major_slice(&self.coef_l[..nl], nl, 1);
            matmul(wm, Accum::Add, y, c, -1.0, self.par);
        }
        if k > 0 {
            let v = MatRef::from_column_major_slice(&basis[..n * k], n, k);
            let c = MatRef::from_column_major_slice(&self.coef[..k], k, 1);
            let wm = MatMut::from_column_major_slice_mut(&mut *w, n, 1);
            matmul(wm, Accum::Add, v, c, -1.0, self.par);
            if let Some(h) = h_col {
                for (hi, ci) in h.iter_mut().zip(&self.coef[..k]) {
                    *hi += ci;
                }
            }
        }
        self.m.matvec(w, z);
        dot(w, z).max(0.0).sqrt()
    }

    /// Fills `w` with a random vector M-orthogonal to the locked vectors and
    /// the first `k` basis vectors, M-normalised, with `z = M w`. `false` if
    /// no such vector exists numerically.
    fn random_orthogonal(
        &mut self,
        rng: &mut SplitMix64,
        basis: &[f64],
        k: usize,
        w: &mut [f64],
        z: &mut [f64],
    ) -> bool {
        for _ in 0..3 {
            rng.fill(w);
            self.m.matvec(w, z);
            let n0 = dot(w, z).max(0.0).sqrt();
            self.cgs_pass(basis, k, w, z, None);
            let n1 = self.cgs_pass(basis, k, w, z, None);
            if n1 > 1e-8 * n0 && n1.is_finite() {
                let inv = 1.0 / n1;
                w.iter_mut().for_each(|x| *x *= inv);
                z.iter_mut().for_each(|x| *x *= inv);
                return true;
            }
        }
        false
    }
}

/// Convergence checks during a restart cycle happen every this many steps.
const CHECK_EVERY: usize = 8;

/// Rayleigh–Ritz data of the current projection.
struct Ritz {
    theta: Vec<f64>,
    y: Mat<f64>,
    /// Indices by decreasing `|θ|` (nearest σ first).
    order: Vec<usize>,
    conv: Vec<bool>,
    /// `σ + 1/θ`.
    lam: Vec<f64>,
    beta_last: f64,
}

impl Ritz {
    fn new(
        h: &Mat<f64>,
        mcur: usize,
        beta_last: f64,
        sigma: f64,
        params: &LanczosParams,
    ) -> Result<Self, EigenError> {
        let s = Mat::from_fn(mcur, mcur, |i, jj| 0.5 * (h[(i, jj)] + h[(jj, i)]));
        let (theta, y) = sym_eig(s.as_ref(), params.par)?;
        let mut order: Vec<usize> = (0..mcur).collect();
        order.sort_by(|&a, &b| theta[b].abs().total_cmp(&theta[a].abs()));
        let conv = (0..mcur)
            .map(|i| (beta_last * y[(mcur - 1, i)]).abs() <= params.tol * theta[i].abs())
            .collect();
        let lam = theta.iter().map(|t| sigma + 1.0 / t).collect();
        Ok(Self {
            theta,
            y,
            order,
            conv,
            lam,
            beta_last,
        })
    }

    fn count_inside(&self, lower: f64, upper: f64) -> usize {
        (0..self.lam.len())
            .filter(|&i| self.conv[i] && self.lam[i] >= lower && self.lam[i] < upper)
            .count()
    }
}

/// Runs thick-restart shift-invert Lanczos at `op.sigma` for the `want`
/// eigenvalues nearest σ inside `[lower, upper)`, deflated against the
/// `n_locked` M-orthonormal columns of `locked` (column-major, `n × n_locked`).
/// All converged pairs in `[lower, return_upper)` are returned
/// (`return_upper ≥ upper`), so that converged neighbours above the interval
/// can be handed to the next slice.
///
/// `nev` Ritz values are targeted (`want` plus a guard), the basis holds at
/// most `ncv` vectors.
#[allow(clippy::too_many_arguments)]
pub(super) fn run(
    op: &mut ShiftFactor,
    m: &SymCsc,
    locked: &[f64],
    n_locked: usize,
    (lower, upper): (f64, f64),
    return_upper: f64,
    want: usize,
    nev: usize,
    ncv: usize,
    params: &LanczosParams,
) -> Result<LanczosOutcome, EigenError> {
    let n = m.n();
    let sigma = op.sigma;
    let avail = n.saturating_sub(n_locked);
    let mut out = LanczosOutcome {
        values: Vec::new(),
        vectors: Vec::new(),
        others: Vec::new(),
        steps: 0,
        restarts: 0,
        stop: StopReason::Exhausted,
    };
    if want == 0 || avail == 0 {
        out.stop = StopReason::Converged;
        return Ok(out);
    }
    let ncv = ncv.min(avail).max(1);
    let nev = nev.max(want).min(ncv);
    let mut rng = SplitMix64::new(params.seed);
    let mut work = Work {
        n,
        m,
        locked,
        n_locked,
        par: params.par,
        coef: vec![0.0; ncv + 1],
        coef_l: vec![0.0; n_locked],
    };
    let mut v = vec![0.0f64; n * (ncv + 1)];
    let mut h = Mat::<f64>::zeros(ncv + 1, ncv);
    let mut w = vec![0.0f64; n];
    let mut z = vec![0.0f64; n];
    let mut p = vec![0.0f64; n];
    let mut p_prev = vec![0.0f64; n];
    let mut tmp = vec![0.0f64; n * ncv];

    // start vector: Op applied to a random vector, deflated and normalised
    if !work.random_orthogonal(&mut rng, &v, 0, &mut w, &mut z) {
        return Ok(out);
    }
    op.solve_in_place(&mut z);
    out.steps += 1;
    w.copy_from_slice(&z);
    m.matvec(&w, &mut z);
    work.cgs_pass(&v, 0, &mut w, &mut z, None);
    let nrm = work.cgs_pass(&v, 0, &mut w, &mut z, None);
    if !(nrm > 0.0 && nrm.is_finite()) {
        if !work.random_orthogonal(&mut rng, &v, 0, &mut w, &mut z) {
            return Ok(out);
        }
    } else {
        w.iter_mut().for_each(|x| *x /= nrm);
        z.iter_mut().for_each(|x| *x /= nrm);
    }
    v[..n].copy_from_slice(&w);
    p.copy_from_slice(&z);

    let mut k = 0usize;
    loop {
        let mut mcur = ncv;
        let mut exhausted = false;
        let mut early: Option<Ritz> = None;
        for j in k..ncv {
            // w = Op v_j = (K − σM)⁻¹ M v_j
            w.copy_from_slice(&p);
            op.solve_in_place(&mut w);
            out.steps += 1;
            m.matvec(&w, &mut z);
            let norm_op = dot(&w, &z).max(0.0).sqrt();
            let full = j == k;
            if !full {
                // three-term step; z is updated with the stored M v_j, M v_{j-1}
                let alpha = dot(&w, &p);
                let beta_prev = h[(j, j - 1)];
                let (head, tail) = v.split_at(j * n);
                let vj = &tail[..n];
                let vjm1 = &head[(j - 1) * n..];
                for ((wi, &a), &b) in w.iter_mut().zip(vj).zip(vjm1) {
                    *wi -= alpha * a + beta_prev * b;
                }
                for ((zi, &a), &b) in z.iter_mut().zip(&p).zip(&p_prev) {
                    *zi -= alpha * a + beta_prev * b;
                }
                h[(j, j)] += alpha;
                h[(j - 1, j)] += beta_prev;
            }
            let mut norm0 = dot(&w, &z).max(0.0).sqrt();
            let mut hcol = vec![0.0f64; j + 1];
            for pass in 0..2 {
                let norm1 = work.cgs_pass(&v, j + 1, &mut w, &mut z, Some(&mut hcol));
                let enough = !full && pass == 0 && norm1 > std::f64::consts::FRAC_1_SQRT_2 * norm0;
                norm0 = norm1;
                if enough {
                    break;
                }
            }
            for (i, c) in hcol.iter().enumerate() {
                h[(i, j)] += c;
            }
            let beta = norm0;
            let dst = (j + 1) * n;
            if beta > 1e-13 * norm_op && beta.is_finite() {
                let inv = 1.0 / beta;
                for (d, &x) in v[dst..dst + n].iter_mut().zip(&w) {
                    *d = x * inv;
                }
                std::mem::swap(&mut p, &mut p_prev);
                for (d, &x) in p.iter_mut().zip(&z) {
                    *d = x * inv;
                }
                h[(j + 1, j)] = beta;
                // early convergence check
                let m_now = j + 1;
                if m_now < ncv && m_now >= want + 2 && (m_now - k) % CHECK_EVERY == 0 {
                    let rz = Ritz::new(&h, m_now, beta, sigma, params)?;
                    if rz.count_inside(lower, upper) >= want {
                        early = Some(rz);
                        mcur = m_now;
                        break;
                    }
                }
            } else if j + 1 < avail && work.random_orthogonal(&mut rng, &v, j + 1, &mut w, &mut z) {
                // invariant subspace: continue with a fresh direction
                v[dst..dst + n].copy_from_slice(&w);
                std::mem::swap(&mut p, &mut p_prev);
                p.copy_from_slice(&z);
                h[(j + 1, j)] = 0.0;
            } else {
                exhausted = true;
                mcur = j + 1;
                break;
            }
        }

        // Rayleigh–Ritz on the projection
        let rz = match early.take() {
            Some(rz) => rz,
            None => {
                let beta_last = if exhausted { 0.0 } else { h[(mcur, mcur - 1)] };
                Ritz::new(&h, mcur, beta_last, sigma, params)?
            }
        };
        let Ritz {
            theta,
            y,
            order,
            conv,
            lam,
            beta_last,
        } = rz;
        let inside = |i: usize| lam[i] >= lower && lam[i] < upper;
        let top = want.min(mcur);
        let top_conv = order[..top].iter().all(|&i| conv[i]);
        let n_in_conv = (0..mcur).filter(|&i| conv[i] && inside(i)).count();
        let stop = if n_in_conv >= want {
            Some(StopReason::Converged)
        } else if exhausted {
            Some(StopReason::Exhausted)
        } else if top_conv {
            Some(StopReason::Stagnated)
        } else if out.restarts >= params.max_restarts {
            Some(StopReason::MaxRestarts)
        } else {
            None
        };
        if let Some(reason) = stop {
            let returned = |i: usize| lam[i] >= lower && lam[i] < return_upper.max(upper);
            let mut sel: Vec<usize> = (0..mcur).filter(|&i| conv[i] && returned(i)).collect();
            sel.sort_by(|&a, &b| lam[a].total_cmp(&lam[b]));
            let ysel = Mat::from_fn(mcur, sel.len(), |i, c| y[(i, sel[c])]);
            let mut x = vec![0.0f64; n * sel.len()];
            if !sel.is_empty() {
                matmul(
                    MatMut::from_column_major_slice_mut(&mut x, n, sel.len()),
                    Accum::Replace,
                    MatRef::from_column_major_slice(&v[..n * mcur], n, mcur),
                    ysel.as_ref(),
                    1.0,
                    params.par,
                );
            }
            out.values = sel.iter().map(|&i| lam[i]).collect();
            out.vectors = x;
            out.others = (0..mcur)
                .filter(|i| !sel.contains(i))
                .map(|i| (lam[i], conv[i]))
                .collect();
            out.stop = reason;
            return Ok(out);
        }

        // thick restart: keep the Ritz vectors nearest σ
        let keep_n = (nev + (ncv - nev) / 2).max(nev).min(ncv - 1).min(mcur);
        if keep_n == 0 {
            out.stop = StopReason::MaxRestarts;
            return Ok(out);
        }
        let keep = &order[..keep_n];
        let ykeep = Mat::from_fn(mcur, keep_n, |i, c| y[(i, keep[c])]);
        matmul(
            MatMut::from_column_major_slice_mut(&mut tmp[..n * keep_n], n, keep_n),
            Accum::Replace,
            MatRef::from_column_major_slice(&v[..n * mcur], n, mcur),
            ykeep.as_ref(),
            1.0,
            params.par,
        );
        v[..n * keep_n].copy_from_slice(&tmp[..n * keep_n]);
        v.copy_within(mcur * n..(mcur + 1) * n, keep_n * n);
        // p already holds M v_{mcur}
        h.fill(0.0);
        for (c, &i) in keep.iter().enumerate() {
            h[(c, c)] = theta[i];
            h[(keep_n, c)] = beta_last * y[(mcur - 1, i)];
        }
        k = keep_n;
        out.restarts += 1;
    }
}

#[cfg(test)]
mod tests {
    use super::super::factor::Factorizer;
    use super::super::sparse::ShiftPattern;
    use super::*;
    use faer::sparse::{SparseColMat, Triplet};

    fn laplace(n: usize) -> (SymCsc, SymCsc) {
        let mut tk = Vec::new();
        let mut tm = Vec::new();
        for i in 0..n {
            tk.push(Triplet::new(i, i, 2.0));
            tm.push(Triplet::new(i, i, 1.0 + 0.5 * (i % 3) as f64));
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

    fn check_pairs(k: &SymCsc, m: &SymCsc, out: &LanczosOutcome) {
        let n = k.n();
        let mut kx = vec![0.0; n];
        let mut mx = vec![0.0; n];
        for (c, &l) in out.values.iter().enumerate() {
            let x = &out.vectors[c * n..(c + 1) * n];
            k.matvec(x, &mut kx);
            m.matvec(x, &mut mx);
            let r: f64 = kx
                .iter()
                .zip(&mx)
                .map(|(a, b)| (a - l * b).powi(2))
                .sum::<f64>()
                .sqrt();
            let s: f64 = kx.iter().map(|a| a * a).sum::<f64>().sqrt();
            assert!(r <= 1e-8 * s.max(1e-300), "residual {r} for {l}");
            for c2 in 0..out.values.len() {
                let x2 = &out.vectors[c2 * n..(c2 + 1) * n];
                let g = dot(x2, &mx);
                let e = if c == c2 { 1.0 } else { 0.0 };
                assert!((g - e).abs() < 1e-12, "gram {c},{c2} = {g}");
            }
        }
    }

    #[test]
    fn interior_slice_with_restarts_and_locking() {
        let n = 400;
        let (k, m) = laplace(n);
        let mut fz = Factorizer::new(ShiftPattern::new(&k, &m), Par::Seq).unwrap();
        // count eigenvalues in [0.8, 1.0)
        let na = fz.factorize(0.8).unwrap().unwrap().quality.negative;
        let nb = fz.factorize(1.0).unwrap().unwrap().quality.negative;
        let want = nb - na;
        assert!(want > 10);
        let mut op = fz.factorize(0.9).unwrap().unwrap();
        let params = LanczosParams {
            tol: 1e-10,
            max_restarts: 200,
            par: Par::Seq,
            seed: 1,
        };
        let out = run(
            &mut op,
            &m,
            &[],
            0,
            (0.8, 1.0),
            1.0,
            want,
            want + 4,
            want + 14,
            &params,
        )
        .unwrap();
        assert_eq!(out.stop, StopReason::Converged);
        assert_eq!(out.values.len(), want);
        assert!(out.restarts > 0);
        check_pairs(&k, &m, &out);
        // lock the first half; a second run must find exactly the rest
        let half = want / 2;
        let locked = out.vectors[..n * half].to_vec();
        let out2 = run(
            &mut op,
            &m,
            &locked,
            half,
            (0.8, 1.0),
            1.0,
            want - half,
            want - half + 4,
            want + 14,
            &params,
        )
        .unwrap();
        assert_eq!(out2.values.len(), want - half);
        for (a, b) in out2.values.iter().zip(&out.values[half..]) {
            assert!((a - b).abs() < 1e-10 * b.abs());
        }
    }

    #[test]
    fn tiny_problem_exhausts_space() {
        let n = 6;
        let (k, m) = laplace(n);
        let mut fz = Factorizer::new(ShiftPattern::new(&k, &m), Par::Seq).unwrap();
        let mut op = fz.factorize(-0.1).unwrap().unwrap();
        let params = LanczosParams {
            tol: 1e-12,
            max_restarts: 10,
            par: Par::Seq,
            seed: 3,
        };
        let out = run(
            &mut op,
            &m,
            &[],
            0,
            (-0.1, f64::INFINITY),
            f64::INFINITY,
            6,
            10,
            20,
            &params,
        )
        .unwrap();
        assert_eq!(out.values.len(), 6);
        check_pairs(&k, &m, &out);
    }
}
