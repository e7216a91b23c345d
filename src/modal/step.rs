//! The allocation-free time step of the reduced modal model with moving pantographs.
//!
//! Per mode `[q, q̇]ₙ₊₁ = A [q, q̇]ₙ + b₀ pₙ + b₁ pₙ₊₁` ([`super::discretise`]). The interface
//! forces at n+1 (penalty contact of each pantograph through the Hermite-interpolated mode
//! rows under its head, and for each slack dropper the correction that cancels the force the
//! taut linear model would give it) enter through b₁, so the CW displacement and the dropper
//! elongations at n+1 are affine in them: q = q̃ + b₁∘Σⱼ rⱼ fⱼ. The small dense system for the
//! active forces is solved in pre-allocated storage and the active set iterated exactly as in
//! [`crate::dynamics::Simulation::step`] (block pivots, then least-index single flips).
//!
//! Droppers are checked only within a window around each pantograph and moving force (two
//! spans behind, one ahead by default; plus those already slack): far from every pantograph
//! the catenary moves by the small waves it radiates, which cannot overcome the static dropper
//! tensions (hundreds of N against dropper forces changing by a few N there).
//! [`ModalStepper::slack_outside_window`] checks that claim on demand (offline runs call it
//! periodically; it is not part of the cycle).
//!
//! # Cost
//! The step is bound by the bytes of mode rows it reads, so it reads each as few times as it
//! can: the entries of the interface system are formed once per step, not once per
//! active-set iteration (dropper–dropper entries are constant and tabulated at set-up; those
//! with a contact row are sums of products per station, cached while the head is on the
//! station's elements (`step_entries.rs`); the free response, the contact rows and their
//! products are one pass, a block of modes at a time (`step_prepare.rs`)), and the
//! dropper checks, the one pass per iteration over every dropper in the windows, read the
//! dropper rows in single precision (widened exactly; the check only takes the sign of a
//! tension, and the rows' rounding, ≈ 6·10⁻⁸ relative, moves it by micronewtons). The forces
//! themselves are solved from double-precision rows.
//!
//! # Real-time
//! [`ModalStepper::step`] allocates nothing and its cost is independent of the line length
//! for a given number of modes: O(modes × (pantographs + droppers in the windows)).

use super::check::DropperChecks;
use super::discretise::{ModalScheme, mode_step};
use super::error::ModalError;
use super::kernels::{dot, dot_f32, sum_sq_diff};
use super::reduced::ReducedModel;
use super::residual::{BandIndex, InterfaceVector};
use crate::dynamics::{MovingForce, Newmark, SimulationError};
use crate::model::Pantograph;
use crate::pantograph::{ChainDynamics, ControlSummary, ForceController};

/// Settings of the modal stepper.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ModalSettings {
    /// Train speed [m/s].
    pub speed_mps: f64,
    /// Time step \[s\].
    pub dt_s: f64,
    /// Discretisation of the modes.
    pub scheme: ModalScheme,
    /// Newmark rule of the pantograph chains (same as the full model).
    pub chain_newmark: Newmark,
    /// Maximum active-set iterations per step.
    pub max_iterations: usize,
    /// Droppers checked behind each pantograph \[m\].
    pub window_behind_m: f64,
    /// Droppers checked ahead of each pantograph \[m\].
    pub window_ahead_m: f64,
    /// Largest number of slack droppers at once (sizes the interface system).
    pub max_slack_droppers: usize,
}

impl ModalSettings {
    /// Defaults for a run: exact discretisation, dropper windows of two spans behind and one
    /// span ahead of each pantograph (docs/validation.md, "Dropper windows"), at most 256 slack
    /// droppers at once (capped at the line's droppers).
    pub fn for_run(speed_mps: f64, dt_s: f64, span_m: f64, chain_newmark: Newmark) -> Self {
        Self {
            speed_mps,
            dt_s,
            scheme: ModalScheme::Exact,
            chain_newmark,
            max_iterations: 100,
            window_behind_m: WINDOW_BEHIND_SPANS * span_m,
            window_ahead_m: WINDOW_AHEAD_SPANS * span_m,
            max_slack_droppers: 256,
        }
    }
}

/// Default dropper window behind each pantograph \[spans\]: slack droppers were found up to
/// 1.6 spans behind (EN 50318 at 320 km/h); 1.25 spans already changed a run.
pub const WINDOW_BEHIND_SPANS: f64 = 2.0;

/// Default dropper window ahead of each pantograph \[spans\]: on the EN 50318 cases a quarter
/// span changed nothing; on Beijing–Tianjin at 350 km/h one span moves the statistics by at
/// most 3·10⁻⁵ relative to checking every dropper.
pub const WINDOW_AHEAD_SPANS: f64 = 1.0;

/// Counters of a modal run.
#[derive(Debug, Clone, Copy, Default, PartialEq, serde::Serialize)]
pub struct ModalCounters {
    /// Steps taken.
    pub steps: usize,
    /// Total active-set iterations.
    pub iterations: usize,
    /// Largest number of iterations in one step.
    pub max_iterations_in_step: usize,
    /// Steps during which at least one pantograph had lost contact.
    pub contact_loss_steps: usize,
    /// Largest number of slack droppers at one time.
    pub max_slack_droppers: usize,
    /// Largest number of droppers checked in one step.
    pub max_checked_droppers: usize,
    /// Dropper checks decided by the drift bound, without a dot ([`super::check`]).
    pub drift_checks: usize,
    /// Dropper checks decided by the single-precision dot.
    pub single_checks: usize,
    /// Dropper checks left to the exact dot (too close to the slack threshold).
    pub exact_checks: usize,
    /// Stations whose products with a slack dropper were computed for the entries with a
    /// contact row (the rest came from the cache, `step_entries.rs`).
    pub entry_stations: usize,
}

/// The contact wire at a pantograph's contact point after a step
/// ([`ModalStepper::contact_readout`]).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct ContactReadout {
    /// Static CW height there \[m\].
    pub static_height_m: f64,
    /// CW height: static shape, modes and residual flexibility \[m\].
    pub height_m: f64,
    /// The part of the height the kept modes carry (static shape plus modes) \[m\].
    pub modal_height_m: f64,
    /// Vertical CW velocity (modes) [m/s].
    pub velocity_mps: f64,
}

/// How a pantograph slot is coupled to the catenary.
///
/// The two external couplings are the two causalities of hardware-in-the-loop emulation: the
/// pantograph is on a test rig, and the stepper exchanges one quantity per step with it.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Coupling {
    /// A simulated lumped-mass pantograph with penalty contact (offline runs).
    #[default]
    Chain,
    /// Force in, displacement out: the contact force at n+1 is given
    /// ([`ModalStepper::set_force_input`]); the stepper returns the CW height at the point.
    Force,
    /// Displacement in, force out: the head displacement from its static pose at n+1 is given
    /// ([`ModalStepper::set_head_input`]); the penalty contact force with the CW is solved with
    /// the step and returned (loss of contact included).
    Head,
}

struct Slot {
    coupling: Coupling,
    /// External input: the force \[N\] (`Force`) or the head displacement \[m\] (`Head`).
    input: f64,
    dynamics: ChainDynamics,
    q: Vec<f64>,
    v: Vec<f64>,
    a: Vec<f64>,
    q_bar: Vec<f64>,
    r: Vec<f64>,
    start_x_m: f64,
    head_static_height_m: f64,
    force_n: f64,
    in_contact: bool,
    static_cw_m: f64,
    head_free_m: f64,
    /// Contact row at the current position (m).
    row: Vec<f64>,
    /// Element under the head and the shape functions' weights of the contact row.
    weights: (usize, [f64; 4]),
    /// Interface vector at the current position (residual flexibility).
    vec: InterfaceVector,
    /// An active pantograph's controller (`Chain` coupling only; `None`: passive).
    control: Option<ForceController>,
}

