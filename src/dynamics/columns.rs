//! Columns of the inverse effective stiffness, K̂⁻¹·eᵢ, computed on demand and cached: the
//! influence of a unit force at one DOF on every DOF. They let the time step add the contact
//! forces and the slack-dropper corrections exactly (a low-rank update) while K̂ is factorised
//! once.
//!
//! K̂ = K + a0·M + a1·C is dominated by the inertia term a0·M = 4M/Δt², so its inverse decays
//! exponentially away from the loaded DOF, over a length of order c·Δt (a few centimetres for
//! a contact wire at Δt = 0.5 ms; see `columns_are_local` below). A column is therefore stored
//! as the window where it is not negligible: entries below [`TRUNCATION`] times its largest
//! entry are dropped. The work of the interface forces per step is then independent of the
//! line length.

use crate::fem::banded::{BandMatrix, BandedCholesky, SpdSolve};
use std::collections::HashMap;

/// Entries of an influence column smaller than this times its largest entry are dropped (they
/// change no displacement by more than a rounding error of the largest one).
pub const TRUNCATION: f64 = 1e-16;

/// A vector that is zero outside `start .. start + values.len()`.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct LocalColumn {
    /// First stored index.
    pub start: usize,
    /// Stored entries.
    pub values: Vec<f64>,
}

impl LocalColumn {
    /// Entry `i` (zero outside the window).
    #[inline]
    pub fn at(&self, i: usize) -> f64 {
        i.checked_sub(self.start)
            .and_then(|k| self.values.get(k))
            .copied()
            .unwrap_or(0.0)
    }

    /// One past the last stored index.
    pub fn end(&self) -> usize {
        self.start + self.values.len()
    }

    /// y ← y + s·self.
    #[inline]
    pub fn axpy_into(&self, s: f64, y: &mut [f64]) {
        for (yi, v) in y[self.start..self.end()].iter_mut().zip(&self.values) {
            *yi += s * v;
        }
    }

    /// Keeps the window of `full` where |entry| > [`TRUNCATION`]·max|entry| (reusing this
    /// column's storage).
    pub fn set_truncated(&mut self, full: &[f64]) {
        let peak = full.iter().fold(0.0_f64, |m, v| m.max(v.abs()));
        let keep = |v: &f64| v.abs() > TRUNCATION * peak;
        let first = full.iter().position(keep).unwrap_or(0);
        let last = full.iter().rposition(keep).map_or(first, |i| i + 1);
        self.start = first;
        self.values.clear();
        self.values.extend_from_slice(&full[first..last]);
    }

    /// self ← Σ wₖ·colₖ over the given columns (window: the union of theirs).
    pub fn set_combination(&mut self, terms: &[(f64, &LocalColumn)]) {
        let start = terms.iter().map(|(_, c)| c.start).min().unwrap_or(0);
        let end = terms.iter().map(|(_, c)| c.end()).max().unwrap_or(start);
        self.start = start;
        self.values.clear();
        self.values.resize(end - start, 0.0);
        for (w, c) in terms {
            let off = c.start - start;
            for (y, v) in self.values[off..off + c.values.len()]
                .iter_mut()
                .zip(&c.values)
            {
                *y += w * v;
            }
        }
    }
}

/// Half-width (in DOFs) of the first window tried by [`influence_column`].
const FIRST_HALF_WINDOW: usize = 64;

/// Work space of [`influence_column`].
#[derive(Debug, Default)]
pub struct ColumnWork {
    rhs: Vec<f64>,
}

/// The column K̂⁻¹(e_plus − e_minus), truncated (see [`TRUNCATION`]), into `out`.
///
/// It is computed on a window of K̂ around the loaded DOFs (a principal submatrix, i.e. the
/// line clamped at the window ends), which is widened until the solution at both cut ends is
/// below the truncation level; the clamping then changes no kept entry by more than that
/// level. A window reaching the end of the line is exact there. The cost is independent of the
/// line length.
pub fn influence_column(
    khat: &BandMatrix,
    plus: Option<usize>,
    minus: Option<usize>,
    work: &mut ColumnWork,
    out: &mut LocalColumn,
) {
    let n = khat.dim();
    let (Some(first), Some(last)) = (
        plus.into_iter().chain(minus).min(),
        plus.into_iter().chain(minus).max(),
    ) else {
        out.start = 0;
        out.values.clear();
        return;
    };
    let bw = khat.bandwidth().max(1);
    let mut half = FIRST_HALF_WINDOW.max(4 * bw);
    loop {
        let lo = first.saturating_sub(half);
        let hi = (last + half + 1).min(n);
        let mut window = BandMatrix::default();
        khat.window_into(lo, hi, &mut window);
        let chol = BandedCholesky::from_band(window)
            .expect("a principal submatrix of an SPD matrix is SPD");
        work.rhs.clear();
        work.rhs.resize(hi - lo, 0.0);
        if let Some(i) = plus {
            work.rhs[i - lo] += 1.0;
        }
        if let Some(i) = minus {
            work.rhs[i - lo] -= 1.0;
        }
        chol.solve_in_place(&mut work.rhs);
        let peak = work.rhs.iter().fold(0.0_f64, |m, v| m.max(v.abs()));
        let edge = |r: &[f64]| r.iter().fold(0.0_f64, |m, v| m.max(v.abs()));
        let m = work.rhs.len();
        let left_ok = lo == 0 || edge(&work.rhs[..bw.min(m)]) <= TRUNCATION * peak;
        let right_ok = hi == n || edge(&work.rhs[m.saturating_sub(bw)..]) <= TRUNCATION * peak;
        if (left_ok && right_ok) || (lo == 0 && hi == n) {
            out.set_truncated(&work.rhs);
            out.start += lo;
            return;
        }
        half *= 2;
    }
}

