//! Spectrum slicing driver.
//!
//! The search range `[lo, hi)` (ω²; `lo` slightly negative so that rigid
//! modes are included, `hi = (2π f_max)²`) is swept upwards in slices. Each
//! slice `[a, b)` gets the exact count `ν(b) − ν(a)` of its eigenvalues from
//! the inertia of the LDLᵀ factorisations at its ends (Sylvester), and a
//! shift-invert Lanczos run at one shift finds them; the vectors of the
//! previous slice nearest `a` are locked (deflated) so that modes of clusters
//! straddling a boundary stay M-orthogonal, and only Ritz pairs whose
//! Rayleigh quotient lies in `[a, b)` are accepted, so no mode is found twice.
//! When a run returns fewer pairs than the count (e.g. a multiple eigenvalue
//! that single-vector Lanczos cannot see twice), the slice is rerun from a new
//! random start vector, deflated against everything already found in it,
//! until the count matches.
//!
//! The first slice is one-sided (shift just below the spectrum at the scale
//! of the lowest non-rigid eigenvalue, found by inertia counts on a decade
//! grid; the lowest eigenvalues converge first, as with ARPACK's
//! `sigma = 0`), and its upper end is placed in a gap of the converged
//! spectrum. The following slices have their shift at the midpoint, and their
//! width is extrapolated from the eigenvalue density of the previous slice
//! (then checked by inertia and adjusted). Converged pairs a run finds above
//! its slice are handed to the next slice (locked and counted there). After
//! a slice is complete its modes are M-orthogonalised once against the
//! nearby earlier modes (only significant inside dense clusters).

use std::f64::consts::PI;

use faer::linalg::matmul::matmul;
use faer::{Accum, Mat, MatMut, MatRef};

use super::factor::{Factorizer, ShiftFactor};
use super::lanczos::{self, LanczosParams, StopReason};
use super::report::{
    EigenReport, OrthogonalityScope, SliceReport, gram_error, m_times, rayleigh, to_mat,
};
use super::sparse::{ShiftPattern, SymCsc};
use super::{EigenError, EigenOptions, Eigenpairs};

/// Relative width of the window of previous-slice modes locked in a slice.
const LOCK_FRACTION: f64 = 0.1;
/// At most this many previous-slice modes are locked.
const MAX_LOCKED_PREVIOUS: usize = 64;
/// Perturbation attempts for a shift whose factorisation is unacceptable.
const SHIFT_RETRIES: usize = 6;

/// A converged eigenpair above the slice that found it, handed over to the
/// next slice (where it is locked and counted).
struct Carried {
    lambda: f64,
    residual: f64,
    backward_error: f64,
    vector: Vec<f64>,
}

struct Driver<'a> {
    k: &'a SymCsc,
    m: &'a SymCsc,
    opts: &'a EigenOptions,
    n: usize,
    fz: Factorizer,
    report: EigenReport,
    vals: Vec<f64>,
    res: Vec<f64>,
    bwd: Vec<f64>,
    vecs: Vec<f64>,
    /// First mode index of every slice.
    slice_begin: Vec<usize>,
    hi: Option<(f64, usize)>,
    carry: Vec<Carried>,
    /// Per slice, the first earlier mode it was M-orthogonalised against.
    polish_from: Vec<usize>,
}

/// Lower end of the search: a tiny negative multiple of the largest
/// `K_ii / M_ii`, far below any physical eigenvalue but above the rounding
/// level of rigid-body modes.
pub(super) fn lower_bound(k: &SymCsc, m: &SymCsc) -> f64 {
    let kd = k.diag();
    let md = m.diag();
    let s = kd
        .iter()
        .zip(&md)
        .filter(|(_, m)| **m > 0.0)
        .map(|(k, m)| k.abs() / m)
        .fold(0.0f64, f64::max);
    -1e-12 * if s > 0.0 { s } else { 1.0 }
}