/// A running reduced-model simulation.
pub struct ModalStepper<'a> {
    model: &'a ReducedModel,
    settings: ModalSettings,
    a11: Vec<f64>,
    a12: Vec<f64>,
    a21: Vec<f64>,
    a22: Vec<f64>,
    b0q: Vec<f64>,
    b0v: Vec<f64>,
    b1q: Vec<f64>,
    b1v: Vec<f64>,
    q: Vec<f64>,
    v: Vec<f64>,
    q_pred: Vec<f64>,
    v_pred: Vec<f64>,
    /// Modal force at the start of the step.
    p_prev: Vec<f64>,
    /// Modal force of the moving forces at the end of the step.
    p_ext: Vec<f64>,
    /// Σ rⱼ fⱼ of the interface forces.
    g: Vec<f64>,
    /// q + (c/k)·q̇ for the fused dropper check.
    z: Vec<f64>,
    /// The same of the free response (fused dropper rows of the interface system).
    z_pred: Vec<f64>,
    /// b₁q + (c/k)·b₁v, when the droppers share one c/k (else empty).
    b1z: Vec<f64>,
    row_tmp: Vec<f64>,
    /// Accumulator lanes of the step's first pass ([`prepare::lane_count`]).
    lanes: Vec<prepare::Lanes>,
    /// The dropper checks (single-precision rows and the screens' memory).
    checks: DropperChecks,
    /// The dropper–dropper entries of the interface system, constant for a run: for dropper d
    /// the droppers `pair_lo[d]..pair_hi[d]` (within both windows' reach), values from
    /// `pair_off[d]`; other pairs are computed when needed ([`ModalStepper::dropper_pair`]).
    pair_lo: Vec<usize>,
    pair_hi: Vec<usize>,
    pair_off: Vec<usize>,
    pair_val: Vec<f64>,
    /// Per step: contact–contact entries r_p·(b₁q∘r_p') + R(p, p'), `pantographs²`, and the
    /// contact rows' r_p·q̃.
    cc: Vec<f64>,
    c_free: Vec<f64>,
    /// Per step, filled when first needed (stamped): contact row p × dropper column d
    /// (r_d·(b₁q∘r_p) + R(p, d)) and dropper row d × contact column p (the dropper's force
    /// per unit contact force), `pantographs × droppers`.
    cd: Vec<f64>,
    dc: Vec<f64>,
    cd_stamp: Vec<u64>,
    /// The products of the contact rows' stations with the dropper rows (`step_entries.rs`).
    entries: entries::EntryCache,
    /// Per step, filled when first needed (stamped): the dropper's force under the free
    /// response (k·r_d·z̃, or k·r_d·q̃ + c·r_d·ṽ).
    d_free: Vec<f64>,
    d_free_stamp: Vec<u64>,
    /// Active interface forces: index < pantographs = contact, else dropper + pantographs.
    active: Vec<usize>,
    /// Interface vectors of the active forces.
    active_vec: Vec<InterfaceVector>,
    /// The active forces' vectors by interface index, for the residual part of the checks.
    active_band: BandIndex,
    mat: Vec<f64>,
    rhs: Vec<f64>,
    slots: Vec<Slot>,
    slack: Vec<bool>,
    slack_list: Vec<usize>,
    checked: Vec<usize>,
    dropper_x_m: Vec<f64>,
    /// Interface vector of every dropper (for the residual flexibility), cached.
    dropper_vecs: Vec<InterfaceVector>,
    mark: Vec<u64>,
    stamp: u64,
    /// Common damping/stiffness ratio of the droppers, if they share one \[s\].
    dropper_ratio_s: Option<f64>,
    forces: Vec<MovingForce>,
    time_s: f64,
    /// Distance travelled by the train since the start \[m\].
    distance_m: f64,
    /// Exact free-response coefficients of each mode over the prediction horizon (empty until
    /// [`ModalStepper::set_prediction_horizon_s`]): q(t+τ) = a₁₁q + a₁₂q̇ + b·p.
    pred_a11: Vec<f64>,
    pred_a12: Vec<f64>,
    pred_b: Vec<f64>,
    pred_horizon_s: f64,
    counters: ModalCounters,
}

impl<'a> ModalStepper<'a> {
    /// Starts from the static equilibrium of the reduced model under the pantographs' static
    /// forces (and `forces`), with the tension-only droppers resolved.
    ///
    /// # Errors
    /// [`ModalError`] for invalid settings, a pantograph that cannot be prepared, or a static
    /// start whose active set does not settle.
    pub fn new(
        model: &'a ReducedModel,
        pantographs: &[(Pantograph, f64)],
        forces: &[MovingForce],
        settings: ModalSettings,
    ) -> Result<Self, ModalError> {
        let slots: Vec<_> = pantographs
            .iter()
            .map(|(p, x)| (p.clone(), *x, Coupling::Chain))
            .collect();
        Self::with_couplings(model, &slots, forces, settings)
    }

