//! The reduced modal model of a line: modal frequencies and damping, and the rows of the mode
//! shapes the time step needs (contact wire w and θ at every station, dropper elongations),
//! plus the static geometry. Everything is plain contiguous `f64` data (structure of arrays),
//! rows stored row-major by DOF: each row holds all modes contiguously, so the displacement at
//! a DOF is one dot product of length `mode_count`.
//!
//! # Damping
//! Rayleigh damping αM + βK is diagonal in the modes: cₖ = α + β ωₖ² (= 2ζₖωₖ). The discrete
//! dampers (steady-arm and messenger-support dampers) are not proportional; they enter as the
//! diagonal of their modal projection, cₖ += Σ_d c_d φₖ(d)² (the off-diagonal coupling is
//! dropped: stable, costs nothing per step; its effect is measured in the tests and in
//! docs/validation.md).

use super::error::ModalError;
pub use super::kernels::dot;
use super::line_modes::LineModes;
use super::residual::{InterfaceVector, NONE, Residual, residual_flexibility};
use crate::fem::{Dof, Structure};
use crate::model::Line;
use sha2::{Digest, Sha256};

/// A dropper of the reduced model (tension-only spring between its CW and MW DOFs).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ReducedDropper {
    /// Station of the dropper.
    pub station: usize,
    /// Axial stiffness [N/m].
    pub stiffness_n_per_m: f64,
    /// Damping of the dropper (its Rayleigh β part) [N·s/m].
    pub damping_n_s_per_m: f64,
    /// Static tension \[N\].
    pub tension_n: f64,
}

/// The reduced modal model.
#[derive(Debug, Clone, PartialEq)]
pub struct ReducedModel {
    /// SHA-256 of the line it was built from ([`line_hash`]).
    pub line_hash: [u8; 32],
    /// Cut-off frequency used to select the modes \[Hz\].
    pub max_frequency_hz: f64,
    /// How many of the modes, at the end, are dropper pseudo-modes (modal truncation
    /// augmentation, [`super::augment`]) rather than eigenmodes below the cut-off.
    pub pseudo_mode_count: usize,
    /// Eigenvalues ω² [rad²/s²].
    pub omega2: Vec<f64>,
    /// Modal damping cₖ = 2ζₖωₖ [1/s].
    pub damping_per_s: Vec<f64>,
    /// Station positions \[m\].
    pub station_x_m: Vec<f64>,
    /// Static contact-wire height at every station \[m\].
    pub cw_height_m: Vec<f64>,
    /// Static contact-wire slope at every station [-].
    pub cw_slope: Vec<f64>,
    /// Contact-wire vertical DOF rows, `station × mode` (zero where constrained).
    pub cw_w_rows: Vec<f64>,
    /// Contact-wire rotation DOF rows, `station × mode` (zero where constrained).
    pub cw_rot_rows: Vec<f64>,
    /// Support stations.
    pub support_stations: Vec<usize>,
    /// Droppers, in order of position.
    pub droppers: Vec<ReducedDropper>,
    /// Dropper rows φ(cw) − φ(mw), `dropper × mode`.
    pub dropper_rows: Vec<f64>,
    /// Reach of the residual flexibility \[m\].
    pub residual_reach_m: f64,
    /// Residual flexibility of the truncated modes at the interface DOFs.
    pub residual: Residual,
}

/// Default reach of the residual flexibility \[m\]: three contact-wire wavelengths at the
/// cut-off, and at least twice the largest gap between neighbouring droppers (across a support
/// too), so that every dropper is coupled to its neighbours. Measured: on EN 50318 at 80 Hz a
/// reach of 4.8 m (below the 5.75 m dropper spacing) let slack droppers cascade; 12 m is
/// stable and accurate.
pub fn default_residual_reach_m(line: &Line, max_frequency_hz: f64) -> f64 {
    let c = (line.contact.tension_n / line.contact.line_density_kg_per_m).sqrt();
    let waves = 3.0 * c / max_frequency_hz;
    let p = &line.dropper_positions_m;
    let mut gap: f64 = 0.0;
    for w in p.windows(2) {
        gap = gap.max(w[1] - w[0]);
    }
    if let (Some(first), Some(last), Some(span)) =
        (p.first(), p.last(), line.span_lengths_m.first())
    {
        gap = gap.max(span - last + first);
    }
    let r = if waves.is_finite() { waves } else { 0.0 };
    r.max(2.0 * gap).max(2.0)
}