pub(super) fn solve(k: &SymCsc, m: &SymCsc, opts: &EigenOptions) -> Result<Eigenpairs, EigenError> {
    let n = k.n();
    let hi_omega2 = opts.max_frequency_hz.map(|f| (2.0 * PI * f).powi(2));
    let lo = lower_bound(k, m);
    let fz = Factorizer::new(ShiftPattern::new(k, m), opts.parallelism)?;
    let report = EigenReport {
        n,
        factor_nnz: fz.factor_nnz(),
        shifts: Vec::new(),
        factorizations: 0,
        lanczos_steps: 0,
        lanczos_restarts: 0,
        max_residual: 0.0,
        max_backward_error: 0.0,
        max_orthogonality_error: 0.0,
        orthogonality_scope: if opts.full_orthogonality_check {
            OrthogonalityScope::Full
        } else {
            OrthogonalityScope::NearbySlices
        },
        inertia_checks: Vec::new(),
        expected_modes: 0,
        found_modes: 0,
        lower_bound: lo,
        slices: Vec::new(),
        warnings: Vec::new(),
    };
    let mut d = Driver {
        k,
        m,
        opts,
        n,
        fz,
        report,
        vals: Vec::new(),
        res: Vec::new(),
        bwd: Vec::new(),
        vecs: Vec::new(),
        slice_begin: Vec::new(),
        hi: None,
        carry: Vec::new(),
        polish_from: Vec::new(),
    };
    d.sweep(lo, hi_omega2)?;
    d.finish()
}