    /// As [`ModalStepper::new`], with each pantograph's [`Coupling`]. External slots start
    /// from the same static state as a simulated pantograph (the pantograph's static force at
    /// the settings' speed): a `Force` slot's input starts at that force, a `Head` slot's at 0.
    ///
    /// # Errors
    /// As [`ModalStepper::new`].
    pub fn with_couplings(
        model: &'a ReducedModel,
        pantographs: &[(Pantograph, f64, Coupling)],
        forces: &[MovingForce],
        settings: ModalSettings,
    ) -> Result<Self, ModalError> {
        if settings.dt_s.is_nan() || settings.dt_s <= 0.0 {
            return Err(ModalError::Invalid(format!(
                "time step {} s",
                settings.dt_s
            )));
        }
        let m = model.mode_count();
        let coef: Vec<_> = model
            .omega2
            .iter()
            .zip(&model.damping_per_s)
            .map(|(w2, c)| mode_step(*w2, *c, settings.dt_s, settings.scheme))
            .collect();
        let col = |f: fn(&super::discretise::ModeStep) -> f64| coef.iter().map(f).collect();
        let np = pantographs.len();
        let nd = model.droppers.len();
        let cap = np + settings.max_slack_droppers.min(nd);
        let mut slots = Vec::with_capacity(np);
        for (p, x0, coupling) in pantographs {
            let dynamics = ChainDynamics::new(p, settings.speed_mps, &settings.chain_newmark)?;
            let input = match coupling {
                Coupling::Force => dynamics.static_force_n,
                Coupling::Chain | Coupling::Head => 0.0,
            };
            let n = dynamics.dof_count();
            let control = match coupling {
                Coupling::Chain => p.control.map(|c| {
                    ForceController::new(&c, dynamics.static_force_n, settings.chain_newmark.dt_s)
                }),
                Coupling::Force | Coupling::Head => None,
            };
            let mut row = vec![0.0; m];
            model.contact_row_into(*x0, &mut row);
            let vec = model.contact_vector(*x0);
            slots.push(Slot {
                coupling: *coupling,
                input,
                dynamics,
                q: vec![0.0; n],
                v: vec![0.0; n],
                a: vec![0.0; n],
                q_bar: vec![0.0; n],
                r: vec![0.0; n],
                start_x_m: *x0,
                head_static_height_m: 0.0,
                force_n: 0.0,
                in_contact: true,
                static_cw_m: 0.0,
                head_free_m: 0.0,
                row,
                weights: model.contact_weights(*x0),
                vec,
                control,
            });
        }
        let ratio0 = model
            .droppers
            .first()
            .map(|d| d.damping_n_s_per_m / d.stiffness_n_per_m);
        let dropper_ratio_s = ratio0.filter(|r| {
            model.droppers.iter().all(|d| {
                (d.damping_n_s_per_m - r * d.stiffness_n_per_m).abs()
                    <= 1e-12 * d.damping_n_s_per_m.abs().max(1e-300)
            })
        });
        let mut s = Self {
            model,
            settings,
            a11: col(|c| c.a[0][0]),
            a12: col(|c| c.a[0][1]),
            a21: col(|c| c.a[1][0]),
            a22: col(|c| c.a[1][1]),
            b0q: col(|c| c.b0[0]),
            b0v: col(|c| c.b0[1]),
            b1q: col(|c| c.b1[0]),
            b1v: col(|c| c.b1[1]),
            q: vec![0.0; m],
            v: vec![0.0; m],
            q_pred: vec![0.0; m],
            v_pred: vec![0.0; m],
            p_prev: vec![0.0; m],
            p_ext: vec![0.0; m],
            g: vec![0.0; m],
            z: vec![0.0; m],
            z_pred: vec![0.0; m],
            b1z: match dropper_ratio_s {
                Some(ratio) => coef.iter().map(|c| c.b1[0] + ratio * c.b1[1]).collect(),
                None => Vec::new(),
            },
            row_tmp: vec![0.0; m],
            lanes: vec![[0.0; 8]; prepare::lane_count(np, cap - np)],
            checks: DropperChecks::new(&model.dropper_rows, m, nd, dropper_ratio_s.is_some()),
            pair_lo: Vec::new(),
            pair_hi: Vec::new(),
            pair_off: Vec::new(),
            pair_val: Vec::new(),
            cc: vec![0.0; np * np],
            c_free: vec![0.0; np],
            cd: vec![0.0; np * nd],
            dc: vec![0.0; np * nd],
            cd_stamp: vec![0; np * nd],
            entries: entries::EntryCache::new(np, nd),
            d_free: vec![0.0; nd],
            d_free_stamp: vec![0; nd],
            active: Vec::with_capacity(cap),
            active_vec: Vec::with_capacity(cap),
            active_band: BandIndex::with_capacity(cap),
            mat: vec![0.0; cap * cap],
            rhs: vec![0.0; cap],
            slots,
            slack: vec![false; nd],
            slack_list: Vec::with_capacity(nd),
            checked: Vec::with_capacity(nd),
            dropper_x_m: (0..nd).map(|d| model.dropper_x_m(d)).collect(),
            dropper_vecs: (0..nd).map(|d| model.dropper_vector(d)).collect(),
            mark: vec![0; nd],
            stamp: 0,
            dropper_ratio_s,
            forces: forces.to_vec(),
            time_s: 0.0,
            distance_m: 0.0,
            pred_a11: Vec::new(),
            pred_a12: Vec::new(),
            pred_b: Vec::new(),
            pred_horizon_s: 0.0,
            counters: ModalCounters::default(),
        };
        // A slack dropper of one pantograph meets, in the interface system, the slack
        // droppers of every other: the table reaches across the train as well.
        let starts = s
            .slots
            .iter()
            .map(|p| p.start_x_m)
            .chain(s.forces.iter().map(|f| f.start_x_m));
        let (lo, hi) = starts.fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), x| {
            (lo.min(x), hi.max(x))
        });
        let spread_m = if hi >= lo { hi - lo } else { 0.0 };
        s.build_pair_table(settings.window_behind_m + settings.window_ahead_m + spread_m);
        s.static_start()?;
        Ok(s)
    }

    /// Fills the dropper–dropper table for pairs closer than `reach` \[m\] (at construction: the
    /// two windows together plus the spread of the pantographs, the farthest apart two
    /// checked droppers can be).
    fn build_pair_table(&mut self, reach: f64) {
        let nd = self.model.droppers.len();
        let x = &self.dropper_x_m;
        let (mut lo, mut hi, mut off, mut val) = (
            Vec::with_capacity(nd),
            Vec::with_capacity(nd),
            Vec::with_capacity(nd),
            Vec::new(),
        );
        for d in 0..nd {
            let a = x.partition_point(|&xj| xj < x[d] - reach);
            let b = x.partition_point(|&xj| xj <= x[d] + reach);
            lo.push(a);
            hi.push(b);
            off.push(val.len());
            for d2 in a..b {
                val.push(self.dropper_pair_exact(d, d2));
            }
        }
        (self.pair_lo, self.pair_hi, self.pair_off, self.pair_val) = (lo, hi, off, val);
    }

    /// Entry (dropper row d, dropper column d2) of the interface system without the identity:
    /// the force of dropper d per unit force of dropper d2 through the step's b₁ and the
    /// residual flexibility.
    fn dropper_pair_exact(&self, d: usize, d2: usize) -> f64 {
        let m = self.model.mode_count();
        let e = self.model.droppers[d];
        let (r, r2) = (
            &self.model.dropper_row(d)[..m],
            &self.model.dropper_row(d2)[..m],
        );
        let res = self
            .model
            .residual
            .between(&self.dropper_vecs[d], &self.dropper_vecs[d2]);
        if self.dropper_ratio_s.is_some() {
            e.stiffness_n_per_m * (dot3(r, &self.b1z[..m], r2) + res)
        } else {
            e.stiffness_n_per_m * (dot3(r, &self.b1q[..m], r2) + res)
                + e.damping_n_s_per_m * dot3(r, &self.b1v[..m], r2)
        }
    }

    /// [`ModalStepper::dropper_pair_exact`] from the table, or computed outside its reach.
    #[inline]
    fn dropper_pair(&self, d: usize, d2: usize) -> f64 {
        if (self.pair_lo[d]..self.pair_hi[d]).contains(&d2) {
            self.pair_val[self.pair_off[d] + d2 - self.pair_lo[d]]
        } else {
            self.dropper_pair_exact(d, d2)
        }
    }

    /// Static equilibrium with the pantographs' static forces: q = Ω⁻²(p + Σ r_d s_d), the
    /// slack set of the droppers iterated to a fixed point (all droppers checked: set-up time).
    fn static_start(&mut self) -> Result<(), ModalError> {
        let m = self.model.mode_count();
        let mut p = vec![0.0; m];
        for s in &self.slots {
            let f0 = s.dynamics.static_force_n;
            for k in 0..m {
                p[k] += f0 * s.row[k];
            }
        }
        for f in &self.forces {
            self.model.contact_row_into(f.start_x_m, &mut self.row_tmp);
            for k in 0..m {
                p[k] += f.force_n * self.row_tmp[k];
            }
        }
        let q0: Vec<f64> = (0..m).map(|k| p[k] / self.model.omega2[k]).collect();
        let nd = self.model.droppers.len();
        let mut slack = vec![false; nd];
        let mut s_vals: Vec<f64> = Vec::new();
        let mut q = q0.clone();
        let mut settled = false;
        let res = &self.model.residual;
        let contact_vecs: Vec<(InterfaceVector, f64)> = self
            .slots
            .iter()
            .map(|s| (s.vec, s.dynamics.static_force_n))
            .chain(
                self.forces
                    .iter()
                    .map(|f| (self.model.contact_vector(f.start_x_m), f.force_n)),
            )
            .collect();
        for pass in 0..200 {
            let list: Vec<usize> = (0..nd).filter(|&d| slack[d]).collect();
            let n = list.len();
            let mut a = nalgebra::DMatrix::<f64>::zeros(n, n);
            let mut b = nalgebra::DVector::<f64>::zeros(n);
            for (i, &d) in list.iter().enumerate() {
                let e = self.model.droppers[d];
                let rd = self.model.dropper_row(d);
                let vd = self.dropper_vecs[d];
                a[(i, i)] += 1.0;
                for (j, &dj) in list.iter().enumerate() {
                    let rj = self.model.dropper_row(dj);
                    let gij: f64 = (0..m).map(|k| rd[k] * rj[k] / self.model.omega2[k]).sum();
                    a[(i, j)] -= e.stiffness_n_per_m
                        * (gij + res.between(&vd, &self.model.dropper_vector(dj)));
                }
                let ures: f64 = contact_vecs
                    .iter()
                    .map(|(v, f)| f * res.between(&vd, v))
                    .sum();
                b[i] = -e.tension_n + e.stiffness_n_per_m * (dot(rd, &q0) + ures);
            }
            s_vals = if n > 0 {
                a.lu()
                    .solve(&b)
                    .ok_or(ModalError::StaticStart { iterations: 0 })?
                    .iter()
                    .copied()
                    .collect()
            } else {
                Vec::new()
            };
            q.copy_from_slice(&q0);
            for (i, &d) in list.iter().enumerate() {
                let rd = self.model.dropper_row(d);
                for k in 0..m {
                    q[k] += s_vals[i] * rd[k] / self.model.omega2[k];
                }
            }
            let mut changed = false;
            for d in 0..nd {
                // Block pivots first, then one flip per pass (least index), as in the step.
                if pass >= BLOCK_PIVOT_PASSES && changed {
                    break;
                }
                let e = self.model.droppers[d];
                let vd = self.dropper_vecs[d];
                let ures: f64 = contact_vecs
                    .iter()
                    .map(|(v, f)| f * res.between(&vd, v))
                    .sum::<f64>()
                    + list
                        .iter()
                        .zip(&s_vals)
                        .map(|(&dj, sj)| sj * res.between(&vd, &self.model.dropper_vector(dj)))
                        .sum::<f64>();
                let t =
                    e.tension_n - e.stiffness_n_per_m * (dot(self.model.dropper_row(d), &q) + ures);
                if (t < 0.0) != slack[d] {
                    slack[d] = t < 0.0;
                    changed = true;
                }
            }
            if !changed {
                settled = true;
                break;
            }
        }
        if !settled {
            return Err(ModalError::StaticStart { iterations: 200 });
        }
        if slack.iter().filter(|s| **s).count() > self.settings.max_slack_droppers {
            return Err(ModalError::Invalid(format!(
                "more droppers slack at the static start than max_slack_droppers = {}",
                self.settings.max_slack_droppers
            )));
        }
        self.q.copy_from_slice(&q);
        self.v.iter_mut().for_each(|v| *v = 0.0);
        for k in 0..m {
            self.p_prev[k] = q[k] * self.model.omega2[k];
        }
        self.slack = slack;
        self.slack_list.clear();
        for d in 0..nd {
            if self.slack[d] {
                self.slack_list.push(d);
            }
        }
        // The interface forces of the static state (for the residual flexibility).
        self.active.clear();
        self.active_vec.clear();
        let np = self.slots.len();
        let mut k = 0;
        for (p, s) in self.slots.iter().enumerate() {
            self.active.push(p);
            self.active_vec.push(s.vec);
            self.rhs[k] = s.dynamics.static_force_n;
            k += 1;
        }
        for (&d, sv) in self.slack_list.iter().zip(&s_vals) {
            self.active.push(np + d);
            self.active_vec.push(self.dropper_vecs[d]);
            self.rhs[k] = *sv;
            k += 1;
        }
        let _ = contact_vecs;
        for i in 0..self.slots.len() {
            let s = &self.slots[i];
            let mut cw = self.model.static_cw_height_m(s.start_x_m) + dot(&s.row, &self.q);
            cw += self.residual_at(&s.vec);
            for f in &self.forces {
                cw += f.force_n
                    * self
                        .model
                        .residual
                        .between(&s.vec, &self.model.contact_vector(f.start_x_m));
            }
            let s = &mut self.slots[i];
            s.head_static_height_m =
                cw + s.dynamics.static_force_n / s.dynamics.contact_stiffness_n_per_m;
            s.force_n = s.dynamics.static_force_n;
        }
        Ok(())
    }

    /// The model.
    pub fn model(&self) -> &ReducedModel {
        self.model
    }

    /// Time \[s\].
    pub fn time_s(&self) -> f64 {
        self.time_s
    }

    /// Counters so far.
    pub fn counters(&self) -> ModalCounters {
        let checks = self.checks.counters();
        ModalCounters {
            drift_checks: checks.drift,
            single_checks: checks.single,
            exact_checks: checks.exact,
            entry_stations: self.entries.computed(),
            ..self.counters
        }
    }

    /// Modal displacements.
    pub fn modal_displacement(&self) -> &[f64] {
        &self.q
    }

    /// Number of pantographs.
    pub fn pantograph_count(&self) -> usize {
        self.slots.len()
    }

    /// Contact-point position of pantograph `i` \[m\].
    pub fn pantograph_x_m(&self, i: usize) -> f64 {
        self.slots[i].start_x_m + self.distance_m
    }

    /// Distance the train has travelled since the start \[m\].
    pub fn distance_m(&self) -> f64 {
        self.distance_m
    }

    /// Train speed used by the next step [m/s].
    pub fn speed_mps(&self) -> f64 {
        self.settings.speed_mps
    }

    /// Sets the train speed for the following steps (speed profiles). The pantographs' static
    /// and aerodynamic forces stay those of the speed the stepper was built with.
    ///
    /// # Real-time
    /// Real-time safe.
    pub fn set_speed_mps(&mut self, speed_mps: f64) {
        self.settings.speed_mps = speed_mps;
    }

    /// Coupling of pantograph `i`.
    pub fn coupling(&self, i: usize) -> Coupling {
        self.slots[i].coupling
    }

    /// Static contact force of pantograph `i` at the start \[N\].
    pub fn static_force_n(&self, i: usize) -> f64 {
        self.slots[i].dynamics.static_force_n
    }

    /// Sets the contact force \[N\] that a [`Coupling::Force`] slot applies in the next step
    /// (ignored by other slots).
    ///
    /// # Real-time
    /// Real-time safe.
    pub fn set_force_input(&mut self, i: usize, force_n: f64) {
        self.slots[i].input = force_n;
    }

    /// Sets the head displacement from its static pose \[m\] that a [`Coupling::Head`] slot has
    /// at the end of the next step (ignored by other slots).
    ///
    /// # Real-time
    /// Real-time safe.
    pub fn set_head_input(&mut self, i: usize, head_displacement_m: f64) {
        self.slots[i].input = head_displacement_m;
    }

    /// Absolute contact-wire height at pantograph `i`'s contact point now \[m\]: the static
    /// shape plus the modal and residual displacement.
    ///
    /// # Real-time
    /// Real-time safe: O(modes + active interface forces).
    pub fn cw_height_at_pantograph_m(&self, i: usize) -> f64 {
        let x = self.pantograph_x_m(i);
        self.model.static_cw_height_m(x) + self.cw_displacement_m(x)
    }

    /// What the emulator reads at pantograph `i`'s contact point after a step, each row's dot
    /// computed once: the values of [`ModalStepper::cw_height_at_pantograph_m`],
    /// [`ModalStepper::cw_modal_height_at_pantograph_m`] and [`ModalStepper::cw_velocity_mps`]
    /// there, bit for bit (the same dots summed in the same order), for half the reads of the
    /// mode rows and a third of those of q.
    ///
    /// # Real-time
    /// Real-time safe: O(modes + active interface forces).
    pub fn contact_readout(&self, i: usize) -> ContactReadout {
        let x = self.pantograph_x_m(i);
        let rows = self.contact_rows(x);
        let (wq, wv) = (
            rows.map(|(w, r)| w * dot(r, &self.q)),
            rows.map(|(w, r)| w * dot(r, &self.v)),
        );
        let modal: f64 = wq.iter().sum();
        let static_m = self.model.static_cw_height_m(x);
        let displacement = modal + self.residual_at(&self.model.contact_vector(x));
        ContactReadout {
            static_height_m: static_m,
            height_m: static_m + displacement,
            modal_height_m: static_m + modal,
            velocity_mps: wv.iter().sum(),
        }
    }

    /// The part of [`ModalStepper::cw_height_at_pantograph_m`] carried by the kept modes \[m\]
    /// (static shape plus modal displacement, without the residual flexibility's quasi-static
    /// response to the interface forces).
    ///
    /// # Real-time
    /// Real-time safe: O(modes).
    pub fn cw_modal_height_at_pantograph_m(&self, i: usize) -> f64 {
        let x = self.pantograph_x_m(i);
        let modal: f64 = self
            .contact_rows(x)
            .iter()
            .map(|(w, r)| w * dot(r, &self.q))
            .sum();
        self.model.static_cw_height_m(x) + modal
    }

    /// Static CW height where pantograph `i`'s contact point will be `ahead_s` seconds from
    /// now at the present speed \[m\] (the geometry the pantograph is about to meet: exact).
    ///
    /// # Real-time
    /// Real-time safe.
    pub fn static_cw_height_ahead_m(&self, i: usize, ahead_s: f64) -> f64 {
        let x = (self.pantograph_x_m(i) + self.settings.speed_mps * ahead_s)
            .clamp(0.0, self.model.length_m());
        self.model.static_cw_height_m(x)
    }

    /// Predicted modal CW displacement at pantograph `i`'s contact point `ahead_s` seconds
    /// from now \[m\]: the modal displacement where the contact point will be, extrapolated to
    /// first order in time (q + q̇·t). The residual flexibility's part is left out (it answers
    /// the future force, unknown here), as is the static shape
    /// ([`ModalStepper::static_cw_height_ahead_m`]).
    ///
    /// # Real-time
    /// Real-time safe: O(modes).
    pub fn cw_modal_prediction_m(&self, i: usize, ahead_s: f64) -> f64 {
        let x = (self.pantograph_x_m(i) + self.settings.speed_mps * ahead_s)
            .clamp(0.0, self.model.length_m());
        self.contact_rows(x)
            .iter()
            .map(|(w, r)| w * (dot(r, &self.q) + ahead_s * dot(r, &self.v)))
            .sum()
    }

    /// Sets the horizon τ of [`ModalStepper::cw_modal_forecast_m`] and computes each mode's
    /// exact response over it (set-up time: allocates).
    pub fn set_prediction_horizon_s(&mut self, horizon_s: f64) {
        let m = self.model.mode_count();
        self.pred_a11 = Vec::with_capacity(m);
        self.pred_a12 = Vec::with_capacity(m);
        self.pred_b = Vec::with_capacity(m);
        for k in 0..m {
            let c = mode_step(
                self.model.omega2[k],
                self.model.damping_per_s[k],
                horizon_s.max(1e-12),
                ModalScheme::Exact,
            );
            self.pred_a11.push(c.a[0][0]);
            self.pred_a12.push(c.a[0][1]);
            self.pred_b.push(c.b0[0] + c.b1[0]);
        }
        self.pred_horizon_s = horizon_s;
    }

    /// Forecast of the modal CW displacement at pantograph `i`'s contact point one horizon τ
    /// ahead ([`ModalStepper::set_prediction_horizon_s`]) \[m\]: each mode propagated exactly over
    /// τ with its present modal force held (no amplification of the high modes, unlike a
    /// Taylor extrapolation), read where the contact point will be. Without a horizon set, the
    /// first-order extrapolation [`ModalStepper::cw_modal_prediction_m`] over 0 s.
    ///
    /// # Real-time
    /// Real-time safe: O(modes).
    pub fn cw_modal_forecast_m(&self, i: usize) -> f64 {
        if self.pred_a11.is_empty() {
            return self.cw_modal_prediction_m(i, 0.0);
        }
        let tau = self.pred_horizon_s;
        let x = (self.pantograph_x_m(i) + self.settings.speed_mps * tau)
            .clamp(0.0, self.model.length_m());
        // The forecast modal displacement in chunks on the stack, each chunk read by the four
        // rows with the vectorised dot (no allocation, one pass over the modes).
        const CHUNK: usize = 64;
        let rows = self.contact_rows(x);
        let m = self.q.len();
        let (a11, a12, b) = (&self.pred_a11[..m], &self.pred_a12[..m], &self.pred_b[..m]);
        let (q, v, p) = (&self.q[..m], &self.v[..m], &self.p_prev[..m]);
        let mut acc = [0.0f64; 4];
        let mut f = [0.0f64; CHUNK];
        let mut start = 0;
        while start < m {
            let end = (start + CHUNK).min(m);
            let f = &mut f[..end - start];
            for (j, fk) in f.iter_mut().enumerate() {
                let k = start + j;
                *fk = a11[k] * q[k] + a12[k] * v[k] + b[k] * p[k];
            }
            for (a, (_, r)) in acc.iter_mut().zip(&rows) {
                *a += dot(&r[start..end], f);
            }
            start = end;
        }
        rows.iter().zip(&acc).map(|((w, _), a)| w * a).sum()
    }

    /// Vertical velocity of the contact wire at `x_m` [m/s]: the modal part (the residual
    /// flexibility is quasi-static and adds no velocity of its own here).
    ///
    /// # Real-time
    /// Real-time safe: O(modes).
    pub fn cw_velocity_mps(&self, x_m: f64) -> f64 {
        self.contact_rows(x_m)
            .iter()
            .map(|(w, r)| w * dot(r, &self.v))
            .sum()
    }

    /// Static height of pantograph `i`'s head at the start \[m\] (absolute).
    pub fn head_static_height_m(&self, i: usize) -> f64 {
        self.slots[i].head_static_height_m
    }

    /// Whether pantograph `i` is in contact after the last step (a `Force` slot always is).
    pub fn in_contact(&self, i: usize) -> bool {
        self.slots[i].in_contact
    }

    /// Contact force of pantograph `i` \[N\].
    pub fn contact_force_n(&self, i: usize) -> f64 {
        self.slots[i].force_n
    }

    /// Actuator force of active pantograph `i` during the last step, upwards \[N\]
    /// (`None`: a passive pantograph, or one on the rig).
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

    /// Head displacement of pantograph `i` from its static pose \[m\].
    /// (For a `Head` slot, its input; for a `Force` slot, 0: the head is on the rig.)
    pub fn head_displacement_m(&self, i: usize) -> f64 {
        let s = &self.slots[i];
        match s.coupling {
            Coupling::Chain => s.q[0],
            Coupling::Head => s.input,
            Coupling::Force => 0.0,
        }
    }

    /// The four Hermite-weighted CW mode rows at `x_m`: (w, θ at the element's first station,
    /// w, θ at its second), each with its shape-function weight.
    fn contact_rows(&self, x_m: f64) -> [(f64, &[f64]); 4] {
        let (e, w) = self.model.contact_weights(x_m);
        [
            (w[0], self.model.cw_w_row(e)),
            (w[1], self.model.cw_rot_row(e)),
            (w[2], self.model.cw_w_row(e + 1)),
            (w[3], self.model.cw_rot_row(e + 1)),
        ]
    }

    /// Quasi-static displacement R·f of the current interface forces along `v` \[m\].
    fn residual_at(&self, v: &InterfaceVector) -> f64 {
        let res = &self.model.residual;
        self.active_vec
            .iter()
            .zip(&self.rhs)
            .map(|(a, f)| f * res.between(v, a))
            .sum()
    }

    /// Modal velocities.
    pub fn modal_velocity(&self) -> &[f64] {
        &self.v
    }

    /// The residual flexibility's part of the CW displacement at station `s` \[m\]: what
    /// [`Self::cw_station_displacement_m`] adds to the modes' `cw_w_row(s)·q`.
    pub fn cw_station_residual_m(&self, s: usize) -> f64 {
        self.residual_at(&self.model.station_vector(s))
    }

    /// Whether dropper `d` is slack now.
    pub fn dropper_slack(&self, d: usize) -> bool {
        self.slack[d]
    }

    /// The residual flexibility's part of dropper `d`'s elongation \[m\]: what the taut tension
    /// adds to the modes' `dropper_row(d)·q`.
    pub fn dropper_residual_m(&self, d: usize) -> f64 {
        self.residual_at(&self.dropper_vecs[d])
    }

    /// Contact-wire displacement at station `s` \[m\] (modes plus residual flexibility).
    pub fn cw_station_displacement_m(&self, s: usize) -> f64 {
        dot(self.model.cw_w_row(s), &self.q) + self.residual_at(&self.model.station_vector(s))
    }

    /// Contact-wire displacement at `x_m` \[m\] (allocation-free).
    pub fn cw_displacement_m(&self, x_m: f64) -> f64 {
        let modal: f64 = self
            .contact_rows(x_m)
            .iter()
            .map(|(w, r)| w * dot(r, &self.q))
            .sum();
        modal + self.residual_at(&self.model.contact_vector(x_m))
    }

    /// Dropper forces now (0 when slack) \[N\]. O(droppers × modes): not for the cycle.
    pub fn dropper_forces_into(&self, out: &mut [f64]) {
        for (d, o) in out.iter_mut().enumerate() {
            *o = if self.slack[d] {
                0.0
            } else {
                self.taut_tension_n(d).max(0.0)
            };
        }
    }

    /// Number of slack droppers now.
    pub fn slack_count(&self) -> usize {
        self.slack_list.len()
    }

    /// Tension dropper `d` would carry if taut, with the current state \[N\].
    fn taut_tension_n(&self, d: usize) -> f64 {
        let e = self.model.droppers[d];
        let r = self.model.dropper_row(d);
        let ures = self.residual_at(&self.dropper_vecs[d]);
        e.tension_n
            - e.stiffness_n_per_m * (dot(r, &self.q) + ures)
            - e.damping_n_s_per_m * dot(r, &self.v)
    }

    /// The tension dropper `d` would carry if taut, as the step's exact check computes it:
    /// its single-precision row against the state the checks read (z when the droppers share
    /// one c/k), a quarter of the bytes of [`ModalStepper::taut_tension_n`] then.
    fn checked_tension_n(&self, d: usize) -> f64 {
        let e = self.model.droppers[d];
        let r = self.checks.row(d);
        let ures = self.residual_at(&self.dropper_vecs[d]);
        match self.dropper_ratio_s {
            Some(_) => e.tension_n - e.stiffness_n_per_m * (dot_f32(r, &self.z) + ures),
            None => {
                e.tension_n
                    - e.stiffness_n_per_m * (dot_f32(r, &self.q) + ures)
                    - e.damping_n_s_per_m * dot_f32(r, &self.v)
            }
        }
    }

    /// Droppers outside every pantograph's window that would be slack now (the window claim
    /// checked, with the step's own check). O(droppers × modes): offline use, not for the
    /// cycle.
    pub fn slack_outside_window(&self) -> usize {
        (0..self.model.droppers.len())
            .filter(|&d| !self.slack[d] && !self.in_window(d) && self.checked_tension_n(d) < 0.0)
            .count()
    }

    fn in_window(&self, d: usize) -> bool {
        let x = self.dropper_x_m[d];
        let starts = self.slots.iter().map(|s| s.start_x_m);
        starts
            .chain(self.forces.iter().map(|f| f.start_x_m))
            .any(|x0| {
                let xp = x0 + self.distance_m;
                x >= xp - self.settings.window_behind_m && x <= xp + self.settings.window_ahead_m
            })
    }

    /// Advances one time step; returns the active-set iterations it took.
    ///
    /// # Errors
    /// [`SimulationError::OffLine`] when a pantograph or force leaves the line,
    /// [`SimulationError::ActiveSet`] when the active set does not settle or more droppers go
    /// slack than the settings allow, [`SimulationError::Singular`], and
    /// [`SimulationError::NonFinite`].
    ///
    /// # Real-time
    /// Allocation-free.
    pub fn step(&mut self) -> Result<usize, SimulationError> {
        #[cfg(target_arch = "x86_64")]
        {
            if std::arch::is_x86_feature_detected!("avx2") {
                // SAFETY: AVX2 is available on this CPU (checked just above).
                return unsafe { self.step_avx2() };
            }
        }
        self.step_body()
    }

    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2")]
    unsafe fn step_avx2(&mut self) -> Result<usize, SimulationError> {
        self.step_body()
    }

    #[inline(always)]
    fn step_body(&mut self) -> Result<usize, SimulationError> {
        let m = self.model.mode_count();
        let np = self.slots.len();
        let nd = self.model.droppers.len();
        let step_index = self.counters.steps;
        let t_new = self.time_s + self.settings.dt_s;
        let length_m = self.model.length_m();
        // Distance travelled at n+1 (speed profiles change the speed between steps).
        let d_new = self.distance_m + self.settings.speed_mps * self.settings.dt_s;

        // External moving forces at n+1 (p_ext stays zero without them).
        let moving_forces = !self.forces.is_empty();
        if moving_forces {
            self.p_ext.iter_mut().for_each(|x| *x = 0.0);
        }
        for (i, f) in self.forces.iter().enumerate() {
            let x = f.start_x_m + d_new;
            if !(0.0..=length_m).contains(&x) {
                return Err(SimulationError::OffLine {
                    index: np + i,
                    x_m: x,
                    length_m,
                });
            }
            self.model.contact_row_into(x, &mut self.row_tmp);
            for k in 0..m {
                self.p_ext[k] += f.force_n * self.row_tmp[k];
            }
        }
        // Pantograph predictions and the contact rows' weights at the new position.
        let nm = self.settings.chain_newmark;
        for (i, s) in self.slots.iter_mut().enumerate() {
            let x = s.start_x_m + d_new;
            if !(0.0..=length_m).contains(&x) {
                return Err(SimulationError::OffLine {
                    index: i,
                    x_m: x,
                    length_m,
                });
            }
            match s.coupling {
                Coupling::Chain => {
                    chain_predict(s, &nm);
                    if let Some(c) = &mut s.control {
                        let (mass, force_n) = (c.acts_on(), c.apply());
                        chain_add_force(s, mass, force_n);
                    }
                    s.head_free_m =
                        s.q_bar[0] + s.dynamics.head_flexibility() * s.dynamics.static_force_n;
                }
                Coupling::Head => s.head_free_m = s.input,
                Coupling::Force => s.in_contact = true,
            }
            s.weights = self.model.contact_weights(x);
            s.vec = self.model.contact_vector(x);
            s.static_cw_m = self.model.static_cw_height_m(x);
        }
        // The free response, the contact rows and the interface products constant over the
        // step's iterations, in one pass over the modes (`prepare`).
        self.stamp = self.stamp.wrapping_add(1);
        self.prepare_pass(moving_forces);
        // Droppers to check: the windows, and every slack dropper.
        self.checked.clear();
        let np_all = self.slots.len() + self.forces.len();
        for i in 0..np_all {
            let xp = if i < self.slots.len() {
                self.slots[i].start_x_m
            } else {
                self.forces[i - self.slots.len()].start_x_m
            } + d_new;
            let lo = self
                .dropper_x_m
                .partition_point(|&x| x < xp - self.settings.window_behind_m);
            let hi = self
                .dropper_x_m
                .partition_point(|&x| x <= xp + self.settings.window_ahead_m);
            for d in lo..hi {
                if self.mark[d] != self.stamp {
                    self.mark[d] = self.stamp;
                    self.checked.push(d);
                }
            }
        }
        for &d in &self.slack_list {
            if self.mark[d] != self.stamp {
                self.mark[d] = self.stamp;
                self.checked.push(d);
            }
        }

        let mut iterations = 0;
        loop {
            iterations += 1;
            if iterations > self.settings.max_iterations {
                return Err(SimulationError::ActiveSet {
                    step: step_index,
                    time_s: t_new,
                    iterations: iterations - 1,
                });
            }
            self.active.clear();
            self.active_vec.clear();
            for p in 0..np {
                if self.slots[p].in_contact {
                    self.active.push(p);
                    self.active_vec.push(self.slots[p].vec);
                }
            }
            for &d in &self.slack_list {
                if self.active.len() == self.active.capacity() {
                    return Err(SimulationError::ActiveSet {
                        step: step_index,
                        time_s: t_new,
                        iterations,
                    });
                }
                self.active.push(np + d);
                self.active_vec.push(self.dropper_vecs[d]);
            }
            let na = self.active.len();
            self.fill_dropper_entries();
            let model: &'a ReducedModel = self.model;
            let res = &model.residual;
            for i in 0..na {
                let a = self.active[i];
                for j in 0..na {
                    self.mat[i * na + j] = 0.0;
                }
                if a < np && self.slots[a].coupling == Coupling::Force {
                    // A given force: the identity row.
                    self.mat[i * na + i] = 1.0;
                    self.rhs[i] = self.slots[a].input;
                } else if a < np {
                    let s = &self.slots[a];
                    let kc = s.dynamics.contact_stiffness_n_per_m;
                    let flex = match s.coupling {
                        Coupling::Chain => s.dynamics.head_flexibility(),
                        Coupling::Head | Coupling::Force => 0.0,
                    };
                    self.mat[i * na + i] += 1.0 + kc * flex;
                    for j in 0..na {
                        let b = self.active[j];
                        let c = if b < np {
                            self.cc[a * np + b]
                        } else {
                            self.cd[a * nd + b - np]
                        };
                        self.mat[i * na + j] += kc * c;
                    }
                    self.rhs[i] = kc
                        * (s.head_static_height_m + s.head_free_m - s.static_cw_m - self.c_free[a]);
                } else {
                    let d = a - np;
                    self.mat[i * na + i] += 1.0;
                    for j in 0..na {
                        let b = self.active[j];
                        let c = if b < np {
                            self.dc[b * nd + d]
                        } else {
                            self.dropper_pair(d, b - np)
                        };
                        self.mat[i * na + j] -= c;
                    }
                    self.rhs[i] = -self.model.droppers[d].tension_n + self.d_free[d];
                }
            }
            if na > 0 && !lu_solve_in_place(&mut self.mat[..na * na], na, &mut self.rhs[..na]) {
                return Err(SimulationError::Singular { step: step_index });
            }
            self.active_band.rebuild(&self.active_vec);
            // q = q̃ + b₁ ∘ Σ rⱼ fⱼ, a block of modes at a time: g of the block is summed over
            // the active rows (in their order, as a pass per row would) and used while it is
            // still in the L1 cache.
            {
                let model: &'a ReducedModel = self.model;
                let (q_pred, v_pred, g) = (&self.q_pred[..m], &self.v_pred[..m], &mut self.g[..m]);
                let (b1q, b1v) = (&self.b1q[..m], &self.b1v[..m]);
                let (q, v, z) = (&mut self.q[..m], &mut self.v[..m], &mut self.z[..m]);
                let buf = self.checks.update_mut();
                let (sq, sv) = (&mut buf.state[..m], buf.state_v);
                let (state_sq, drift_sq, v_sq) = (buf.state_sq, buf.drift_sq, buf.v_sq);
                let (active, rhs, slots) = (&self.active, &self.rhs, &self.slots);
                let ratio = self.dropper_ratio_s;
                let mut lo = 0;
                while lo < m {
                    let hi = (lo + UPDATE_BLOCK).min(m);
                    let gb = &mut g[lo..hi];
                    gb.iter_mut().for_each(|x| *x = 0.0);
                    for (j, &a) in active.iter().enumerate() {
                        let f = rhs[j];
                        let r = if a < np {
                            &slots[a].row[lo..hi]
                        } else {
                            &model.dropper_row(a - np)[lo..hi]
                        };
                        for (g, r) in gb.iter_mut().zip(r) {
                            *g += f * r;
                        }
                    }
                    // The new state, a check block at a time, and per block the sums of
                    // squares the dropper checks' bounds need (the block is in the L1 cache).
                    for c0 in (lo..hi).step_by(CHECK_BLOCK) {
                        let c1 = (c0 + CHECK_BLOCK).min(hi);
                        let b = c0 / CHECK_BLOCK;
                        match ratio {
                            // z = q + (c/k)·q̇ for the fused dropper checks, in the same pass.
                            Some(ratio) => {
                                let mut old = [0.0f64; CHECK_BLOCK];
                                let old = &mut old[..c1 - c0];
                                old.copy_from_slice(&z[c0..c1]);
                                for k in c0..c1 {
                                    let qn = q_pred[k] + b1q[k] * g[k];
                                    let vn = v_pred[k] + b1v[k] * g[k];
                                    q[k] = qn;
                                    v[k] = vn;
                                    let zn = qn + ratio * vn;
                                    z[k] = zn;
                                    sq[k] = zn as f32;
                                }
                                state_sq[b] = dot(&z[c0..c1], &z[c0..c1]);
                                drift_sq[b] = sum_sq_diff(&z[c0..c1], old);
                            }
                            None => {
                                for k in c0..c1 {
                                    let qn = q_pred[k] + b1q[k] * g[k];
                                    let vn = v_pred[k] + b1v[k] * g[k];
                                    q[k] = qn;
                                    v[k] = vn;
                                    sq[k] = qn as f32;
                                    sv[k] = vn as f32;
                                }
                                state_sq[b] = dot(&q[c0..c1], &q[c0..c1]);
                                v_sq[b] = dot(&v[c0..c1], &v[c0..c1]);
                            }
                        }
                    }
                    lo = hi;
                }
                self.checks.updated();
            }
            for (j, &a) in self.active.iter().enumerate() {
                if a < np {
                    self.slots[a].force_n = self.rhs[j];
                }
            }
            // Active-set check, as in the full model.
            let single = iterations > BLOCK_PIVOT_PASSES;
            let mut changed = false;
            for s in self.slots.iter_mut() {
                if single && changed {
                    break;
                }
                if s.coupling == Coupling::Force {
                    continue;
                }
                if s.in_contact {
                    if s.force_n < 0.0 {
                        s.in_contact = false;
                        changed = true;
                    }
                } else {
                    s.force_n = 0.0;
                    let ures =
                        self.active_band
                            .weighted_between(res, &s.vec, &self.active_vec, &self.rhs);
                    let gap = s.head_static_height_m + s.head_free_m
                        - s.static_cw_m
                        - dot(&s.row, &self.q)
                        - ures;
                    if gap > 0.0 {
                        s.in_contact = true;
                        changed = true;
                    }
                }
            }
            for &d in &self.checked {
                if single && changed {
                    break;
                }
                let e = self.model.droppers[d];
                let vd = self.dropper_vecs[d];
                let ures = self
                    .active_band
                    .weighted_between(res, &vd, &self.active_vec, &self.rhs);
                let state = match self.dropper_ratio_s {
                    Some(_) => &self.z,
                    None => &self.q,
                };
                let want = self.checks.is_slack(d, &e, ures, state, &self.v);
                if want != self.slack[d] {
                    self.slack[d] = want;
                    changed = true;
                    if want {
                        self.slack_list.push(d);
                    } else if let Some(pos) = self.slack_list.iter().position(|&x| x == d) {
                        self.slack_list.remove(pos);
                    }
                }
            }
            if !changed {
                break;
            }
        }
        // The modal force at n+1 starts the next step: p_ext + g, or g itself without moving
        // forces (p_ext = 0), taken by swapping the buffers (g is refilled every iteration).
        if moving_forces {
            for ((p, e), g) in self.p_prev[..m]
                .iter_mut()
                .zip(&self.p_ext[..m])
                .zip(&self.g[..m])
            {
                *p = e + g;
            }
        } else {
            std::mem::swap(&mut self.p_prev, &mut self.g);
        }
        let mut lost = false;
        for s in self.slots.iter_mut() {
            if !s.in_contact {
                s.force_n = 0.0;
                lost = true;
            }
            if s.coupling == Coupling::Chain {
                let f = s.force_n;
                chain_finish(s, &nm, f);
                if let Some(c) = &mut s.control {
                    c.observe(f);
                }
            }
        }
        // The checks' sums of squares are finite only if every z (or q) is, and a finite z
        // implies a finite q: the pass over q is needed only when they are not.
        if !self.checks.state_is_finite() && !self.q.iter().all(|x| x.is_finite()) {
            return Err(SimulationError::NonFinite { step: step_index });
        }
        self.time_s = t_new;
        self.distance_m = d_new;
        let c = &mut self.counters;
        c.steps += 1;
        c.iterations += iterations;
        c.max_iterations_in_step = c.max_iterations_in_step.max(iterations);
        if lost {
            c.contact_loss_steps += 1;
        }
        c.max_slack_droppers = c.max_slack_droppers.max(self.slack_list.len());
        c.max_checked_droppers = c.max_checked_droppers.max(self.checked.len());
        Ok(iterations)
    }
}