/// SHA-256 of the validated line (its canonical JSON): the identity a model file carries.
pub fn line_hash(line: &Line) -> [u8; 32] {
    let json = serde_json::to_vec(line).unwrap_or_default();
    Sha256::digest(&json).into()
}

/// Lower-case hex of a hash.
pub fn hash_hex(h: &[u8; 32]) -> String {
    h.iter().map(|b| format!("{b:02x}")).collect()
}

impl ReducedModel {
    /// Builds the reduced model of `line` from its assembled `structure` and `modes`
    /// (computed with every dropper taut) and the residual flexibility within
    /// [`default_residual_reach_m`]; `max_frequency_hz` is recorded.
    ///
    /// # Errors
    /// [`ModalError::Fem`] when the stiffness cannot be factorised.
    pub fn new(
        line: &Line,
        structure: &Structure,
        modes: &LineModes,
        max_frequency_hz: f64,
    ) -> Result<ReducedModel, ModalError> {
        let reach_m = default_residual_reach_m(line, max_frequency_hz);
        Self::with_reach(line, structure, modes, max_frequency_hz, reach_m)
    }

    /// As [`ReducedModel::new`] with the residual flexibility kept within `reach_m`.
    ///
    /// # Errors
    /// [`ModalError::Fem`] when the stiffness cannot be factorised.
    pub fn with_reach(
        line: &Line,
        structure: &Structure,
        modes: &LineModes,
        max_frequency_hz: f64,
        reach_m: f64,
    ) -> Result<ReducedModel, ModalError> {
        let residual = residual_flexibility(structure, modes, reach_m)?;
        let m = modes.mode_count();
        let mesh = &structure.mesh;
        let ns = mesh.station_count();
        let mut damping_per_s: Vec<f64> = modes
            .omega2
            .iter()
            .map(|w2| line.rayleigh_alpha_per_s + line.rayleigh_beta_s * w2)
            .collect();
        for &s in &mesh.support_stations {
            for (dof, c) in [
                (
                    mesh.dof(s, Dof::ContactW),
                    line.steady_arm.vertical_damping_n_s_per_m,
                ),
                (
                    mesh.dof(s, Dof::MessengerW),
                    line.messenger_support.damping_n_s_per_m,
                ),
            ] {
                if let (Some(i), true) = (dof, c != 0.0) {
                    for (k, d) in damping_per_s.iter_mut().enumerate() {
                        let phi = modes.shape(k)[i];
                        *d += c * phi * phi;
                    }
                }
            }
        }
        let row = |dof: Option<usize>, out: &mut Vec<f64>| {
            for k in 0..m {
                out.push(dof.map_or(0.0, |i| modes.shape(k)[i]));
            }
        };
        let mut cw_w_rows = Vec::with_capacity(ns * m);
        let mut cw_rot_rows = Vec::with_capacity(ns * m);
        for s in 0..ns {
            row(mesh.dof(s, Dof::ContactW), &mut cw_w_rows);
            row(mesh.dof(s, Dof::ContactRot), &mut cw_rot_rows);
        }
        let mut dropper_rows = Vec::with_capacity(structure.droppers.len() * m);
        for d in &structure.droppers {
            for k in 0..m {
                let sh = modes.shape(k);
                dropper_rows
                    .push(d.cw_dof.map_or(0.0, |i| sh[i]) - d.mw_dof.map_or(0.0, |i| sh[i]));
            }
        }
        Ok(ReducedModel {
            line_hash: line_hash(line),
            max_frequency_hz,
            pseudo_mode_count: 0,
            omega2: modes.omega2.clone(),
            damping_per_s,
            station_x_m: mesh.x_m.clone(),
            cw_height_m: structure.cw_height_m.clone(),
            cw_slope: structure.cw_slope.clone(),
            cw_w_rows,
            cw_rot_rows,
            support_stations: mesh.support_stations.clone(),
            droppers: structure
                .droppers
                .iter()
                .map(|d| ReducedDropper {
                    station: d.station,
                    stiffness_n_per_m: d.stiffness_n_per_m,
                    damping_n_s_per_m: d.damping_n_s_per_m,
                    tension_n: d.tension_n,
                })
                .collect(),
            dropper_rows,
            residual_reach_m: reach_m,
            residual,
        })
    }

