//! Time stepping of the full nonlinear FEM with moving pantographs.
//!
//! Each step solves, with the Newmark rule, the linear catenary (all droppers taut, effective
//! stiffness K̂ = K + a0·M + a1·C factorised once) coupled to the pantographs through two
//! kinds of scalar interface forces: the penalty contact force of each pantograph in contact,
//! acting through the Hermite shape functions of the element under the head, and, for each
//! slack dropper, the correction that cancels the force the linear model would give it. With
//! u = ū + Σ zⱼ sⱼ (ū the solution without interface forces, zⱼ = K̂⁻¹ vⱼ) the interface forces
//! solve a small dense system; the set of active contacts and slack droppers is iterated to a
//! fixed point within the step (the iterations are reported).

use super::columns::{ColumnCache, ColumnWork, LocalColumn, influence_column};
use super::newmark::Newmark;
use crate::fem::band_product::BandPair;
use crate::fem::banded::BandMatrix;
use crate::fem::partitioned::PartitionedCholesky;
use crate::fem::sparse::combine;
use crate::fem::{FemError, Structure};
use crate::model::Pantograph;
use crate::pantograph::{
    ChainDynamics, ChainState, ControlSummary, ForceController, PantographError,
};
use crate::statics::solve_static;
use nalgebra::{DMatrix, DVector};
use std::collections::HashMap;

/// Active-set passes that flip every violated constraint at once before switching to single
/// flips.
const BLOCK_PIVOT_PASSES: usize = 6;

/// Errors of a dynamic simulation.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SimulationError {
    /// FEM assembly, factorisation or static solve.
    #[error(transparent)]
    Fem(#[from] FemError),
    /// A pantograph could not be prepared.
    #[error(transparent)]
    Pantograph(#[from] PantographError),
    /// The active set did not settle within the step.
    #[error(
        "step {step} (t = {time_s:.4} s): contact/dropper active set did not settle in {iterations} iterations"
    )]
    ActiveSet {
        /// Step index.
        step: usize,
        /// Time \[s\].
        time_s: f64,
        /// Iterations made.
        iterations: usize,
    },
    /// The interface system was singular.
    #[error("step {step}: singular interface system")]
    Singular {
        /// Step index.
        step: usize,
    },
    /// A pantograph left the modelled line.
    #[error("pantograph {index} at x = {x_m:.1} m left the line (0 … {length_m:.1} m)")]
    OffLine {
        /// Pantograph index.
        index: usize,
        /// Position \[m\].
        x_m: f64,
        /// Line length \[m\].
        length_m: f64,
    },
    /// The state became non-finite.
    #[error("non-finite state at step {step}")]
    NonFinite {
        /// Step index.
        step: usize,
    },
}

/// Settings of a simulation.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct SimulationSettings {
    /// Train speed [m/s].
    pub speed_mps: f64,
    /// Integrator (and its time step).
    pub newmark: Newmark,
    /// Maximum active-set iterations per step.
    pub max_iterations: usize,
}

/// A constant vertical force moving along the contact wire at the train speed (the wave
/// analysis of the double-pantograph method, and analytic tests).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MovingForce {
    /// Upward force \[N\].
    pub force_n: f64,
    /// Position at t = 0 \[m\].
    pub start_x_m: f64,
}

/// One pantograph on the line.
#[derive(Debug, Clone)]
pub struct PantographPlacement {
    /// Its model.
    pub model: Pantograph,
    /// Contact-point position at t = 0 \[m\].
    pub start_x_m: f64,
}

struct Slot {
    dynamics: ChainDynamics,
    state: ChainState,
    start_x_m: f64,
    /// Absolute head height in the static pose \[m\].
    head_static_height_m: f64,
    force_n: f64,
    in_contact: bool,
    /// K̂⁻¹ Nᵀ: the displacement per unit contact force (local window).
    z: LocalColumn,
    dofs: [Option<usize>; 4],
    weights: [f64; 4],
    static_cw_m: f64,
    head_free_m: f64,
    /// The active pantograph's controller (`None`: passive).
    control: Option<ForceController>,
}