impl ModalStepper<'_> {
    /// Fills, once per step, the entries of the interface system that involve a slack
    /// dropper and a pantograph (from the stations' products, `step_entries.rs`), and the
    /// free-response forces of the droppers that went slack during the step (those slack at
    /// its start come from the first pass).
    #[inline(always)]
    fn fill_dropper_entries(&mut self) {
        let m = self.model.mode_count();
        let nd = self.model.droppers.len();
        for j in 0..self.slack_list.len() {
            let d = self.slack_list[j];
            let e = self.model.droppers[d];
            if self.d_free_stamp[d] != self.stamp {
                let r = &self.model.dropper_row(d)[..m];
                self.d_free_stamp[d] = self.stamp;
                self.d_free[d] = match self.dropper_ratio_s {
                    Some(_) => e.stiffness_n_per_m * dot(r, &self.z_pred),
                    None => {
                        e.stiffness_n_per_m * dot(r, &self.q_pred)
                            + e.damping_n_s_per_m * dot(r, &self.v_pred)
                    }
                };
            }
            for p in 0..self.slots.len() {
                let i = p * nd + d;
                if self.cd_stamp[i] == self.stamp {
                    continue;
                }
                self.cd_stamp[i] = self.stamp;
                let (el, w) = self.slots[p].weights;
                let (a, b) = self.element_products(p, d, el);
                let sum = |k: usize| w[0] * a[k] + w[1] * a[k + 1] + w[2] * b[k] + w[3] * b[k + 1];
                // r_d·(b₁q∘r_p), r_d·(b₁z∘r_p) (or b₁v), R(p, d).
                let (rq, ry, rr) = (sum(0), sum(2), sum(4));
                self.cd[i] = rq + rr;
                self.dc[i] = match self.dropper_ratio_s {
                    Some(_) => e.stiffness_n_per_m * (ry + rr),
                    None => e.stiffness_n_per_m * (rq + rr) + e.damping_n_s_per_m * ry,
                };
            }
        }
    }
}

