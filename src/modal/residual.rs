//! Residual (static) flexibility of the truncated modes at the interface DOFs:
//! R = K⁻¹ − Φ Ω⁻² Φᵀ restricted to the contact-wire w and θ DOFs of every station and the
//! messenger w DOF at every dropper station.
//!
//! A truncated modal basis misses the quasi-static, local response to point forces. That
//! matters for a slack dropper: its correction force cancels a stiff spring (≈ 200 kN/m), and
//! the interface equation (1 − k_d g) s = … amplifies any error in the flexibility g. Adding
//! the residual flexibility R of the interface forces (u = Φq + R f, quasi-static) restores
//! the full model's static flexibility exactly; with every mode kept R = 0. R is local (the
//! high modes' static response decays over a few wavelengths at the cut-off), so it is kept
//! for DOF pairs closer than a reach and stored as a band over the interface DOFs ordered
//! by station.

use super::error::ModalError;
use super::line_modes::LineModes;
use crate::fem::banded::{BandedCholesky, SpdSolve};
use crate::fem::{Dof, Structure};

/// Marks a constrained (absent) interface DOF.
pub const NONE: u32 = u32::MAX;

/// Banded residual flexibility over the interface DOFs.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Residual {
    /// Interface index of (CW w, CW θ, MW w at a dropper) at every station, [`NONE`] if absent.
    pub index: Vec<[u32; 3]>,
    /// Half bandwidth in interface indices.
    pub band: usize,
    /// `interface × (2·band + 1)`: entry (i, j) at `i·(2·band+1) + band + j − i` [m/N].
    pub values: Vec<f64>,
}

/// A load vector on at most four interface DOFs (a point force on the CW through the Hermite
/// weights, or a dropper pair), with its index range precomputed so that
/// [`Residual::between`] rejects pairs farther apart than the band with two comparisons.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct InterfaceVector {
    idx: [u32; 4],
    w: [f64; 4],
    /// Smallest and largest interface index with a non-zero weight (`NONE`, 0 when none).
    lo: u32,
    hi: u32,
}

impl Default for InterfaceVector {
    fn default() -> Self {
        Self::new([NONE; 4], [0.0; 4])
    }
}

impl InterfaceVector {
    /// The vector with weight `w[p]` on interface index `idx[p]` ([`NONE`] entries skipped).
    pub fn new(idx: [u32; 4], w: [f64; 4]) -> Self {
        let (mut lo, mut hi) = (NONE, 0);
        for p in 0..4 {
            if w[p] != 0.0 && idx[p] != NONE {
                lo = lo.min(idx[p]);
                hi = hi.max(idx[p]);
            }
        }
        Self { idx, w, lo, hi }
    }

    /// Interface indices.
    pub fn indices(&self) -> [u32; 4] {
        self.idx
    }

    /// Weights.
    pub fn weights(&self) -> [f64; 4] {
        self.w
    }

    /// Smallest and largest interface index with a non-zero weight, `None` for a vector
    /// without any.
    pub fn index_range(&self) -> Option<(u32, u32)> {
        (self.lo <= self.hi).then_some((self.lo, self.hi))
    }
}

/// The interface vectors of a set of forces ordered by their lowest index, so that the few
/// within the band of another vector are found without a look at every pair.
///
/// The step asks, for every dropper it checks, for Σⱼ fⱼ·aᵀRbⱼ over the active forces: with
/// fifty droppers checked and twenty forces active that is a thousand pairs per active-set
/// iteration, nearly all farther apart than the band. Allocation-free after
/// [`BandIndex::with_capacity`].
#[derive(Debug, Clone, Default)]
pub struct BandIndex {
    /// Indices of the vectors with a non-zero weight, by their lowest interface index.
    order: Vec<usize>,
    /// Their lowest interface indices, in that order.
    lows: Vec<u32>,
    /// The candidates of one query, in the order of the vectors.
    near: Vec<usize>,
    /// Largest hi − lo of the vectors.
    span: u32,
}

impl BandIndex {
    /// An index for up to `n` vectors.
    pub fn with_capacity(n: usize) -> Self {
        Self {
            order: Vec::with_capacity(n),
            lows: Vec::with_capacity(n),
            near: Vec::with_capacity(n),
            span: 0,
        }
    }