/// Counters of a run.
#[derive(Debug, Clone, Copy, Default, PartialEq, serde::Serialize)]
pub struct SimulationCounters {
    /// Steps taken.
    pub steps: usize,
    /// Total active-set iterations.
    pub iterations: usize,
    /// Largest number of iterations in one step.
    pub max_iterations_in_step: usize,
    /// Linear solves with K̂ (one per step plus the influence columns).
    pub solves: usize,
    /// Steps during which at least one pantograph had lost contact.
    pub contact_loss_steps: usize,
    /// Largest number of slack droppers at one time.
    pub max_slack_droppers: usize,
}

/// A running simulation.
pub struct Simulation<'a> {
    structure: &'a Structure,
    settings: SimulationSettings,
    /// K̂'s factor, solved by chunks side by side.
    khat: PartitionedCholesky,
    /// K̂ itself, for the windowed influence columns.
    khat_band: BandMatrix,
    /// M and C by diagonals, for the right-hand side M·w + C·h.
    mass_damping: BandPair,
    /// Displacements u and velocities v of the catenary; the acceleration is not stored: it
    /// enters only through w and h.
    u: Vec<f64>,
    v: Vec<f64>,
    /// The step's solution ū (the next u; the two buffers are swapped at the end of the step).
    u_bar: Vec<f64>,
    /// h = a1 u + a4 v + a5 a of the current state.
    h: Vec<f64>,
    /// w = a0 u + a2 v + a3 a of the current state.
    work: Vec<f64>,
    slots: Vec<Slot>,
    slack: Vec<bool>,
    columns: ColumnCache,
    dropper_columns: HashMap<usize, LocalColumn>,
    column_work: ColumnWork,
    time_s: f64,
    counters: SimulationCounters,
    line_length_m: f64,
    forces: Vec<MovingForce>,
}

impl<'a> Simulation<'a> {
    /// Starts a simulation from the static equilibrium of the catenary with every pantograph
    /// pressing with its static contact force at its start position.
    pub fn new(
        structure: &'a Structure,
        pantographs: &[PantographPlacement],
        settings: SimulationSettings,
    ) -> Result<Self, SimulationError> {
        Self::with_forces(structure, pantographs, &[], settings)
    }

    /// As [`Simulation::new`], with constant moving forces besides the pantographs; the start
    /// is the static equilibrium under all of them.
    pub fn with_forces(
        structure: &'a Structure,
        pantographs: &[PantographPlacement],
        forces: &[MovingForce],
        settings: SimulationSettings,
    ) -> Result<Self, SimulationError> {
        let nm = settings.newmark;
        let n = structure.dof_count();
        let line_length_m = *structure.mesh.x_m.last().unwrap_or(&0.0);
        let khat_m = combine(1.0, &structure.stiffness, nm.a0, &structure.mass)?;
        let khat_m = combine(1.0, &khat_m, nm.a1, &structure.damping)?;
        let khat_band = BandMatrix::from_sparse(&khat_m);
        let khat = PartitionedCholesky::from_band(&khat_band)?;

        let mut slots = Vec::new();
        let mut f = vec![0.0; n];
        for (i, p) in pantographs.iter().enumerate() {
            if !(0.0..=line_length_m).contains(&p.start_x_m) {
                return Err(SimulationError::OffLine {
                    index: i,
                    x_m: p.start_x_m,
                    length_m: line_length_m,
                });
            }
            let dynamics = ChainDynamics::new(&p.model, settings.speed_mps, &nm)?;
            let (dofs, w) = structure.contact_weights(p.start_x_m);
            for (d, wk) in dofs.iter().zip(&w) {
                if let Some(d) = d {
                    f[*d] += wk * dynamics.static_force_n;
                }
            }
            let ndof = dynamics.dof_count();
            let control = p
                .model
                .control
                .map(|c| ForceController::new(&c, dynamics.static_force_n, nm.dt_s));
            slots.push(Slot {
                state: ChainState::at_rest(ndof),
                dynamics,
                start_x_m: p.start_x_m,
                head_static_height_m: 0.0,
                force_n: 0.0,
                in_contact: true,
                z: LocalColumn::default(),
                dofs,
                weights: w,
                static_cw_m: 0.0,
                head_free_m: 0.0,
                control,
            });
        }
        for (i, mf) in forces.iter().enumerate() {
            if !(0.0..=line_length_m).contains(&mf.start_x_m) {
                return Err(SimulationError::OffLine {
                    index: pantographs.len() + i,
                    x_m: mf.start_x_m,
                    length_m: line_length_m,
                });
            }
            let (dofs, w) = structure.contact_weights(mf.start_x_m);
            for (d, wk) in dofs.iter().zip(&w) {
                if let Some(d) = d {
                    f[*d] += wk * mf.force_n;
                }
            }
        }
        let st = solve_static(structure, &f)?;
        let mut slack = vec![false; structure.droppers.len()];
        for &d in &st.slack {
            slack[d] = true;
        }
        for s in &mut slots {
            let cw = structure.static_cw_height_m(s.start_x_m)
                + structure.cw_displacement_m(&st.u, s.start_x_m);
            s.head_static_height_m =
                cw + s.dynamics.static_force_n / s.dynamics.contact_stiffness_n_per_m;
            s.force_n = s.dynamics.static_force_n;
        }
        let mass_damping = BandPair::new(
            &BandMatrix::from_sparse(&structure.mass),
            &BandMatrix::from_sparse(&structure.damping),
        );
        let mut sim = Self {
            structure,
            settings,
            khat,
            khat_band,
            mass_damping,
            u: st.u,
            v: vec![0.0; n],
            u_bar: vec![0.0; n],
            h: vec![0.0; n],
            work: vec![0.0; n],
            slots,
            slack,
            columns: ColumnCache::new(),
            dropper_columns: HashMap::new(),
            column_work: ColumnWork::default(),
            time_s: 0.0,
            counters: SimulationCounters::default(),
            line_length_m,
            forces: forces.to_vec(),
        };
        sim.prepare_rhs();
        Ok(sim)
    }