impl Driver<'_> {
    /// Factorises at `x`, perturbing it slightly (by `1e-7·scale` steps) when
    /// the factorisation breaks down or has tiny pivots. Returns the point
    /// actually used, its count and the factor.
    fn factor_near(
        &mut self,
        x: f64,
        scale: f64,
        what: &str,
    ) -> Result<(f64, ShiftFactor), EigenError> {
        let mut last = String::new();
        for attempt in 0..SHIFT_RETRIES {
            let step = match attempt {
                0 => 0.0,
                a => {
                    let mag = (a as f64 + 1.0) / 2.0;
                    if a % 2 == 1 { mag } else { -mag }
                }
            };
            let sigma = x + step * 1e-7 * scale;
            let r = self.fz.factorize(sigma)?;
            self.report.factorizations = self.fz.count;
            match r {
                Ok(f) => {
                    self.report.inertia_checks.push((sigma, f.quality.negative));
                    if f.quality.acceptable() {
                        if attempt > 0 {
                            self.report.warnings.push(format!(
                                "{what}: shift moved from {x:e} to {sigma:e} ({last})"
                            ));
                        }
                        return Ok((sigma, f));
                    }
                    last = format!(
                        "{} tiny pivot(s), min relative pivot {:e}, backward error {:e}",
                        f.quality.tiny_pivots,
                        f.quality.min_relative_pivot,
                        f.quality.backward_error
                    );
                }
                Err(reason) => last = reason,
            }
        }
        Err(EigenError::FactorizationFailed {
            shift: x,
            detail: last,
        })
    }

    fn sweep(&mut self, lo: f64, hi: Option<f64>) -> Result<(), EigenError> {
        let opts = self.opts;
        let (lo, f_lo) =
            self.factor_near(lo, lo.abs().max(f64::MIN_POSITIVE) * 1e5, "lower bound")?;
        let nu_lo = f_lo.quality.negative;
        self.report.lower_bound = lo;
        if nu_lo > 0 {
            return Err(EigenError::NegativeEigenvalues {
                count: nu_lo,
                lower_bound: lo,
            });
        }
        let target = match hi {
            Some(h) => {
                let (h, f_hi) = self.factor_near(h, h.abs().max(1.0), "cut-off")?;
                let nu = f_hi.quality.negative.saturating_sub(nu_lo);
                self.hi = Some((h, f_hi.quality.negative));
                self.report.expected_modes = nu;
                opts.max_modes.map_or(nu, |mm| mm.min(nu))
            }
            None => {
                let t = opts.max_modes.unwrap_or(0).min(self.n);
                self.report.expected_modes = t;
                t
            }
        };
        if target == 0 {
            return Ok(());
        }
        // the modes are stored column by column; avoid regrowing the buffer
        let reserve = (target + opts.slice_modes).saturating_mul(self.n);
        if self.vecs.try_reserve_exact(reserve).is_err() {
            return Err(EigenError::Faer {
                detail: format!(
                    "out of memory reserving {target} mode shapes of length {}",
                    self.n
                ),
            });
        }
        let slice_modes = opts.slice_modes.max(1);

        // first slice, one-sided below the spectrum
        let f_first = self.first_shift(lo, f_lo)?;
        let first_want = target.min(slice_modes);
        let b_known = match self.hi {
            Some((h, nu_h))
                if nu_h.saturating_sub(nu_lo) <= slice_modes + slice_modes / 4
                    && opts
                        .max_modes
                        .is_none_or(|mm| mm >= nu_h.saturating_sub(nu_lo)) =>
            {
                Some((h, nu_h))
            }
            _ => None,
        };
        let (mut a, mut nu_a, mut width) =
            self.process_slice(lo, nu_lo, b_known, Some(f_first), first_want)?;

        let mut prev_density = self.density_of_last_slice(lo, a);
        while self.vals.len() < target {
            let hi_reached = self.hi.is_some_and(|(h, _)| a >= h);
            if hi_reached {
                break;
            }
            let remaining = target - self.vals.len();
            let c_t = slice_modes.min(remaining + 2).max(1);
            let mut w = if prev_density > 0.0 {
                c_t as f64 / prev_density
            } else {
                2.0 * width
            };
            if !(w.is_finite() && w > 0.0) {
                w = 2.0 * width.max(a.abs() * 1e-3).max(f64::MIN_POSITIVE);
            }
            let (b, nu_b) = self.choose_upper(a, nu_a, w, c_t)?;
            let (na, nua, nw) = self.process_slice(a, nu_a, Some((b, nu_b)), None, 0)?;
            prev_density = self.density_of_last_slice(a, na);
            a = na;
            nu_a = nua;
            width = nw;
        }
        Ok(())
    }

    /// Shift of the one-sided first slice: `−x/2`, where `x` is the largest
    /// decade point (searched down from the cut-off or `max K_ii/M_ii`)
    /// below which there are no eigenvalues except numerically zero ones
    /// (those below `|lo|`). Keeping the shift at the scale of the lowest
    /// non-rigid eigenvalue keeps `K − σM` well conditioned when `K` is
    /// singular, and separates the lowest eigenvalues well.
    fn first_shift(&mut self, lo: f64, f_lo: ShiftFactor) -> Result<ShiftFactor, EigenError> {
        let floor = lo.abs();
        let (_, f0) = self.factor_near(floor, floor * 1e5, "zero-mode bound")?;
        let zero_modes = f0.quality.negative;
        let top = 1e12 * floor;
        let mut x = self.hi.map_or(top, |(h, _)| h.min(top));
        while x > 20.0 * floor {
            let (xs, f) = self.factor_near(x, x, "first-shift search")?;
            if f.quality.negative <= zero_modes {
                let sigma = (-0.5 * xs).min(lo);
                let (_, f) = self.factor_near(sigma, 0.5 * xs, "first slice shift")?;
                return Ok(f);
            }
            x /= 10.0;
        }
        Ok(f_lo)
    }

    /// Density (eigenvalues per unit ω²) of the upper half of the last slice.
    fn density_of_last_slice(&self, a: f64, b: f64) -> f64 {
        let begin = self.slice_begin.last().copied().unwrap_or(0);
        let vals = &self.vals[begin..];
        let w = b - a;
        if w.partial_cmp(&0.0) != Some(std::cmp::Ordering::Greater) {
            return 0.0;
        }
        let mid = a + 0.5 * w;
        let upper = vals.iter().filter(|&&l| l >= mid).count();
        if upper >= 4 {
            upper as f64 / (0.5 * w)
        } else {
            vals.len() as f64 / w
        }
    }

    /// Places the upper end of the next slice so that it holds about `c_t`
    /// eigenvalues, using inertia counts; snaps to the cut-off.
    fn choose_upper(
        &mut self,
        a: f64,
        nu_a: usize,
        mut w: f64,
        c_t: usize,
    ) -> Result<(f64, usize), EigenError> {
        for _ in 0..4 {
            let mut b = a + w;
            if let Some((h, nu_h)) = self.hi {
                if b >= h || h - b < 0.3 * w {
                    b = h;
                    if nu_h.saturating_sub(nu_a) <= 2 * c_t + 10 {
                        return Ok((h, nu_h));
                    }
                }
            }
            let (b, f) = self.factor_near(b, w, "slice boundary")?;
            let nu_b = f.quality.negative;
            let c = nu_b.saturating_sub(nu_a);
            if c > 2 * c_t + 10 {
                w = (b - a) * (c_t as f64 / c as f64).max(0.1);
            } else if 2 * c < c_t && self.hi.is_none_or(|(h, _)| b < h) {
                w = (b - a) * (c_t as f64 / c.max(1) as f64).min(4.0);
            } else {
                return Ok((b, nu_b));
            }
        }
        let b = a + w;
        let b = self.hi.map_or(b, |(h, _)| b.min(h));
        let (b, f) = self.factor_near(b, w, "slice boundary")?;
        Ok((b, f.quality.negative))
    }

    /// Finds every eigenpair in `[a, b)`. `b = None` for the one-sided first
    /// slice (shift `a`, `first_want` lowest modes, upper end chosen after the
    /// first run). Returns `(b, ν(b), b − a)`.
    fn process_slice(
        &mut self,
        a: f64,
        nu_a: usize,
        b_known: Option<(f64, usize)>,
        factor_at_a: Option<ShiftFactor>,
        first_want: usize,
    ) -> Result<(f64, usize, f64), EigenError> {
        let n = self.n;
        let begin = self.vals.len();
        self.slice_begin.push(begin);
        let mut upper = b_known;
        let mut op = match (factor_at_a, b_known) {
            (Some(f), _) => f,
            (_, Some((b, _))) => {
                let w = b - a;
                let mut chosen = None;
                let mut last_err = None;
                for t in 0..SHIFT_RETRIES {
                    let off = [0.0, 1e-3, -1e-3, 7e-3, -7e-3, 3e-2][t];
                    match self.factor_near(a + (0.5 + off) * w, w, "slice shift") {
                        Ok((_, f)) => {
                            chosen = Some(f);
                            break;
                        }
                        Err(e) => last_err = Some(e),
                    }
                }
                match (chosen, last_err) {
                    (Some(f), _) => f,
                    (None, Some(e)) => return Err(e),
                    (None, None) => {
                        return Err(EigenError::FactorizationFailed {
                            shift: a,
                            detail: "no shift".into(),
                        });
                    }
                }
            }
            (None, None) => {
                let (_, f) = self.factor_near(a, a.abs().max(1.0), "slice shift")?;
                f
            }
        };
        let sigma = op.sigma;
        self.report.shifts.push(sigma);
        // previous modes locked: those nearest a
        let lock_window = match upper {
            Some((b, _)) => LOCK_FRACTION * (b - a),
            None => 0.0,
        };
        let mut lock_from = begin;
        while lock_from > 0
            && begin - lock_from < MAX_LOCKED_PREVIOUS
            && self.vals[lock_from - 1] >= a - lock_window
            && lock_window > 0.0
        {
            lock_from -= 1;
        }
        // converged modes handed over by the previous slice
        let carried = std::mem::take(&mut self.carry);
        let mut n_carried = 0usize;
        if let Some((b, _)) = upper {
            for c in carried {
                if c.lambda >= a && c.lambda < b {
                    self.vals.push(c.lambda);
                    self.res.push(c.residual);
                    self.bwd.push(c.backward_error);
                    self.vecs.extend_from_slice(&c.vector);
                    n_carried += 1;
                }
            }
            self.sort_slice(begin);
        }
        let mut attempts = 0usize;
        let mut steps = 0usize;
        let mut kx = vec![0.0; n];
        let mut mx = vec![0.0; n];
        let norms = (self.k.norm1(), self.m.norm1());
        loop {
            let found = self.vals.len() - begin;
            let want = match upper {
                Some((_, nu_b)) => nu_b.saturating_sub(nu_a).saturating_sub(found),
                None => first_want.saturating_sub(found),
            };
            if want == 0 || attempts >= self.opts.max_slice_attempts.max(1) {
                break;
            }
            attempts += 1;
            if attempts > 1 {
                self.report.warnings.push(format!(
                    "slice [{a:e}, {:e}): rerun {attempts} for {want} missing mode(s)",
                    upper.map_or(f64::INFINITY, |u| u.0)
                ));
            }
            let nev = want + (want / 4).max(8);
            let ncv = (2 * nev).max(nev + 24);
            let n_locked = self.vals.len() - lock_from;
            let params = LanczosParams {
                tol: self.opts.tolerance,
                max_restarts: self.opts.max_restarts,
                par: self.opts.parallelism,
                seed: self
                    .opts
                    .seed
                    .wrapping_add((self.slice_begin.len() as u64) << 20)
                    .wrapping_add(attempts as u64),
            };
            let b_run = upper.map_or(f64::INFINITY, |u| u.0);
            let out = lanczos::run(
                &mut op,
                self.m,
                &self.vecs[lock_from * n..],
                n_locked,
                (a, b_run),
                b_run + 2.0 * (b_run - a),
                want,
                nev,
                ncv,
                &params,
            )?;
            steps += out.steps;
            self.report.lanczos_steps += out.steps;
            self.report.lanczos_restarts += out.restarts;
            if out.stop == StopReason::MaxRestarts {
                self.report.warnings.push(format!(
                    "slice [{a:e}, {b_run:e}): Lanczos hit the restart limit"
                ));
            }
            let mut x = out.vectors;
            // converged neighbours above the slice from an earlier attempt
            // are not deflated in this one: keep only this attempt's
            self.carry.clear();
            for c in 0..out.values.len() {
                let col = &mut x[c * n..(c + 1) * n];
                let q = rayleigh(self.k, self.m, norms, col, &mut kx, &mut mx);
                let lam = q.lambda;
                if lam >= a && lam < b_run {
                    self.vals.push(lam);
                    self.res.push(q.residual);
                    self.bwd.push(q.backward_error);
                    self.vecs.extend_from_slice(col);
                } else if lam >= b_run {
                    self.carry.push(Carried {
                        lambda: lam,
                        residual: q.residual,
                        backward_error: q.backward_error,
                        vector: col.to_vec(),
                    });
                }
            }
            self.sort_slice(begin);
            if upper.is_none() {
                let b = self.gap_above(begin, first_want, &out.others, a);
                let (b, nu_b) = match self.hi {
                    Some((h, nu_h)) if b >= h => (h, nu_h),
                    _ => {
                        let (b, f) = self.factor_near(
                            b,
                            (b - a).abs().max(f64::MIN_POSITIVE),
                            "slice boundary",
                        )?;
                        (b, f.quality.negative)
                    }
                };
                upper = Some((b, nu_b));
                // modes at or above the chosen end go to the next slice
                let keep = self.vals[begin..].iter().filter(|&&l| l < b).count();
                for i in begin + keep..self.vals.len() {
                    self.carry.push(Carried {
                        lambda: self.vals[i],
                        residual: self.res[i],
                        backward_error: self.bwd[i],
                        vector: self.vecs[i * n..(i + 1) * n].to_vec(),
                    });
                }
                self.truncate(begin + keep);
            }
        }
        let (b, nu_b) = match upper {
            Some(u) => u,
            None => (a, nu_a),
        };
        if nu_b < nu_a {
            self.report.warnings.push(format!(
                "inconsistent inertia: nu({b:e}) = {nu_b} < nu({a:e}) = {nu_a}"
            ));
        }
        let expected = nu_b.saturating_sub(nu_a);
        let mut found = self.vals.len() - begin;
        if found > expected {
            // classification ambiguity at the upper end: drop extras that lie
            // within rounding distance of b
            let tol = 1e-8 * b.abs().max(b - a);
            while found > expected && self.vals.last().is_some_and(|&l| b - l <= tol) {
                self.truncate(self.vals.len() - 1);
                found -= 1;
            }
        }
        self.report.slices.push(SliceReport {
            lower: a,
            upper: b,
            shift: sigma,
            expected,
            found,
            attempts,
            carried: n_carried,
            lanczos_steps: steps,
        });
        if found != expected {
            return Err(EigenError::SliceIncomplete {
                lower: a,
                upper: b,
                expected,
                found,
            });
        }
        self.polish_slice(begin, a, b);
        Ok((b, nu_b, b - a))
    }

    /// M-orthogonalises the modes of the slice `[a, b)` starting at `begin`
    /// against the earlier modes above `a − 2(b − a)` and at least the whole
    /// previous slice (one classical Gram–Schmidt pass). The modes nearest
    /// the common boundary were locked during the Lanczos run and are
    /// orthogonal already; for the others the components removed are of the
    /// order of the Lanczos tolerance over the eigenvalue gap, which matters
    /// only in dense clusters. One pass is exact to rounding and leaves the
    /// Rayleigh quotients unchanged to second order (they are recomputed).
    /// Records the first mode projected against, for the final check.
    fn polish_slice(&mut self, begin: usize, a: f64, b: f64) {
        let n = self.n;
        let c = self.vals.len() - begin;
        let prev_begin = match self.slice_begin.len() {
            0 | 1 => begin,
            l => self.slice_begin[l - 2],
        };
        let window = self.vals[..begin].partition_point(|&l| l < a - 2.0 * (b - a));
        let cap = 4 * self.opts.slice_modes.max(1) + 64;
        let p0 = window.min(prev_begin).max(begin.saturating_sub(cap));
        self.polish_from.push(p0);
        let cp = begin - p0;
        if c == 0 || cp == 0 {
            return;
        }
        let par = self.opts.parallelism;
        let (head, x) = self.vecs.split_at_mut(begin * n);
        let pmat = MatRef::from_column_major_slice(&head[p0 * n..], n, cp);
        let mut coef = Mat::<f64>::zeros(cp, c);
        let mx = m_times(self.m, x, c);
        matmul(
            coef.as_mut(),
            Accum::Replace,
            pmat.transpose(),
            MatRef::from_column_major_slice(&mx, n, c),
            1.0,
            par,
        );
        matmul(
            MatMut::from_column_major_slice_mut(x, n, c),
            Accum::Add,
            pmat,
            coef.as_ref(),
            -1.0,
            par,
        );
        let norms = (self.k.norm1(), self.m.norm1());
        let mut kv = vec![0.0; n];
        let mut mv = vec![0.0; n];
        for j in 0..c {
            // unchanged to rounding: nothing to update
            if (0..cp).all(|i| coef[(i, j)].abs() <= 1e-15) {
                continue;
            }
            let col = &mut self.vecs[(begin + j) * n..(begin + j + 1) * n];
            let q = rayleigh(self.k, self.m, norms, col, &mut kv, &mut mv);
            self.vals[begin + j] = q.lambda;
            self.res[begin + j] = q.residual;
            self.bwd[begin + j] = q.backward_error;
        }
        self.sort_slice(begin);
    }

    /// Upper end for the one-sided first slice: the widest gap among the
    /// converged values around the `want`-th, or between the highest one and
    /// the next Ritz value.
    fn gap_above(&self, begin: usize, want: usize, others: &[(f64, bool)], a: f64) -> f64 {
        let vals = &self.vals[begin..];
        let f = vals.len();
        if f == 0 {
            let next = others
                .iter()
                .map(|o| o.0)
                .filter(|&l| l > a)
                .fold(f64::INFINITY, f64::min);
            return if next.is_finite() {
                a + 0.5 * (next - a)
            } else {
                a.abs().max(1.0)
            };
        }
        let q = want.min(f);
        let mut best: Option<(f64, f64)> = None;
        if f > q {
            for t in q.saturating_sub(3).max(1)..=(q + 3).min(f - 1) {
                let gap = vals[t] - vals[t - 1];
                if best.is_none_or(|(g, _)| gap > g) {
                    best = Some((gap, 0.5 * (vals[t] + vals[t - 1])));
                }
            }
        }
        if let Some((_, b)) = best {
            return b;
        }
        let top = vals[f - 1];
        let next = others
            .iter()
            .map(|o| o.0)
            .filter(|&l| l > top)
            .fold(f64::INFINITY, f64::min);
        if next.is_finite() {
            top + 0.5 * (next - top)
        } else {
            let step = if f > 1 { top - vals[f - 2] } else { top - a };
            top + 0.5 * step.max(1e-9 * top.abs()).max(f64::MIN_POSITIVE)
        }
    }

    /// Sorts the modes from `begin` on by eigenvalue.
    fn sort_slice(&mut self, begin: usize) {
        let n = self.n;
        let cnt = self.vals.len() - begin;
        let mut idx: Vec<usize> = (0..cnt).collect();
        idx.sort_by(|&i, &j| self.vals[begin + i].total_cmp(&self.vals[begin + j]));
        if idx.iter().enumerate().all(|(p, &i)| p == i) {
            return;
        }
        let vals: Vec<f64> = idx.iter().map(|&i| self.vals[begin + i]).collect();
        let res: Vec<f64> = idx.iter().map(|&i| self.res[begin + i]).collect();
        let bwd: Vec<f64> = idx.iter().map(|&i| self.bwd[begin + i]).collect();
        let mut vecs = Vec::with_capacity(cnt * n);
        for &i in &idx {
            vecs.extend_from_slice(&self.vecs[(begin + i) * n..(begin + i + 1) * n]);
        }
        self.vals[begin..].copy_from_slice(&vals);
        self.res[begin..].copy_from_slice(&res);
        self.bwd[begin..].copy_from_slice(&bwd);
        self.vecs[begin * n..].copy_from_slice(&vecs);
    }

    fn truncate(&mut self, len: usize) {
        self.vals.truncate(len);
        self.res.truncate(len);
        self.bwd.truncate(len);
        self.vecs.truncate(len * self.n);
    }

    fn finish(mut self) -> Result<Eigenpairs, EigenError> {
        let n = self.n;
        let target = match self.opts.max_modes {
            Some(mm) => mm.min(self.vals.len()),
            None => self.vals.len(),
        };
        self.truncate(target);
        let count = self.vals.len();
        // slice blocks, clipped to the kept modes, with the first earlier
        // mode each was orthogonalised against
        let mut blocks: Vec<(usize, usize, usize)> = Vec::new();
        for (s, &b0) in self.slice_begin.iter().enumerate() {
            let e0 = self
                .slice_begin
                .get(s + 1)
                .copied()
                .unwrap_or(usize::MAX)
                .min(count);
            if b0 < e0 {
                let p0 = self.polish_from.get(s).copied().unwrap_or(b0).min(b0);
                blocks.push((p0, b0, e0));
            }
        }
        let par = self.opts.parallelism;
        let mut orth = 0.0f64;
        for &(p0, b0, e0) in &blocks {
            let mb = m_times(self.m, &self.vecs[b0 * n..e0 * n], e0 - b0);
            let diag = gram_error(
                &self.vecs[b0 * n..e0 * n],
                e0 - b0,
                &mb,
                e0 - b0,
                n,
                true,
                par,
            );
            // earlier modes: all of them, or those this slice was
            // orthogonalised against (which include the previous slice)
            let from = if self.opts.full_orthogonality_check {
                0
            } else {
                p0
            };
            let off = gram_error(
                &self.vecs[from * n..b0 * n],
                b0 - from,
                &mb,
                e0 - b0,
                n,
                false,
                par,
            );
            orth = orth.max(diag).max(off);
        }
        self.report.max_orthogonality_error = orth;
        self.report.max_residual = self.res.iter().fold(0.0f64, |m, &r| m.max(r));
        self.report.max_backward_error = self.bwd.iter().fold(0.0f64, |m, &r| m.max(r));
        self.report.found_modes = count;
        self.report.factorizations = self.fz.count;
        let frequency_hz = self
            .vals
            .iter()
            .map(|&l| l.max(0.0).sqrt() / (2.0 * PI))
            .collect();
        let modes = to_mat(&self.vecs, n, count);
        Ok(Eigenpairs {
            omega2: self.vals,
            frequency_hz,
            modes,
            residuals: self.res,
            backward_errors: self.bwd,
            report: self.report,
        })
    }
}