    /// Indexes `vecs` (at most the capacity: beyond it the vectors are still found, with
    /// an allocation).
    pub fn rebuild(&mut self, vecs: &[InterfaceVector]) {
        self.order.clear();
        self.span = 0;
        for (j, v) in vecs.iter().enumerate() {
            if let Some((lo, hi)) = v.index_range() {
                self.order.push(j);
                self.span = self.span.max(hi - lo);
            }
        }
        self.order.sort_unstable_by_key(|&j| (vecs[j].lo, j));
        self.lows.clear();
        self.lows.extend(self.order.iter().map(|&j| vecs[j].lo));
    }

    /// Σⱼ fⱼ·aᵀR(vecs)ⱼ over the indexed `vecs` (those of the last [`BandIndex::rebuild`]),
    /// the non-zero terms summed in the order of `vecs`: the sum over every pair, but for
    /// the sign of a zero result.
    pub fn weighted_between(
        &mut self,
        res: &Residual,
        a: &InterfaceVector,
        vecs: &[InterfaceVector],
        f: &[f64],
    ) -> f64 {
        let Some((lo, hi)) = a.index_range() else {
            return 0.0;
        };
        let band = u32::try_from(res.band).unwrap_or(u32::MAX);
        // A vector b within the band has b.lo ≤ a.hi + band and b.lo ≥ b.hi − span ≥
        // a.lo − band − span.
        let from = lo.saturating_sub(band.saturating_add(self.span));
        let to = hi.saturating_add(band);
        let start = self.lows.partition_point(|&l| l < from);
        self.near.clear();
        for (&l, &j) in self.lows[start..].iter().zip(&self.order[start..]) {
            if l > to {
                break;
            }
            self.near.push(j);
        }
        self.near.sort_unstable();
        self.near
            .iter()
            .map(|&j| f[j] * res.between(a, &vecs[j]))
            .sum()
    }
}

impl Residual {
    /// Entry (i, j) [m/N] (0 outside the band or for absent DOFs).
    #[inline]
    pub fn get(&self, i: u32, j: u32) -> f64 {
        if i == NONE || j == NONE {
            return 0.0;
        }
        let (i, j) = (i as usize, j as usize);
        let b = self.band;
        if i.abs_diff(j) > b {
            return 0.0;
        }
        self.values[i * (2 * b + 1) + b + j - i]
    }

    /// aᵀ R b.
    #[inline(always)]
    pub fn between(&self, a: &InterfaceVector, b: &InterfaceVector) -> f64 {
        // Most pairs the step asks for are farther apart than the band: reject them from the
        // index ranges, inline at the caller, before looking at any entry.
        let band = u32::try_from(self.band).unwrap_or(u32::MAX);
        if a.lo > a.hi
            || b.lo > b.hi
            || a.lo > b.hi.saturating_add(band)
            || b.lo > a.hi.saturating_add(band)
        {
            return 0.0;
        }
        self.between_near(a, b)
    }

    /// aᵀ R b for vectors within the band of each other.
    #[inline(never)]
    fn between_near(&self, a: &InterfaceVector, b: &InterfaceVector) -> f64 {
        let mut s = 0.0;
        for p in 0..4 {
            if a.w[p] == 0.0 {
                continue;
            }
            for q in 0..4 {
                if b.w[q] != 0.0 {
                    s += a.w[p] * b.w[q] * self.get(a.idx[p], b.idx[q]);
                }
            }
        }
        s
    }

    /// Number of interface DOFs.
    pub fn len(&self) -> usize {
        let w = 2 * self.band + 1;
        self.values.len().checked_div(w).unwrap_or(0)
    }

    /// Whether there are no interface DOFs.
    pub fn is_empty(&self) -> bool {
        self.values.is_empty()
    }
}