/// Σₖ aₖ wₖ bₖ (set-up and the rare dropper pairs outside the table).
fn dot3(a: &[f64], w: &[f64], b: &[f64]) -> f64 {
    let mut acc = [0.0f64; 4];
    let n = a.len().min(w.len()).min(b.len());
    let mut k = 0;
    while k + 4 <= n {
        for l in 0..4 {
            acc[l] += a[k + l] * w[k + l] * b[k + l];
        }
        k += 4;
    }
    let mut s = (acc[0] + acc[2]) + (acc[1] + acc[3]);
    for k in k..n {
        s += a[k] * w[k] * b[k];
    }
    s
}

/// Modes per block of the state update (g, q, v and z of a block stay in the L1 cache).
const UPDATE_BLOCK: usize = 256;

/// Modes per block of the dropper checks' bounds (divides [`UPDATE_BLOCK`]).
const CHECK_BLOCK: usize = super::check::BLOCK;
const _: () = assert!(UPDATE_BLOCK % CHECK_BLOCK == 0);

/// Active-set passes that flip every violated constraint at once (as the full model).
const BLOCK_PIVOT_PASSES: usize = 6;

/// q̄ = K̂⁻¹ [M(a0 q + a2 v + a3 a) + C(a1 q + a4 v + a5 a)] in place.
fn chain_predict(s: &mut Slot, nm: &Newmark) {
    let n = s.q.len();
    let d = &s.dynamics;
    for i in 0..n {
        let mut r = 0.0;
        for j in 0..n {
            r += d.mass[(i, j)] * (s.q[j] * nm.a0 + s.v[j] * nm.a2 + s.a[j] * nm.a3)
                + d.damping[(i, j)] * (s.q[j] * nm.a1 + s.v[j] * nm.a4 + s.a[j] * nm.a5);
        }
        s.r[i] = r;
    }
    for i in 0..n {
        let mut x = 0.0;
        for j in 0..n {
            x += d.khat_inv[(i, j)] * s.r[j];
        }
        s.q_bar[i] = x;
    }
}