    /// The Newmark combinations of the state for the next step's right-hand side:
    /// w = a0 u + a2 v + a3 a (`work`) and h = a1 u + a4 v + a5 a (`h`), for a state set from
    /// outside, which starts with a = 0 (the step forms them in its state update).
    fn prepare_rhs(&mut self) {
        let nm = self.settings.newmark;
        let states = self.u.iter().zip(&self.v);
        for ((w, h), (u, v)) in self.work.iter_mut().zip(self.h.iter_mut()).zip(states) {
            *w = nm.a0 * u + nm.a2 * v;
            *h = nm.a1 * u + nm.a4 * v;
        }
    }

    /// Time \[s\].
    pub fn time_s(&self) -> f64 {
        self.time_s
    }

    /// Settings.
    pub fn settings(&self) -> &SimulationSettings {
        &self.settings
    }

    /// Counters so far.
    pub fn counters(&self) -> SimulationCounters {
        let mut c = self.counters;
        c.solves += self.columns.solves;
        c
    }

    /// Displacements of the catenary from its gravity static state \[m\].
    pub fn displacement(&self) -> &[f64] {
        &self.u
    }

    /// Velocities of the catenary [m/s].
    pub fn velocity(&self) -> &[f64] {
        &self.v
    }

    /// Number of pantographs.
    pub fn pantograph_count(&self) -> usize {
        self.slots.len()
    }

    /// Position of moving force `i` \[m\].
    pub fn force_x_m(&self, i: usize) -> f64 {
        self.forces[i].start_x_m + self.settings.speed_mps * self.time_s
    }

    /// Total energy of the catenary's linear part, ½vᵀMv + ½uᵀKu \[J\] (exact for taut droppers).
    pub fn linear_energy_j(&self) -> f64 {
        let n = self.u.len();
        let mut mv = vec![0.0; n];
        let mut ku = vec![0.0; n];
        crate::fem::sparse::matvec_into(&self.structure.mass, &self.v, &mut mv, 0.0, 1.0);
        crate::fem::sparse::matvec_into(&self.structure.stiffness, &self.u, &mut ku, 0.0, 1.0);
        0.5 * (mv.iter().zip(&self.v).map(|(a, b)| a * b).sum::<f64>()
            + ku.iter().zip(&self.u).map(|(a, b)| a * b).sum::<f64>())
    }

    /// Sets the catenary state (tests and restarts); the acceleration starts at zero.
    pub fn set_state(&mut self, u: &[f64], v: &[f64]) {
        self.u.copy_from_slice(u);
        self.v.copy_from_slice(v);
        self.prepare_rhs();
    }

    /// Contact-point position of pantograph `i` \[m\].
    pub fn pantograph_x_m(&self, i: usize) -> f64 {
        self.slots[i].start_x_m + self.settings.speed_mps * self.time_s
    }

    /// Contact force of pantograph `i` \[N\].
    pub fn contact_force_n(&self, i: usize) -> f64 {
        self.slots[i].force_n
    }

