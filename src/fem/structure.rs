//! The assembled catenary: stiffness, mass and damping matrices of both wires with droppers,
//! steady arms, messenger supports and lumped masses, linearised about the static state.
//!
//! Unknowns are displacements from the static state. Droppers enter the matrices taut; their
//! slackening is handled by the solvers as a correction (a dropper's force may not go below 0).

use super::FemError;
use super::element::{beam_mass, beam_stiffness};
use super::mesh::{Dof, Mesh};
use super::sparse::{SymMatrix, Triplets, combine};
use crate::model::Line;
use crate::statics::StaticState;

/// A dropper as the solvers see it: a tension-only spring between two DOFs.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DropperElement {
    /// Contact-wire vertical DOF (`None` if constrained).
    pub cw_dof: Option<usize>,
    /// Messenger vertical DOF (`None` if constrained).
    pub mw_dof: Option<usize>,
    /// Axial stiffness [N/m].
    pub stiffness_n_per_m: f64,
    /// Stiffness-proportional (Rayleigh β) damping of the dropper [N·s/m].
    pub damping_n_s_per_m: f64,
    /// Static tension \[N\].
    pub tension_n: f64,
    /// Station of the dropper.
    pub station: usize,
}

impl DropperElement {
    /// Elongation from the static state, e = u_mw − u_cw \[m\].
    pub fn elongation_m(&self, u: &[f64]) -> f64 {
        let mw = self.mw_dof.map_or(0.0, |i| u[i]);
        let cw = self.cw_dof.map_or(0.0, |i| u[i]);
        mw - cw
    }

    /// Tension for displacements `u` if it could push (linear) \[N\].
    pub fn linear_tension_n(&self, u: &[f64]) -> f64 {
        self.tension_n + self.stiffness_n_per_m * self.elongation_m(u)
    }
}

/// The assembled structure.
#[derive(Debug, Clone)]
pub struct Structure {
    /// The mesh.
    pub mesh: Mesh,
    /// Stiffness with every dropper taut [N/m].
    pub stiffness: SymMatrix,
    /// Mass \[kg\].
    pub mass: SymMatrix,
    /// Damping: Rayleigh αM + βK plus the discrete dampers [N·s/m].
    pub damping: SymMatrix,
    /// Droppers.
    pub droppers: Vec<DropperElement>,
    /// Contact-wire height in the static state at each station \[m\].
    pub cw_height_m: Vec<f64>,
    /// Contact-wire slope in the static state at each station (for the static contact height
    /// between stations) [-].
    pub cw_slope: Vec<f64>,
}

impl Structure {
    /// Assembles the structure of `line` on `mesh` about `state`.
    pub fn assemble(line: &Line, mesh: &Mesh, state: &StaticState) -> Result<Structure, FemError> {
        let n = mesh.dof_count;
        let mut k = Triplets::new(n);
        let mut m = Triplets::new(n);
        let mut c_discrete = Triplets::new(n);
        for e in 0..mesh.station_count() - 1 {
            let h = mesh.element_length_m(e);
            for (wire, contact) in [(&line.contact, true), (&line.messenger, false)] {
                let dofs = mesh.element_dofs(e, contact);
                k.add_element(
                    &dofs,
                    &beam_stiffness(h, wire.tension_n, wire.bending_stiffness_n_m2),
                );
                m.add_element(&dofs, &beam_mass(h, wire.line_density_kg_per_m));
            }
        }
        let mut droppers = Vec::with_capacity(state.droppers.len());
        for d in &state.droppers {
            let cw = mesh.dof(d.station, Dof::ContactW);
            let mw = mesh.dof(d.station, Dof::MessengerW);
            k.add_spring(cw, mw, d.stiffness_n_per_m);
            let half = 0.5 * d.mass_kg;
            if let Some(i) = cw {
                m.add(i, i, line.clamp_mass_contact_kg + half);
            }
            if let Some(i) = mw {
                m.add(i, i, line.clamp_mass_messenger_kg + half);
            }
            droppers.push(DropperElement {
                cw_dof: cw,
                mw_dof: mw,
                stiffness_n_per_m: d.stiffness_n_per_m,
                damping_n_s_per_m: line.rayleigh_beta_s * d.stiffness_n_per_m,
                tension_n: d.tension_n,
                station: d.station,
            });
        }
        for &s in &mesh.support_stations {
            let cw = mesh.dof(s, Dof::ContactW);
            let mw = mesh.dof(s, Dof::MessengerW);
            k.add_spring(cw, None, line.steady_arm.vertical_stiffness_n_per_m);
            c_discrete.add_spring(cw, None, line.steady_arm.vertical_damping_n_s_per_m);
            if let Some(i) = cw {
                m.add(i, i, line.steady_arm.tip_mass_kg());
            }
            k.add_spring(mw, None, line.messenger_support.stiffness_n_per_m);
            c_discrete.add_spring(mw, None, line.messenger_support.damping_n_s_per_m);
        }
        let stiffness = k.to_matrix()?;
        let mass = m.to_matrix()?;
        let rayleigh = combine(
            line.rayleigh_alpha_per_s,
            &mass,
            line.rayleigh_beta_s,
            &stiffness,
        )?;
        let damping = combine(1.0, &rayleigh, 1.0, &c_discrete.to_matrix()?)?;
        // Static slopes of the contact wire: the shape is smooth, use central differences.
        let x = &mesh.x_m;
        let y = &state.cw_height_m;
        let ns = x.len();
        let cw_slope = (0..ns)
            .map(|i| {
                let (a, b) = if i == 0 {
                    (0, 1)
                } else if i == ns - 1 {
                    (ns - 2, ns - 1)
                } else {
                    (i - 1, i + 1)
                };
                (y[b] - y[a]) / (x[b] - x[a])
            })
            .collect();
        Ok(Structure {
            mesh: mesh.clone(),
            stiffness,
            mass,
            damping,
            droppers,
            cw_height_m: state.cw_height_m.clone(),
            cw_slope,
        })
    }

    /// Number of DOFs.
    pub fn dof_count(&self) -> usize {
        self.mesh.dof_count
    }

    /// Contact-wire interpolation at `x_m`: the four element DOFs and their Hermite weights, so
    /// that the CW displacement there is `Σ wᵢ·u[dofᵢ]` and a point force F distributes as wᵢ·F.
    pub fn contact_weights(&self, x_m: f64) -> ([Option<usize>; 4], [f64; 4]) {
        let (e, xi) = self.mesh.locate(x_m);
        let h = self.mesh.element_length_m(e);
        (
            self.mesh.element_dofs(e, true),
            super::element::hermite(h, xi),
        )
    }

    /// Static contact-wire height at `x_m` (Hermite interpolation of the static shape) \[m\].
    pub fn static_cw_height_m(&self, x_m: f64) -> f64 {
        let (e, xi) = self.mesh.locate(x_m);
        let h = self.mesh.element_length_m(e);
        let n = super::element::hermite(h, xi);
        n[0] * self.cw_height_m[e]
            + n[1] * self.cw_slope[e]
            + n[2] * self.cw_height_m[e + 1]
            + n[3] * self.cw_slope[e + 1]
    }

    /// Contact-wire displacement at `x_m` for displacements `u` \[m\].
    pub fn cw_displacement_m(&self, u: &[f64], x_m: f64) -> f64 {
        let (dofs, w) = self.contact_weights(x_m);
        dofs.iter()
            .zip(&w)
            .map(|(d, w)| d.map_or(0.0, |i| w * u[i]))
            .sum()
    }
}
