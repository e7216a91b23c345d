//! Pantograph dynamics: the lumped-mass chain in Newmark form, and its static pose.
//!
//! Coordinates are displacements of each mass from its static pose at the start of a run, so
//! the chain equations are M q̈ + C q̇ + K q = −e_head·(f_c − f_c0), where f_c0 is the static
//! contact force (the sum of uplift and aerodynamic forces at the run's speed).

pub mod control;

pub use control::{ControlSummary, ForceController};

use crate::dynamics::newmark::Newmark;
use crate::model::Pantograph;
use nalgebra::{DMatrix, DVector};

/// A pantograph prepared for time stepping at a fixed speed and time step.
#[derive(Debug, Clone)]
pub struct ChainDynamics {
    /// Mass matrix (diagonal).
    pub mass: DMatrix<f64>,
    /// Stiffness matrix.
    pub stiffness: DMatrix<f64>,
    /// Damping matrix.
    pub damping: DMatrix<f64>,
    /// Inverse of the Newmark effective stiffness K + a0 M + a1 C.
    pub khat_inv: DMatrix<f64>,
    /// Static contact force at this speed \[N\].
    pub static_force_n: f64,
    /// Penalty contact stiffness [N/m].
    pub contact_stiffness_n_per_m: f64,
}

/// Errors preparing a pantograph.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum PantographError {
    /// The chain has no stiffness to the roof: its static pose is undefined.
    #[error(
        "pantograph `{0}`: the chain is not held (the lowest mass needs a spring to the roof > 0)"
    )]
    Unsupported(String),
}

impl ChainDynamics {
    /// Prepares `p` for speed `speed_mps` and integrator `nm`.
    pub fn new(p: &Pantograph, speed_mps: f64, nm: &Newmark) -> Result<Self, PantographError> {
        let n = p.dof_count();
        let mass = DMatrix::from_diagonal(&DVector::from_iterator(
            n,
            p.masses.iter().map(|m| m.mass_kg),
        ));
        let stiffness = DMatrix::from_row_slice(n, n, &p.stiffness_matrix());
        let damping = DMatrix::from_row_slice(n, n, &p.damping_matrix());
        if stiffness.clone().cholesky().is_none() {
            return Err(PantographError::Unsupported(p.name.clone()));
        }
        let khat = &stiffness + &mass * nm.a0 + &damping * nm.a1;
        let khat_inv = khat
            .try_inverse()
            .ok_or_else(|| PantographError::Unsupported(p.name.clone()))?;
        Ok(Self {
            mass,
            stiffness,
            damping,
            khat_inv,
            static_force_n: p.mean_contact_force_n(speed_mps),
            contact_stiffness_n_per_m: p.contact_stiffness_n_per_m,
        })
    }

    /// Number of DOFs.
    pub fn dof_count(&self) -> usize {
        self.mass.nrows()
    }

    /// Head flexibility of the effective system, (K̂⁻¹)₀₀ [m/N].
    pub fn head_flexibility(&self) -> f64 {
        self.khat_inv[(0, 0)]
    }
}

/// Per-run state of one pantograph: displacements from the static pose and their rates.
#[derive(Debug, Clone)]
pub struct ChainState {
    /// Displacements \[m\].
    pub q: DVector<f64>,
    /// Velocities [m/s].
    pub v: DVector<f64>,
    /// Accelerations [m/s²].
    pub a: DVector<f64>,
    /// Prediction q̄ = K̂⁻¹·r for the current step: the displacements if the contact force
    /// stayed at its static value (scratch).
    pub q_bar: DVector<f64>,
}

impl ChainState {
    /// At rest in the static pose.
    pub fn at_rest(n: usize) -> Self {
        Self {
            q: DVector::zeros(n),
            v: DVector::zeros(n),
            a: DVector::zeros(n),
            q_bar: DVector::zeros(n),
        }
    }

    /// Computes q̄ for the next step (the head displacement if the contact force stayed at its
    /// static value).
    pub fn predict(&mut self, d: &ChainDynamics, nm: &Newmark) {
        let r = &d.mass * (&self.q * nm.a0 + &self.v * nm.a2 + &self.a * nm.a3)
            + &d.damping * (&self.q * nm.a1 + &self.v * nm.a4 + &self.a * nm.a5);
        self.q_bar = &d.khat_inv * r;
    }

    /// Adds an upward force `force_n` on mass `mass` during the step being predicted (after
    /// [`Self::predict`]): q̄ += K̂⁻¹ e_mass · force. Forces are relative to the static pose,
    /// as the contact force's f − f0.
    pub fn add_force(&mut self, d: &ChainDynamics, mass: usize, force_n: f64) {
        self.q_bar.axpy(force_n, &d.khat_inv.column(mass), 1.0);
    }

    /// Completes the step with contact force `f_n` (q = q̄ − K̂⁻¹ e_head (f − f0)).
    pub fn finish(&mut self, d: &ChainDynamics, nm: &Newmark, f_n: f64) {
        let df = f_n - d.static_force_n;
        let q_new = &self.q_bar - d.khat_inv.column(0) * df;
        let a_new = (&q_new - &self.q) * nm.a0 - &self.v * nm.a2 - &self.a * nm.a3;
        let v_new = &self.v + (&self.a * (1.0 - nm.gamma) + &a_new * nm.gamma) * nm.dt_s;
        self.q = q_new;
        self.v = v_new;
        self.a = a_new;
    }

    /// Head displacement predicted with the static contact force \[m\].
    pub fn head_prediction_m(&self) -> f64 {
        self.q_bar[0]
    }
}