/// Cache of K̂⁻¹ columns keyed by DOF, with a tag (a position along the line) for eviction.
#[derive(Debug, Default)]
pub struct ColumnCache {
    columns: HashMap<usize, (f64, LocalColumn)>,
    spare: Vec<LocalColumn>,
    work: ColumnWork,
    /// Solves made so far.
    pub solves: usize,
}

impl ColumnCache {
    /// An empty cache.
    pub fn new() -> Self {
        Self::default()
    }

    /// Makes sure the column of `dof` is cached (tagged with position `x_m`).
    pub fn ensure(&mut self, khat: &BandMatrix, dof: usize, x_m: f64) {
        if self.columns.contains_key(&dof) {
            return;
        }
        let mut col = self.spare.pop().unwrap_or_default();
        influence_column(khat, Some(dof), None, &mut self.work, &mut col);
        self.solves += 1;
        self.columns.insert(dof, (x_m, col));
    }

    /// The cached column of `dof`, if any.
    pub fn get(&self, dof: usize) -> Option<&LocalColumn> {
        self.columns.get(&dof).map(|(_, c)| c)
    }

    /// Drops the columns tagged with a position below `x_m` (kept for reuse).
    pub fn evict_before(&mut self, x_m: f64) {
        let old: Vec<usize> = self
            .columns
            .iter()
            .filter(|(_, (x, _))| *x < x_m)
            .map(|(d, _)| *d)
            .collect();
        for d in old {
            if let Some((_, c)) = self.columns.remove(&d) {
                self.spare.push(c);
            }
        }
    }

    /// Number of cached columns.
    pub fn len(&self) -> usize {
        self.columns.len()
    }

    /// Whether the cache is empty.
    pub fn is_empty(&self) -> bool {
        self.columns.is_empty()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn truncation_keeps_the_significant_window() {
        let full = [1e-20, 1e-3, 0.5, -1.0, 2e-17, 1e-30];
        let mut c = LocalColumn::default();
        c.set_truncated(&full);
        assert_eq!((c.start, c.values.as_slice()), (1, &full[1..4]));
        assert_eq!(c.at(0), 0.0);
        assert_eq!(c.at(3), -1.0);
        assert_eq!(c.at(9), 0.0);
        let mut y = [0.0; 6];
        c.axpy_into(2.0, &mut y);
        assert_eq!(y, [0.0, 2e-3, 1.0, -2.0, 0.0, 0.0]);
        c.set_truncated(&[0.0; 4]);
        assert!(c.values.is_empty());
    }

    /// A tridiagonal SPD matrix 2 + s on the diagonal, −1 off it: its inverse decays by
    /// about 1/(1 + √s) per index.
    fn decaying(n: usize, s: f64) -> crate::fem::sparse::SymMatrix {
        let mut t = crate::fem::sparse::Triplets::new(n);
        for i in 0..n {
            t.add(i, i, 2.0 + s + 0.01 * (i % 5) as f64);
            if i + 1 < n {
                t.add(i, i + 1, -1.0);
                t.add(i + 1, i, -1.0);
            }
        }
        t.to_matrix().unwrap()
    }

    #[test]
    fn windowed_columns_equal_full_solves() {
        // Fast decay (one window), slow decay (the window must grow), columns at the ends and
        // a difference of two unit loads (a dropper).
        for (n, s) in [(3000, 1.0), (3000, 1e-3), (300, 1e-6)] {
            let a = decaying(n, s);
            let band = BandMatrix::from_sparse(&a);
            let chol = BandedCholesky::new(&a).unwrap();
            for (plus, minus) in [
                (Some(n / 2), None),
                (Some(0), None),
                (Some(n - 1), None),
                (Some(n / 3), Some(n / 3 + 2)),
                (None, Some(5)),
            ] {
                let mut full = vec![0.0; n];
                if let Some(i) = plus {
                    full[i] += 1.0;
                }
                if let Some(i) = minus {
                    full[i] -= 1.0;
                }
                chol.solve_in_place(&mut full);
                let peak = full.iter().fold(0.0_f64, |m, v| m.max(v.abs()));
                let mut col = LocalColumn::default();
                influence_column(&band, plus, minus, &mut ColumnWork::default(), &mut col);
                for (i, f) in full.iter().enumerate() {
                    assert!(
                        (col.at(i) - f).abs() <= 4.0 * TRUNCATION * peak + 1e-15 * f.abs(),
                        "n {n} s {s} {plus:?} {minus:?} at {i}: {} vs {f}",
                        col.at(i)
                    );
                }
                if s == 1.0 {
                    assert!(col.values.len() < 200, "{} entries kept", col.values.len());
                }
            }
        }
    }

    #[test]
    fn combination_spans_the_union() {
        let a = LocalColumn {
            start: 2,
            values: vec![1.0, 2.0],
        };
        let b = LocalColumn {
            start: 3,
            values: vec![10.0, 20.0, 30.0],
        };
        let mut c = LocalColumn::default();
        c.set_combination(&[(1.0, &a), (0.5, &b)]);
        assert_eq!(c.start, 2);
        assert_eq!(c.values, vec![1.0, 7.0, 10.0, 15.0]);
    }
}