    /// Interface vector of a unit upward point force on the CW at `x_m`.
    pub fn contact_vector(&self, x_m: f64) -> InterfaceVector {
        let (e, w) = self.contact_weights(x_m);
        let (a, b) = (self.residual_index(e), self.residual_index(e + 1));
        InterfaceVector::new([a[0], a[1], b[0], b[1]], w)
    }

    /// Interface vector of dropper `d` (e_cw − e_mw).
    pub fn dropper_vector(&self, d: usize) -> InterfaceVector {
        let a = self.residual_index(self.droppers[d].station);
        InterfaceVector::new([a[0], a[2], NONE, NONE], [1.0, -1.0, 0.0, 0.0])
    }

    /// Interface vector of the CW w DOF at `station`.
    pub fn station_vector(&self, station: usize) -> InterfaceVector {
        let a = self.residual_index(station);
        InterfaceVector::new([a[0], NONE, NONE, NONE], [1.0, 0.0, 0.0, 0.0])
    }

    fn residual_index(&self, station: usize) -> [u32; 3] {
        self.residual
            .index
            .get(station)
            .copied()
            .unwrap_or([NONE; 3])
    }

    /// Number of modes (eigenmodes and pseudo-modes).
    pub fn mode_count(&self) -> usize {
        self.omega2.len()
    }

    /// Number of eigenmodes below the cut-off (the modes without the pseudo-modes).
    pub fn eigenmode_count(&self) -> usize {
        self.omega2.len() - self.pseudo_mode_count.min(self.omega2.len())
    }

    /// Length of the line \[m\].
    pub fn length_m(&self) -> f64 {
        *self.station_x_m.last().unwrap_or(&0.0)
    }

    /// Row of the contact-wire w DOF at `station`.
    pub fn cw_w_row(&self, station: usize) -> &[f64] {
        let m = self.mode_count();
        &self.cw_w_rows[station * m..(station + 1) * m]
    }

    /// Row of the contact-wire θ DOF at `station`.
    pub fn cw_rot_row(&self, station: usize) -> &[f64] {
        let m = self.mode_count();
        &self.cw_rot_rows[station * m..(station + 1) * m]
    }

    /// Row of dropper `d` (φ(cw) − φ(mw)).
    pub fn dropper_row(&self, d: usize) -> &[f64] {
        let m = self.mode_count();
        &self.dropper_rows[d * m..(d + 1) * m]
    }

    /// Position of dropper `d` \[m\].
    pub fn dropper_x_m(&self, d: usize) -> f64 {
        self.station_x_m[self.droppers[d].station]
    }

    /// Element containing `x_m` (clamped to the line) and the local coordinate ξ ∈ [0, 1],
    /// as [`crate::fem::Mesh::locate`].
    pub fn locate(&self, x_m: f64) -> (usize, f64) {
        let x = &self.station_x_m;
        let n = x.len();
        let e = match x.binary_search_by(|p| p.total_cmp(&x_m)) {
            Ok(i) => i.min(n - 2),
            Err(0) => 0,
            Err(i) => (i - 1).min(n - 2),
        };
        let h = x[e + 1] - x[e];
        (e, ((x_m - x[e]) / h).clamp(0.0, 1.0))
    }

    /// Element and Hermite weights of the contact wire at `x_m`.
    pub fn contact_weights(&self, x_m: f64) -> (usize, [f64; 4]) {
        let (e, xi) = self.locate(x_m);
        let h = self.station_x_m[e + 1] - self.station_x_m[e];
        (e, crate::fem::element::hermite(h, xi))
    }

    /// Static contact-wire height at `x_m` \[m\].
    pub fn static_cw_height_m(&self, x_m: f64) -> f64 {
        let (e, w) = self.contact_weights(x_m);
        w[0] * self.cw_height_m[e]
            + w[1] * self.cw_slope[e]
            + w[2] * self.cw_height_m[e + 1]
            + w[3] * self.cw_slope[e + 1]
    }

    /// Writes the modal row of the contact-wire displacement at `x_m` into `out` (the Hermite
    /// combination of the four DOF rows of the element). Allocation-free.
    pub fn contact_row_into(&self, x_m: f64, out: &mut [f64]) {
        let (e, w) = self.contact_weights(x_m);
        let (r0, r1) = (self.cw_w_row(e), self.cw_rot_row(e));
        let (r2, r3) = (self.cw_w_row(e + 1), self.cw_rot_row(e + 1));
        for k in 0..out.len() {
            out[k] = w[0] * r0[k] + w[1] * r1[k] + w[2] * r2[k] + w[3] * r3[k];
        }
    }
}