    /// Actuator force of active pantograph `i` during the last step, upwards \[N\]
    /// (`None`: a passive pantograph).
    pub fn control_force_n(&self, i: usize) -> Option<f64> {
        self.slots[i]
            .control
            .as_ref()
            .map(ForceController::applied_n)
    }

    /// What the controller of active pantograph `i` did so far (`None`: passive).
    pub fn control_summary(&self, i: usize) -> Option<ControlSummary> {
        self.slots[i].control.as_ref().map(ForceController::summary)
    }

    /// Head height of pantograph `i` above the static contact-wire height at its start \[m\]
    /// (its displacement from the static pose).
    pub fn head_displacement_m(&self, i: usize) -> f64 {
        self.slots[i].state.q[0]
    }

    /// Absolute head height of pantograph `i` \[m\].
    pub fn head_height_m(&self, i: usize) -> f64 {
        self.slots[i].head_static_height_m + self.slots[i].state.q[0]
    }

    /// Dropper forces now (0 when slack) \[N\].
    pub fn dropper_forces_into(&self, out: &mut [f64]) {
        for ((o, d), s) in out
            .iter_mut()
            .zip(&self.structure.droppers)
            .zip(&self.slack)
        {
            *o = if *s {
                0.0
            } else {
                let ev = d.mw_dof.map_or(0.0, |i| self.v[i]) - d.cw_dof.map_or(0.0, |i| self.v[i]);
                (d.linear_tension_n(&self.u) + d.damping_n_s_per_m * ev).max(0.0)
            };
        }
    }

    /// Number of slack droppers now.
    pub fn slack_count(&self) -> usize {
        self.slack.iter().filter(|s| **s).count()
    }

