//! Columns of the inverse effective stiffness, K̂⁻¹·eᵢ, computed on demand and cached: the
//! influence of a unit force at one DOF on every DOF. They let the time step add the contact
//! forces and the slack-dropper corrections exactly (a low-rank update) while K̂ is factorised
//! once.

use crate::fem::banded::SpdSolve;
use std::collections::HashMap;

/// Cache of K̂⁻¹ columns keyed by DOF, with a tag (a position along the line) for eviction.
#[derive(Debug, Default)]
pub struct ColumnCache {
    columns: HashMap<usize, (f64, Vec<f64>)>,
    spare: Vec<Vec<f64>>,
    /// Solves made so far.
    pub solves: usize,
}

impl ColumnCache {
    /// An empty cache.
    pub fn new() -> Self {
        Self::default()
    }

    /// Makes sure the column of `dof` is cached (tagged with position `x_m`).
    pub fn ensure<S: SpdSolve>(&mut self, khat: &S, dof: usize, x_m: f64) {
        if self.columns.contains_key(&dof) {
            return;
        }
        let n = khat.dim();
        let mut col = self.spare.pop().unwrap_or_else(|| vec![0.0; n]);
        col.iter_mut().for_each(|v| *v = 0.0);
        col[dof] = 1.0;
        khat.solve_in_place(&mut col);
        self.solves += 1;
        self.columns.insert(dof, (x_m, col));
    }

    /// The cached column of `dof`, if any.
    pub fn get(&self, dof: usize) -> Option<&[f64]> {
        self.columns.get(&dof).map(|(_, c)| c.as_slice())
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
