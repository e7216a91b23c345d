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