    /// Advances one time step. Returns the active-set iterations it took.
    pub fn step(&mut self) -> Result<usize, SimulationError> {
        let nm = self.settings.newmark;
        let step_index = self.counters.steps;
        let t_new = self.time_s + nm.dt_s;

        // r = M w + C h with w = a0 u + a2 v + a3 a, h = a1 u + a4 v + a5 a (computed by the
        // previous step's state update, or `prepare_rhs`).
        self.mass_damping
            .product_into(&self.work, &self.h, &mut self.u_bar);
        for (i, mf) in self.forces.iter().enumerate() {
            let x = mf.start_x_m + self.settings.speed_mps * t_new;
            if !(0.0..=self.line_length_m).contains(&x) {
                return Err(SimulationError::OffLine {
                    index: self.slots.len() + i,
                    x_m: x,
                    length_m: self.line_length_m,
                });
            }
            let (dofs, w) = self.structure.contact_weights(x);
            for (d, wk) in dofs.iter().zip(&w) {
                if let Some(d) = d {
                    self.u_bar[*d] += wk * mf.force_n;
                }
            }
        }
        self.khat.solve_in_place(&mut self.u_bar);

        // Pantograph predictions and contact geometry at the new position.
        let mut min_x = f64::INFINITY;
        for (i, s) in self.slots.iter_mut().enumerate() {
            let x = s.start_x_m + self.settings.speed_mps * t_new;
            if !(0.0..=self.line_length_m).contains(&x) {
                return Err(SimulationError::OffLine {
                    index: i,
                    x_m: x,
                    length_m: self.line_length_m,
                });
            }
            min_x = min_x.min(x);
            s.state.predict(&s.dynamics, &nm);
            if let Some(c) = &mut s.control {
                s.state.add_force(&s.dynamics, c.acts_on(), c.apply());
            }
            s.head_free_m = s.state.head_prediction_m()
                + s.dynamics.head_flexibility() * s.dynamics.static_force_n;
            let (dofs, w) = self.structure.contact_weights(x);
            s.dofs = dofs;
            s.weights = w;
            s.static_cw_m = self.structure.static_cw_height_m(x);
            for d in dofs.iter().flatten() {
                self.columns.ensure(&self.khat_band, *d, x);
            }
            let terms: Vec<(f64, &LocalColumn)> = dofs
                .iter()
                .zip(&w)
                .filter_map(|(d, wk)| d.and_then(|d| self.columns.get(d)).map(|c| (*wk, c)))
                .collect();
            s.z.set_combination(&terms);
        }
        self.columns.evict_before(min_x - 1.0);

        // Active-set iteration. The candidate displacement is u = ū + Σ s_j z_j; it is only
        // evaluated where the constraints are checked, and formed once the set has settled.
        let mut iterations = 0;
        let mut contacts: Vec<usize> = Vec::new();
        let mut slack: Vec<usize> = Vec::new();
        let mut s_vals;
        let mut gaps = vec![0.0; self.slots.len()];
        let mut taut_tension = vec![0.0; self.structure.droppers.len()];
        loop {
            iterations += 1;
            if iterations > self.settings.max_iterations {
                return Err(SimulationError::ActiveSet {
                    step: step_index,
                    time_s: t_new,
                    iterations: iterations - 1,
                });
            }
            contacts.clear();
            contacts.extend((0..self.slots.len()).filter(|&p| self.slots[p].in_contact));
            slack.clear();
            slack.extend((0..self.slack.len()).filter(|&d| self.slack[d]));
            for &d in &slack {
                self.ensure_dropper_column(d);
            }
            let zs: Vec<&LocalColumn> = contacts
                .iter()
                .map(|&p| &self.slots[p].z)
                .chain(slack.iter().map(|d| &self.dropper_columns[d]))
                .collect();
            let m = zs.len();
            s_vals = DVector::<f64>::zeros(m);
            if m > 0 {
                let mut amat = DMatrix::<f64>::zeros(m, m);
                let mut rhs = DVector::<f64>::zeros(m);
                for (row, &p) in contacts.iter().enumerate() {
                    let s = &self.slots[p];
                    let kc = s.dynamics.contact_stiffness_n_per_m;
                    amat[(row, row)] += 1.0 + kc * s.dynamics.head_flexibility();
                    for (j, z) in zs.iter().enumerate() {
                        amat[(row, j)] += kc * contact_dot(&s.dofs, &s.weights, |i| z.at(i));
                    }
                    rhs[row] = kc
                        * (s.head_static_height_m + s.head_free_m
                            - s.static_cw_m
                            - contact_dot(&s.dofs, &s.weights, |i| self.u_bar[i]));
                }
                for (k, &d) in slack.iter().enumerate() {
                    let row = contacts.len() + k;
                    let e = &self.structure.droppers[d];
                    let khat_d = e.stiffness_n_per_m + e.damping_n_s_per_m * nm.a1;
                    amat[(row, row)] += 1.0;
                    for (j, z) in zs.iter().enumerate() {
                        amat[(row, j)] -= khat_d * dropper_dot(e.cw_dof, e.mw_dof, |i| z.at(i));
                    }
                    rhs[row] = -e.tension_n
                        - e.damping_n_s_per_m * dropper_dot(e.cw_dof, e.mw_dof, |i| self.h[i])
                        + khat_d * dropper_dot(e.cw_dof, e.mw_dof, |i| self.u_bar[i]);
                }
                s_vals = amat
                    .lu()
                    .solve(&rhs)
                    .ok_or(SimulationError::Singular { step: step_index })?;
            }
            // The candidate displacement at DOF i.
            let u_at = |i: usize| -> f64 {
                self.u_bar[i]
                    + zs.iter()
                        .zip(s_vals.iter())
                        .map(|(z, s)| s * z.at(i))
                        .sum::<f64>()
            };
            for (p, s) in self.slots.iter().enumerate() {
                gaps[p] = s.head_static_height_m + s.head_free_m
                    - s.static_cw_m
                    - contact_dot(&s.dofs, &s.weights, u_at);
            }
            for (d, e) in self.structure.droppers.iter().enumerate() {
                // The force a taut dropper would carry, elastic plus damping, with the velocity
                // that the candidate displacement implies: slack where it would push.
                let khat_d = e.stiffness_n_per_m + e.damping_n_s_per_m * nm.a1;
                taut_tension[d] = e.tension_n - khat_d * dropper_dot(e.cw_dof, e.mw_dof, u_at)
                    + e.damping_n_s_per_m * dropper_dot(e.cw_dof, e.mw_dof, |i| self.h[i]);
            }
            drop(zs);
            // Check the active set. Block pivoting (every violated constraint flips) for the
            // first passes; then one flip per pass, the first violated constraint in a fixed
            // order (Murty's least-index rule), which cannot cycle.
            for (j, &p) in contacts.iter().enumerate() {
                self.slots[p].force_n = s_vals[j];
            }
            let single = iterations > BLOCK_PIVOT_PASSES;
            let mut changed = false;
            for (s, gap) in self.slots.iter_mut().zip(&gaps) {
                if single && changed {
                    break;
                }
                if s.in_contact {
                    if s.force_n < 0.0 {
                        s.in_contact = false;
                        changed = true;
                    }
                } else {
                    s.force_n = 0.0;
                    if *gap > 0.0 {
                        s.in_contact = true;
                        changed = true;
                    }
                }
            }
            for (d, t) in taut_tension.iter().enumerate() {
                if single && changed {
                    break;
                }
                let want_slack = *t < 0.0;
                if want_slack != self.slack[d] {
                    self.slack[d] = want_slack;
                    changed = true;
                }
            }
            if !changed {
                break;
            }
        }
        // u = ū + Σ z_j s_j with the settled set (formed in place in ū).
        for (j, &p) in contacts.iter().enumerate() {
            self.slots[p].z.axpy_into(s_vals[j], &mut self.u_bar);
        }
        for (k, d) in slack.iter().enumerate() {
            self.dropper_columns[d].axpy_into(s_vals[contacts.len() + k], &mut self.u_bar);
        }

        // Update the catenary state; `non_finite` collects (exponent all ones = inf or NaN) with
        // an integer OR, which vectorises, unlike a floating-point reduction.
        const EXPONENT: u64 = 0x7ff0_0000_0000_0000;
        let mut non_finite = false;
        // With w and h of this step, the Newmark updates are a_{n+1} = a0 (u_{n+1} − u_n) −
        // a2 v_n − a3 a_n = a0 u_{n+1} − w_n and v_{n+1} = a1 u_{n+1} − h_n: the old u and a are
        // not needed (a is not stored), and the new u is ū itself (swapped in below). The next
        // step's w and h are formed in the same pass.
        let next = self.work.iter_mut().zip(self.h.iter_mut());
        for ((v, &un), (w, h)) in self.v.iter_mut().zip(&self.u_bar).zip(next) {
            let an = nm.a0 * un - *w;
            let vn = nm.a1 * un - *h;
            *w = nm.a0 * un + nm.a2 * vn + nm.a3 * an;
            *h = nm.a1 * un + nm.a4 * vn + nm.a5 * an;
            *v = vn;
            non_finite |= un.to_bits() & EXPONENT == EXPONENT;
        }
        std::mem::swap(&mut self.u, &mut self.u_bar);
        let mut lost = false;
        for s in self.slots.iter_mut() {
            if !s.in_contact {
                s.force_n = 0.0;
                lost = true;
            }
            let f = s.force_n;
            s.state.finish(&s.dynamics, &nm, f);
            if let Some(c) = &mut s.control {
                c.observe(f);
            }
        }
        if non_finite {
            return Err(SimulationError::NonFinite { step: step_index });
        }
        self.time_s = t_new;
        self.counters.steps += 1;
        self.counters.solves += 1;
        self.counters.iterations += iterations;
        self.counters.max_iterations_in_step = self.counters.max_iterations_in_step.max(iterations);
        if lost {
            self.counters.contact_loss_steps += 1;
        }
        self.counters.max_slack_droppers = self.counters.max_slack_droppers.max(self.slack_count());
        Ok(iterations)
    }

    fn ensure_dropper_column(&mut self, d: usize) {
        if self.dropper_columns.contains_key(&d) {
            return;
        }
        let e = &self.structure.droppers[d];
        let mut col = LocalColumn::default();
        influence_column(
            &self.khat_band,
            e.cw_dof,
            e.mw_dof,
            &mut self.column_work,
            &mut col,
        );
        self.counters.solves += 1;
        self.dropper_columns.insert(d, col);
    }
}

/// Nᵀ z at the contact point, with z given entry-wise.
#[inline]
fn contact_dot(dofs: &[Option<usize>; 4], w: &[f64; 4], z: impl Fn(usize) -> f64) -> f64 {
    dofs.iter()
        .zip(w)
        .map(|(d, w)| d.map_or(0.0, |i| w * z(i)))
        .sum()
}

/// b_dᵀ z with b_d = e_cw − e_mw, z given entry-wise.
#[inline]
fn dropper_dot(cw: Option<usize>, mw: Option<usize>, z: impl Fn(usize) -> f64) -> f64 {
    cw.map_or(0.0, &z) - mw.map_or(0.0, &z)
}