/// Adds an upward force on mass `mass` during the predicted step (as `ChainState::add_force`,
/// in place).
fn chain_add_force(s: &mut Slot, mass: usize, force_n: f64) {
    for i in 0..s.q_bar.len() {
        s.q_bar[i] += s.dynamics.khat_inv[(i, mass)] * force_n;
    }
}

/// Completes the chain step with contact force `f_n` (as `ChainState::finish`, in place).
fn chain_finish(s: &mut Slot, nm: &Newmark, f_n: f64) {
    let df = f_n - s.dynamics.static_force_n;
    for i in 0..s.q.len() {
        let q_new = s.q_bar[i] - s.dynamics.khat_inv[(i, 0)] * df;
        let a_new = (q_new - s.q[i]) * nm.a0 - s.v[i] * nm.a2 - s.a[i] * nm.a3;
        s.v[i] += (s.a[i] * (1.0 - nm.gamma) + a_new * nm.gamma) * nm.dt_s;
        s.a[i] = a_new;
        s.q[i] = q_new;
    }
}

/// Solves the row-major n×n system in place by LU with partial pivoting (b ← A⁻¹b).
/// Returns false when singular.
fn lu_solve_in_place(a: &mut [f64], n: usize, b: &mut [f64]) -> bool {
    for c in 0..n {
        let mut piv = c;
        for r in c + 1..n {
            if a[r * n + c].abs() > a[piv * n + c].abs() {
                piv = r;
            }
        }
        if a[piv * n + c] == 0.0 || !a[piv * n + c].is_finite() {
            return false;
        }
        if piv != c {
            for j in 0..n {
                a.swap(c * n + j, piv * n + j);
            }
            b.swap(c, piv);
        }
        let d = a[c * n + c];
        for r in c + 1..n {
            let f = a[r * n + c] / d;
            if f != 0.0 {
                for j in c..n {
                    a[r * n + j] -= f * a[c * n + j];
                }
                b[r] -= f * b[c];
            }
        }
    }
    for c in (0..n).rev() {
        let mut x = b[c];
        for j in c + 1..n {
            x -= a[c * n + j] * b[j];
        }
        b[c] = x / a[c * n + c];
    }
    true
}

#[path = "step_prepare.rs"]
mod prepare;

#[path = "step_entries.rs"]
mod entries;

#[cfg(test)]
#[path = "step_tests.rs"]
mod tests;