/// Residual flexibility of `modes` on `structure` for DOF pairs within `reach_m`.
///
/// # Errors
/// [`ModalError::Fem`] when K cannot be factorised.
pub fn residual_flexibility(
    structure: &Structure,
    modes: &LineModes,
    reach_m: f64,
) -> Result<Residual, ModalError> {
    let mesh = &structure.mesh;
    let ns = mesh.station_count();
    let mut dropper_station = vec![false; ns];
    for d in &structure.droppers {
        dropper_station[d.station] = true;
    }
    let mut index = vec![[NONE; 3]; ns];
    let mut dofs: Vec<usize> = Vec::new();
    let mut station_of: Vec<usize> = Vec::new();
    for s in 0..ns {
        let kinds = [
            mesh.dof(s, Dof::ContactW),
            mesh.dof(s, Dof::ContactRot),
            if dropper_station[s] {
                mesh.dof(s, Dof::MessengerW)
            } else {
                None
            },
        ];
        for (k, d) in kinds.iter().enumerate() {
            if let Some(d) = d {
                index[s][k] = dofs.len() as u32;
                dofs.push(*d);
                station_of.push(s);
            }
        }
    }
    let ni = dofs.len();
    let x = &mesh.x_m;
    let mut band = 0;
    let mut j = 0;
    for i in 0..ni {
        j = j.max(i);
        while j + 1 < ni && x[station_of[j + 1]] - x[station_of[i]] <= reach_m {
            j += 1;
        }
        band = band.max(j - i);
    }
    let m = modes.mode_count();
    // ψᵢ = Φ(dᵢ, :)/ω, so that (ΦΩ⁻²Φᵀ)ᵢⱼ = ψᵢ·ψⱼ.
    let mut psi = vec![0.0; ni * m];
    for k in 0..m {
        let inv_w = 1.0 / modes.omega2[k].sqrt();
        let sh = modes.shape(k);
        for i in 0..ni {
            psi[i * m + k] = sh[dofs[i]] * inv_w;
        }
    }
    let chol = BandedCholesky::new(&structure.stiffness)?;
    let w = 2 * band + 1;
    let mut values = vec![0.0; ni * w];
    let mut col = vec![0.0; chol.dim()];
    for i in 0..ni {
        col.iter_mut().for_each(|v| *v = 0.0);
        col[dofs[i]] = 1.0;
        chol.solve_in_place(&mut col);
        let lo = i.saturating_sub(band);
        let hi = (i + band).min(ni - 1);
        for j in lo..=hi {
            if (x[station_of[j]] - x[station_of[i]]).abs() > reach_m {
                continue;
            }
            let modal = super::reduced::dot(&psi[i * m..(i + 1) * m], &psi[j * m..(j + 1) * m]);
            values[i * w + band + j - i] = col[dofs[j]] - modal;
        }
    }
    // Symmetrise (the two triangles differ by rounding only).
    for i in 0..ni {
        for j in i + 1..=(i + band).min(ni.saturating_sub(1)) {
            let a = values[i * w + band + j - i];
            let b = values[j * w + band + i - j];
            let s = 0.5 * (a + b);
            values[i * w + band + j - i] = s;
            values[j * w + band + i - j] = s;
        }
    }
    Ok(Residual {
        index,
        band,
        values,
    })
}

#[cfg(test)]
mod tests {
    use super::{BandIndex, InterfaceVector, NONE, Residual};

    /// The indexed sum equals the sum over every pair (to the sign of a zero), for vectors
    /// scattered over a banded R, near each other and far apart, with empty ones among them.
    #[test]
    fn the_band_index_finds_every_pair_within_the_band() {
        let (n, band) = (400usize, 7usize);
        let w = 2 * band + 1;
        let mut state = 0x9e37_79b9_7f4a_7c15u64;
        let mut next = move || {
            state = state
                .wrapping_mul(6_364_136_223_846_793_005)
                .wrapping_add(1);
            (state >> 11) as f64 / (1u64 << 53) as f64
        };
        let mut values = vec![0.0; n * w];
        for i in 0..n {
            for j in i.saturating_sub(band)..=(i + band).min(n - 1) {
                values[i * w + band + j - i] = next() - 0.5;
            }
        }
        let res = Residual {
            index: Vec::new(),
            band,
            values,
        };
        let random_vector = |next: &mut dyn FnMut() -> f64| {
            let base = (next() * (n - 4) as f64) as u32;
            let mut idx = [NONE; 4];
            let mut wt = [0.0; 4];
            for p in 0..4 {
                if next() < 0.8 {
                    idx[p] = base + (next() * 4.0) as u32;
                    wt[p] = if next() < 0.1 { 0.0 } else { next() - 0.5 };
                }
            }
            InterfaceVector::new(idx, wt)
        };
        let mut index = BandIndex::with_capacity(32);
        let mut compared = 0;
        for _ in 0..200 {
            let count = 1 + (next() * 30.0) as usize;
            let vecs: Vec<_> = (0..count).map(|_| random_vector(&mut next)).collect();
            let f: Vec<f64> = (0..count).map(|_| 100.0 * (next() - 0.5)).collect();
            index.rebuild(&vecs);
            for _ in 0..20 {
                let a = random_vector(&mut next);
                let all: f64 = vecs
                    .iter()
                    .zip(&f)
                    .map(|(b, f)| f * res.between(&a, b))
                    .sum();
                let got = index.weighted_between(&res, &a, &vecs, &f);
                assert!(got == all, "{got} against {all}");
                compared += usize::from(all != 0.0);
            }
        }
        assert!(compared > 1000, "{compared} non-zero sums");
    }
}
